//! The MAT-file: the columns as the struct `ScopeData` that Simulink's scope saves ("Structure
//! with time"), and the metadata as the struct `LoopbookMeta`, so that in MATLAB or Octave
//!
//! ```text
//! load('run.mat'); plot(ScopeData.time, ScopeData.signals.values); legend(ScopeData.signals.label)
//! ```
//!
//! draws the recording, and `scipy.io.loadmat('run.mat', simplify_cells=True)` gives dicts.
//!
//! - `ScopeData.time`: N×1 double, `t_s`.
//! - `ScopeData.signals.values`: N×k double, the other columns in order (`count` exactly, as
//!   every count is within ±2⁵³; a missing value is NaN).
//! - `ScopeData.signals.dimensions`: k. `ScopeData.signals.label`: 1×k cell of the column
//!   names. `ScopeData.signals.title`: the recording's label (or `''`).
//!   `ScopeData.signals.plotStyle`: 1×k zeros, as Simulink writes it.
//! - `ScopeData.blockName`: `loopbook/<lab>/<experiment>`, as far as they are known.
//! - `LoopbookMeta`: `format` (`'loopbook-recording'`), `version` (1), then the fields of
//!   [`Meta`] with the names of the other formats: texts as char arrays, numbers as doubles,
//!   `signal` and `controller` as structs.
//!
//! The reader also takes a file saved again by MATLAB (compressed, `-v7`) or written by
//! scipy, a `signals` struct array (one element per scope input, as Simulink writes a scope
//! with several inputs), labels as a char matrix, and no `LoopbookMeta` at all.

pub(crate) mod v5;

use crate::csv::{FORMAT, VERSION, check_version};
use crate::error::Error;
use crate::fmt::num;
use crate::meta::{Meta, Node, Tree};
use crate::model::{COUNT, COUNT_MAX, Column, REQUIRED, Recording, T_S, Values};
use v5::{Array, Out, Value};

fn tree_out(tree: &Tree) -> Vec<(String, Out)> {
    tree.0
        .iter()
        .map(|(k, v)| {
            let o = match v {
                Node::Text(s) => Out::Text(s.clone()),
                Node::Number(x) => Out::Double { rows: 1, cols: 1, data: vec![*x] },
                Node::Tree(t) => Out::Struct(tree_out(t)),
            };
            (k.clone(), o)
        })
        .collect()
}

/// The recording as a MAT-file (version 5, uncompressed).
pub fn to_mat(rec: &Recording) -> Result<Vec<u8>, Error> {
    let rows = rec.rows();
    let meta = rec.meta();
    let signals: Vec<_> = rec.columns().iter().skip(1).collect();
    let k = signals.len();
    let mut values = Vec::with_capacity(rows * k);
    for c in &signals {
        values.extend((0..rows).map(|i| c.values.get(i).unwrap_or(f64::NAN)));
    }
    let labels = signals.iter().map(|c| Out::Text(c.name.clone())).collect();
    #[allow(clippy::cast_precision_loss)]
    let k_f = k as f64;
    let block = [
        "loopbook",
        meta.lab.as_deref().unwrap_or("bench"),
        meta.experiment.as_deref().unwrap_or("recording"),
    ]
    .join("/");
    let scope = Out::Struct(vec![
        ("time".into(), Out::Double { rows, cols: 1, data: rec.t_s().to_vec() }),
        (
            "signals".into(),
            Out::Struct(vec![
                ("values".into(), Out::Double { rows, cols: k, data: values }),
                ("dimensions".into(), Out::Double { rows: 1, cols: 1, data: vec![k_f] }),
                ("label".into(), Out::Cell(labels)),
                ("title".into(), Out::Text(meta.label.clone().unwrap_or_default())),
                ("plotStyle".into(), Out::Double { rows: 1, cols: k, data: vec![0.0; k] }),
            ]),
        ),
        ("blockName".into(), Out::Text(block)),
    ]);
    let mut fields = vec![
        ("format".to_string(), Out::Text(FORMAT.into())),
        ("version".to_string(), Out::Double { rows: 1, cols: 1, data: vec![f64::from(VERSION)] }),
    ];
    fields.extend(tree_out(&meta.to_tree()));
    v5::write(
        &format!(
            "written by Loopbook (loopbook-recording {VERSION}); load it with load('file.mat')"
        ),
        &[("ScopeData", scope), ("LoopbookMeta", Out::Struct(fields))],
    )
}

/// The metadata struct as a tree; `path` names it in messages (`LoopbookMeta.signal`).
fn tree_of(a: &Array, path: &str) -> Result<Tree, Error> {
    let Value::Struct { fields, elements } = &a.value else {
        return Err(Error::at(path, format!("is {}; it must be a 1×1 struct", a.describe())));
    };
    let [values] = elements.as_slice() else {
        return Err(Error::at(path, format!("is {}; it must be a 1×1 struct", a.describe())));
    };
    let mut out = Vec::with_capacity(fields.len());
    for (name, v) in fields.iter().zip(values) {
        let sub = format!("{path}.{name}");
        let node = match &v.value {
            Value::Char(_) => Node::Text(v.text().unwrap_or_default()),
            Value::Numeric { data, complex: false } if data.len() == 1 => {
                Node::Number(data.first().copied().unwrap_or(f64::NAN))
            }
            Value::Struct { .. } => Node::Tree(tree_of(v, &sub)?),
            Value::Other(_) => {
                return Err(Error::at(
                    sub,
                    format!(
                        "is {}; write text as a char array in single quotes ('…'), not as a string in double quotes",
                        v.describe()
                    ),
                ));
            }
            _ => {
                return Err(Error::at(
                    sub,
                    format!("is {}; it must be text, one number or a struct", v.describe()),
                ));
            }
        };
        out.push((name.clone(), node));
    }
    Ok(Tree(out))
}

/// The labels of one element of `signals`, `width` of them.
fn labels(e: Option<&Array>, width: usize, j: usize) -> Vec<String> {
    let named = |i: usize| format!("signal{}", j + i + 1);
    let list: Vec<String> = match e.map(|a| &a.value) {
        Some(Value::Cell(items)) => items.iter().map(|a| a.text().unwrap_or_default()).collect(),
        Some(Value::Char(_)) => {
            let a = e.and_then(|a| {
                if a.dims.first().is_some_and(|&r| r > 1) {
                    a.rows()
                } else {
                    a.text().map(|t| vec![t])
                }
            });
            let rows = a.unwrap_or_default();
            match rows.as_slice() {
                [one] if width > 1 && !one.is_empty() => {
                    (1..=width).map(|i| format!("{one}({i})")).collect()
                }
                _ => rows,
            }
        }
        _ => Vec::new(),
    };
    (0..width)
        .map(|i| list.get(i).filter(|s| !s.is_empty()).cloned().unwrap_or_else(|| named(i)))
        .collect()
}

/// Reads a recording from the bytes of a MAT-file (see the module documentation).
pub fn from_mat(bytes: &[u8]) -> Result<Recording, Error> {
    let vars = v5::read(bytes)?;
    let find = |name: &str| vars.iter().find(|(n, _)| n == name).map(|(_, a)| a);
    let Some(scope) = find("ScopeData") else {
        let names: Vec<&str> = vars.iter().map(|(n, _)| n.as_str()).collect();
        let has = if names.is_empty() {
            "no variables".to_string()
        } else {
            format!("only {}", names.join(", "))
        };
        return Err(Error::new(format!(
            "the MAT-file has no variable `ScopeData` ({has}); a recording is saved as the struct ScopeData with the fields time and signals"
        )));
    };
    let field = |name: &str| {
        scope.field(name).ok_or_else(|| {
            Error::at("ScopeData", format!("has no field `{name}`; it needs time and signals"))
        })
    };
    let time = field("time")?;
    let Value::Numeric { data: t, complex: false } = &time.value else {
        return Err(Error::at(
            "ScopeData.time",
            format!("is {}; it must be a column of times in s", time.describe()),
        ));
    };
    let n = t.len();
    if time.dims.iter().filter(|&&d| d != 1).count() > 1 {
        return Err(Error::at("ScopeData.time", format!("is {}; it must be N×1", time.describe())));
    }
    let signals = field("signals")?;
    let Value::Struct { fields, elements } = &signals.value else {
        return Err(Error::at(
            "ScopeData.signals",
            format!("is {}; it must be a struct with values and label", signals.describe()),
        ));
    };
    fn at<'a>(fields: &[String], name: &str, e: &'a [Array]) -> Option<&'a Array> {
        fields.iter().position(|f| f == name).and_then(|i| e.get(i))
    }
    let mut columns = vec![Column::real(T_S, t.clone())];
    for e in elements {
        let Some(values) = at(fields, "values", e) else {
            return Err(Error::at("ScopeData.signals", "has no field `values`"));
        };
        let (Value::Numeric { data, complex: false }, [rows, width]) =
            (&values.value, values.dims.as_slice())
        else {
            return Err(Error::at(
                "ScopeData.signals.values",
                format!("is {}; it must be an N×k matrix of real numbers", values.describe()),
            ));
        };
        if *rows != n {
            return Err(Error::at(
                "ScopeData.signals.values",
                format!("has {rows} rows, but ScopeData.time has {n}; each row is one sample"),
            ));
        }
        let names = labels(at(fields, "label", e), *width, columns.len() - 1);
        for (i, name) in names.into_iter().enumerate() {
            let name = REQUIRED
                .iter()
                .find(|r| r.eq_ignore_ascii_case(&name))
                .map_or(name, |r| (*r).to_string());
            let col = data.get(i * n..(i + 1) * n).unwrap_or(&[]).to_vec();
            if name == COUNT {
                let mut counts = Vec::with_capacity(n);
                for (r, x) in col.iter().enumerate() {
                    #[allow(clippy::cast_precision_loss)]
                    let exact = x.fract() == 0.0 && x.abs() <= COUNT_MAX as f64;
                    if !exact {
                        return Err(Error::at(
                            format!(
                                "ScopeData.signals.values, row {}, column {} (`count`)",
                                r + 1,
                                columns.len()
                            ),
                            format!("`{}` is not a whole number of encoder counts", num(*x)),
                        ));
                    }
                    // Exact: a whole number within ±2^53.
                    #[allow(clippy::cast_possible_truncation)]
                    counts.push(*x as i64);
                }
                columns.push(Column { name, values: Values::Count(counts) });
            } else {
                columns.push(Column::real(name, col));
            }
        }
    }
    let meta = match find("LoopbookMeta") {
        None => Meta::default(),
        Some(m) => {
            let mut tree = tree_of(m, "LoopbookMeta")?;
            match tree.get("format") {
                Some(Node::Text(f)) if f == FORMAT => {}
                Some(_) => {
                    return Err(Error::at(
                        "LoopbookMeta.format",
                        format!("is not '{FORMAT}'; this is not a Loopbook recording"),
                    ));
                }
                None => {
                    return Err(Error::at(
                        "LoopbookMeta",
                        format!("has no field `format` ('{FORMAT}')"),
                    ));
                }
            }
            let version = match tree.get("version") {
                Some(Node::Number(v)) => num(*v),
                Some(Node::Text(v)) => v.clone(),
                _ => String::from("missing"),
            };
            check_version(&version, "LoopbookMeta.version")?;
            tree.0.retain(|(k, _)| k != "format" && k != "version");
            Meta::from_tree(tree)?
        }
    };
    Recording::new(meta, columns)
}
