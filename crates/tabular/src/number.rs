//! One number as people write it: `1000`, `1e3`, `1 000`, `1,5`, `1.000,5`, `−2`.
//!
//! The rules, in the order they are applied:
//!
//! 1. Surrounding white space is ignored. A leading `+`, `-` or `−` (U+2212) is the sign.
//! 2. `inf`, `infinity` and `nan` (any case) are numbers, but not finite ones: refused.
//! 3. An exponent is `e` or `E`, an optional sign and digits: `1e3`, `7.05E-2`, `1,5e−3`.
//! 4. What is left (the mantissa) is digits and separators. Any other character means that
//!    this is not a plain number ([`NumberError::NotANumber`]): `1/14.5` or `2*pi` are for the
//!    expression language.
//! 5. A space (also U+00A0 no-break space, U+202F narrow no-break space and U+2009 thin space)
//!    or an apostrophe (`'`, `’`) between digits separates thousands, so `1 000` and `1'000`
//!    are one thousand.
//! 6. The decimal mark, when the file's mark is not known (an answer box):
//!    - a single `.` is a decimal point: `1.000` is one, `1000.0` is a thousand;
//!    - when both `.` and `,` appear, the last one is the decimal mark and the other separates
//!      thousands: `1,000.5` and `1.000,5` are both a thousand and a half;
//!    - a single `,` is a decimal comma (`1,5`, `0,0705`, `12,34`), except when exactly three
//!      digits follow it after a leading group of one to three digits that is not zero:
//!      `1,000` and `12,500` may be thousands or decimals, so they are refused with both
//!      readings spelled out ([`NumberError::Ambiguous`]). `0,500` is a half, and `1 000,500`
//!      (spaces already separate the thousands) is a thousand and a half;
//!    - several commas, or several points, separate thousands: `1,000,000`, `1.000.000`.
//! 7. When a file's decimal mark is known ([`parse_number_with`]), that mark is the decimal
//!    mark (at most once) and the other one separates thousands; a number written with the
//!    other mark is refused with its corrected spelling ([`NumberError::WrongDecimal`]).
//! 8. Separators between digits must form groups of three after a first group of one to three
//!    digits, all with the same separator, and only before the decimal mark; anything else is
//!    refused ([`NumberError::Grouping`]): `1,00,0`, `1.5.3`, `3.141 592`.
//! 9. A number too large for `f64` (`1e999`) is refused as not finite.
//!
//! Once the rules have found the digits, the value is `str::parse::<f64>` of the plain ASCII
//! form, so it is the correctly rounded nearest `f64`.

use std::fmt;

/// The mark between the whole part and the fraction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Decimal {
    /// `1.5`
    Point,
    /// `1,5`
    Comma,
}

impl Decimal {
    /// The character of the mark.
    pub fn mark(self) -> char {
        match self {
            Decimal::Point => '.',
            Decimal::Comma => ',',
        }
    }

    /// "decimal point" or "decimal comma".
    pub fn name(self) -> &'static str {
        match self {
            Decimal::Point => "decimal point",
            Decimal::Comma => "decimal comma",
        }
    }
}

/// Why a text was not read as a number. The `Display` form is written for a student.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NumberError {
    /// Not written as a plain number (letters, operators, brackets): something else, such as
    /// the expression language, may read it.
    NotANumber,
    /// `1,000`: one thousand or one? Both readings, in plain ASCII (`1000`, `1.0`).
    Ambiguous { text: String, whole: String, decimal: String },
    /// Separators in places that are not groups of three digits, or several decimal marks.
    Grouping { text: String },
    /// The file's decimal mark is known and the number uses the other one; `fixed` is the
    /// number written with the file's mark.
    WrongDecimal { text: String, expected: Decimal, fixed: String },
    /// `inf`, `NaN`, or beyond the range of `f64` (`overflow`).
    NotFinite { text: String, overflow: bool },
}

impl fmt::Display for NumberError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NumberError::NotANumber => write!(f, "that is not a number"),
            NumberError::Ambiguous { text, whole, decimal } => write!(
                f,
                "`{text}` is ambiguous: write {whole} if the comma separates thousands, or {decimal} (or {}) if it is a decimal comma",
                decimal.replace('.', ",")
            ),
            NumberError::Grouping { text } => write!(
                f,
                "`{text}` has separators in unusual places: group the digits in threes (1 000 000 or 1,000,000) and use one decimal mark (1.5 or 1,5)"
            ),
            NumberError::WrongDecimal { text, expected, fixed } => {
                let other = match expected {
                    Decimal::Point => Decimal::Comma,
                    Decimal::Comma => Decimal::Point,
                };
                write!(
                    f,
                    "`{text}` has a {}, but the numbers here use a {}: write {fixed}",
                    other.name(),
                    expected.name()
                )
            }
            NumberError::NotFinite { text, overflow: false } => {
                write!(f, "`{text}` is not a finite number")
            }
            NumberError::NotFinite { text, overflow: true } => {
                write!(f, "`{text}` is too large to be a finite number")
            }
        }
    }
}

impl std::error::Error for NumberError {}

/// Reads a number typed by a student, whose decimal mark is not known (rule 6).
///
/// ```
/// use loopbook_tabular::{NumberError, parse_number};
/// assert_eq!(parse_number("1 000"), Ok(1000.0));
/// assert_eq!(parse_number("1e3"), Ok(1000.0));
/// assert_eq!(parse_number("0,0705"), Ok(0.0705));
/// assert_eq!(parse_number("1.000,5"), Ok(1000.5));
/// assert!(matches!(parse_number("1,000"), Err(NumberError::Ambiguous { .. })));
/// assert_eq!(parse_number("1/14.5"), Err(NumberError::NotANumber));
/// ```
pub fn parse_number(text: &str) -> Result<f64, NumberError> {
    read(text, None)
}

/// Reads a number whose decimal mark is known, such as a cell of a file whose dialect was
/// detected (rule 7).
///
/// ```
/// use loopbook_tabular::{Decimal, parse_number_with};
/// assert_eq!(parse_number_with("1,000", Decimal::Comma), Ok(1.0));
/// assert_eq!(parse_number_with("1,000", Decimal::Point), Ok(1000.0));
/// assert!(parse_number_with("2.5", Decimal::Comma).unwrap_err().to_string().contains("write 2,5"));
/// ```
pub fn parse_number_with(text: &str, decimal: Decimal) -> Result<f64, NumberError> {
    read(text, Some(decimal))
}

/// Whether `text` is written as a number at all, readable or not (ambiguous, badly grouped,
/// not finite): what tells a header cell from a data cell.
pub fn looks_numeric(text: &str) -> bool {
    !matches!(read(text, None), Err(NumberError::NotANumber))
}

/// Whether `text` reads as a number, or would but for an ambiguity or for not being finite:
/// what tells a separator that splits numbers from one that splits through them.
pub(crate) fn readable(text: &str) -> bool {
    !matches!(read(text, None), Err(NumberError::NotANumber | NumberError::Grouping { .. }))
}

fn read(text: &str, known: Option<Decimal>) -> Result<f64, NumberError> {
    let n = normalise(text, known)?;
    let v: f64 = n.ascii('.').parse().map_err(|_| NumberError::NotANumber)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(NumberError::NotFinite { text: text.trim().to_string(), overflow: true })
    }
}

/// A separator inside the mantissa.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sep {
    Point,
    Comma,
    Space,
    Apostrophe,
}

fn sep_of(c: char) -> Option<Sep> {
    match c {
        '.' => Some(Sep::Point),
        ',' => Some(Sep::Comma),
        ' ' | '\u{a0}' | '\u{202f}' | '\u{2009}' => Some(Sep::Space),
        '\'' | '\u{2019}' => Some(Sep::Apostrophe),
        _ => None,
    }
}

/// A number reduced to its digits.
#[derive(Debug)]
struct Normal<'a> {
    negative: bool,
    /// Every digit of the mantissa, in order.
    digits: String,
    /// Where the fraction starts in `digits`, when there is a decimal mark.
    point: Option<usize>,
    /// The exponent's sign and digits, when there is one.
    exponent: Option<(bool, &'a str)>,
}

impl Normal<'_> {
    /// `digits[..point]`, `digits[point..]`.
    fn parts(&self) -> (&str, &str) {
        let at = self.point.unwrap_or(self.digits.len());
        // `digits` is ASCII, so `at` is a char boundary; `get` keeps panics out regardless.
        (self.digits.get(..at).unwrap_or(""), self.digits.get(at..).unwrap_or(""))
    }

    /// The number written with `mark` as the decimal mark and no thousands separators;
    /// `fraction` replaces the fraction's digits when given.
    fn written(&self, mark: char, whole: &str, fraction: Option<&str>) -> String {
        let mut s = String::with_capacity(self.digits.len() + 8);
        if self.negative {
            s.push('-');
        }
        s.push_str(whole);
        if let Some(f) = fraction {
            s.push(mark);
            s.push_str(f);
        }
        if let Some((negative, e)) = self.exponent {
            s.push_str(if negative { "e-" } else { "e" });
            s.push_str(e);
        }
        s
    }

    fn ascii(&self, mark: char) -> String {
        let (whole, fraction) = self.parts();
        self.written(mark, whole, self.point.map(|_| fraction))
    }
}

fn split_sign(s: &str) -> (bool, &str) {
    if let Some(r) = s.strip_prefix('+') {
        (false, r)
    } else if let Some(r) = s.strip_prefix('-').or_else(|| s.strip_prefix('\u{2212}')) {
        (true, r)
    } else {
        (false, s)
    }
}

fn normalise(text: &str, known: Option<Decimal>) -> Result<Normal<'_>, NumberError> {
    let s = text.trim();
    let (negative, body) = split_sign(s);
    if ["inf", "infinity", "nan"].iter().any(|w| body.eq_ignore_ascii_case(w)) {
        return Err(NumberError::NotFinite { text: s.to_string(), overflow: false });
    }
    let (mantissa, exponent) = match body.split_once(['e', 'E']) {
        Some((m, e)) => {
            let (negative, digits) = split_sign(e);
            if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
                return Err(NumberError::NotANumber);
            }
            (m, Some((negative, digits)))
        }
        None => (body, None),
    };
    // One pass: the digits, and each separator with the number of digits before it.
    let mut digits = String::with_capacity(mantissa.len());
    let mut seps: Vec<(Sep, usize)> = Vec::new();
    for c in mantissa.chars() {
        match sep_of(c) {
            _ if c.is_ascii_digit() => digits.push(c),
            Some(p) => seps.push((p, digits.len())),
            None => return Err(NumberError::NotANumber),
        }
    }
    if digits.is_empty() {
        return Err(NumberError::NotANumber);
    }
    let refuse = || match known.and_then(|d| wrong_decimal(s, d)) {
        Some(e) => e,
        None => NumberError::Grouping { text: s.to_string() },
    };
    let count = |x: Sep| seps.iter().filter(|p| p.0 == x).count();
    let (points, commas) = (count(Sep::Point), count(Sep::Comma));
    // Which separator is the decimal mark (rules 6 and 7).
    let mark = match known {
        Some(Decimal::Point) => Sep::Point,
        Some(Decimal::Comma) => Sep::Comma,
        None => match seps.iter().rev().find(|p| matches!(p.0, Sep::Point | Sep::Comma)) {
            Some(&(last, _)) if points > 0 && commas > 0 => last,
            _ if points == 1 => Sep::Point,
            _ => Sep::Comma,
        },
    };
    let decimal = match count(mark) {
        0 => None,
        // Several points or commas alone separate thousands.
        _ if known.is_none() && (points == 0 || commas == 0) && count(mark) > 1 => None,
        1 => seps.iter().position(|p| p.0 == mark),
        _ => return Err(refuse()),
    };
    // The decimal mark is the last separator; those before it separate thousands.
    let groups = match decimal {
        Some(i) if i + 1 != seps.len() => return Err(refuse()),
        Some(i) => seps.get(..i).unwrap_or(&[]),
        None => &seps[..],
    };
    let point = decimal.and_then(|i| seps.get(i)).map(|p| p.1);
    let whole_len = point.unwrap_or(digits.len());
    if let Some(&(kind, first)) = groups.first() {
        let mut at = first;
        let mut ok = kind != mark || decimal.is_none();
        ok &= (1..=3).contains(&first);
        for &(k, p) in groups.get(1..).unwrap_or(&[]) {
            ok &= k == kind && p == at + 3;
            at = p;
        }
        if !(ok && whole_len == at + 3) {
            return Err(refuse());
        }
    }
    let normal = Normal { negative, digits, point, exponent };
    let (whole, fraction) = normal.parts();
    // `5.` is a number as programmers write it; `5,` in an answer box is more likely a slip.
    if known.is_none() && mark == Sep::Comma && point.is_some() && fraction.is_empty() {
        return Err(NumberError::NotANumber);
    }
    if known.is_none()
        && mark == Sep::Comma
        && point.is_some()
        && groups.is_empty()
        && (1..=3).contains(&whole.len())
        && whole.bytes().any(|b| b != b'0')
        && fraction.len() == 3
    {
        let short = match fraction.trim_end_matches('0') {
            "" => "0",
            f => f,
        };
        return Err(NumberError::Ambiguous {
            text: s.to_string(),
            whole: normal.written('.', &normal.digits, None),
            decimal: normal.written('.', whole, Some(short)),
        });
    }
    Ok(normal)
}

/// `text` read with the other decimal mark than `expected`, as an error that shows it written
/// with `expected`; `None` when that reading fails too or has no fraction.
fn wrong_decimal(text: &str, expected: Decimal) -> Option<NumberError> {
    let n = normalise(text, None).ok()?;
    n.point?;
    Some(NumberError::WrongDecimal {
        text: text.to_string(),
        expected,
        fixed: n.ascii(expected.mark()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(text: &str) -> f64 {
        parse_number(text).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    #[test]
    fn plain_exponent_and_signed_forms() {
        assert_eq!(ok("1000"), 1000.0);
        assert_eq!(ok(" 1000.0 "), 1000.0);
        assert_eq!(ok("1e3"), 1000.0);
        assert_eq!(ok("1E+3"), 1000.0);
        assert_eq!(ok("7.05E-2"), 0.0705);
        assert_eq!(ok("1,5e-3"), 0.0015);
        assert_eq!(ok("1,5e\u{2212}3"), 0.0015);
        assert_eq!(ok("+2.5"), 2.5);
        assert_eq!(ok("-2.5"), -2.5);
        assert_eq!(ok("\u{2212}2.5"), -2.5);
        assert_eq!(ok(".5"), 0.5);
        assert_eq!(ok("5."), 5.0);
        assert_eq!(ok("-0"), 0.0);
        assert!(ok("-0").is_sign_negative());
    }

    #[test]
    fn a_single_point_is_a_decimal_point() {
        assert_eq!(ok("1.000"), 1.0);
        assert_eq!(ok("0.0705"), 0.0705);
        assert_eq!(ok("12.5"), 12.5);
    }

    #[test]
    fn spaces_and_apostrophes_separate_thousands() {
        assert_eq!(ok("1 000"), 1000.0);
        assert_eq!(ok("1\u{a0}000"), 1000.0);
        assert_eq!(ok("1\u{202f}000\u{202f}000"), 1e6);
        assert_eq!(ok("1\u{2009}000.25"), 1000.25);
        assert_eq!(ok("1'000'000"), 1e6);
        assert_eq!(ok("1\u{2019}000"), 1000.0);
        assert_eq!(ok("12 345,5"), 12345.5);
        // Spaces already separate the thousands, so the comma is a decimal comma.
        assert_eq!(ok("1 000,500"), 1000.5);
        assert_eq!(ok("-1 000"), -1000.0);
    }

    #[test]
    fn a_single_comma_is_a_decimal_comma_unless_three_digits_follow() {
        assert_eq!(ok("1,5"), 1.5);
        assert_eq!(ok("0,0705"), 0.0705);
        assert_eq!(ok("12,34"), 12.34);
        assert_eq!(ok("0,500"), 0.5);
        assert_eq!(ok("1234,567"), 1234.567);
        assert_eq!(ok(",5"), 0.5);
        for (text, whole, decimal) in [
            ("1,000", "1000", "1.0"),
            ("12,500", "12500", "12.5"),
            ("-1,234", "-1234", "-1.234"),
            ("100,000", "100000", "100.0"),
            ("1,000e3", "1000e3", "1.0e3"),
        ] {
            let e = parse_number(text).unwrap_err();
            assert_eq!(
                e,
                NumberError::Ambiguous {
                    text: text.into(),
                    whole: whole.into(),
                    decimal: decimal.into()
                },
                "{text}"
            );
        }
        assert_eq!(
            parse_number("1,000").unwrap_err().to_string(),
            "`1,000` is ambiguous: write 1000 if the comma separates thousands, or 1.0 (or 1,0) if it is a decimal comma"
        );
    }

    #[test]
    fn several_marks_of_one_kind_separate_thousands() {
        assert_eq!(ok("1,000,000"), 1e6);
        assert_eq!(ok("1.000.000"), 1e6);
        assert_eq!(ok("-12,345,678"), -12345678.0);
    }

    #[test]
    fn with_both_marks_the_last_is_the_decimal_mark() {
        assert_eq!(ok("1,000.5"), 1000.5);
        assert_eq!(ok("1.000,5"), 1000.5);
        assert_eq!(ok("1,234,567.125"), 1234567.125);
        assert_eq!(ok("1.234.567,125"), 1234567.125);
        assert_eq!(ok("1,000.5e-3"), 1.0005);
        for bad in ["1,00.5", "1.0000,5", "1.000,000,5", "1,000.000.5", "1.5,000"] {
            assert!(
                matches!(parse_number(bad), Err(NumberError::Grouping { .. })),
                "{bad}: {:?}",
                parse_number(bad)
            );
        }
    }

    #[test]
    fn separators_out_of_place_are_refused() {
        for bad in ["1,00,0", "1.5.3", "1,2,3", "3.141 592", "1 00", "10 00", "1 000'000", "1,,5"] {
            let e = parse_number(bad).unwrap_err();
            assert!(matches!(e, NumberError::Grouping { .. }), "{bad}: {e:?}");
            assert!(e.to_string().contains("group the digits in threes"), "{e}");
        }
    }

    #[test]
    fn anything_else_is_not_a_plain_number() {
        for other in [
            "", " ", "-", ".", "e3", "1e", "1e3.5", "1/14.5", "2*pi*3", "abc", "1,", "(1)", "--1",
            "1-2", "0x10",
        ] {
            assert_eq!(parse_number(other), Err(NumberError::NotANumber), "{other}");
        }
    }

    #[test]
    fn non_finite_values_are_refused() {
        for text in ["inf", "-Infinity", "NaN", "nan"] {
            let e = parse_number(text).unwrap_err();
            assert_eq!(e.to_string(), format!("`{text}` is not a finite number"));
        }
        assert_eq!(
            parse_number("1e999").unwrap_err().to_string(),
            "`1e999` is too large to be a finite number"
        );
        assert_eq!(ok("1e-400"), 0.0);
    }

    #[test]
    fn a_known_decimal_mark_decides() {
        use Decimal::*;
        assert_eq!(parse_number_with("1,000", Comma), Ok(1.0));
        assert_eq!(parse_number_with("1,000", Point), Ok(1000.0));
        assert_eq!(parse_number_with("1.000", Comma), Ok(1000.0));
        assert_eq!(parse_number_with("1.000,25", Comma), Ok(1000.25));
        assert_eq!(parse_number_with("1 000,25", Comma), Ok(1000.25));
        assert_eq!(parse_number_with("5,", Comma), Ok(5.0));
        assert_eq!(
            parse_number_with("2.5", Comma).unwrap_err().to_string(),
            "`2.5` has a decimal point, but the numbers here use a decimal comma: write 2,5"
        );
        assert_eq!(
            parse_number_with("0,5e-3", Point).unwrap_err(),
            NumberError::WrongDecimal {
                text: "0,5e-3".into(),
                expected: Point,
                fixed: "0.5e-3".into()
            }
        );
        assert!(matches!(parse_number_with("1,000,5", Comma), Err(NumberError::Grouping { .. })));
        assert!(matches!(parse_number_with("1.2.3", Point), Err(NumberError::Grouping { .. })));
    }

    #[test]
    fn numeric_looking_text() {
        assert!(looks_numeric("1,000"));
        assert!(looks_numeric("NaN"));
        assert!(looks_numeric("1.2.3"));
        assert!(!looks_numeric("t"));
        assert!(!looks_numeric("time (s)"));
        assert!(readable("1,000"));
        assert!(!readable("5 1"));
    }
}
