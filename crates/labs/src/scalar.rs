//! A number written either literally or as an expression over the parameters.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A numeric field that an author may write as a number (`7`) or as an expression string
/// (`"r_ref"`, `"5*tau"`) evaluated with the lab's parameters and the figure's sliders.
///
/// In JSON it keeps the same form: a number or a string.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Scalar {
    /// A literal number.
    Number(f64),
    /// An expression in the Loopbook expression language that must evaluate to a number.
    Expr(String),
}

impl Scalar {
    /// The literal value, if this is a number.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Scalar::Number(x) => Some(*x),
            Scalar::Expr(_) => None,
        }
    }

    /// The expression source: the expression itself, or the number written out.
    pub fn source(&self) -> String {
        match self {
            Scalar::Number(x) => format_number(*x),
            Scalar::Expr(e) => e.clone(),
        }
    }

    pub(crate) fn check(&self, what: &str) -> Result<(), crate::SpecError> {
        match self {
            Scalar::Number(x) if !x.is_finite() => {
                Err(crate::SpecError::new(format!("`{what}` must be a finite number")))
            }
            Scalar::Expr(e) if e.trim().is_empty() => Err(crate::SpecError::new(format!(
                "`{what}` is an empty expression: write a number or an expression"
            ))),
            _ => Ok(()),
        }
    }
}

impl From<f64> for Scalar {
    fn from(x: f64) -> Self {
        Scalar::Number(x)
    }
}

impl fmt::Display for Scalar {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.source())
    }
}

/// Shortest decimal form of a number that reads back to the same `f64` (Rust's `Display`),
/// used for parameter values in HTML.
pub fn format_number(x: f64) -> String {
    if x == 0.0 { "0".to_string() } else { format!("{x}") }
}
