//! The expression language students type in a page's system box and on the command line (the
//! student reference is `docs/expression-language.md`).
//!
//! ```
//! use sim_core::expr::{eval, Env, Value};
//! let mut env = Env::new();
//! env.insert("Kp".into(), 10.0);
//! let v = eval("G = 2.42/(0.0705*s + 1); feedback(Kp*G, 1)", &env).unwrap();
//! let Value::System(cl) = v else { panic!("a system") };
//! assert_eq!(cl.den().len(), 2); // first order: s + (1 + 24.2)/0.0705
//! assert!((cl.den()[1] - 25.2 / 0.0705).abs() < 1e-9);
//!
//! let err = eval("feedback(G, 1", &env).unwrap_err();
//! assert!(err.to_string().starts_with("at column 14: expected `,` or `)`"));
//! ```
//!
//! Conventions: coefficient lists are in descending powers (MATLAB order); `s` is the Laplace
//! variable; discrete models come from `tf(num, den, Ts)`, `zpk(z, p, k, Ts)`, `tf('z', Ts)` or
//! `c2d`. Columns in errors are 0-based character offsets in [`ExprError::column`] and 1-based in
//! every message. Nothing typed here can panic: input length, nesting depth, powers and model
//! orders are all bounded, and every number is checked to be finite.

mod ast;
mod builtins;
mod eval;
mod lexer;
mod names;
mod numeric;
mod parser;

use std::collections::BTreeMap;
use std::fmt;

pub use ast::{BinOp, Expr, ExprKind, Program, Stmt};
pub use eval::{Value, eval, eval_program};
pub use names::{Builtin, Cost, FUNCTIONS, FunctionDoc};
pub use numeric::NumericProgram;
pub use parser::parse;

use crate::error::SimError;

/// Parameters a page or the CLI passes in (slider values such as `Kp`, `tau`): name → number.
/// Local assignments shadow them; they cannot redefine `s` or `pi`.
pub type Env = BTreeMap<String, f64>;

/// Why `name` cannot be a parameter, if it cannot: `s` and `pi` always mean the Laplace
/// variable and π in an expression, so a parameter of that name would be silently ignored.
///
/// ```
/// assert!(sim_core::expr::reserved("s").is_some());
/// assert!(sim_core::expr::reserved("Kp").is_none());
/// ```
pub fn reserved(name: &str) -> Option<&'static str> {
    match name {
        "s" => Some(
            "`s` is the Laplace variable in every expression, so it cannot be a parameter; choose another name",
        ),
        "pi" => Some(
            "`pi` is the constant 3.14159… in every expression, so it cannot be a parameter; choose another name",
        ),
        _ => None,
    }
}

/// Longest accepted input, in characters.
pub const MAX_LEN: usize = 10_000;
/// Deepest accepted nesting (parentheses, unary signs, calls, and operator chains).
pub const MAX_DEPTH: usize = 200;
/// Highest model order an expression may build (pole or zero count).
pub const MAX_ORDER: usize = 100;

/// A syntax or evaluation error, with the column (0-based, in characters) it refers to.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    /// What was wrong and what to type instead.
    pub message: String,
    /// Where, as a character column into the source (0-based), when known.
    pub column: Option<usize>,
    /// The sim-core error behind an evaluation error (an improper model, mixed domains, …).
    pub cause: Option<Box<SimError>>,
}

impl ExprError {
    /// An error at a column.
    pub fn at(message: impl Into<String>, column: usize) -> Self {
        ExprError { message: message.into(), column: Some(column), cause: None }
    }

    /// A sim-core error raised by the operation at `column`.
    pub fn from_sim(e: SimError, column: usize) -> Self {
        match e {
            SimError::Expr(inner) => inner,
            other => ExprError {
                message: other.to_string(),
                column: Some(column),
                cause: Some(Box::new(other)),
            },
        }
    }

    /// The source line that holds the error, a caret `^` under the offending column, and the
    /// message after it:
    ///
    /// ```text
    /// G = (s+1
    ///         ^ expected `)` to close the `(` at column 5, found the end of the input
    /// ```
    /// Multi-line sources show only the offending line and name it. Tabs are shown as spaces so
    /// the caret lines up.
    pub fn render(&self, src: &str) -> String {
        let Some(col) = self.column else {
            return self.message.clone();
        };
        let chars: Vec<char> = src.chars().collect();
        let col = col.min(chars.len());
        let line_start =
            chars.get(..col).unwrap_or(&[]).iter().rposition(|&c| c == '\n').map_or(0, |p| p + 1);
        let line_end = chars
            .get(col..)
            .unwrap_or(&[])
            .iter()
            .position(|&c| c == '\n')
            .map_or(chars.len(), |p| col + p);
        let line: String = chars
            .get(line_start..line_end)
            .unwrap_or(&[])
            .iter()
            .map(|&c| if c == '\t' || c == '\r' { ' ' } else { c })
            .collect();
        let line_no = chars.get(..line_start).unwrap_or(&[]).iter().filter(|&&c| c == '\n').count();
        let pad = " ".repeat(col - line_start);
        if chars.contains(&'\n') {
            format!(
                "line {}: {line}\n{}{pad}^ {}",
                line_no + 1,
                " ".repeat(format!("line {}: ", line_no + 1).len()),
                self.message
            )
        } else {
            format!("{line}\n{pad}^ {}", self.message)
        }
    }
}

impl fmt::Display for ExprError {
    /// One line: `at column N: message` (1-based column).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.column {
            Some(c) => write!(f, "at column {}: {}", c + 1, self.message),
            None => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for ExprError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.cause.as_deref().map(|e| e as &(dyn std::error::Error + 'static))
    }
}

#[cfg(test)]
mod tests;
