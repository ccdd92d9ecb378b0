//! Identification: models fitted to measured data.
//!
//! ## Conventions
//! - Time in seconds, the input in its own unit (V on the bench), the output in its own unit
//!   (rad/s on the bench). Samples are given as parallel slices `t_s[i]`, `y[i]`, with strictly
//!   increasing times (they need not be evenly spaced).
//! - A sample that is an average over an interval, such as a velocity computed as the difference
//!   quotient of two encoder counts, belongs at the **midpoint** of that interval: stamp it there
//!   before fitting, or the fitted time constant absorbs half a sample period of delay.
//! - Bad data is a typed [`IdentError`] with a message written for a student, never a panic and
//!   never a made-up number.
//!
//! ## First-order model from a step ([`fit_first_order`])
//! The input steps from `u_initial` to `u_final` at `t_step_s`; the output is modelled as the
//! step response of `K/(τs + 1)` from an initial offset `y0`:
//!
//! ```text
//! y(t) = y0                                     for t < t_step
//! y(t) = y0 + K·Δu·(1 − exp(−(t − t_step)/τ))   for t ≥ t_step,   Δu = u_final − u_initial
//! ```
//!
//! `y0` is the output already present before the step (the speed at 2 V in a 2 → 9 V step). It
//! is estimated together with `K` and `τ` unless [`StepFitOptions::y0`] fixes it; the fit uses
//! every sample after the step and the last half of the samples before it (the first half may
//! still hold the transient that led to `y0`).
//!
//! Method: non-linear least squares on the residuals `y_i − y(t_i)`, solved with
//! Levenberg–Marquardt (Marquardt's scaling by the diagonal of `JᵀJ`, `τ` kept positive). The
//! initial guess comes from the data alone: `y0` from the mean before the step, the final value
//! from the mean of the last tenth of the record, `K = (y_final − y0)/Δu`, and `τ` from the time
//! the output first reaches 63.2 % of its change (`1 − e⁻¹`).
//!
//! ```
//! use sim_core::ident::{fit_first_order, StepData, StepFitOptions};
//! // A 0 → 7 V step at t = 1 s into K = 2.42 rad/s/V, τ = 0.0705 s, sampled at 200 Hz.
//! let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.005).collect();
//! let y: Vec<f64> = t
//!     .iter()
//!     .map(|&t| if t < 1.0 { 0.0 } else { 2.42 * 7.0 * (1.0 - (-(t - 1.0) / 0.0705).exp()) })
//!     .collect();
//! let data = StepData { t_s: &t, y: &y, t_step_s: 1.0, u_initial: 0.0, u_final: 7.0 };
//! let fit = fit_first_order(&data, &StepFitOptions::default()).unwrap();
//! assert!((fit.k - 2.42).abs() < 1e-6 && (fit.tau_s - 0.0705).abs() < 1e-6);
//! ```
//!
//! [`find_step`] and [`find_steps`] locate the steps in a recorded input, so that a recording
//! can be fitted without typing its step time.

mod breakaway;
mod etfe;
mod first_order;
mod frf;
mod frf_tf;
mod regress;
mod sine;
mod step;

pub use breakaway::{Breakaway, BreakawayOptions, find_breakaway};
pub use etfe::{FrfPoint, chirp_frequencies, etfe};
pub use first_order::{FirstOrderFit, FirstOrderGuess, StepData, StepFitOptions, fit_first_order};
pub use frf::{FrfFit, FrfFitOptions, FrfGuess, fit_first_order_frf, frd_points};
pub use frf_tf::{TfFit, fit_tf_frf};
pub use regress::{Arx, LinearFit, MotorParams, arx, dc_motor, least_squares};
pub use sine::{FreqPoint, SineFit, SineOptions, fit_sine, measure_sine, unwrap_phase_deg};
pub use step::{StepEdge, find_step, find_steps};

use thiserror::Error;

/// Why a model could not be identified from the data.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum IdentError {
    /// The time and value columns differ in length.
    #[error(
        "the time column has {t} samples but the value column has {y}: give one value per time"
    )]
    LengthMismatch {
        /// Samples of time.
        t: usize,
        /// Samples of the values.
        y: usize,
    },

    /// A sample is NaN or infinite.
    #[error("{what} sample {index} is not a finite number: remove it or record again")]
    NonFinite {
        /// Which column ("time", "output", "input").
        what: &'static str,
        /// 0-based index of the sample.
        index: usize,
    },

    /// A scalar argument is NaN or infinite.
    #[error("{what} must be a finite number, but it is {value}")]
    NonFiniteArgument {
        /// Which argument.
        what: &'static str,
        /// Its value, as text.
        value: String,
    },

    /// Times that do not increase.
    #[error(
        "the times must increase from one sample to the next, but sample {index} is not later than the one before it"
    )]
    TimeNotIncreasing {
        /// 0-based index of the first sample that is not later than its predecessor.
        index: usize,
    },

    /// The input did not change.
    #[error(
        "the input step has zero size (initial and final input are both {}): the model gain cannot be found without a step",
        crate::fmt::num(u)
    )]
    ZeroStep {
        /// The input level.
        u: f64,
    },

    /// No step was found in an input record.
    #[error("the input never changes in this record, so there is no step to fit")]
    NoStep,

    /// The step time lies outside the record.
    #[error(
        "the step at t = {} s is outside the record, which runs from {} s to {} s",
        crate::fmt::num(t_step_s),
        crate::fmt::num(t_first_s),
        crate::fmt::num(t_last_s)
    )]
    StepOutsideRecord {
        /// The step time.
        t_step_s: f64,
        /// The first time in the record.
        t_first_s: f64,
        /// The last time in the record.
        t_last_s: f64,
    },

    /// Too few samples after the step.
    #[error(
        "only {have} samples follow the step; at least {need} are needed: record for longer after the step"
    )]
    TooFewSamples {
        /// Samples at or after the step.
        have: usize,
        /// Samples needed.
        need: usize,
    },

    /// The output does not respond to the step (its change is lost in the noise).
    #[error(
        "the output does not respond to the step (it changes by {}, within its noise of ±{}): check that the motor is armed and turning",
        crate::fmt::num(change),
        crate::fmt::num(noise)
    )]
    NoResponse {
        /// Estimated change of the output.
        change: f64,
        /// Estimated noise level (standard deviation before the step; 0 when unknown).
        noise: f64,
    },

    /// A sine record with too few samples per period to fit.
    #[error(
        "the record has only {} samples per period of the {} rad/s sine; record at least 8 per period (a shorter sample time or a lower frequency)",
        crate::fmt::num(samples_per_period),
        crate::fmt::num(w_rad_s)
    )]
    SineUnderSampled {
        /// The frequency, rad/s.
        w_rad_s: f64,
        /// Samples per period in the record.
        samples_per_period: f64,
    },

    /// A sine record shorter than the periods it should hold.
    #[error(
        "the record lasts {} s, but measuring the {} rad/s sine needs {} s (whole periods after the transient); record for longer",
        crate::fmt::num(record_s),
        crate::fmt::num(w_rad_s),
        crate::fmt::num(needed_s)
    )]
    SineTooShort {
        /// The frequency, rad/s.
        w_rad_s: f64,
        /// The record's length, s.
        record_s: f64,
        /// What it needs, s.
        needed_s: f64,
    },

    /// A ramp that never set the shaft turning.
    #[error(
        "the speed never stays above {} rad/s (its noise at rest, or 2 % of its peak) while the input reaches {}: ramp to a larger input, or check that the motor is armed and free to turn",
        crate::fmt::num(*threshold_rad_s),
        crate::fmt::num(*u_peak)
    )]
    NoBreakaway {
        /// The input of largest magnitude in the record.
        u_peak: f64,
        /// The speed threshold used, rad/s.
        threshold_rad_s: f64,
    },

    /// An argument outside the range it must lie in.
    #[error("{what} must be {allowed}, not {value}")]
    OutOfRange {
        /// Which argument.
        what: &'static str,
        /// Its value, as text.
        value: String,
        /// What it may be.
        allowed: &'static str,
    },

    /// Too few frequency-response points for the fit.
    #[error(
        "the fit needs at least {need} frequency points but has {have}: measure more frequencies (the lab's table asks for at least 7 between 0 and 30 rad/s)"
    )]
    TooFewPoints {
        /// Points given.
        have: usize,
        /// Points needed.
        need: usize,
    },

    /// A frequency-response point that cannot be used.
    #[error("frequency-response point {index} {reason}")]
    BadPoint {
        /// 0-based index of the point.
        index: usize,
        /// What is wrong with it, and what to do.
        reason: &'static str,
    },

    /// The data do not determine the model.
    #[error("the data do not determine {what}: {hint}")]
    NotIdentifiable {
        /// What could not be determined.
        what: &'static str,
        /// What to measure instead.
        hint: &'static str,
    },

    /// The least-squares iteration did not converge.
    #[error(
        "the fit did not converge after {iterations} iterations: the record may not look like a first-order step response"
    )]
    NoConvergence {
        /// Iterations done.
        iterations: usize,
    },
}
