#![cfg_attr(
    test,
    allow(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::float_cmp
    )
)]
//! Tables of numbers as students save them, and numbers as they type them.
//!
//! Conventions: rows count data rows from 1 (a header, blank lines and `#` comment lines are
//! not rows); lines count the file's lines from 1, whatever their ending (`\n`, `\r\n`, `\r`);
//! columns count from 1 in messages and from 0 in indices. Every error's `Display` is written
//! for a student: where the problem is and what to write instead.
//!
//! - [`parse_number`] reads one number typed into a box: `1e3`, `1 000`, `1000.0`, `0,0705`,
//!   `1.000,5`, and refuses `1,000` (a thousand, or one?) with both readings spelled out.
//!   [`number`] lists the rules.
//! - [`read`] reads a delimited table of numbers: it detects the separator (`,`, `;`, tab or
//!   runs of spaces), the decimal mark and an optional header (see [`dialect`]), skips a UTF-8
//!   byte-order mark, blank and `#` lines, honours quoted fields as spreadsheet programs write
//!   them, and returns the columns with the [`Dialect`] it found, whose `Display` is a line to
//!   show beside the data.
//!
//! ```
//! use loopbook_tabular::{Options, read};
//! let file = "\u{feff}\"Zeit\";\"Drehzahl\"\r\n0;0\r\n0,005;0,342\r\n0,01;0,655\r\n";
//! let layouts: &[&[&str]] = &[&["t", "y"], &["t", "u", "y"]];
//! let t = read(file.as_bytes(), &Options { layouts, min_rows: 3, increasing: true, ..Options::default() })
//!     .unwrap();
//! assert_eq!(t.columns[1], vec![0.0, 0.342, 0.655]);
//! assert_eq!(t.dialect.to_string(), "separator ';', decimal comma, header `Zeit;Drehzahl`, 3 rows");
//!
//! let e = read(b"t,y\n0,1\n0.1,one\n", &Options::default()).unwrap_err();
//! assert_eq!(e.in_file("run.csv"), "run.csv: row 2 (line 3), column 2 (`y`): `one` is not a number");
//! ```
//!
//! Depends on `csv-core` only (the record splitter of the `csv` crate), so that the page and
//! the command line read files the same way.

pub mod dialect;
mod error;
pub mod number;
mod records;
mod table;

pub use dialect::{Dialect, Separator};
pub use error::{Error, ErrorKind, Place};
pub use number::{Decimal, NumberError, looks_numeric, parse_number, parse_number_with};
pub use table::{Options, Table, read};
