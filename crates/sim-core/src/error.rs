//! The one error type of sim-core. Every message is written for a student: it says what was wrong
//! and, where it can, what to type instead.

use thiserror::Error;

/// Everything that can go wrong in sim-core.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A denominator with no non-zero coefficient.
    #[error(
        "the denominator is zero: a transfer function needs at least one non-zero denominator coefficient"
    )]
    ZeroDenominator,

    /// NaN or infinity where a finite number is needed.
    #[error("{what} must be a finite number, but it is {value}")]
    NonFinite {
        /// What the number was for.
        what: String,
        /// The offending value, as text.
        value: String,
    },

    /// A response that needs a proper model was asked of an improper one.
    #[error(
        "this system is improper (numerator order {num_order} is above denominator order {den_order}), so its {response} cannot be computed; add fast poles, e.g. multiply by 1/(0.001*s+1)"
    )]
    Improper {
        /// Numerator order.
        num_order: usize,
        /// Denominator order.
        den_order: usize,
        /// The response that was asked for.
        response: &'static str,
    },

    /// Continuous and discrete systems were mixed.
    #[error(
        "cannot combine a continuous-time system with a discrete-time one (Ts = {} s): discretise the continuous one first, e.g. c2d(G, {})",
        crate::fmt::num(ts),
        crate::fmt::num(ts)
    )]
    DomainMismatch {
        /// The sample time of the discrete operand.
        ts: f64,
    },

    /// Two discrete systems with different sample times were mixed.
    #[error(
        "cannot combine discrete-time systems with different sample times ({} s and {} s): use one sample time for both",
        crate::fmt::num(a),
        crate::fmt::num(b)
    )]
    SampleTimeMismatch {
        /// One sample time.
        a: f64,
        /// The other.
        b: f64,
    },

    /// An argument out of its allowed range, or inconsistent arguments.
    #[error("{0}")]
    InvalidArgument(String),

    /// A time vector that is not evenly spaced.
    #[error(
        "the time column must be evenly spaced: row {row} is {} s after the previous one, but the first step was {} s",
        crate::fmt::num(actual),
        crate::fmt::num(expected)
    )]
    UnevenTime {
        /// The 1-based row (data row) where the spacing breaks.
        row: usize,
        /// The step found there.
        actual: f64,
        /// The step expected from the first two rows.
        expected: f64,
    },

    /// An iterative algorithm did not converge.
    #[error(
        "the {what} computation did not converge; the model may be badly scaled (coefficients spanning many orders of magnitude)"
    )]
    NoConvergence {
        /// Which computation.
        what: &'static str,
    },

    /// A time step so long that one step of the model's fastest mode leaves f64's range.
    #[error("{}", step_too_long(*dt, *context))]
    StepTooLong {
        /// The step, s.
        dt: f64,
        /// Where the step came from, which decides the advice.
        context: StepContext,
    },

    /// Feedback that leaves 1 + G·H identically zero.
    #[error("the feedback loop is algebraic and singular (1 + G·H is identically zero)")]
    SingularFeedback,

    /// A syntax or evaluation error in the expression language.
    #[error("{0}")]
    Expr(#[from] crate::expr::ExprError),
}

/// Where a time step came from (for the advice in [`SimError::StepTooLong`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepContext {
    /// A simulation whose step the caller chose (`dt`).
    Simulation,
    /// The spacing of a measured or given input's time column.
    InputSampling,
    /// The sample time of a discretisation.
    Discretisation,
}

fn step_too_long(dt: f64, context: StepContext) -> String {
    let what = crate::fmt::num(dt);
    match context {
        StepContext::Simulation => format!(
            "the time step {what} s is far too long for this model's fastest dynamics (one step would overflow); use a smaller dt"
        ),
        StepContext::InputSampling => format!(
            "the input is sampled every {what} s, far too coarsely for this model's fastest dynamics (one step would overflow); sample the input more finely (a smaller step in its time column)"
        ),
        StepContext::Discretisation => format!(
            "the sample time {what} s is far too long for this model's fastest dynamics (one step would overflow); choose a shorter sample time"
        ),
    }
}

impl SimError {
    /// The same error with the advice for a time step that came from `context`.
    pub fn in_context(self, context: StepContext) -> Self {
        match self {
            SimError::StepTooLong { dt, .. } => SimError::StepTooLong { dt, context },
            other => other,
        }
    }
}

/// Shorthand used across the crate.
pub type Result<T> = core::result::Result<T, SimError>;

/// Fails with [`SimError::NonFinite`] unless `value` is finite.
pub(crate) fn finite(what: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::NonFinite { what: what.to_owned(), value: crate::fmt::num(value) })
    }
}
