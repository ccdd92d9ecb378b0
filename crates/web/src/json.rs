//! JSON: reading the specs in the page's `data-` attributes, the saved progress and the
//! workbench settings; writing the progress and the exported answers.
//!
//! The text format is serde's, both ways: the specs are written by serde_json when the site is
//! built, and progress saved by earlier versions of the page (serde's derive through
//! `JSON.stringify`) must still load; the tests in `json/tests.rs` hold both directions to it.
//! The code is not serde's. A serde deserializer compiles its visitor machinery once for every
//! type it fills, and a derive such as nanoserde's compiles a state machine per type with a
//! local and a drop path per field: either cost the page's wasm module tens of kilobytes. Here
//! instead:
//! - [`from_str`] parses the text once, with one non-generic parser, into a [`Value`] tree, then
//!   each type takes its fields out of it with one line per field ([`FromJson`], written by hand
//!   in `json/labs.rs` for the lab types and beside the page's own types; the struct literal
//!   makes the compiler insist on every field). The parser follows the JSON grammar strictly,
//!   reads numbers with Rust's correctly rounded reader (as `JSON.parse` reads them), and
//!   refuses nesting deeper than [`MAX_DEPTH`], so that hostile text costs a bounded stack and
//!   gives an error, never a panic.
//! - [`to_string`] writes through [`ToJson`], a few lines per type over one [`Writer`], in the
//!   layout of serde_json and `JSON.stringify` (compact, or indented by two spaces), with
//!   numbers as `JSON.stringify` writes them: the page writes the text it wrote before.
//!
//! Field names, defaults and strictness are serde's: a missing field takes the default that the
//! serde attributes give, a spec with an unknown or repeated field is refused (serde's
//! `deny_unknown_fields`), and saved progress ignores what it does not know. Where the page
//! follows `JSON.parse` rather than serde_json: of a key repeated in progress the last wins, a
//! number too large for `f64` is infinite, and a whole number written `3.0` is a count of 3.

use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The deepest nesting of arrays and objects that [`from_str`] accepts. What the page stores
/// and reads is nested four deep at most.
pub const MAX_DEPTH: usize = 64;

/// Parses `text` into `T`. The error is a one-line description.
pub fn from_str<T: FromJson>(text: &str) -> Result<T, String> {
    T::from_json(parse(text)?)
}

/// Writes `value` as JSON, indented by two spaces when `pretty` (for files people read).
pub fn to_string<T: ToJson + ?Sized>(value: &T, pretty: bool) -> String {
    let mut w = Writer { out: String::new(), pretty, depth: 0, first: true };
    value.write(&mut w);
    w.out
}

// ---- reading ----

/// A JSON value. An object keeps its members in the order written, repeats included.
#[derive(Debug)]
pub enum Value {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Value>),
    Object(Vec<(String, Value)>),
}

impl Value {
    /// What the value is, for messages.
    fn kind(&self) -> &'static str {
        match self {
            Value::Null => "null",
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::String(_) => "a string",
            Value::Array(_) => "an array",
            Value::Object(_) => "an object",
        }
    }

    /// The error "expected `what`, found …" for this value.
    pub fn expected<T>(&self, what: &str) -> Result<T, String> {
        Err(format!("expected {what}, found {}", self.kind()))
    }
}

/// Parses `text` as one JSON value.
#[inline(never)]
pub fn parse(text: &str) -> Result<Value, String> {
    let mut p = Parser { text, i: 0 };
    let v = p.value(0)?;
    p.ws();
    if p.i < text.len() {
        return p.fail("the end of the text");
    }
    Ok(v)
}

/// A recursive-descent parser over the bytes of the text; the recursion is bounded by
/// [`MAX_DEPTH`].
struct Parser<'a> {
    text: &'a str,
    /// The next byte.
    i: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<u8> {
        self.text.as_bytes().get(self.i).copied()
    }

    fn fail<T>(&self, what: &str) -> Result<T, String> {
        Err(format!("not JSON: expected {what} at byte {}", self.i))
    }

    fn ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.i += 1;
        }
    }

    /// Consumes `byte` after whitespace, or fails with "expected `what`".
    fn expect(&mut self, byte: u8, what: &str) -> Result<(), String> {
        self.ws();
        if self.peek() != Some(byte) {
            return self.fail(what);
        }
        self.i += 1;
        Ok(())
    }

    /// Consumes `byte` after whitespace if it is next.
    fn eat(&mut self, byte: u8) -> bool {
        self.ws();
        let next = self.peek() == Some(byte);
        if next {
            self.i += 1;
        }
        next
    }

    fn value(&mut self, depth: usize) -> Result<Value, String> {
        self.ws();
        match self.peek() {
            Some(open @ (b'[' | b'{')) => {
                if depth >= MAX_DEPTH {
                    return Err(format!("not JSON: nested deeper than {MAX_DEPTH} levels"));
                }
                self.i += 1;
                if open == b'[' {
                    let mut items = Vec::new();
                    if !self.eat(b']') {
                        loop {
                            items.push(self.value(depth + 1)?);
                            if !self.eat(b',') {
                                break;
                            }
                        }
                        self.expect(b']', "`,` or `]`")?;
                    }
                    Ok(Value::Array(items))
                } else {
                    let mut members = Vec::new();
                    if !self.eat(b'}') {
                        loop {
                            self.ws();
                            if self.peek() != Some(b'"') {
                                return self.fail("a key");
                            }
                            let key = self.string()?;
                            self.expect(b':', "`:`")?;
                            members.push((key, self.value(depth + 1)?));
                            if !self.eat(b',') {
                                break;
                            }
                        }
                        self.expect(b'}', "`,` or `}`")?;
                    }
                    Ok(Value::Object(members))
                }
            }
            Some(b'"') => self.string().map(Value::String),
            Some(b'-' | b'0'..=b'9') => self.number().map(Value::Number),
            _ => {
                let rest = self.text.get(self.i..).unwrap_or_default();
                for (word, v) in [
                    ("true", Value::Bool(true)),
                    ("false", Value::Bool(false)),
                    ("null", Value::Null),
                ] {
                    if rest.starts_with(word) {
                        self.i += word.len();
                        return Ok(v);
                    }
                }
                self.fail("a value")
            }
        }
    }

    /// The string that opens at the next byte.
    fn string(&mut self) -> Result<String, String> {
        let start = self.i;
        self.i += 1;
        let mut out = String::new();
        // Start of the run of plain characters not yet copied to `out`.
        let mut run = self.i;
        loop {
            let Some(c) = self.peek() else {
                self.i = start;
                return self.fail("the end of this string");
            };
            if c == b'"' || c == b'\\' {
                // Both are ASCII, so the run ends on a character boundary.
                out.push_str(self.text.get(run..self.i).unwrap_or_default());
            }
            match c {
                b'"' => {
                    self.i += 1;
                    return Ok(out);
                }
                b'\\' => {
                    self.i += 1;
                    let e = self.peek();
                    self.i += 1;
                    let c = match e {
                        Some(b'"') => '"',
                        Some(b'\\') => '\\',
                        Some(b'/') => '/',
                        Some(b'b') => '\u{8}',
                        Some(b'f') => '\u{c}',
                        Some(b'n') => '\n',
                        Some(b'r') => '\r',
                        Some(b't') => '\t',
                        Some(b'u') => {
                            let hi = self.hex4()?;
                            let code = if (0xd800..0xdc00).contains(&hi) {
                                // A surrogate pair: `\uD83C\uDF9B`.
                                if self.peek() != Some(b'\\')
                                    || self.text.as_bytes().get(self.i + 1) != Some(&b'u')
                                {
                                    return self.fail("the second half of a surrogate pair");
                                }
                                self.i += 2;
                                let lo = self.hex4()?;
                                if !(0xdc00..0xe000).contains(&lo) {
                                    return self.fail("the second half of a surrogate pair");
                                }
                                0x10000 + ((hi - 0xd800) << 10) + (lo - 0xdc00)
                            } else {
                                hi
                            };
                            match char::from_u32(code) {
                                Some(c) => c,
                                None => return self.fail("a character, not half a surrogate pair"),
                            }
                        }
                        _ => {
                            self.i -= 1;
                            return self.fail("an escape (one of \\\" \\\\ / b f n r t u)");
                        }
                    };
                    out.push(c);
                    run = self.i;
                }
                0..0x20 => return self.fail("no control character in a string"),
                _ => self.i += 1,
            }
        }
    }

    /// Four hex digits.
    fn hex4(&mut self) -> Result<u32, String> {
        let mut code = 0;
        for _ in 0..4 {
            let Some(d) = self.peek().and_then(|c| char::from(c).to_digit(16)) else {
                return self.fail("four hex digits");
            };
            code = code * 16 + d;
            self.i += 1;
        }
        Ok(code)
    }

    /// The number that starts at the next byte, by the JSON grammar.
    fn number(&mut self) -> Result<f64, String> {
        let start = self.i;
        let digits = |p: &mut Self| {
            let from = p.i;
            while p.peek().is_some_and(|c| c.is_ascii_digit()) {
                p.i += 1;
            }
            p.i - from
        };
        if self.peek() == Some(b'-') {
            self.i += 1;
        }
        let leading_zero = self.peek() == Some(b'0');
        let n = digits(self);
        let mut ok = n == 1 || (n > 1 && !leading_zero);
        if self.peek() == Some(b'.') {
            self.i += 1;
            ok &= digits(self) > 0;
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            self.i += 1;
            if matches!(self.peek(), Some(b'+' | b'-')) {
                self.i += 1;
            }
            ok &= digits(self) > 0;
        }
        // What remains is Rust's number grammar too; its reader rounds correctly.
        match self.text.get(start..self.i).map(str::parse::<f64>) {
            Some(Ok(x)) if ok => Ok(x),
            _ => {
                self.i = start;
                self.fail("a number")
            }
        }
    }
}

/// A type read from a JSON [`Value`].
pub trait FromJson: Sized {
    fn from_json(v: Value) -> Result<Self, String>;
}

impl FromJson for Value {
    fn from_json(v: Value) -> Result<Self, String> {
        Ok(v)
    }
}

impl FromJson for String {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            Value::String(s) => Ok(s),
            v => v.expected("a string"),
        }
    }
}

impl FromJson for f64 {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            Value::Number(x) => Ok(x),
            v => v.expected("a number"),
        }
    }
}

impl FromJson for u32 {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            Value::Number(x) if x.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&x) => {
                Ok(x as u32)
            }
            v => v.expected("a whole number from 0 to 4294967295"),
        }
    }
}

impl FromJson for bool {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            Value::Bool(b) => Ok(b),
            v => v.expected("true or false"),
        }
    }
}

impl<T: FromJson> FromJson for Option<T> {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            Value::Null => Ok(None),
            v => T::from_json(v).map(Some),
        }
    }
}

impl<T: FromJson> FromJson for Vec<T> {
    fn from_json(v: Value) -> Result<Self, String> {
        let Value::Array(items) = v else { return v.expected("an array") };
        let mut out = Vec::with_capacity(items.len());
        for item in items {
            out.push(T::from_json(item)?);
        }
        Ok(out)
    }
}

impl FromJson for [f64; 2] {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            Value::Array(items) => match items.as_slice() {
                [Value::Number(a), Value::Number(b)] => Ok([*a, *b]),
                _ => Err("expected two numbers, `[lo, hi]`".into()),
            },
            v => v.expected("two numbers, `[lo, hi]`"),
        }
    }
}

impl<V: FromJson> FromJson for BTreeMap<String, V> {
    fn from_json(v: Value) -> Result<Self, String> {
        let Value::Object(members) = v else { return v.expected("an object") };
        let mut map = BTreeMap::new();
        for (k, v) in members {
            let v = V::from_json(v).map_err(|e| in_field(&k, e))?;
            map.insert(k, v);
        }
        Ok(map)
    }
}

/// `error`, said of the field `name`.
#[inline(never)]
fn in_field(name: &str, error: String) -> String {
    format!("`{name}`: {error}")
}

/// The members of an object, taken out one field at a time by a [`FromJson`] impl.
///
/// A field that cannot be read gives its fallback and keeps the first error for
/// [`Fields::finish`], so that an impl builds its struct in one expression with no early
/// return per field: each early return would compile its own drops of the fields before it.
#[derive(Debug)]
pub struct Fields {
    members: Vec<(String, Value)>,
    error: Option<String>,
}

impl Fields {
    /// The members of `v`, which must be an object.
    pub fn of(v: Value) -> Result<Fields, String> {
        match v {
            Value::Object(members) => Ok(Fields { members, error: None }),
            v => v.expected("an object"),
        }
    }

    /// Takes out the member `name` (its last occurrence).
    fn take(&mut self, name: &str) -> Option<Value> {
        let k = self.members.iter().rposition(|(key, _)| key == name)?;
        Some(self.members.swap_remove(k).1)
    }

    fn fail(&mut self, error: String) {
        self.error.get_or_insert(error);
    }

    /// The field `name`; `fallback` when it is absent and not `required`, or unreadable.
    #[inline(never)]
    fn get<T: FromJson>(&mut self, name: &str, fallback: T, required: bool) -> T {
        let read = match self.take(name) {
            Some(v) => T::from_json(v),
            None if required => Err("missing".to_string()),
            None => return fallback,
        };
        match read {
            Ok(v) => v,
            Err(e) => {
                self.fail(in_field(name, e));
                fallback
            }
        }
    }

    /// The field `name`, which must be present.
    #[inline]
    pub fn required<T: FromJson + Default>(&mut self, name: &str) -> T {
        self.get(name, T::default(), true)
    }

    /// The field `name`, which must be present, for a type without a default: `placeholder`
    /// stands in until [`Fields::finish`] reports the error.
    #[inline]
    pub fn required_or<T: FromJson>(&mut self, name: &str, placeholder: T) -> T {
        self.get(name, placeholder, true)
    }

    /// The field `name`, or `T`'s default when it is absent (serde's `#[serde(default)]`).
    #[inline]
    pub fn or_default<T: FromJson + Default>(&mut self, name: &str) -> T {
        self.get(name, T::default(), false)
    }

    /// The field `name`, or `default` when it is absent (`#[serde(default = "…")]`).
    #[inline]
    pub fn or<T: FromJson>(&mut self, name: &str, default: T) -> T {
        self.get(name, default, false)
    }

    /// The first field that could not be read. With `deny_unknown`, also the members not taken:
    /// fields the type does not have, or repeated ones (serde's `deny_unknown_fields`, which
    /// also refuses repeats).
    pub fn finish(self, deny_unknown: bool) -> Result<(), String> {
        if let Some(e) = self.error {
            return Err(e);
        }
        match self.members.first() {
            Some((name, _)) if deny_unknown => Err(format!("unknown or repeated field `{name}`")),
            _ => Ok(()),
        }
    }
}

// ---- writing ----

/// JSON text being written, compact or indented by two spaces.
#[derive(Debug)]
pub struct Writer {
    out: String,
    pretty: bool,
    /// Open brackets.
    depth: usize,
    /// Whether the innermost open bracket has no item yet.
    first: bool,
}

impl Writer {
    fn newline(&mut self) {
        if self.pretty {
            self.out.push('\n');
            for _ in 0..self.depth {
                self.out.push_str("  ");
            }
        }
    }

    /// Opens an object (`{`) or an array (`[`).
    pub fn open(&mut self, bracket: char) {
        self.out.push(bracket);
        self.depth += 1;
        self.first = true;
    }

    /// Closes the innermost object (`}`) or array (`]`).
    pub fn close(&mut self, bracket: char) {
        self.depth = self.depth.saturating_sub(1);
        if !self.first {
            self.newline();
        }
        self.out.push(bracket);
        // The closed one was an item of its parent.
        self.first = false;
    }

    /// Starts an item of the innermost array.
    pub fn item(&mut self) {
        if !self.first {
            self.out.push(',');
        }
        self.first = false;
        self.newline();
    }

    /// Starts a member of the innermost object: its key and colon.
    pub fn key(&mut self, key: &str) {
        self.item();
        self.string(key);
        self.out.push(':');
        if self.pretty {
            self.out.push(' ');
        }
    }

    /// A string, escaped as serde_json and `JSON.stringify` escape it.
    pub fn string(&mut self, s: &str) {
        self.out.push('"');
        for c in s.chars() {
            match c {
                '"' => self.out.push_str("\\\""),
                '\\' => self.out.push_str("\\\\"),
                '\n' => self.out.push_str("\\n"),
                '\r' => self.out.push_str("\\r"),
                '\t' => self.out.push_str("\\t"),
                '\u{8}' => self.out.push_str("\\b"),
                '\u{c}' => self.out.push_str("\\f"),
                c if c < ' ' => {
                    let hex = |d: u32| char::from_digit(d, 16).unwrap_or('0');
                    self.out.push_str("\\u00");
                    self.out.push(hex(u32::from(c) >> 4));
                    self.out.push(hex(u32::from(c) & 0xf));
                }
                c => self.out.push(c),
            }
        }
        self.out.push('"');
    }

    /// A number as `JSON.stringify` writes it: the shortest digits that read back to `x`,
    /// in exponent form below 1e-6 and from 1e21 on; `null` when not finite, `0` for −0.
    pub fn number(&mut self, x: f64) {
        if !x.is_finite() {
            self.out.push_str("null");
        } else if x == 0.0 {
            self.out.push('0');
        } else {
            self.digits(x < 0.0, &format!("{}", x.abs()));
        }
    }

    /// An `f32` as [`Writer::number`] writes an `f64`, with the shortest digits that read
    /// back to the same `f32` (`0.1`, not the `0.10000000149011612` of its `f64`).
    pub fn number_f32(&mut self, x: f32) {
        if !x.is_finite() {
            self.out.push_str("null");
        } else if x == 0.0 {
            self.out.push('0');
        } else {
            self.digits(x < 0.0, &format!("{}", x.abs()));
        }
    }

    /// Writes the number whose magnitude `Display` wrote as `plain` (no exponent) in
    /// `JSON.stringify`'s form: the exponent-form formatter would add its own code to the
    /// module.
    fn digits(&mut self, negative: bool, plain: &str) {
        if negative {
            self.out.push('-');
        }
        // |x| = 0.d₁d₂…d_k × 10ⁿ.
        let (int, frac) = plain.split_once('.').unwrap_or((plain, ""));
        let all = format!("{int}{frac}");
        let leading = all.len() - all.trim_start_matches('0').len();
        let digits = all.trim_matches('0');
        let k = digits.len() as i64;
        let n = int.len() as i64 - leading as i64;
        let zeros = |w: &mut String, count: i64| (0..count).for_each(|_| w.push('0'));
        let split = |at: i64| {
            let at = at.clamp(0, k) as usize;
            (digits.get(..at).unwrap_or_default(), digits.get(at..).unwrap_or_default())
        };
        if k <= n && n <= 21 {
            self.out.push_str(digits);
            zeros(&mut self.out, n - k);
        } else if 0 < n && n <= 21 {
            let (a, b) = split(n);
            self.out.push_str(a);
            self.out.push('.');
            self.out.push_str(b);
        } else if -6 < n && n <= 0 {
            self.out.push_str("0.");
            zeros(&mut self.out, -n);
            self.out.push_str(digits);
        } else {
            let (a, b) = split(1);
            self.out.push_str(a);
            if !b.is_empty() {
                self.out.push('.');
                self.out.push_str(b);
            }
            let e = n - 1;
            let _ = write!(self.out, "e{}{}", if e < 0 { '-' } else { '+' }, e.unsigned_abs());
        }
    }
}

/// A value that can be written as JSON.
pub trait ToJson {
    fn write(&self, w: &mut Writer);
}

impl ToJson for str {
    fn write(&self, w: &mut Writer) {
        w.string(self);
    }
}

impl ToJson for String {
    fn write(&self, w: &mut Writer) {
        w.string(self);
    }
}

impl ToJson for f64 {
    fn write(&self, w: &mut Writer) {
        w.number(*self);
    }
}

impl ToJson for f32 {
    fn write(&self, w: &mut Writer) {
        w.number_f32(*self);
    }
}

/// Integers, exactly (`usize` up to 2⁵³).
macro_rules! to_json_integer {
    ($($t:ty),*) => {$(
        impl ToJson for $t {
            fn write(&self, w: &mut Writer) {
                w.number(*self as f64);
            }
        }
    )*};
}
to_json_integer!(u8, u16, u32, i32, usize);

impl ToJson for bool {
    fn write(&self, w: &mut Writer) {
        w.out.push_str(if *self { "true" } else { "false" });
    }
}

impl<T: ToJson> ToJson for Option<T> {
    fn write(&self, w: &mut Writer) {
        match self {
            Some(v) => v.write(w),
            None => w.out.push_str("null"),
        }
    }
}

impl<T: ToJson + ?Sized> ToJson for &T {
    fn write(&self, w: &mut Writer) {
        (**self).write(w);
    }
}

impl<T: ToJson> ToJson for [T] {
    fn write(&self, w: &mut Writer) {
        w.open('[');
        for v in self {
            w.item();
            v.write(w);
        }
        w.close(']');
    }
}

impl<T: ToJson> ToJson for Vec<T> {
    fn write(&self, w: &mut Writer) {
        self.as_slice().write(w);
    }
}

impl<V: ToJson> ToJson for BTreeMap<String, V> {
    fn write(&self, w: &mut Writer) {
        w.open('{');
        for (k, v) in self {
            w.key(k);
            v.write(w);
        }
        w.close('}');
    }
}

/// Implements [`ToJson`] for a struct as the object of the fields listed, in their order of
/// declaration (the order serde writes). `field as "name"` names the member (serde's
/// `rename`); `field if keep` writes the field only when `keep(&field)` holds, as serde's
/// `skip_serializing_if` with the opposite test.
macro_rules! json_object {
    ($ty:ty { $($field:ident $(as $name:literal)? $(if $keep:expr)?),* $(,)? }) => {
        impl $crate::json::ToJson for $ty {
            fn write(&self, w: &mut $crate::json::Writer) {
                w.open('{');
                $(
                    if true $(&& ($keep)(&self.$field))? {
                        w.key($crate::json::json_object!(@key $field $($name)?));
                        $crate::json::ToJson::write(&self.$field, w);
                    }
                )*
                w.close('}');
            }
        }
    };
    (@key $field:ident) => { stringify!($field) };
    (@key $field:ident $name:literal) => { $name };
}
pub(crate) use json_object;

mod labs;
#[cfg(feature = "setup")]
pub(crate) mod setup;
#[cfg(test)]
mod tests;
