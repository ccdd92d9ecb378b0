//! The CSV file: the metadata as leading `# key: value` lines, then the header and one row per
//! sample, as the bench page exports it:
//!
//! ```text
//! # format: loopbook-recording
//! # version: 1
//! # label: Step 0 → 7 V
//! # signal.kind: step
//! # signal.final: 7
//! t_s,u_V,count,velocity_rad_s,setpoint
//! 0,0,0,,0
//! 0.005,7,3,3.84,7
//! ```
//!
//! A spreadsheet shows the `#` lines as text above the table. A value that is
//! empty, has spaces at either end, a line break (also U+2028, U+2029) or another control
//! character, starts with `"`
//! or ends with `,` or `;` is written as a JSON string (`# notes: "warm motor\nsecond try"`).
//! A missing value is an empty cell. The table is read by loopbook-tabular, so a file saved
//! again by a spreadsheet (`;`, a decimal comma, quoted cells, `\r\n`) still reads.

use loopbook_tabular::{Options, Separator, Table};

use crate::error::Error;
use crate::fmt::{json_string, num};
use crate::meta::{Meta, Tree};
use crate::model::{COUNT, COUNT_MAX, Column, REQUIRED, Recording, T_S, Values};

/// The value of the `format` field in every file.
pub const FORMAT: &str = "loopbook-recording";
/// The version of the files this crate writes and the newest it reads.
pub const VERSION: u32 = 1;

fn needs_quotes(v: &str) -> bool {
    v.is_empty()
        || v.trim() != v
        || v.starts_with('"')
        || v.ends_with([',', ';'])
        || v.chars().any(|c| c.is_control() || c == '\u{2028}' || c == '\u{2029}')
}

/// The recording as CSV text.
pub fn to_csv(rec: &Recording) -> String {
    let cols = rec.columns();
    let mut out = String::with_capacity(24 * cols.len() * (rec.rows() + 1) + 256);
    out.push_str(&format!("# format: {FORMAT}\n# version: {VERSION}\n"));
    for (k, v) in rec.meta().to_tree().flatten() {
        let v = if needs_quotes(&v) { json_string(&v) } else { v };
        out.push_str(&format!("# {k}: {v}\n"));
    }
    let names: Vec<&str> = cols.iter().map(|c| c.name.as_str()).collect();
    out.push_str(&names.join(","));
    out.push('\n');
    for i in 0..rec.rows() {
        for (k, c) in cols.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            match &c.values {
                Values::Real(v) => {
                    if let Some(x) = v.get(i).filter(|x| !x.is_nan()) {
                        out.push_str(&num(*x));
                    }
                }
                Values::Count(v) => {
                    if let Some(x) = v.get(i) {
                        out.push_str(&x.to_string());
                    }
                }
            }
        }
        out.push('\n');
    }
    out
}

/// The lines of `data` up to the first that is neither blank nor a `#` line, with their
/// numbers (from 1).
fn leading_lines(data: &[u8]) -> Vec<(u64, &[u8])> {
    let mut out = Vec::new();
    let mut rest = data;
    let mut line = 1u64;
    while !rest.is_empty() {
        let end = rest.iter().position(|&b| b == b'\n' || b == b'\r').unwrap_or(rest.len());
        let (text, tail) = rest.split_at(end);
        let trimmed = text.trim_ascii();
        if !trimmed.is_empty() && !trimmed.starts_with(b"#") {
            break;
        }
        if trimmed.starts_with(b"#") {
            out.push((line, text));
        }
        rest = match tail {
            [b'\r', b'\n', t @ ..] | [b'\r' | b'\n', t @ ..] => t,
            t => t,
        };
        line += 1;
    }
    out
}

/// A line as text: UTF-8, or else Latin-1 (a spreadsheet's "CSV" in a western locale).
fn text_of(bytes: &[u8]) -> String {
    match std::str::from_utf8(bytes) {
        Ok(s) => s.to_string(),
        Err(_) => bytes.iter().map(|&b| char::from(b)).collect(),
    }
}

fn is_key(k: &str) -> bool {
    !k.is_empty()
        && k.split('.').all(|p| {
            let mut c = p.chars();
            c.next().is_some_and(|c| c.is_ascii_alphabetic())
                && c.all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
}

/// The value after `key:`: a JSON string if it starts with `"`, else the text without the
/// separators a spreadsheet adds to fill a row (`# lab: motor,,,`).
fn value_of(raw: &str, line: u64, key: &str) -> Result<String, Error> {
    let v = raw.trim();
    if !v.starts_with('"') {
        return Ok(v.trim_end_matches([',', ';', '\t', ' ']).to_string());
    }
    let b = v.as_bytes();
    let mut i = 1;
    let mut end = None;
    while let Some(&c) = b.get(i) {
        match c {
            b'\\' => i += 2,
            b'"' => {
                end = Some(i);
                break;
            }
            _ => i += 1,
        }
    }
    let fail = || {
        Error::at(
            format!("line {line}"),
            format!(
                "the value of `{key}` starts with \" but is not a complete quoted text; write it without the quote, or as \"…\" with \\\" for a quote inside"
            ),
        )
    };
    let end = end.ok_or_else(fail)?;
    let (quoted, rest) = v.split_at(end + 1);
    if !rest.trim_matches([',', ';', '\t', ' ']).is_empty() {
        return Err(fail());
    }
    serde_json::from_str::<String>(quoted).map_err(|_| fail())
}

/// The `# key: value` lines: the metadata, and the version of the file's format.
fn read_meta(data: &[u8]) -> Result<Meta, Error> {
    let mut pairs: Vec<(String, String)> = Vec::new();
    for (line, bytes) in leading_lines(data) {
        let text = text_of(bytes);
        let body = text.trim().trim_start_matches('#');
        let Some((key, raw)) = body.split_once(':') else { continue };
        let key = key.trim();
        if !is_key(key) {
            // A comment of the student's own, not a field.
            continue;
        }
        let value = value_of(raw, line, key)?;
        match key {
            "format" if value != FORMAT => {
                return Err(Error::at(
                    format!("line {line}"),
                    format!(
                        "the format is `{value}`, not `{FORMAT}`; this is not a Loopbook recording"
                    ),
                ));
            }
            "format" => {}
            "version" => check_version(&value, &format!("line {line}"))?,
            _ => pairs.push((key.to_string(), value)),
        }
    }
    Meta::from_tree(Tree::unflatten(pairs)?)
}

/// Refuses a version this crate does not read.
pub(crate) fn check_version(v: &str, place: &str) -> Result<(), Error> {
    match v.trim().parse::<u64>() {
        Ok(1) => Ok(()),
        Ok(n) if n > u64::from(VERSION) => Err(Error::at(
            place,
            format!(
                "the recording is of format version {n}, newer than this Loopbook reads ({VERSION}); update Loopbook to read it"
            ),
        )),
        _ => Err(Error::at(
            place,
            format!("`{v}` is not a version of the recording format; it is {VERSION}"),
        )),
    }
}

fn joined(names: &[String], separator: Separator) -> String {
    let sep = match separator {
        Separator::Tab | Separator::Spaces => " ",
        s => s.text(),
    };
    names.join(sep)
}

/// `row 3 (line 9), column 3 (`count`)`, as loopbook-tabular names a place.
fn place(table: &Table, row: usize, column: usize, name: &str) -> String {
    format!("row {row} (line {}), column {} (`{name}`)", table.line_of(row), column + 1)
}

/// Reads a recording from CSV bytes (see the module documentation).
pub fn from_csv(bytes: &[u8]) -> Result<Recording, Error> {
    let data = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let options = Options { missing: true, ..Options::default() };
    let mut table = loopbook_tabular::read(data, &options)?;
    let meta = read_meta(data)?;
    let want = REQUIRED.join(",");
    let Some(header) = table.dialect.header.clone() else {
        return Err(Error::new(format!(
            "the file has no header: after the # lines, the first line must name the columns, `{want}`"
        )));
    };
    // The names of a recording's own columns whatever their case; the others as they are.
    let names: Vec<String> = header
        .iter()
        .map(|h| {
            REQUIRED
                .iter()
                .find(|r| r.eq_ignore_ascii_case(h))
                .map_or_else(|| h.clone(), |r| (*r).to_string())
        })
        .collect();
    let missing: Vec<&str> =
        REQUIRED.iter().copied().filter(|r| !names.iter().any(|n| n == r)).collect();
    if !missing.is_empty() {
        return Err(Error::new(format!(
            "the header `{}` has no column{} {}; a recording's header is `{want}` (further columns may follow)",
            joined(&header, table.dialect.separator),
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        )));
    }
    let values = std::mem::take(&mut table.columns);
    let mut time: Option<Column> = None;
    let mut columns: Vec<Column> = Vec::with_capacity(names.len());
    for (k, (name, v)) in names.iter().zip(values).enumerate() {
        if name == COUNT {
            let mut counts = Vec::with_capacity(v.len());
            for (i, x) in v.iter().enumerate() {
                if x.is_nan() {
                    return Err(Error::at(
                        place(&table, i + 1, k, name),
                        "is empty; every sample has a count",
                    ));
                }
                #[allow(clippy::cast_precision_loss)]
                let exact = x.fract() == 0.0 && x.abs() <= COUNT_MAX as f64;
                if !exact {
                    return Err(Error::at(
                        place(&table, i + 1, k, name),
                        format!("`{}` is not a whole number of encoder counts", num(*x)),
                    ));
                }
                // Exact: a whole number within ±2^53.
                #[allow(clippy::cast_possible_truncation)]
                counts.push(*x as i64);
            }
            columns.push(Column::count(counts));
            continue;
        }
        if name == T_S {
            if let Some(i) = v.iter().position(|x| x.is_nan()) {
                return Err(Error::at(
                    place(&table, i + 1, k, name),
                    "is empty; every sample has a time",
                ));
            }
            for (i, w) in v.windows(2).enumerate() {
                if let [a, b] = *w
                    && b <= a
                {
                    return Err(Error::at(
                        place(&table, i + 2, k, name),
                        format!(
                            "t_s = {} does not come after the previous time {}; the time column must increase",
                            num(b),
                            num(a)
                        ),
                    ));
                }
            }
            time = Some(Column::real(T_S, v));
            continue;
        }
        columns.push(Column::real(name.clone(), v));
    }
    if let Some(t) = time {
        columns.insert(0, t);
    }
    Recording::new(meta, columns)
}
