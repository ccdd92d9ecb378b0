//! The dialect of a table: how its columns are separated, its decimal mark, its header.
//!
//! Detection reads the first [`SAMPLE`] records (blank and `#` lines do not count):
//!
//! - **Separator.** Each candidate (tab, `;`, `,`, runs of spaces) splits the sample. A
//!   candidate scores one for every record that has the most common field count (at least 2)
//!   and whose cells all read as numbers (ambiguous ones included). Between equal scores, one
//!   that splits the first record (a header, perhaps) into as many fields wins, and then the
//!   candidate listed first, so
//!   `0,5;1,5` is two columns separated by `;` (split on `,`, `5;1` is not a number).
//! - **Header.** The first record is a header when one of its cells is not written as a
//!   number at all (`t`, `time (s)`); `inf`, `1,000` or `1.2.3` are data, readable or not.
//! - **Decimal mark.** A `,`-separated file has a decimal point. Otherwise every cell of the
//!   sample with a `.` or `,` votes: `0,5` or `1.000,5` for a decimal comma, `0.5` or
//!   `1,000.5` for a point. A cell like `1,000` or `1.000` (one mark before three digits,
//!   which could separate thousands) votes weakly, and counts only when no cell is certain.
//!   The majority wins; when the sample holds no mark at all, the first cell of the file that
//!   has one decides.

use std::fmt;

use crate::number::{Decimal, readable};
use crate::records::Records;

/// How many records detection reads.
pub const SAMPLE: usize = 64;

/// What separates the columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Separator {
    Comma,
    Semicolon,
    Tab,
    /// One or more spaces or tabs, as aligned columns are written (no quoting).
    Spaces,
}

impl Separator {
    /// The candidates, in the order that breaks ties.
    pub const ALL: [Separator; 4] =
        [Separator::Tab, Separator::Semicolon, Separator::Comma, Separator::Spaces];

    pub(crate) fn byte(self) -> u8 {
        match self {
            Separator::Comma => b',',
            Separator::Semicolon => b';',
            Separator::Tab => b'\t',
            Separator::Spaces => b' ',
        }
    }

    /// What the file has between two fields (one of them, for runs of spaces).
    pub fn text(self) -> &'static str {
        match self {
            Separator::Comma => ",",
            Separator::Semicolon => ";",
            Separator::Tab => "\t",
            Separator::Spaces => " ",
        }
    }
}

impl fmt::Display for Separator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Separator::Comma => "','",
            Separator::Semicolon => "';'",
            Separator::Tab => "tab",
            Separator::Spaces => "spaces",
        })
    }
}

/// What was detected in a file, and how much it held. `Display` is the one-line description
/// shown next to imported data: `separator ';', decimal comma, header `t;y`, 2001 rows`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dialect {
    pub separator: Separator,
    pub decimal: Decimal,
    /// The header's names (trimmed), when the file has a header.
    pub header: Option<Vec<String>>,
    pub columns: usize,
    /// Data rows (the header, blank and comment lines not counted).
    pub rows: usize,
}

impl fmt::Display for Dialect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "separator {}, {}, ", self.separator, self.decimal.name())?;
        match &self.header {
            Some(h) => write!(f, "header `{}`", join(h, self.separator))?,
            None => write!(f, "no header ({} columns)", self.columns)?,
        }
        write!(f, ", {} row{}", self.rows, if self.rows == 1 { "" } else { "s" })
    }
}

/// Names joined as the file would write them (runs of spaces and tabs as one space).
pub(crate) fn join<S: AsRef<str>>(names: &[S], separator: Separator) -> String {
    let sep = match separator {
        Separator::Tab | Separator::Spaces => " ",
        s => s.text(),
    };
    names.iter().map(AsRef::as_ref).collect::<Vec<_>>().join(sep)
}

/// A cell as trimmed text, if it is UTF-8.
pub(crate) fn cell_text(cell: &[u8]) -> Option<&str> {
    std::str::from_utf8(cell).ok().map(str::trim)
}

/// What detection found before reading the whole file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Sniffed {
    pub separator: Separator,
    /// `None` when the sample has no decimal mark.
    pub decimal: Option<Decimal>,
    pub header: bool,
}

/// The separator's score on the sample (see the module documentation): the records with the
/// most common field count whose cells all read as numbers, then whether the first record (a
/// header, perhaps) has that count too.
fn score(data: &[u8], crs: bool, separator: Separator) -> (usize, bool) {
    let mut records = Records::new(data, separator, crs);
    let mut counts = Vec::with_capacity(SAMPLE);
    let mut numeric = Vec::with_capacity(SAMPLE);
    while counts.len() < SAMPLE && records.advance() {
        counts.push(records.len());
        numeric.push(
            records.fields().all(|c| cell_text(c).is_some_and(|t| t.is_empty() || readable(t))),
        );
    }
    let data_counts = counts.get(1..).filter(|c| !c.is_empty()).unwrap_or(counts.as_slice());
    let Some(mode) = most_common(data_counts).filter(|&m| m >= 2) else {
        return (0, false);
    };
    let rows = counts.iter().zip(&numeric).filter(|&(&n, &num)| n == mode && num).count();
    (rows, counts.first() == Some(&mode))
}

fn most_common(xs: &[usize]) -> Option<usize> {
    let mut best: Option<(usize, usize)> = None;
    for &x in xs {
        let n = xs.iter().filter(|&&y| y == x).count();
        if best.is_none_or(|(_, m)| n > m) {
            best = Some((x, n));
        }
    }
    best.map(|b| b.0)
}

/// What a cell says about the decimal mark: the mark, and whether it is certain.
pub(crate) fn evidence(text: &str) -> Option<(Decimal, bool)> {
    let body = text.trim_start_matches(['+', '-', '\u{2212}']);
    let mantissa = body.split(['e', 'E']).next().unwrap_or("");
    let points = mantissa.matches('.').count();
    let commas = mantissa.matches(',').count();
    // One mark after one to three digits (not all zero) and before exactly three: it could
    // separate thousands.
    let maybe_thousands = |mark: char| {
        mantissa.split_once(mark).is_some_and(|(a, b)| {
            (1..=3).contains(&a.len())
                && a.bytes().all(|x| x.is_ascii_digit())
                && a.bytes().any(|x| x != b'0')
                && b.len() == 3
                && b.bytes().all(|x| x.is_ascii_digit())
        })
    };
    match (points, commas) {
        (0, 0) => None,
        (1, 0) => Some((Decimal::Point, !maybe_thousands('.'))),
        (0, 1) => Some((Decimal::Comma, !maybe_thousands(','))),
        (_, 0) => Some((Decimal::Comma, false)),
        (0, _) => Some((Decimal::Point, false)),
        _ => {
            let last = mantissa.rfind(['.', ',']);
            let mark = last.and_then(|i| mantissa.get(i..)).and_then(|s| s.chars().next());
            Some((if mark == Some(',') { Decimal::Comma } else { Decimal::Point }, true))
        }
    }
}

/// Detects the separator, whether the first record is a header, and the decimal mark; `crs`
/// as for [`Records::new`].
pub(crate) fn sniff(data: &[u8], crs: bool) -> Sniffed {
    let mut separator = Separator::Comma;
    let mut best = (0, false);
    for candidate in Separator::ALL {
        let s = score(data, crs, candidate);
        if s > best {
            best = s;
            separator = candidate;
        }
    }
    let mut records = Records::new(data, separator, crs);
    let header = records.advance() && !records.fields().all(crate::table::numeric);
    if separator == Separator::Comma {
        return Sniffed { separator, decimal: Some(Decimal::Point), header };
    }
    // Votes: [certain point, certain comma, weak point, weak comma].
    let mut votes = [0usize; 4];
    let mut seen = 0;
    let mut more = !header || records.advance();
    while more && seen < SAMPLE {
        for cell in records.fields() {
            if let Some((d, certain)) = cell_text(cell).and_then(evidence) {
                let i = usize::from(d == Decimal::Comma) + if certain { 0 } else { 2 };
                if let Some(v) = votes.get_mut(i) {
                    *v += 1;
                }
            }
        }
        seen += 1;
        more = records.advance();
    }
    let [point, comma, weak_point, weak_comma] = votes;
    let decimal = if point + comma > 0 {
        Some(if comma > point { Decimal::Comma } else { Decimal::Point })
    } else if weak_point + weak_comma > 0 {
        Some(if weak_comma > weak_point { Decimal::Comma } else { Decimal::Point })
    } else {
        None
    };
    Sniffed { separator, decimal, header }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sniffed(text: &str) -> (Separator, Option<Decimal>, bool) {
        let s = sniff(text.as_bytes(), text.contains('\r'));
        (s.separator, s.decimal, s.header)
    }

    #[test]
    fn separators_and_headers() {
        use Decimal::Point;
        use Separator::{Semicolon, Spaces, Tab};
        let comma = Some(Decimal::Comma);
        assert_eq!(sniffed("t,y\n0,1.5\n0.1,2\n"), (Separator::Comma, Some(Point), true));
        assert_eq!(sniffed("t;y\n0,0;1,5\n0,1;2\n"), (Semicolon, comma, true));
        assert_eq!(sniffed("0\t1.5\n1\t2\n"), (Tab, Some(Point), false));
        assert_eq!(sniffed("  0.0  1.5\n  1.0  2.5\n"), (Spaces, Some(Point), false));
        assert_eq!(sniffed("0,5 1,5\n1,0 2,5\n"), (Spaces, comma, false));
        assert_eq!(sniffed("t;y\n0;1\n1;2\n"), (Semicolon, None, true));
        // A header with spaces in its names is still split on the tabs.
        assert_eq!(sniffed("time s\tspeed rad/s\n0\t1\n"), (Tab, None, true));
    }

    #[test]
    fn decimal_votes() {
        assert_eq!(evidence("0,5"), Some((Decimal::Comma, true)));
        assert_eq!(evidence("1,000"), Some((Decimal::Comma, false)));
        assert_eq!(evidence("0,500"), Some((Decimal::Comma, true)));
        assert_eq!(evidence("-1.000,5e3"), Some((Decimal::Comma, true)));
        assert_eq!(evidence("1,000.5"), Some((Decimal::Point, true)));
        assert_eq!(evidence("1.000.000"), Some((Decimal::Comma, false)));
        assert_eq!(evidence("12"), None);
        // Certain votes outweigh weak ones: `1.000` is a thousand in a decimal-comma file.
        assert_eq!(sniffed("1.000;0,5\n2.000;0,7\n").1, Some(Decimal::Comma));
        assert_eq!(sniffed("1,500;2\n2,250;3\n").1, Some(Decimal::Comma));
    }
}
