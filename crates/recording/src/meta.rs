//! The metadata of a recording: what ran, on what, with which settings.
//!
//! Every field is optional, so that a file with only columns still reads. The files hold the
//! fields as a [`Tree`] of texts and numbers with the same names everywhere: `# signal.kind:
//! step` in a CSV file, `"signal": {"kind": "step"}` in JSON, `LoopbookMeta.signal.kind` in a
//! MAT-file. Names and units follow `docs/protocol.md` (sections 5.2, 5.3 and 5.5).

use crate::error::Error;
use crate::fmt::num;

/// A metadata value as the files hold it.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    Text(String),
    Number(f64),
    Tree(Tree),
}

/// Named values in their order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tree(pub Vec<(String, Node)>);

impl Tree {
    /// The entries as `key.sub: value` pairs (the CSV file's form), texts as they are and
    /// numbers written to read back exactly.
    pub fn flatten(&self) -> Vec<(String, String)> {
        fn walk(prefix: &str, tree: &Tree, out: &mut Vec<(String, String)>) {
            for (k, v) in &tree.0 {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                match v {
                    Node::Text(s) => out.push((key, s.clone())),
                    Node::Number(x) => out.push((key, num(*x))),
                    Node::Tree(t) => walk(&key, t, out),
                }
            }
        }
        let mut out = Vec::new();
        walk("", self, &mut out);
        out
    }

    /// The inverse of [`Tree::flatten`]: `signal.kind: step` becomes `signal: {kind: step}`.
    /// Every value is text; [`Meta::from_tree`] reads numbers from text.
    pub fn unflatten(pairs: Vec<(String, String)>) -> Result<Tree, Error> {
        let mut tree = Tree::default();
        for (key, value) in pairs {
            let mut node = &mut tree;
            let mut parts = key.split('.').peekable();
            while let Some(part) = parts.next() {
                let last = parts.peek().is_none();
                let at = node.0.iter().position(|(k, _)| k == part);
                if last {
                    if at.is_some() {
                        return Err(field(&key, "is given twice; keep one of the lines"));
                    }
                    node.0.push((part.to_string(), Node::Text(value)));
                    break;
                }
                let i = match at {
                    Some(i) => i,
                    None => {
                        node.0.push((part.to_string(), Node::Tree(Tree::default())));
                        node.0.len() - 1
                    }
                };
                node = match node.0.get_mut(i) {
                    Some((_, Node::Tree(t))) => t,
                    _ => {
                        return Err(field(
                            &key,
                            format!("cannot be given: `{part}` already has a value of its own"),
                        ));
                    }
                };
            }
        }
        Ok(tree)
    }

    pub(crate) fn get(&self, key: &str) -> Option<&Node> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }
}

impl serde::Serialize for Tree {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl serde::Serialize for Node {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Node::Text(t) => s.serialize_str(t),
            // Whole numbers as JSON integers (`"protocol": 1`); -0 stays a float.
            #[allow(clippy::cast_possible_truncation)]
            Node::Number(x)
                if x.fract() == 0.0 && x.abs() < 9.0e15 && !(*x == 0.0 && x.is_sign_negative()) =>
            {
                s.serialize_i64(*x as i64)
            }
            Node::Number(x) => s.serialize_f64(*x),
            Node::Tree(t) => t.serialize(s),
        }
    }
}

/// Where the recording came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// A real board on a serial port.
    Board,
    /// The page's virtual bench (the simulated HexaMotor).
    Virtual,
}

/// The loop that ran (`loop` of `SetMode`, section 5.2 of `docs/protocol.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopKind {
    OpenLoop,
    Velocity,
    Position,
}

/// The reference `r(t)` that ran, with the parameters of section 5.2 of `docs/protocol.md`
/// (in the unit of the loop: V, rad/s or rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Signal {
    Constant {
        level: f64,
    },
    Step {
        initial: f64,
        r#final: f64,
        t_step_s: f64,
    },
    Sine {
        amplitude: f64,
        w_rad_s: f64,
        offset: f64,
    },
    Square {
        amplitude: f64,
        period_s: f64,
        width_s: f64,
        delay_s: f64,
    },
    Chirp {
        amplitude: f64,
        f0_hz: f64,
        f1_hz: f64,
        duration_s: f64,
    },
    /// `start` until `t_start_s`, then `rate_per_s` per second until `end`, then held.
    Ramp {
        start: f64,
        rate_per_s: f64,
        t_start_s: f64,
        end: f64,
    },
}

/// Each signal's name and parameters, in the order of the protocol's table.
const SIGNALS: [(&str, &[&str]); 6] = [
    ("constant", &["level"]),
    ("step", &["initial", "final", "t_step_s"]),
    ("sine", &["amplitude", "w_rad_s", "offset"]),
    ("square", &["amplitude", "period_s", "width_s", "delay_s"]),
    ("chirp", &["amplitude", "f0_hz", "f1_hz", "duration_s"]),
    ("ramp", &["start", "rate_per_s", "t_start_s", "end"]),
];

impl Signal {
    /// The name in the files (`step`) and the values of the parameters, in [`Signal::names`]
    /// order.
    pub fn parts(&self) -> (&'static str, Vec<f64>) {
        match *self {
            Signal::Constant { level } => ("constant", vec![level]),
            Signal::Step { initial, r#final, t_step_s } => {
                ("step", vec![initial, r#final, t_step_s])
            }
            Signal::Sine { amplitude, w_rad_s, offset } => {
                ("sine", vec![amplitude, w_rad_s, offset])
            }
            Signal::Square { amplitude, period_s, width_s, delay_s } => {
                ("square", vec![amplitude, period_s, width_s, delay_s])
            }
            Signal::Chirp { amplitude, f0_hz, f1_hz, duration_s } => {
                ("chirp", vec![amplitude, f0_hz, f1_hz, duration_s])
            }
            Signal::Ramp { start, rate_per_s, t_start_s, end } => {
                ("ramp", vec![start, rate_per_s, t_start_s, end])
            }
        }
    }

    /// The names of a signal's parameters, or `None` for a name that is no signal.
    pub fn names(kind: &str) -> Option<&'static [&'static str]> {
        SIGNALS.iter().find(|(k, _)| *k == kind).map(|(_, p)| *p)
    }

    /// The signal from its name and its parameters in [`Signal::names`] order.
    pub fn from_parts(kind: &str, p: &[f64]) -> Option<Signal> {
        Some(match (kind, p) {
            ("constant", &[level]) => Signal::Constant { level },
            ("step", &[initial, r#final, t_step_s]) => Signal::Step { initial, r#final, t_step_s },
            ("sine", &[amplitude, w_rad_s, offset]) => Signal::Sine { amplitude, w_rad_s, offset },
            ("square", &[amplitude, period_s, width_s, delay_s]) => {
                Signal::Square { amplitude, period_s, width_s, delay_s }
            }
            ("chirp", &[amplitude, f0_hz, f1_hz, duration_s]) => {
                Signal::Chirp { amplitude, f0_hz, f1_hz, duration_s }
            }
            ("ramp", &[start, rate_per_s, t_start_s, end]) => {
                Signal::Ramp { start, rate_per_s, t_start_s, end }
            }
            _ => return None,
        })
    }
}

/// The controller's settings (`SetParams`, section 5.3 of `docs/protocol.md`): gains in V per
/// rad/s (velocity loop) or V per rad (position loop), the derivative filter, the Coulomb
/// feed-forwards and the output limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    pub tf_s: f64,
    pub ff_pos_v: f64,
    pub ff_neg_v: f64,
    pub v_limit: f64,
}

const CONTROLLER: [&str; 7] = ["kp", "ki", "kd", "tf_s", "ff_pos_v", "ff_neg_v", "v_limit"];

impl Controller {
    fn values(&self) -> [f64; 7] {
        [self.kp, self.ki, self.kd, self.tf_s, self.ff_pos_v, self.ff_neg_v, self.v_limit]
    }
}

/// What ran, on what, with which settings. Every field is optional.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Meta {
    /// The recording's name as the student sees it (`Step 0 → 7 V`).
    pub label: Option<String>,
    /// The lab's slug (its folder under `labs/`).
    pub lab: Option<String>,
    /// The experiment's id within the lab.
    pub experiment: Option<String>,
    /// When it was recorded, ISO-8601 (`2025-03-12` or `2025-03-12T14:05:00Z`), as the caller
    /// gives it: this crate has no clock.
    pub date: Option<String>,
    pub source: Option<Source>,
    /// The board's name (`HexaMotor (MKR Zero + MKR Motor Carrier)`).
    pub board: Option<String>,
    /// The firmware version, `major.minor.patch`.
    pub firmware: Option<String>,
    /// The protocol version of the link.
    pub protocol: Option<u32>,
    /// The loop rate, Hz.
    pub rate_hz: Option<f64>,
    pub loop_kind: Option<LoopKind>,
    pub signal: Option<Signal>,
    pub controller: Option<Controller>,
    /// The velocity filter's time constant T (section 7 of `docs/protocol.md`), s.
    pub vel_filter_s: Option<f64>,
    /// Encoder counts per output revolution (979.62 on the HexaMotor).
    pub counts_per_rev: Option<f64>,
    /// Free text, also several lines.
    pub notes: Option<String>,
    /// Further fields, in their order: a name (a letter, then letters, digits and `_`, at most
    /// 63 in all, so that MATLAB takes it as a field name) and a text.
    pub extra: Vec<(String, String)>,
}

/// The names the files reserve: the format's own and [`Meta`]'s fields.
pub const KEYS: [&str; 17] = [
    "format",
    "version",
    "label",
    "lab",
    "experiment",
    "date",
    "source",
    "board",
    "firmware",
    "protocol",
    "rate_hz",
    "loop",
    "signal",
    "controller",
    "vel_filter_s",
    "counts_per_rev",
    "notes",
];

/// An error about the metadata field `key`.
fn field(key: &str, what: impl std::fmt::Display) -> Error {
    Error::at(format!("metadata field `{key}`"), what.to_string())
}

fn text(key: &str, node: Node) -> Result<String, Error> {
    match node {
        Node::Text(s) => Ok(s),
        Node::Number(x) => Err(field(key, format!("is the number {}; it must be text", num(x)))),
        Node::Tree(_) => Err(field(key, "holds fields of its own; it must be text")),
    }
}

fn number(key: &str, node: Node) -> Result<f64, Error> {
    match node {
        Node::Number(x) if x.is_finite() => Ok(x),
        Node::Number(_) => Err(field(key, "is not a finite number")),
        Node::Text(s) => loopbook_tabular::parse_number(s.trim()).map_err(|e| match e {
            loopbook_tabular::NumberError::NotANumber => {
                field(key, format!("is `{s}`, which is not a number"))
            }
            e => field(key, e),
        }),
        Node::Tree(_) => Err(field(key, "holds fields of its own; it must be a number")),
    }
}

fn choice<T: Copy>(key: &str, node: Node, options: &[(&str, T)]) -> Result<T, Error> {
    let s = text(key, node)?;
    match options.iter().find(|(name, _)| *name == s.trim()) {
        Some(&(_, v)) => Ok(v),
        None => {
            let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
            Err(field(key, format!("is `{s}`; write one of {}", names.join(", "))))
        }
    }
}

const SOURCES: [(&str, Source); 2] = [("board", Source::Board), ("virtual", Source::Virtual)];
const LOOPS: [(&str, LoopKind); 3] = [
    ("open-loop", LoopKind::OpenLoop),
    ("velocity", LoopKind::Velocity),
    ("position", LoopKind::Position),
];

fn name_of<T: PartialEq + Copy>(options: &[(&'static str, T)], v: T) -> &'static str {
    options.iter().find(|(_, x)| *x == v).map_or("", |(n, _)| n)
}

/// The fields of a struct-like node by name, with a message for a missing or unknown one.
fn fields(key: &str, node: Node, names: &[&str], what: &str) -> Result<Vec<f64>, Error> {
    let Node::Tree(tree) = node else {
        return Err(field(key, format!("must hold the fields {}", names.join(", "))));
    };
    for (k, _) in &tree.0 {
        if !names.contains(&k.as_str()) && k != "kind" {
            return Err(field(
                &format!("{key}.{k}"),
                format!("is not a field of {what}; it has {}", names.join(", ")),
            ));
        }
    }
    let mut out = Vec::with_capacity(names.len());
    for name in names {
        let sub = format!("{key}.{name}");
        match tree.get(name) {
            Some(node) => out.push(number(&sub, node.clone())?),
            None => {
                return Err(field(&sub, format!("is missing: {what} needs {}", names.join(", "))));
            }
        }
    }
    Ok(out)
}

/// Whether `key` may name an extra field: MATLAB's rule for a field name.
pub(crate) fn is_identifier(key: &str) -> bool {
    let mut chars = key.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && key.len() <= 63
}

/// `YYYY-MM-DD`, optionally followed by `T` (or a space) and `hh:mm`, `:ss`, a fraction, and
/// `Z` or an offset `±hh:mm`.
fn is_iso_date(s: &str) -> bool {
    let b = s.as_bytes();
    let digits =
        |r: std::ops::Range<usize>| b.get(r).is_some_and(|d| d.iter().all(u8::is_ascii_digit));
    let two = |i: usize| -> Option<u32> {
        let d = b.get(i..i + 2)?;
        d.iter()
            .all(u8::is_ascii_digit)
            .then(|| d.iter().fold(0, |a, &x| a * 10 + u32::from(x - b'0')))
    };
    let date = digits(0..4)
        && b.get(4) == Some(&b'-')
        && two(5).is_some_and(|m| (1..=12).contains(&m))
        && b.get(7) == Some(&b'-')
        && two(8).is_some_and(|d| (1..=31).contains(&d));
    if !date {
        return false;
    }
    let Some(rest) = b.get(10..) else { return false };
    if rest.is_empty() {
        return true;
    }
    let mut i = 10;
    if !matches!(b.get(i), Some(b'T' | b' ')) {
        return false;
    }
    i += 1;
    if !(two(i).is_some_and(|h| h <= 24)
        && b.get(i + 2) == Some(&b':')
        && two(i + 3).is_some_and(|m| m < 60))
    {
        return false;
    }
    i += 5;
    if b.get(i) == Some(&b':') {
        if two(i + 1).is_none_or(|s| s > 60) {
            return false;
        }
        i += 3;
        if matches!(b.get(i), Some(b'.' | b',')) {
            i += 1;
            let start = i;
            while b.get(i).is_some_and(u8::is_ascii_digit) {
                i += 1;
            }
            if i == start {
                return false;
            }
        }
    }
    match b.get(i..) {
        None | Some([]) | Some([b'Z']) => true,
        Some([b'+' | b'-', zone @ ..]) => {
            matches!(zone.len(), 2 | 4 | 5)
                && two(i + 1).is_some_and(|h| h <= 14)
                && match zone.len() {
                    4 => two(i + 3).is_some_and(|m| m < 60),
                    5 => zone.get(2) == Some(&b':') && two(i + 4).is_some_and(|m| m < 60),
                    _ => true,
                }
        }
        _ => false,
    }
}

impl Meta {
    /// The fields that are set, in the order of [`KEYS`], then the extra fields.
    pub fn to_tree(&self) -> Tree {
        let mut t: Vec<(String, Node)> = Vec::new();
        let put = |t: &mut Vec<(String, Node)>, k: &str, v: &Option<String>| {
            if let Some(v) = v {
                t.push((k.into(), Node::Text(v.clone())));
            }
        };
        put(&mut t, "label", &self.label);
        put(&mut t, "lab", &self.lab);
        put(&mut t, "experiment", &self.experiment);
        put(&mut t, "date", &self.date);
        if let Some(s) = self.source {
            t.push(("source".into(), Node::Text(name_of(&SOURCES, s).into())));
        }
        put(&mut t, "board", &self.board);
        put(&mut t, "firmware", &self.firmware);
        if let Some(p) = self.protocol {
            t.push(("protocol".into(), Node::Number(f64::from(p))));
        }
        if let Some(r) = self.rate_hz {
            t.push(("rate_hz".into(), Node::Number(r)));
        }
        if let Some(l) = self.loop_kind {
            t.push(("loop".into(), Node::Text(name_of(&LOOPS, l).into())));
        }
        if let Some(s) = &self.signal {
            let (kind, values) = s.parts();
            let mut sub = vec![("kind".to_string(), Node::Text(kind.into()))];
            let names = Signal::names(kind).unwrap_or(&[]);
            sub.extend(names.iter().zip(values).map(|(n, v)| (n.to_string(), Node::Number(v))));
            t.push(("signal".into(), Node::Tree(Tree(sub))));
        }
        if let Some(c) = &self.controller {
            let sub =
                CONTROLLER.iter().zip(c.values()).map(|(n, v)| (n.to_string(), Node::Number(v)));
            t.push(("controller".into(), Node::Tree(Tree(sub.collect()))));
        }
        if let Some(v) = self.vel_filter_s {
            t.push(("vel_filter_s".into(), Node::Number(v)));
        }
        if let Some(v) = self.counts_per_rev {
            t.push(("counts_per_rev".into(), Node::Number(v)));
        }
        put(&mut t, "notes", &self.notes);
        for (k, v) in &self.extra {
            t.push((k.clone(), Node::Text(v.clone())));
        }
        Tree(t)
    }

    /// Reads the fields of a file (without `format` and `version`, which the format's reader
    /// checks). Numbers may be given as text (a CSV file's are); a name that is not a field of
    /// [`Meta`] holding text is an extra field.
    pub fn from_tree(tree: Tree) -> Result<Meta, Error> {
        let mut m = Meta::default();
        let mut seen: Vec<String> = Vec::new();
        for (key, node) in tree.0 {
            if seen.contains(&key) {
                return Err(field(&key, "is given twice; keep one"));
            }
            seen.push(key.clone());
            let k = key.as_str();
            match k {
                "format" | "version" => {
                    return Err(field(k, "belongs to the file's header, not to the metadata"));
                }
                "label" => m.label = Some(text(k, node)?),
                "lab" => m.lab = Some(text(k, node)?),
                "experiment" => m.experiment = Some(text(k, node)?),
                "date" => m.date = Some(text(k, node)?),
                "source" => m.source = Some(choice(k, node, &SOURCES)?),
                "board" => m.board = Some(text(k, node)?),
                "firmware" => m.firmware = Some(text(k, node)?),
                "protocol" => {
                    let v = number(k, node)?;
                    if v.fract() != 0.0 || !(0.0..=f64::from(u32::MAX)).contains(&v) {
                        return Err(field(
                            k,
                            format!("is {}; it must be a whole number such as 1", num(v)),
                        ));
                    }
                    // A whole number within u32's range converts exactly.
                    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                    let p = v as u32;
                    m.protocol = Some(p);
                }
                "rate_hz" => m.rate_hz = Some(number(k, node)?),
                "loop" => m.loop_kind = Some(choice(k, node, &LOOPS)?),
                "signal" => {
                    let kind = match &node {
                        Node::Tree(t) => match t.get("kind") {
                            Some(n) => text("signal.kind", n.clone())?,
                            None => {
                                return Err(field(
                                    "signal.kind",
                                    "is missing: name the signal (constant, step, sine, square or chirp)",
                                ));
                            }
                        },
                        _ => return Err(field(k, "must hold `kind` and the signal's parameters")),
                    };
                    let kind = kind.trim().to_string();
                    let Some(names) = Signal::names(&kind) else {
                        let all: Vec<&str> = SIGNALS.iter().map(|(n, _)| *n).collect();
                        return Err(field(
                            "signal.kind",
                            format!("is `{kind}`; write one of {}", all.join(", ")),
                        ));
                    };
                    let values = fields(k, node, names, &format!("a {kind} signal"))?;
                    m.signal = Signal::from_parts(&kind, &values);
                }
                "controller" => {
                    let v = fields(k, node, &CONTROLLER, "the controller")?;
                    if let [kp, ki, kd, tf_s, ff_pos_v, ff_neg_v, v_limit] = v[..] {
                        m.controller =
                            Some(Controller { kp, ki, kd, tf_s, ff_pos_v, ff_neg_v, v_limit });
                    }
                }
                "vel_filter_s" => m.vel_filter_s = Some(number(k, node)?),
                "counts_per_rev" => m.counts_per_rev = Some(number(k, node)?),
                "notes" => m.notes = Some(text(k, node)?),
                _ => {
                    let v = match node {
                        Node::Text(s) => s,
                        Node::Number(_) | Node::Tree(_) => {
                            return Err(field(
                                k,
                                "is not a field Loopbook knows, and only such fields with text values are kept; write its value as text",
                            ));
                        }
                    };
                    m.extra.push((key, v));
                }
            }
        }
        m.check()?;
        Ok(m)
    }

    /// Checks what the fields' types do not: the date's form, ranges, finite numbers, the
    /// names of the extra fields.
    pub fn check(&self) -> Result<(), Error> {
        if let Some(d) = &self.date
            && !is_iso_date(d)
        {
            return Err(field(
                "date",
                format!(
                    "is `{d}`; write the date as ISO-8601, e.g. 2025-03-12 or 2025-03-12T14:05:00Z"
                ),
            ));
        }
        let positive = [("rate_hz", self.rate_hz), ("counts_per_rev", self.counts_per_rev)];
        for (k, v) in positive {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(field(k, format!("is {}; it must be a number above 0", num(v))));
            }
        }
        if let Some(v) = self.vel_filter_s
            && !(v.is_finite() && v >= 0.0)
        {
            return Err(field("vel_filter_s", format!("is {}; it must be 0 or more", num(v))));
        }
        if let Some(s) = &self.signal {
            let (kind, values) = s.parts();
            for (name, v) in Signal::names(kind).unwrap_or(&[]).iter().zip(values) {
                if !v.is_finite() {
                    return Err(field(&format!("signal.{name}"), "is not a finite number"));
                }
            }
        }
        if let Some(c) = &self.controller {
            for (name, v) in CONTROLLER.iter().zip(c.values()) {
                if !v.is_finite() {
                    return Err(field(&format!("controller.{name}"), "is not a finite number"));
                }
            }
        }
        let mut names: Vec<&str> = Vec::new();
        for (k, _) in &self.extra {
            if !is_identifier(k) {
                return Err(field(
                    k,
                    "is not a name a field can have: start with a letter and use letters, digits and _ only (at most 63), e.g. `rig_number`",
                ));
            }
            if KEYS.contains(&k.as_str()) {
                return Err(field(
                    k,
                    "is one of Loopbook's own fields; give it as that field, not as an extra one",
                ));
            }
            if names.contains(&k.as_str()) {
                return Err(field(k, "is given twice; keep one"));
            }
            names.push(k);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        for ok in [
            "2025-03-12",
            "2025-03-12T14:05",
            "2025-03-12T14:05:00Z",
            "2025-03-12 14:05:07.25+01:00",
            "2025-03-12T14:05:07-0500",
            "2025-03-12T14:05:07+02",
        ] {
            assert!(is_iso_date(ok), "{ok}");
        }
        for bad in [
            "12/03/2025",
            "2025-3-12",
            "2025-13-01",
            "2025-03-12T",
            "2025-03-12T14",
            "2025-03-12T14:05:00Q",
            "",
            "2025-03-12T14:05:00.Z",
        ] {
            assert!(!is_iso_date(bad), "{bad}");
        }
    }

    #[test]
    fn every_signal_has_its_table_row() {
        for (kind, names) in SIGNALS {
            let values: Vec<f64> = (0..names.len()).map(|i| i as f64 + 0.5).collect();
            let s = Signal::from_parts(kind, &values).unwrap();
            assert_eq!(s.parts(), (kind, values));
        }
    }

    #[test]
    fn flatten_and_back() {
        let m = Meta {
            signal: Some(Signal::Step { initial: 0.0, r#final: 7.0, t_step_s: 0.5 }),
            extra: vec![("rig".into(), "bench 3".into())],
            ..Meta::default()
        };
        let flat = m.to_tree().flatten();
        assert_eq!(flat[0], ("signal.kind".to_string(), "step".to_string()));
        let back = Meta::from_tree(Tree::unflatten(flat).unwrap()).unwrap();
        assert_eq!(back, m);
    }
}
