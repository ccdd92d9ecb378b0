//! Two-column CSV input (`t,u` for lsim, `t,y` for stepinfo), with messages that name the row,
//! the line and the column of anything wrong.

use std::path::Path;

use csv::{ByteRecord, ReaderBuilder};

/// Two numeric columns read from a file.
#[derive(Debug, Default)]
pub struct Columns {
    pub t: Vec<f64>,
    pub v: Vec<f64>,
    /// `(row, line)` wherever the line of a row is not the line after the previous row's
    /// (blank lines in between), so that later checks can name the right line.
    jumps: Vec<(usize, u64)>,
}

impl Columns {
    /// The file line of a 1-based data row.
    pub fn line_of(&self, row: usize) -> u64 {
        match self.jumps.iter().rev().find(|(r, _)| *r <= row) {
            Some(&(r, l)) => l + (row - r) as u64,
            None => row as u64 + 1,
        }
    }
}

/// Where a data row is: its 1-based number among the data rows, and its line in the file.
fn place(path: &str, row: usize, line: u64) -> String {
    format!("{path}: row {row} (line {line})")
}

/// Reads a CSV file whose header is exactly `names` (case and surrounding spaces ignored).
pub fn read(path: &Path, names: [&str; 2]) -> Result<Columns, String> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
    parse(&bytes, &shown, names)
}

/// Parses the bytes of a CSV file (see [`read`]).
pub fn parse(bytes: &[u8], path: &str, names: [&str; 2]) -> Result<Columns, String> {
    let header_text = names.join(",");
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(format!(
            "{path} is empty: it needs the header `{header_text}` on line 1 and then one row of numbers per sample"
        ));
    }
    // Fields are trimmed here rather than by the reader: `Trim::All` rebuilds every record,
    // an allocation per row that cost a tenth of the run on a million-row file.
    let mut reader = ReaderBuilder::new().has_headers(false).flexible(true).from_reader(bytes);
    let mut rec = ByteRecord::new();
    let read_rec = |reader: &mut csv::Reader<&[u8]>, rec: &mut ByteRecord| {
        reader.read_byte_record(rec).map_err(|e| csv_error(path, &e))
    };
    if !read_rec(&mut reader, &mut rec)? {
        return Err(format!("{path} is empty: it needs the header `{header_text}` on line 1"));
    }
    let header: Vec<String> =
        rec.iter().map(|f| String::from_utf8_lossy(f).trim().to_ascii_lowercase()).collect();
    if header.len() != 2
        || header.first().map(String::as_str) != Some(names[0])
        || header.get(1).map(String::as_str) != Some(names[1])
    {
        let found = header.join(",");
        let numeric = !header.is_empty() && header.iter().all(|h| h.parse::<f64>().is_ok());
        return Err(if numeric {
            format!(
                "{path}: the header is missing: line 1 must be `{header_text}`, but it holds numbers (`{found}`); add the line `{header_text}` at the top"
            )
        } else {
            format!("{path}: the header must be `{header_text}`, but line 1 is `{found}`")
        });
    }
    let mut out = Columns::default();
    let mut row = 0usize;
    let mut expected_line = 2u64;
    while read_rec(&mut reader, &mut rec)? {
        row += 1;
        let line = rec.position().map_or(expected_line, |p| p.line());
        if line != expected_line {
            out.jumps.push((row, line));
        }
        expected_line = line + 1;
        if rec.len() != 2 {
            return Err(format!(
                "{}: it has {} value{}, but the header `{header_text}` has 2 columns",
                place(path, row, line),
                rec.len(),
                if rec.len() == 1 { "" } else { "s" }
            ));
        }
        for (k, field) in rec.iter().enumerate() {
            let name = names.get(k).copied().unwrap_or("?");
            let at = || format!("{}, column {} (`{name}`)", place(path, row, line), k + 1);
            let text = std::str::from_utf8(field.trim_ascii())
                .map_err(|_| format!("{} is not text", at()))?;
            if text.is_empty() {
                return Err(format!("{} is empty", at()));
            }
            let v: f64 = text.parse().map_err(|_| format!("{}: `{text}` is not a number", at()))?;
            if !v.is_finite() {
                return Err(format!("{}: `{text}` is not a finite number", at()));
            }
            if k == 0 { out.t.push(v) } else { out.v.push(v) }
        }
    }
    if out.t.is_empty() {
        return Err(format!("{path} has the header `{header_text}` but no rows of numbers"));
    }
    Ok(out)
}

fn csv_error(path: &str, e: &csv::Error) -> String {
    match e.position() {
        Some(p) => format!("{path}: line {}: the CSV cannot be read: {e}", p.line()),
        None => format!("{path}: the CSV cannot be read: {e}"),
    }
}

/// Checks that `t` increases from row to row.
pub fn check_increasing(c: &Columns, path: &str) -> Result<(), String> {
    let t = &c.t;
    for (k, pair) in t.windows(2).enumerate() {
        if let [a, b] = *pair
            && b <= a
        {
            let row = k + 2;
            return Err(format!(
                "{}, column 1 (`t`): t = {b} does not come after the previous time {a}; the time column must increase",
                place(path, row, c.line_of(row))
            ));
        }
    }
    Ok(())
}

/// Checks that `t` is evenly spaced, with the tolerance sim-core uses (printed decimals are
/// accepted: 1e-6 of the step, plus rounding of the time values themselves).
pub fn check_even(c: &Columns, path: &str) -> Result<(), String> {
    check_increasing(c, path)?;
    let t = &c.t;
    let (Some(&t0), Some(&t1)) = (t.first(), t.get(1)) else {
        return Ok(());
    };
    let tn = t.last().copied().unwrap_or(t0);
    let first = t1 - t0;
    let tol = 1e-6 * first.abs() + 4.0 * f64::EPSILON * tn.abs().max(t0.abs());
    for (k, pair) in t.windows(2).enumerate() {
        if let [a, b] = *pair
            && ((b - a) - first).abs() > tol
        {
            let row = k + 2;
            return Err(format!(
                "{}, column 1 (`t`): the time step there is {} s, but the first step is {first} s; the time column must be evenly spaced",
                place(path, row, c.line_of(row)),
                b - a
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    fn p(s: &str) -> Result<Columns, String> {
        parse(s.as_bytes(), "in.csv", ["t", "u"])
    }

    #[test]
    fn reads_two_columns() {
        let c = p("\u{feff}t, u\r\n0,1\r\n0.5, 2\n\n1,3\n").unwrap();
        assert_eq!(c.t, vec![0.0, 0.5, 1.0]);
        assert_eq!(c.v, vec![1.0, 2.0, 3.0]);
        assert!(p("T,U\n0,1\n").is_ok());
    }

    #[test]
    fn broken_files_name_row_line_and_column() {
        assert!(p("").unwrap_err().contains("in.csv is empty"));
        assert!(p("  \n").unwrap_err().contains("is empty"));
        assert_eq!(
            p("0,1\n1,2\n").unwrap_err(),
            "in.csv: the header is missing: line 1 must be `t,u`, but it holds numbers (`0,1`); add the line `t,u` at the top"
        );
        assert_eq!(
            p("time,u\n0,1\n").unwrap_err(),
            "in.csv: the header must be `t,u`, but line 1 is `time,u`"
        );
        assert_eq!(
            p("t,u,v\n0,1,2\n").unwrap_err(),
            "in.csv: the header must be `t,u`, but line 1 is `t,u,v`"
        );
        assert_eq!(p("t,u\n").unwrap_err(), "in.csv has the header `t,u` but no rows of numbers");
        assert_eq!(
            p("t,u\n0,1\n0.1,abc\n").unwrap_err(),
            "in.csv: row 2 (line 3), column 2 (`u`): `abc` is not a number"
        );
        assert_eq!(
            p("t,u\n0,1\n0.1,2,3\n").unwrap_err(),
            "in.csv: row 2 (line 3): it has 3 values, but the header `t,u` has 2 columns"
        );
        assert_eq!(
            p("t,u\n0,1\n0.1\n").unwrap_err(),
            "in.csv: row 2 (line 3): it has 1 value, but the header `t,u` has 2 columns"
        );
        assert_eq!(p("t,u\n0,\n").unwrap_err(), "in.csv: row 1 (line 2), column 2 (`u`) is empty");
        assert_eq!(
            p("t,u\n0,inf\n").unwrap_err(),
            "in.csv: row 1 (line 2), column 2 (`u`): `inf` is not a finite number"
        );
    }

    #[test]
    fn spacing_checks() {
        let c = p("t,u\n0,0\n0.1,0\n0.2,0\n0.30000000000000004,0\n").unwrap();
        assert!(check_even(&c, "f").is_ok());
        let c = p("t,u\n0,0\n0.1,0\n0.2,0\n0.35,0\n").unwrap();
        let e = check_even(&c, "f").unwrap_err();
        assert!(e.starts_with("f: row 4 (line 5), column 1 (`t`): the time step there is"), "{e}");
        // A blank line shifts the line numbers of the rows after it.
        let c = p("t,u\n0,0\n\n0.2,0\n0.1,0\n").unwrap();
        assert_eq!(c.line_of(3), 5);
        let e = check_increasing(&c, "f").unwrap_err();
        assert!(
            e.starts_with("f: row 3 (line 5), column 1 (`t`): t = 0.1 does not come after"),
            "{e}"
        );
    }
}
