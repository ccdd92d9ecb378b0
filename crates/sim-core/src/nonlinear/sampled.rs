//! Sampled-data loops: a continuous plant `ẋ = f(t, x, u)` and a discrete controller that
//! reads the plant every `dt` and holds its output until the next sample (zero-order hold), as
//! the bench firmware's loop does. The integrator lands exactly on every sample instant, so the
//! held input changes there and never inside a step.

use super::super::ode::{Dopri5, Dopri5Options, Integrator, NoEvents, OdeError};

/// One sample of a sampled-data run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// The sample instant, s.
    pub t: f64,
    /// The plant state at the instant, before the new output acts.
    pub x: Vec<f64>,
    /// The controller's output from this instant to the next.
    pub u: f64,
}

/// Runs `n` samples of period `dt` from `x0` at t = 0: at each instant `k·dt` the controller
/// `control(k, t, x)` gives the input held until the next instant.
///
/// # Errors
/// A non-positive or non-finite `dt`, a non-finite controller output, and what the integrator
/// refuses.
pub fn sampled_loop(
    mut plant: impl FnMut(f64, &[f64], f64, &mut [f64]),
    x0: &[f64],
    dt: f64,
    n: usize,
    mut control: impl FnMut(usize, f64, &[f64]) -> f64,
    opts: Dopri5Options,
) -> Result<Vec<Sample>, OdeError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(OdeError::BadArgument {
            what: "the sample time",
            value: crate::fmt::num(dt),
            positive: true,
        });
    }
    let mut it = Dopri5::new(0.0, x0, opts)?;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * dt;
        let u = control(k, t, it.x());
        if !u.is_finite() {
            return Err(OdeError::BadArgument {
                what: "the controller's output",
                value: crate::fmt::num(u),
                positive: false,
            });
        }
        let x = it.x().to_vec();
        // A new held input is a discontinuity of the right-hand side: start the step history
        // afresh so no derivative of the old input is reused.
        it.restart(&x)?;
        out.push(Sample { t, x, u });
        let mut f = |t: f64, x: &[f64], dx: &mut [f64]| plant(t, x, u, dx);
        it.advance_to(&mut f, (k + 1) as f64 * dt, &mut NoEvents, &[], &mut |_, _| {})?;
    }
    Ok(out)
}
