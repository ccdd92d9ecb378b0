//! Loopbook lab content as data.
//!
//! A lab is a folder under `labs/` holding a `lab.toml` manifest and Markdown section files.
//! Inside the Markdown, fenced code blocks whose info string is `figure`, `exercise` or
//! `experiment` declare interactive figures, auto-checked exercises and runs on the lab bench
//! with a TOML body. The format is described for
//! authors in `docs/lab-format.md`; this crate is its single implementation.
//!
//! Two layers:
//! - the default layer (no heavy dependencies, builds for wasm32) holds the serde types of a lab
//!   ([`Lab`], [`Param`], [`FigureSpec`], [`ExerciseSpec`], [`Tolerance`]), their validation,
//!   JSON (de)serialisation, the answer check ([`Tolerance::accepts`]) and the per-student
//!   variant rule ([`variant`]). The web crate uses it to read the `data-spec` attributes that the
//!   renderer writes (with a reader of its own that follows these types' serde attributes).
//! - the `render` feature (native only) reads a lab folder from disk and renders it to HTML with
//!   MathML math: [`render::render_lab`].
//!
//! Conventions: every number is in SI units unless its `unit` field says otherwise, angular
//! frequencies are in rad/s, times in seconds. Expressions (plants, controllers, answers) are
//! strings in the Loopbook expression language of `sim_core::expr`; this crate stores them and
//! never evaluates them.

mod exercise;
mod experiment;
mod figure;
pub mod free_form;
mod manifest;
mod scalar;
pub mod setup;
mod tolerance;
pub mod variant;

#[cfg(feature = "render")]
pub mod render;

pub use exercise::{CheckSpec, ExerciseSpec, InputSpec};
pub use experiment::{
    Analysis, ExperimentSpec, LoopKind, MeasurementSpec, SAMPLE_RATES, SignalShape,
};
pub use figure::{AxisLabel, FigureKind, FigureSpec, Marker, Slider, StepSignal};
pub use manifest::{Lab, Param, Workbench};
pub use scalar::Scalar;
pub use tolerance::Tolerance;

/// What is wrong with a lab manifest, a figure or an exercise, in words for a lab author.
///
/// It carries no file or line: the renderer adds those (see `render::LabError`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct SpecError(pub String);

impl SpecError {
    pub(crate) fn new(message: impl Into<String>) -> Self {
        Self(message.into())
    }
}

/// Whether `name` is a valid identifier for a parameter, slider or input: an ASCII letter
/// followed by letters, digits or `_` (the identifiers the expression language accepts).
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    match chars.next() {
        Some(c) if c.is_ascii_alphabetic() => {}
        _ => return false,
    }
    chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Why `name` cannot name a parameter, slider, gain or answer input, if it cannot: not an
/// identifier, or a name the expression language keeps (`s`, `pi`), which an expression would
/// read as the Laplace variable or π, silently ignoring the value. `what` says which it names.
pub fn name_problem(what: &str, name: &str) -> Option<String> {
    if !is_identifier(name) {
        return Some(format!(
            "{what} name `{name}` is not an identifier: use a letter followed by letters, digits or `_`"
        ));
    }
    sim_core::expr::reserved(name).map(|why| format!("{what} name `{name}`: {why}"))
}

/// Whether `id` is a valid figure or exercise id: lowercase ASCII letters, digits and `-`,
/// starting with a letter. Ids become HTML ids (`fig-<id>`, `ex-<id>`) and localStorage keys.
pub fn is_block_id(id: &str) -> bool {
    let mut chars = id.chars();
    match chars.next() {
        Some(c) if c.is_ascii_lowercase() => {}
        _ => return false,
    }
    chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers() {
        assert!(is_identifier("K"));
        assert!(is_identifier("tau_2"));
        assert!(!is_identifier("2tau"));
        assert!(!is_identifier(""));
        assert!(!is_identifier("a-b"));
        assert!(name_problem("slider", "Kp").is_none());
        for bad in ["s", "pi", "2tau", ""] {
            let msg = name_problem("slider", bad).unwrap_or_default();
            assert!(msg.starts_with(&format!("slider name `{bad}`")), "{msg}");
        }
        assert!(name_problem("parameter", "s").unwrap_or_default().contains("Laplace"));
        assert!(is_block_id("step-first-order"));
        assert!(!is_block_id("Step"));
        assert!(!is_block_id("-x"));
        assert!(!is_block_id("a b"));
    }
}
