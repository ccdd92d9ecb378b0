//! The JSON file: one object,
//!
//! ```text
//! {
//!   "format": "loopbook-recording",
//!   "version": 1,
//!   "meta": {"label": "Step 0 → 7 V", "signal": {"kind": "step", "initial": 0, …}, …},
//!   "columns": {"t_s": [0, 0.005, …], "u_V": […], "count": […], "velocity_rad_s": [null, …], …}
//! }
//! ```
//!
//! `meta` holds the fields of [`Meta`] (see `docs/recordings.md`), `columns` every column in
//! order, `null` for a missing value. Each column is one line of the file. Numbers are written
//! with the fewest digits that read back as the same `f64`, and read back exactly.
//!
//! The reader also takes the page's earlier export (`"format": "loopbook-bench-recording"`):
//! its experiment becomes the label, its device the board fields, and its state, supply
//! voltage and link counters extra fields; its fit is left out (fit the data again).

use std::fmt;

use serde::Deserialize;
use serde::de::{self, DeserializeSeed, MapAccess, Visitor};

use crate::csv::{FORMAT, VERSION, check_version};
use crate::error::Error;
use crate::fmt::{json_string, num};
use crate::meta::{Meta, Node, Source, Tree};
use crate::model::{COUNT, Column, REQUIRED, Recording, Values};

/// The format of the page's first JSON export.
const LEGACY: &str = "loopbook-bench-recording";

fn write_node(out: &mut String, node: &Node) {
    match node {
        Node::Text(s) => out.push_str(&json_string(s)),
        Node::Number(x) => out.push_str(&num(*x)),
        Node::Tree(t) => {
            out.push('{');
            for (i, (k, v)) in t.0.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                out.push_str(&json_string(k));
                out.push_str(": ");
                write_node(out, v);
            }
            out.push('}');
        }
    }
}

/// The recording as JSON text.
pub fn to_json(rec: &Recording) -> String {
    let mut out = String::with_capacity(24 * rec.columns().len() * rec.rows() + 512);
    out.push_str(&format!(
        "{{\n  \"format\": \"{FORMAT}\",\n  \"version\": {VERSION},\n  \"meta\": {{"
    ));
    let meta = rec.meta().to_tree();
    for (i, (k, v)) in meta.0.iter().enumerate() {
        out.push_str(if i > 0 { ",\n    " } else { "\n    " });
        out.push_str(&json_string(k));
        out.push_str(": ");
        write_node(&mut out, v);
    }
    out.push_str(if meta.0.is_empty() { "},\n" } else { "\n  },\n" });
    out.push_str("  \"columns\": {");
    for (i, c) in rec.columns().iter().enumerate() {
        out.push_str(if i > 0 { ",\n    " } else { "\n    " });
        out.push_str(&json_string(&c.name));
        out.push_str(": [");
        match &c.values {
            Values::Real(v) => {
                for (j, x) in v.iter().enumerate() {
                    if j > 0 {
                        out.push_str(", ");
                    }
                    if x.is_nan() { out.push_str("null") } else { out.push_str(&num(*x)) }
                }
            }
            Values::Count(v) => {
                for (j, x) in v.iter().enumerate() {
                    if j > 0 {
                        out.push_str(", ");
                    }
                    out.push_str(&x.to_string());
                }
            }
        }
        out.push(']');
    }
    out.push_str("\n  }\n}\n");
    out
}

/// A metadata node read in the file's order.
struct JNode(Node);

impl<'de> Deserialize<'de> for JNode {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NodeVisitor)
    }
}

struct NodeVisitor;

impl<'de> Visitor<'de> for NodeVisitor {
    type Value = JNode;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("text, a number, or an object of such")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<JNode, E> {
        Ok(JNode(Node::Text(v.to_string())))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<JNode, E> {
        Ok(JNode(Node::Number(v)))
    }

    // Integers as JSON writes them; those of a file are within ±2^53 and convert exactly.
    #[allow(clippy::cast_precision_loss)]
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<JNode, E> {
        Ok(JNode(Node::Number(v as f64)))
    }

    #[allow(clippy::cast_precision_loss)]
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<JNode, E> {
        Ok(JNode(Node::Number(v as f64)))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<JNode, A::Error> {
        let mut t = Vec::new();
        while let Some((k, v)) = map.next_entry::<String, JNode>()? {
            t.push((k, v.0));
        }
        Ok(JNode(Node::Tree(Tree(t))))
    }
}

/// The columns in the file's order; `count` as integers.
struct JColumns(Vec<Column>);

impl<'de> Deserialize<'de> for JColumns {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(ColumnsVisitor)
    }
}

struct ColumnsVisitor;

/// One column's array, named in its errors.
struct ColumnSeed<'a>(&'a str);

impl<'de> DeserializeSeed<'de> for ColumnSeed<'_> {
    type Value = Values;

    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Values, D::Error> {
        let named = |e: D::Error| de::Error::custom(format!("column `{}`: {e}", self.0));
        if self.0 == COUNT {
            Vec::<i64>::deserialize(d).map(Values::Count).map_err(named)
        } else {
            let v = Vec::<Option<f64>>::deserialize(d).map_err(named)?;
            Ok(Values::Real(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect()))
        }
    }
}

impl<'de> Visitor<'de> for ColumnsVisitor {
    type Value = JColumns;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an object of columns, each an array of numbers")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<JColumns, A::Error> {
        let mut out = Vec::new();
        while let Some(k) = map.next_key::<String>()? {
            let name = REQUIRED
                .iter()
                .find(|r| r.eq_ignore_ascii_case(&k))
                .map_or(k, |r| (*r).to_string());
            let values = map.next_value_seed(ColumnSeed(&name))?;
            out.push(Column { name, values });
        }
        Ok(JColumns(out))
    }
}

#[derive(Deserialize)]
struct Probe {
    format: Option<String>,
    version: Option<serde_json::Value>,
}

#[derive(Deserialize)]
struct Doc {
    #[serde(default)]
    meta: Option<JNode>,
    columns: JColumns,
}

/// A serde_json error as a place (`line 3, column 14`) and a sentence.
fn json_error(e: &serde_json::Error) -> Error {
    let text = e.to_string();
    let what = text.rsplit_once(" at line ").map_or(text.as_str(), |(w, _)| w);
    let what = match e.classify() {
        serde_json::error::Category::Eof => {
            "the file ends in the middle of the JSON; it may have been cut off while saving"
                .to_string()
        }
        serde_json::error::Category::Syntax => format!("the file is not valid JSON here ({what})"),
        _ => what.to_string(),
    };
    if e.line() == 0 {
        Error::new(what)
    } else {
        Error::at(format!("line {}, column {}", e.line(), e.column()), what)
    }
}

/// Reads a recording from JSON bytes (see the module documentation).
pub fn from_json(bytes: &[u8]) -> Result<Recording, Error> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.iter().find(|b| !b.is_ascii_whitespace()) != Some(&b'{') {
        return Err(Error::new(
            "this is not a JSON recording: it does not start with `{`; give the file the extension of its format (.csv or .mat)",
        ));
    }
    let probe: Probe = serde_json::from_slice(bytes).map_err(|e| json_error(&e))?;
    match probe.format.as_deref() {
        Some(FORMAT) => {}
        Some(LEGACY) => return legacy(bytes),
        Some(other) => {
            return Err(Error::new(format!(
                "the JSON object's format is `{other}`, not `{FORMAT}`; this is not a Loopbook recording"
            )));
        }
        None => {
            return Err(Error::new(format!(
                "the JSON object has no \"format\": \"{FORMAT}\"; this is not a Loopbook recording"
            )));
        }
    }
    let version = match probe.version {
        Some(serde_json::Value::Number(n)) => n.to_string(),
        Some(other) => other.to_string(),
        None => String::from("missing"),
    };
    check_version(&version, "the field `version`")?;
    let doc: Doc = serde_json::from_slice(bytes).map_err(|e| json_error(&e))?;
    let meta = match doc.meta.map(|m| m.0) {
        None => Meta::default(),
        Some(Node::Tree(t)) => Meta::from_tree(t)?,
        Some(_) => return Err(Error::new("`meta` must be an object of fields")),
    };
    Recording::new(meta, order(doc.columns.0))
}

/// The columns with `t_s` first.
fn order(mut columns: Vec<Column>) -> Vec<Column> {
    if let Some(i) = columns.iter().position(|c| c.name == crate::model::T_S) {
        let t = columns.remove(i);
        columns.insert(0, t);
    }
    columns
}

/// The page's first export: `experiment`, `state`, `interruption`, `device`, `counters`,
/// `fit`, `columns`.
fn legacy(bytes: &[u8]) -> Result<Recording, Error> {
    #[derive(Deserialize)]
    struct Device {
        board: Option<String>,
        firmware: Option<String>,
        protocol: Option<u32>,
        counts_per_rev: Option<f64>,
        supply_v: Option<f64>,
        rate_hz: Option<f64>,
    }
    #[derive(Deserialize)]
    struct Old {
        experiment: Option<String>,
        state: Option<String>,
        interruption: Option<String>,
        device: Option<Device>,
        counters: Option<std::collections::BTreeMap<String, u64>>,
        columns: JColumns,
    }
    let old: Old = serde_json::from_slice(bytes).map_err(|e| json_error(&e))?;
    let mut meta = Meta { label: old.experiment.filter(|e| e != "—"), ..Meta::default() };
    if let Some(d) = old.device {
        meta.source = d
            .board
            .as_ref()
            .map(|b| if b.starts_with("virtual bench") { Source::Virtual } else { Source::Board });
        meta.board = d.board;
        meta.firmware = d.firmware;
        meta.protocol = d.protocol;
        meta.counts_per_rev = d.counts_per_rev;
        meta.rate_hz = d.rate_hz;
        if let Some(v) = d.supply_v {
            meta.extra.push(("supply_v".into(), num(v)));
        }
    }
    if let Some(s) = old.state {
        meta.extra.push(("state".into(), s));
    }
    if let Some(s) = old.interruption {
        meta.extra.push(("interruption".into(), s));
    }
    for (k, v) in old.counters.unwrap_or_default() {
        meta.extra.push((k, v.to_string()));
    }
    Recording::new(meta, order(old.columns.0))
}
