//! The expression language students type (see `docs/expression-language.md`).

use thiserror::Error;

/// A syntax or evaluation error, with the column (0-based, in characters) it refers to.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{message}")]
pub struct ExprError {
    /// What was wrong and what to type instead.
    pub message: String,
    /// Where, as a character column into the source (0-based), when known.
    pub column: Option<usize>,
}
