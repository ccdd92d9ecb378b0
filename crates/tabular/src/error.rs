//! What can be wrong with a file, said for a student: where (row, line, column) and what to
//! do about it.

use std::fmt;

use crate::number::NumberError;

/// Where a problem is. Rows count data rows from 1 (the header, blank and comment lines are not
/// rows); lines count the file's lines from 1; columns count from 1.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Place {
    pub line: u64,
    pub row: Option<usize>,
    /// The column's number and name.
    pub column: Option<(usize, String)>,
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.row {
            Some(r) => write!(f, "row {r} (line {})", self.line)?,
            None => write!(f, "line {}", self.line)?,
        }
        if let Some((k, name)) = &self.column {
            write!(f, ", column {k} (`{name}`)")?;
        }
        Ok(())
    }
}

/// What is wrong.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file starts with a UTF-16 byte-order mark.
    Utf16,
    /// The file holds binary data; `spreadsheet` when it is a spreadsheet program's own format.
    NotText {
        spreadsheet: bool,
    },
    /// No records at all; `needs` says what the file should hold.
    Empty {
        needs: String,
    },
    /// A header and nothing else.
    NoRows {
        header: String,
    },
    TooFewRows {
        rows: usize,
        min: usize,
    },
    TooManyRows {
        max: usize,
    },
    /// A header is required and its line holds data.
    HeaderMissing {
        line: u64,
        want: String,
        found: String,
    },
    /// A header is required and the file has another.
    HeaderMismatch {
        line: u64,
        want: String,
        found: String,
    },
    /// The first record has a number of columns no layout has; `want` lists the layouts.
    Columns {
        found: usize,
        want: String,
    },
    /// A row with another number of fields than the first; `header` when there is one.
    Ragged {
        found: usize,
        expected: usize,
        header: Option<String>,
    },
    EmptyCell,
    /// A cell that is not written as a number; `after_header` for the first data row of a
    /// file with a header (often a second header line).
    NotANumber {
        text: String,
        after_header: bool,
    },
    /// A cell written as a number that cannot be read as one (see [`NumberError`]).
    Number(NumberError),
    /// The first column (time) does not increase.
    NotIncreasing {
        name: String,
        t: f64,
        previous: f64,
    },
}

/// A problem with a file, and where it is. `Display` says it without the file's name;
/// [`Error::in_file`] names the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    // Boxed: an `Err` stays one pointer wide on the hot path of `read`.
    inner: Box<(Option<Place>, ErrorKind)>,
}

impl Error {
    pub(crate) fn new(kind: ErrorKind) -> Error {
        Error { inner: Box::new((None, kind)) }
    }

    pub(crate) fn at(place: Place, kind: ErrorKind) -> Error {
        Error { inner: Box::new((Some(place), kind)) }
    }

    /// Where the problem is, when it has a place.
    pub fn place(&self) -> Option<&Place> {
        self.inner.0.as_ref()
    }

    /// What the problem is.
    pub fn kind(&self) -> &ErrorKind {
        &self.inner.1
    }

    /// The message with the file's name first: `run.csv: row 2 (line 3), column 2 (`y`): …`.
    pub fn in_file(&self, file: &str) -> String {
        let mut s = String::new();
        // Writing to a String cannot fail.
        let _ = self.write(&mut s, Some(file));
        s
    }

    fn write(&self, f: &mut dyn fmt::Write, file: Option<&str>) -> fmt::Result {
        let the_file = file.unwrap_or("the file");
        // A sentence about a place: `file: place: what`, or `place: what` without a file.
        if let Some(place) = self.place() {
            if let Some(file) = file {
                write!(f, "{file}: ")?;
            }
            write!(f, "{place}")?;
            return match self.kind() {
                ErrorKind::EmptyCell => f.write_str(" is empty"),
                kind => {
                    f.write_str(": ")?;
                    write_kind(f, kind)
                }
            };
        }
        match self.kind() {
            ErrorKind::Utf16 => {
                write!(f, "{the_file} is saved as UTF-16 text; save it as CSV (UTF-8) instead")
            }
            ErrorKind::NotText { spreadsheet: true } => write!(
                f,
                "{the_file} is a spreadsheet, not a text file; export the sheet as CSV first"
            ),
            ErrorKind::NotText { spreadsheet: false } => write!(
                f,
                "{the_file} is not a text file; export the data as CSV (numbers separated by `,`, `;` or tabs)"
            ),
            ErrorKind::Empty { needs } => write!(f, "{the_file} is empty: it needs {needs}"),
            ErrorKind::NoRows { header } => {
                write!(f, "{the_file} has the header `{header}` but no rows of numbers")
            }
            ErrorKind::TooFewRows { rows, min } => write!(
                f,
                "{the_file} has only {rows} row{} of numbers; at least {min} are needed",
                if *rows == 1 { "" } else { "s" }
            ),
            ErrorKind::TooManyRows { max } => write!(
                f,
                "{the_file} has more than {} rows; keep at most that many (for example every second sample)",
                grouped(*max)
            ),
            kind => {
                if let Some(file) = file {
                    write!(f, "{file}: ")?;
                }
                write_kind(f, kind)
            }
        }
    }
}

fn write_kind(f: &mut dyn fmt::Write, kind: &ErrorKind) -> fmt::Result {
    match kind {
        ErrorKind::HeaderMissing { line, want, found } => write!(
            f,
            "the header is missing: line {line} must be `{want}`, but it holds numbers (`{found}`); add the line `{want}` at the top"
        ),
        ErrorKind::HeaderMismatch { line, want, found } => {
            write!(f, "the header must be `{want}`, but line {line} is `{found}`")
        }
        ErrorKind::Columns { found, want } => {
            write!(f, "expected {want}, found {found}")?;
            if *found == 1 {
                f.write_str("; separate the columns with `,`, `;` or a tab")?;
            }
            Ok(())
        }
        ErrorKind::Ragged { found, expected, header } => {
            write!(f, "it has {found} value{}, but ", if *found == 1 { "" } else { "s" })?;
            match header {
                Some(h) => write!(f, "the header `{h}` has {expected} columns"),
                None => write!(f, "the first row has {expected}"),
            }
        }
        ErrorKind::EmptyCell => f.write_str("the cell is empty"),
        ErrorKind::NotANumber { text, after_header } => {
            write!(f, "`{text}` is not a number")?;
            if *after_header {
                f.write_str(
                    "; only the first line may be a header: delete this line or start it with #",
                )?;
            }
            Ok(())
        }
        ErrorKind::Number(e) => write!(f, "{e}"),
        ErrorKind::NotIncreasing { name, t, previous } => write!(
            f,
            "{name} = {t} does not come after the previous time {previous}; the time column must increase"
        ),
        // The sentences about the whole file, should one come with a place.
        other => Error::new(other.clone()).write(f, None),
    }
}

/// `200 000`: digits in groups of three.
fn grouped(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write(f, None)
    }
}

impl std::error::Error for Error {}
