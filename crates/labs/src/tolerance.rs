//! How close a student's number must be to the model answer.

use crate::SpecError;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// The tolerance of an exercise answer.
///
/// Written as a string in the lab format, and kept in that form in JSON:
/// - `"2%"`: relative, |given − expected| ≤ 2 % of |expected|;
/// - `"0.01"` (or the TOML number `0.01`): absolute, |given − expected| ≤ 0.01 in the answer's unit;
/// - `"2% or 0.001"`: either bound is enough (use it when the expected value may be near zero,
///   where a relative bound alone would demand an exact answer).
///
/// The default, when an exercise gives none, is `"2%"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative bound as a fraction (0.02 for `"2%"`).
    pub relative: Option<f64>,
    /// Absolute bound in the answer's unit.
    pub absolute: Option<f64>,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance { relative: Some(0.02), absolute: None }
    }
}

impl Tolerance {
    /// A relative tolerance given in percent.
    pub fn percent(pct: f64) -> Self {
        Tolerance { relative: Some(pct / 100.0), absolute: None }
    }

    /// An absolute tolerance.
    pub fn absolute(abs: f64) -> Self {
        Tolerance { relative: None, absolute: Some(abs) }
    }

    /// Whether `given` is an acceptable answer when the model answer is `expected`.
    ///
    /// A non-finite `given` or `expected` is never accepted. A hair of slack (1e-9 of the bound)
    /// keeps an answer typed exactly on the bound from failing on rounding.
    pub fn accepts(&self, expected: f64, given: f64) -> bool {
        if !expected.is_finite() || !given.is_finite() {
            return false;
        }
        let err = (given - expected).abs();
        let within = |bound: f64| err <= bound * (1.0 + 1e-9) + f64::MIN_POSITIVE;
        self.relative.is_some_and(|r| within(r * expected.abs()))
            || self.absolute.is_some_and(within)
    }
}

fn parse_part(part: &str) -> Result<(Option<f64>, Option<f64>), SpecError> {
    let part = part.trim();
    let bad = || {
        SpecError::new(format!(
            "tolerance part `{part}` is not understood: write a percentage like \"2%\" or an \
             absolute amount like \"0.01\""
        ))
    };
    let (text, relative) = match part.strip_suffix('%') {
        Some(t) => (t.trim(), true),
        None => (part, false),
    };
    let x: f64 = text.parse().map_err(|_| bad())?;
    if !x.is_finite() || x < 0.0 {
        return Err(SpecError::new(format!("tolerance `{part}` must be a non-negative number")));
    }
    Ok(if relative { (Some(x / 100.0), None) } else { (None, Some(x)) })
}

impl Tolerance {
    /// The tolerance that the number `x` stands for (the TOML number `0.01`): absolute.
    pub fn from_number(x: f64) -> Result<Tolerance, SpecError> {
        parse_part(&x.to_string())?;
        Ok(Tolerance::absolute(x))
    }
}

/// The parts of `s` between the words " or ", as `s.split(" or ")` gives them.
///
/// By hand: a `&str` pattern is the substring searcher, whose panic path brings `Debug`
/// escaping of text into the page's wasm module, and this is the page's only use of it.
fn or_parts(s: &str) -> impl Iterator<Item = &str> {
    let mut rest = Some(s);
    std::iter::from_fn(move || {
        let r = rest?;
        match r.as_bytes().windows(4).position(|w| w == b" or ") {
            // ASCII: both ends are character boundaries.
            Some(p) => {
                rest = r.get(p + 4..);
                r.get(..p)
            }
            None => {
                rest = None;
                Some(r)
            }
        }
    })
}

impl FromStr for Tolerance {
    type Err = SpecError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut tol = Tolerance { relative: None, absolute: None };
        for part in or_parts(s) {
            let (r, a) = parse_part(part)?;
            if (r.is_some() && tol.relative.is_some()) || (a.is_some() && tol.absolute.is_some()) {
                return Err(SpecError::new(format!(
                    "tolerance `{s}` gives the same kind of bound twice: use at most one \
                     percentage and one absolute amount, joined by \" or \""
                )));
            }
            tol.relative = tol.relative.or(r);
            tol.absolute = tol.absolute.or(a);
        }
        Ok(tol)
    }
}

/// A fraction as a percentage without binary noise (0.07 → 7, not 7.000000000000001).
fn percent_of(r: f64) -> f64 {
    (r * 100.0 * 1e9).round() / 1e9
}

impl fmt::Display for Tolerance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.relative, self.absolute) {
            (Some(r), Some(a)) => write!(f, "{}% or {}", percent_of(r), a),
            (Some(r), None) => write!(f, "{}%", percent_of(r)),
            (None, Some(a)) => write!(f, "{a}"),
            (None, None) => f.write_str("0"),
        }
    }
}

impl Serialize for Tolerance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Raw {
    Text(String),
    Number(f64),
}

impl<'de> Deserialize<'de> for Tolerance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match Raw::deserialize(d)? {
            Raw::Text(t) => t.parse().map_err(serde::de::Error::custom),
            Raw::Number(x) => Tolerance::from_number(x).map_err(serde::de::Error::custom),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn parses_the_documented_forms() {
        assert_eq!("2%".parse::<Tolerance>().unwrap(), Tolerance::percent(2.0));
        assert_eq!("0.01".parse::<Tolerance>().unwrap(), Tolerance::absolute(0.01));
        let both: Tolerance = "2% or 0.001".parse().unwrap();
        assert_eq!(both.relative, Some(0.02));
        assert_eq!(both.absolute, Some(0.001));
        assert!("2% or 3%".parse::<Tolerance>().is_err());
        assert!("two percent".parse::<Tolerance>().is_err());
        assert!("-1".parse::<Tolerance>().is_err());
    }

    #[test]
    fn or_parts_splits_as_split_does() {
        for s in ["", "2%", "2% or 0.001", " or ", "a or  or b", "a oror b", "or", "x or", "ω or é"]
        {
            assert_eq!(or_parts(s).collect::<Vec<_>>(), s.split(" or ").collect::<Vec<_>>(), "{s}");
        }
    }

    #[test]
    fn checks_answers() {
        let rel = Tolerance::percent(2.0);
        assert!(rel.accepts(10.0, 10.19));
        assert!(rel.accepts(10.0, 10.2)); // on the bound
        assert!(!rel.accepts(10.0, 10.21));
        assert!(rel.accepts(-10.0, -9.9));
        assert!(!rel.accepts(0.0, 1e-6)); // relative alone demands exactness at zero
        let both: Tolerance = "2% or 0.001".parse().unwrap();
        assert!(both.accepts(0.0, 0.0009));
        assert!(!Tolerance::absolute(0.01).accepts(1.0, f64::NAN));
        assert!(!Tolerance::absolute(0.01).accepts(f64::INFINITY, f64::INFINITY));
    }

    #[test]
    fn json_round_trip_keeps_the_string_form() {
        let t: Tolerance = "5% or 0.5".parse().unwrap();
        let json = serde_json::to_string(&t).unwrap();
        assert_eq!(json, "\"5% or 0.5\"");
        assert_eq!(serde_json::from_str::<Tolerance>(&json).unwrap(), t);
        assert_eq!(serde_json::from_str::<Tolerance>("0.25").unwrap(), Tolerance::absolute(0.25));
        for pct in ["7%", "0.1%", "0.3%", "12.5%"] {
            assert_eq!(pct.parse::<Tolerance>().unwrap().to_string(), pct);
        }
    }
}
