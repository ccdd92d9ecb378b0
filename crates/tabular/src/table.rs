//! Reading a whole table of numbers: [`read`] with [`Options`] gives a [`Table`].

use crate::dialect::{Dialect, Separator, Sniffed, cell_text, evidence, join, sniff};
use crate::error::{Error, ErrorKind, Place};
use crate::number::{Decimal, NumberError, looks_numeric, parse_number_with};
use crate::records::Records;

/// What the caller accepts.
#[derive(Debug, Clone, Copy)]
pub struct Options<'a> {
    /// The column layouts accepted, by name: `&[&["t", "y"], &["t", "u", "y"]]`. The names
    /// stand for the columns in messages when the file has no header, and with
    /// `header_required` the header must be one of them (case and surrounding spaces aside).
    /// Empty: any number of columns.
    pub layouts: &'a [&'a [&'a str]],
    pub header_required: bool,
    /// The fewest data rows.
    pub min_rows: usize,
    /// The most data rows.
    pub max_rows: usize,
    /// The first column is a time that must increase from row to row.
    pub increasing: bool,
    /// An empty cell is a missing value, read as NaN, rather than an error; the first column
    /// (the time) must still be given in every row.
    pub missing: bool,
}

impl Default for Options<'_> {
    fn default() -> Self {
        Options {
            layouts: &[],
            header_required: false,
            min_rows: 1,
            max_rows: usize::MAX,
            increasing: false,
            missing: false,
        }
    }
}

impl Options<'_> {
    /// `2 columns (t, y) or 3 columns (t, u, y)`.
    fn layouts_text(&self) -> String {
        let each: Vec<String> = self
            .layouts
            .iter()
            .map(|l| format!("{} columns ({})", l.len(), l.join(", ")))
            .collect();
        each.join(" or ")
    }

    fn needs(&self, separator: Separator) -> String {
        let first = self.layouts.first().map(|l| join(l, separator)).unwrap_or_default();
        if self.header_required {
            format!("the header `{first}` on line 1 and then one row of numbers per sample")
        } else if self.layouts.is_empty() {
            "one row of numbers per sample".into()
        } else {
            format!("one row of numbers per sample, with {}", self.layouts_text())
        }
    }
}

/// Numeric columns read from a file, with what was detected.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub dialect: Dialect,
    /// One vector per column, all as long as there are rows. Every value is finite, except
    /// the NaN of a missing value when [`Options::missing`] allows them.
    pub columns: Vec<Vec<f64>>,
    /// `(row, line)` for the first row and wherever a row's line is not the line after the
    /// previous row's, so that [`Table::line_of`] can name any row's line.
    jumps: Vec<(usize, u64)>,
}

impl Table {
    /// The number of data rows.
    pub fn rows(&self) -> usize {
        self.dialect.rows
    }

    /// The name of column `k` (0-based): the header's, or `column k+1`.
    pub fn name(&self, k: usize) -> String {
        match self.dialect.header.as_ref().and_then(|h| h.get(k)) {
            Some(n) if !n.is_empty() => n.clone(),
            _ => format!("column {}", k + 1),
        }
    }

    /// The file line of a 1-based data row.
    pub fn line_of(&self, row: usize) -> u64 {
        match self.jumps.iter().rev().find(|(r, _)| *r <= row) {
            Some(&(r, l)) => l + (row - r) as u64,
            None => row as u64,
        }
    }
}

/// The longest decimal-comma cell the fast path copies (a shortest round-trip `f64` has at
/// most 24 bytes).
const FAST_CELL: usize = 40;

/// A plain ASCII number (digits, signs, exponent, the file's decimal mark) through
/// `str::parse`, without allocating: nearly every cell of a real file. `None` sends the cell
/// to [`parse_number_with`], which reads the rest and says what is wrong.
fn fast(cell: &[u8], mark: Option<u8>) -> Option<f64> {
    let plain = |b: &u8| matches!(b, b'0'..=b'9' | b'+' | b'-' | b'e' | b'E');
    if mark == Some(b'.') || mark.is_none() {
        if !cell.iter().all(|b| plain(b) || (*b == b'.' && mark.is_some())) {
            return None;
        }
        let v: f64 = std::str::from_utf8(cell).ok()?.parse().ok()?;
        return v.is_finite().then_some(v);
    }
    let mut buf = [0u8; FAST_CELL];
    let copy = buf.get_mut(..cell.len())?;
    for (d, &b) in copy.iter_mut().zip(cell) {
        *d = match b {
            _ if plain(&b) => b,
            _ if Some(b) == mark => b'.',
            _ => return None,
        };
    }
    let v: f64 = std::str::from_utf8(copy).ok()?.parse().ok()?;
    v.is_finite().then_some(v)
}

/// Reads one cell; `decimal` is decided by the first cell with a mark when detection left it
/// open.
fn cell_value(cell: &[u8], decimal: &mut Option<Decimal>) -> Result<f64, ErrorKind> {
    let cell = cell.trim_ascii();
    if cell.is_empty() {
        return Err(ErrorKind::EmptyCell);
    }
    let mark = decimal.map(|d| match d {
        Decimal::Point => b'.',
        Decimal::Comma => b',',
    });
    if let Some(v) = fast(cell, mark) {
        return Ok(v);
    }
    let Some(text) = cell_text(cell) else {
        let text = String::from_utf8_lossy(cell).into_owned();
        return Err(ErrorKind::NotANumber { text, after_header: false });
    };
    if text.is_empty() {
        return Err(ErrorKind::EmptyCell);
    }
    let d = match *decimal {
        Some(d) => d,
        None => match evidence(text) {
            Some((d, _)) => {
                *decimal = Some(d);
                d
            }
            None => Decimal::Point,
        },
    };
    parse_number_with(text, d).map_err(|e| match e {
        NumberError::NotANumber => ErrorKind::NotANumber { text: text.into(), after_header: false },
        e => ErrorKind::Number(e),
    })
}

/// Whether a cell is empty or written as a number.
pub(crate) fn numeric(cell: &[u8]) -> bool {
    let t = String::from_utf8_lossy(cell);
    let t = t.trim();
    t.is_empty() || looks_numeric(t)
}

/// A header cell as text: UTF-8, or else Latin-1 (what spreadsheet programs write for `°` or
/// `µ` in their "CSV" of a western locale), trimmed.
fn name_of(cell: &[u8]) -> String {
    match std::str::from_utf8(cell) {
        Ok(s) => s.trim().to_string(),
        Err(_) => cell.iter().map(|&b| char::from(b)).collect::<String>().trim().to_string(),
    }
}

/// Refuses what is not text: UTF-16, spreadsheet files, NUL bytes near the start.
fn check_text(data: &[u8]) -> Result<(), Error> {
    if data.starts_with(&[0xFF, 0xFE]) || data.starts_with(&[0xFE, 0xFF]) {
        return Err(Error::new(ErrorKind::Utf16));
    }
    // Zip (xlsx, ods) and OLE (xls) containers.
    if data.starts_with(b"PK\x03\x04") || data.starts_with(&[0xD0, 0xCF, 0x11, 0xE0]) {
        return Err(Error::new(ErrorKind::NotText { spreadsheet: true }));
    }
    let head = data.get(..data.len().min(1 << 16)).unwrap_or(data);
    if head.contains(&0) {
        return Err(Error::new(ErrorKind::NotText { spreadsheet: false }));
    }
    Ok(())
}

/// The number of fields of the current record, trailing empty fields left out (spreadsheet
/// programs write `0;1;` for a sheet with an empty column after the data).
fn width(records: &Records<'_>) -> usize {
    let mut n = records.len();
    while n > 0 && records.field(n - 1).trim_ascii().is_empty() {
        n -= 1;
    }
    n
}

/// Reads a table of numbers: detects the dialect (see [`crate::dialect`]), then reads every
/// row. A UTF-8 byte-order mark is skipped.
///
/// ```
/// use loopbook_tabular::{Options, read};
/// let t = read(b"t;y\r\n0;0\r\n0,5;1,25\r\n", &Options::default()).unwrap();
/// assert_eq!(t.columns, vec![vec![0.0, 0.5], vec![0.0, 1.25]]);
/// assert_eq!(t.dialect.to_string(), "separator ';', decimal comma, header `t;y`, 2 rows");
/// ```
pub fn read(bytes: &[u8], options: &Options<'_>) -> Result<Table, Error> {
    let data = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    check_text(data)?;
    let crs = data.contains(&b'\r');
    let Sniffed { separator, decimal, header } = sniff(data, crs);
    let mut decimal = decimal;
    let mut records = Records::new(data, separator, crs);
    if !records.advance() {
        return Err(Error::new(ErrorKind::Empty { needs: options.needs(separator) }));
    }
    let first_line = records.line();
    let ncols = width(&records).max(1);
    let names: Option<Vec<String>> =
        header.then(|| (0..ncols).map(|k| name_of(records.field(k))).collect());
    let want_header = || options.layouts.first().map(|l| join(l, separator)).unwrap_or_default();
    if options.header_required {
        match &names {
            None => {
                let found: Vec<String> = records.fields().map(name_of).collect();
                return Err(Error::new(ErrorKind::HeaderMissing {
                    line: first_line,
                    want: want_header(),
                    found: join(&found, separator),
                }));
            }
            Some(h) => {
                let fits = |l: &[&str]| {
                    l.len() == h.len()
                        && l.iter().zip(h).all(|(want, got)| want.eq_ignore_ascii_case(got))
                };
                if !options.layouts.is_empty() && !options.layouts.iter().any(|l| fits(l)) {
                    return Err(Error::new(ErrorKind::HeaderMismatch {
                        line: first_line,
                        want: want_header(),
                        found: join(h, separator),
                    }));
                }
            }
        }
    }
    if !options.layouts.is_empty() && !options.layouts.iter().any(|l| l.len() == ncols) {
        let place = Place { line: first_line, row: None, column: None };
        return Err(Error::at(
            place,
            ErrorKind::Columns { found: ncols, want: options.layouts_text() },
        ));
    }
    let layout = options.layouts.iter().find(|l| l.len() == ncols);
    let column_name = |k: usize| -> String {
        match names.as_ref().and_then(|h| h.get(k)).filter(|n| !n.is_empty()) {
            Some(n) => n.clone(),
            None => layout
                .and_then(|l| l.get(k))
                .map_or_else(|| format!("column {}", k + 1), |n| n.to_string()),
        }
    };
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); ncols];
    let mut jumps: Vec<(usize, u64)> = Vec::new();
    let mut rows = 0usize;
    let mut expected_line = 0u64;
    let mut previous_t: Option<f64> = None;
    let mut more = if header { records.advance() } else { true };
    while more {
        rows += 1;
        let line = records.line();
        if line != expected_line {
            jumps.push((rows, line));
        }
        expected_line = line + 1;
        let at = |k: Option<usize>| Place {
            line,
            row: Some(rows),
            column: k.map(|k| (k + 1, column_name(k))),
        };
        if rows > options.max_rows {
            return Err(Error::new(ErrorKind::TooManyRows { max: options.max_rows }));
        }
        let n = records.len();
        if n < ncols || (n > ncols && width(&records) > ncols) {
            return Err(Error::at(
                at(None),
                ErrorKind::Ragged {
                    found: if n < ncols { n } else { width(&records) },
                    expected: ncols,
                    header: names.as_ref().map(|h| join(h, separator)),
                },
            ));
        }
        for (k, column) in columns.iter_mut().enumerate() {
            let v = match cell_value(records.field(k), &mut decimal) {
                Err(ErrorKind::EmptyCell) if options.missing && k > 0 => Ok(f64::NAN),
                v => v,
            };
            let v = v.map_err(|kind| {
                let kind = match kind {
                    // A first data row of words is a second header line (units, say).
                    ErrorKind::NotANumber { text, .. } => ErrorKind::NotANumber {
                        text,
                        after_header: header && rows == 1 && !records.fields().any(numeric),
                    },
                    kind => kind,
                };
                Error::at(at(Some(k)), kind)
            })?;
            if k == 0 && options.increasing {
                if let Some(p) = previous_t
                    && v <= p
                {
                    return Err(Error::at(
                        at(Some(0)),
                        ErrorKind::NotIncreasing { name: column_name(0), t: v, previous: p },
                    ));
                }
                previous_t = Some(v);
            }
            column.push(v);
        }
        more = records.advance();
    }
    if rows == 0 {
        let header = names.as_ref().map(|h| join(h, separator)).unwrap_or_default();
        return Err(Error::new(ErrorKind::NoRows { header }));
    }
    if rows < options.min_rows {
        return Err(Error::new(ErrorKind::TooFewRows { rows, min: options.min_rows }));
    }
    let dialect = Dialect {
        separator,
        decimal: decimal.unwrap_or(Decimal::Point),
        header: names,
        columns: ncols,
        rows,
    };
    Ok(Table { dialect, columns, jumps })
}
