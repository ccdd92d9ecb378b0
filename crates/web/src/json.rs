//! JSON: reading the specs in the page's `data-` attributes, the saved progress and the
//! workbench settings; writing the progress and the exported answers.
//!
//! The text format is serde's, both ways: the specs are written by serde_json when the site is
//! built, and progress saved by earlier versions of the page must still load (the tests in
//! `json/tests.rs` hold both to it). The code is not serde's: a serde deserializer compiles a
//! copy of its visitor machinery for every type it fills, which cost the page's wasm module
//! tens of kilobytes. Instead:
//! - reading is `nanoserde::DeJson`, one non-generic tokenizer with a small match per type
//!   (derived here and in loopbook-labs, feature `nanoserde`). Before it runs, [`from_str`]
//!   checks the text against the JSON grammar in one pass with no recursion, so the tokenizer
//!   only ever sees well-formed JSON nested at most [`MAX_DEPTH`] deep: it then never panics,
//!   never loops and never overflows the stack on hostile text. The same pass rewrites the two
//!   number forms that JSON allows and the tokenizer misreads (`1e+21`, and integers too long
//!   for 64 bits or `-0`), so every number reads as `JSON.parse` reads it.
//! - writing is [`ToJson`], a few lines per type over one [`Writer`], in the layout of
//!   serde_json and `JSON.stringify` (compact, or indented by two spaces), numbers as
//!   `JSON.stringify` writes them: the page writes the text that it wrote before.
//!
//! Where the readers differ from serde's on text that serde would refuse: unknown fields are
//! skipped (the site's build checks the specs strictly) and of a repeated key the last wins (as
//! `JSON.parse`, which the page used before).

use nanoserde::{DeJson, DeJsonErr, DeJsonErrReason};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The deepest nesting of arrays and objects that [`from_str`] accepts. What the page stores
/// and reads is nested four deep at most.
pub const MAX_DEPTH: u32 = 64;

/// Parses `text` into `T`. The error is a one-line description.
pub fn from_str<T: DeJson>(text: &str) -> Result<T, String> {
    let fixed = check(text)?;
    T::deserialize_json(fixed.as_deref().unwrap_or(text)).map_err(|e| message(&e))
}

/// Writes `value` as JSON, indented by two spaces when `pretty` (for files people read).
pub fn to_string<T: ToJson + ?Sized>(value: &T, pretty: bool) -> String {
    let mut w = Writer { out: String::new(), pretty, depth: 0, first: true };
    value.write(&mut w);
    w.out
}

// ---- reading ----

/// A change that the tokenizer needs in a well-formed number.
enum Fix {
    /// Drop the `+` of an exponent at this byte.
    Plus(usize),
    /// Append `.0` to the integer that ends at this byte, so that it is read as a float.
    Float(usize),
}

/// Checks that `text` is one JSON value, nested at most [`MAX_DEPTH`] deep; returns the text
/// with its numbers rewritten when some need it (see the module doc).
///
/// An explicit state machine with a bit per open bracket, rather than a recursive parser, so
/// that its own stack use does not depend on the text either.
#[inline(never)]
fn check(text: &str) -> Result<Option<String>, String> {
    let b = text.as_bytes();
    let at = |i: usize| b.get(i).copied();
    let ws = |i: &mut usize| {
        while matches!(at(*i), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            *i += 1;
        }
    };
    let fail = |what: &str, i: usize| Err(format!("not JSON: expected {what} at byte {i}"));
    let mut fixes = Vec::new();
    // Bit k of `objects` tells whether open bracket k (from the outside) is an object.
    let mut objects = 0u64;
    let mut depth = 0u32;
    let mut i = 0;
    // Whether a value is expected next (else a `,`, a closing bracket or the end).
    let mut want_value = true;
    loop {
        ws(&mut i);
        if want_value {
            match at(i) {
                Some(open @ (b'{' | b'[')) => {
                    if depth == MAX_DEPTH {
                        return Err(format!("not JSON: nested deeper than {MAX_DEPTH} levels"));
                    }
                    i += 1;
                    let is_object = open == b'{';
                    objects = (objects & !(1 << depth)) | (u64::from(is_object) << depth);
                    depth += 1;
                    ws(&mut i);
                    if at(i) == Some(if is_object { b'}' } else { b']' }) {
                        i += 1;
                        depth -= 1;
                        want_value = false;
                    } else if is_object {
                        i = key(b, i)?;
                    }
                }
                Some(b'"') => {
                    i = string(b, i)?;
                    want_value = false;
                }
                Some(b'-' | b'0'..=b'9') => {
                    i = number(b, i, &mut fixes)?;
                    want_value = false;
                }
                _ => {
                    let rest = b.get(i..).unwrap_or_default();
                    let len = [&b"true"[..], b"false", b"null"]
                        .into_iter()
                        .find(|w| rest.starts_with(w))
                        .map(<[u8]>::len);
                    let Some(len) = len else { return fail("a value", i) };
                    i += len;
                    want_value = false;
                }
            }
        } else if depth == 0 {
            if i < b.len() {
                return fail("the end", i);
            }
            break;
        } else {
            let in_object = objects & (1 << (depth - 1)) != 0;
            match at(i) {
                Some(b',') => {
                    i += 1;
                    if in_object {
                        i = key(b, i)?;
                    }
                    want_value = true;
                }
                Some(b'}') if in_object => {
                    i += 1;
                    depth -= 1;
                }
                Some(b']') if !in_object => {
                    i += 1;
                    depth -= 1;
                }
                _ => return fail(if in_object { "`,` or `}`" } else { "`,` or `]`" }, i),
            }
        }
    }
    if fixes.is_empty() {
        return Ok(None);
    }
    let mut out = String::with_capacity(text.len() + 2 * fixes.len());
    let mut from = 0;
    for fix in fixes {
        let (to, skip, insert) = match fix {
            Fix::Plus(p) => (p, 1, ""),
            Fix::Float(p) => (p, 0, ".0"),
        };
        out.push_str(text.get(from..to).unwrap_or_default());
        out.push_str(insert);
        from = to + skip;
    }
    out.push_str(text.get(from..).unwrap_or_default());
    Ok(Some(out))
}

/// Skips an object key and its colon, from byte `i` (whitespace first); returns the byte after.
fn key(b: &[u8], mut i: usize) -> Result<usize, String> {
    while matches!(b.get(i), Some(b' ' | b'\t' | b'\n' | b'\r')) {
        i += 1;
    }
    if b.get(i) != Some(&b'"') {
        return Err(format!("not JSON: expected a key at byte {i}"));
    }
    i = string(b, i)?;
    while matches!(b.get(i), Some(b' ' | b'\t' | b'\n' | b'\r')) {
        i += 1;
    }
    if b.get(i) != Some(&b':') {
        return Err(format!("not JSON: expected `:` at byte {i}"));
    }
    Ok(i + 1)
}

/// Skips the string that opens at byte `i`; returns the byte after its closing quote.
fn string(b: &[u8], start: usize) -> Result<usize, String> {
    let mut i = start + 1;
    loop {
        match b.get(i) {
            Some(b'"') => return Ok(i + 1),
            Some(b'\\') => match b.get(i + 1) {
                Some(b'"' | b'\\' | b'/' | b'b' | b'f' | b'n' | b'r' | b't') => i += 2,
                Some(b'u')
                    if b.get(i + 2..i + 6).is_some_and(|h| h.iter().all(u8::is_ascii_hexdigit)) =>
                {
                    i += 6
                }
                _ => return Err(format!("not JSON: a bad escape at byte {i}")),
            },
            Some(c) if *c >= 0x20 => i += 1,
            Some(_) => {
                return Err(format!("not JSON: a control character in a string at byte {i}"));
            }
            None => return Err(format!("not JSON: the string at byte {start} is not closed")),
        }
    }
}

/// Skips the number that starts at byte `i`, noting the fixes it needs; returns the byte after.
fn number(b: &[u8], start: usize, fixes: &mut Vec<Fix>) -> Result<usize, String> {
    let digits = |i: &mut usize| {
        let from = *i;
        while b.get(*i).is_some_and(u8::is_ascii_digit) {
            *i += 1;
        }
        *i - from
    };
    let bad = || Err(format!("not JSON: a malformed number at byte {start}"));
    let mut i = start;
    let negative = b.get(i) == Some(&b'-');
    if negative {
        i += 1;
    }
    let int_start = i;
    let int_digits = digits(&mut i);
    if int_digits == 0 || (int_digits > 1 && b.get(int_start) == Some(&b'0')) {
        return bad();
    }
    let mut float = false;
    if b.get(i) == Some(&b'.') {
        i += 1;
        if digits(&mut i) == 0 {
            return bad();
        }
        float = true;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        match b.get(i) {
            Some(b'+') => {
                fixes.push(Fix::Plus(i));
                i += 1;
            }
            Some(b'-') => i += 1,
            _ => {}
        }
        if digits(&mut i) == 0 {
            return bad();
        }
        float = true;
    }
    // The tokenizer reads an integer as u64 or i64: one of more than 18 digits may not fit,
    // and -0 would lose its sign.
    if !float && (int_digits > 18 || (negative && b.get(int_start) == Some(&b'0'))) {
        fixes.push(Fix::Float(i));
    }
    Ok(i)
}

/// A reader error in one line, without the tokenizer's `Debug` text.
#[inline(never)]
fn message(e: &DeJsonErr) -> String {
    let what = match &e.msg {
        DeJsonErrReason::UnexpectedKey(k) => format!("unexpected key `{k}`"),
        DeJsonErrReason::UnexpectedToken(_, expected) => format!("expected {expected}"),
        DeJsonErrReason::MissingKey(k) => format!("missing field `{k}`"),
        DeJsonErrReason::NoSuchEnum(name) => format!("unknown name `{name}`"),
        DeJsonErrReason::OutOfRange(v) => format!("number out of range ({v})"),
        DeJsonErrReason::WrongType(t) | DeJsonErrReason::CannotParse(t) => t.clone(),
        _ => "unreadable".to_string(),
    };
    format!("{what} (line {}, column {})", e.line + 1, e.col)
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
    ///
    /// The digits are those of Rust's `Display` (also the shortest round trip), placed here
    /// by hand: the exponent-form formatter would add its own code to the module.
    pub fn number(&mut self, x: f64) {
        if !x.is_finite() {
            self.out.push_str("null");
            return;
        }
        if x == 0.0 {
            self.out.push('0');
            return;
        }
        if x < 0.0 {
            self.out.push('-');
        }
        // |x| = 0.d₁d₂…d_k × 10ⁿ.
        let plain = format!("{}", x.abs());
        let (int, frac) = plain.split_once('.').unwrap_or((plain.as_str(), ""));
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

impl ToJson for u32 {
    fn write(&self, w: &mut Writer) {
        w.number(f64::from(*self));
    }
}

impl ToJson for bool {
    fn write(&self, w: &mut Writer) {
        w.out.push_str(if *self { "true" } else { "false" });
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
/// declaration (the order serde writes). `field if keep` writes the field only when
/// `keep(&field)` holds, as serde's `skip_serializing_if` with the opposite test.
macro_rules! json_object {
    ($ty:ty { $($field:ident $(if $keep:expr)?),* $(,)? }) => {
        impl $crate::json::ToJson for $ty {
            fn write(&self, w: &mut $crate::json::Writer) {
                w.open('{');
                $(
                    if true $(&& ($keep)(&self.$field))? {
                        w.key(stringify!($field));
                        $crate::json::ToJson::write(&self.$field, w);
                    }
                )*
                w.close('}');
            }
        }
    };
}
pub(crate) use json_object;

#[cfg(test)]
mod tests;
