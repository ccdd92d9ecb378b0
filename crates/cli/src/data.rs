//! Two-column input files (`t,u` for lsim, `t,y` for stepinfo), read by loopbook-tabular: the
//! header is required; the separator (`,`, `;`, tab, spaces) and a decimal comma are detected;
//! messages name the row, the line and the column of anything wrong.

use std::path::Path;

use loopbook_tabular::{Options, Table};

/// Two numeric columns read from a file.
#[derive(Debug)]
pub struct Columns {
    pub t: Vec<f64>,
    pub v: Vec<f64>,
    /// The file's table without its columns: the lines of the rows, for later messages.
    table: Table,
}

impl Columns {
    /// The file line of a 1-based data row.
    pub fn line_of(&self, row: usize) -> u64 {
        self.table.line_of(row)
    }
}

/// Where a data row is: its 1-based number among the data rows, and its line in the file.
fn place(path: &str, row: usize, line: u64) -> String {
    format!("{path}: row {row} (line {line})")
}

/// Reads a file whose header is exactly `names` (case and surrounding spaces ignored) and
/// whose first column (time) increases.
pub fn read(path: &Path, names: [&str; 2]) -> Result<Columns, String> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
    parse(&bytes, &shown, names)
}

/// Parses the bytes of a file (see [`read`]).
pub fn parse(bytes: &[u8], path: &str, names: [&str; 2]) -> Result<Columns, String> {
    let layout: &[&str] = &names;
    let options = Options {
        layouts: &[layout],
        header_required: true,
        min_rows: 1,
        max_rows: usize::MAX,
        increasing: true,
        missing: false,
    };
    let mut table = loopbook_tabular::read(bytes, &options).map_err(|e| e.in_file(path))?;
    let mut columns = std::mem::take(&mut table.columns).into_iter();
    let t = columns.next().unwrap_or_default();
    let v = columns.next().unwrap_or_default();
    Ok(Columns { t, v, table })
}

/// Checks that `t` (which [`read`] has checked increases) is evenly spaced, with the tolerance
/// sim-core uses (printed decimals are accepted: 1e-6 of the step, plus rounding of the time
/// values themselves).
pub fn check_even(c: &Columns, path: &str) -> Result<(), String> {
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
    fn reads_semicolons_tabs_and_decimal_commas() {
        let c = p("# bench run\nt;u\n0;1,5\n0,5;2\n1;2,25\n").unwrap();
        assert_eq!(c.t, vec![0.0, 0.5, 1.0]);
        assert_eq!(c.v, vec![1.5, 2.0, 2.25]);
        assert_eq!(c.line_of(1), 3);
        let c = p("\"t\"\t\"u\"\r\n0\t1.5\r\n0.5\t2\r\n").unwrap();
        assert_eq!(c.v, vec![1.5, 2.0]);
        assert_eq!(
            p("t;u\n0;1,5\n0,5;2.5\n").unwrap_err(),
            "in.csv: row 2 (line 3), column 2 (`u`): `2.5` has a decimal point, but the numbers here use a decimal comma: write 2,5"
        );
    }

    #[test]
    fn broken_files_name_row_line_and_column() {
        assert_eq!(
            p("").unwrap_err(),
            "in.csv is empty: it needs the header `t,u` on line 1 and then one row of numbers per sample"
        );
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
        let c = p("t,u\n0,0\n\n0.2,0\n0.3,0\n").unwrap();
        assert_eq!(c.line_of(3), 5);
        let e = p("t,u\n0,0\n\n0.2,0\n0.1,0\n").unwrap_err();
        assert!(
            e.starts_with("in.csv: row 3 (line 5), column 1 (`t`): t = 0.1 does not come after"),
            "{e}"
        );
    }
}
