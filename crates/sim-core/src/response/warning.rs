//! What a student should know about a computed response: typed, so that a page or a test can
//! tell them apart, with the message written for the student as `Display`.

use serde::Serialize;

use crate::fmt::num;

/// A note attached to a time response or to step metrics.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Warning {
    /// Poles on the imaginary axis (or the unit circle): the oscillation never dies out, so an
    /// automatic window shows ten periods.
    Marginal,
    /// An integrator: the response grows without bound, so an automatic window is fixed.
    Integrator,
    /// A pole outside the stability region: the response grows, and is shown only up to a time.
    Unstable {
        /// The fastest growth rate, 1/s.
        growth_rate: f64,
        /// Where the automatic window ends, s.
        shown_until_s: f64,
    },
    /// The automatic window would need to be longer than its limit to show the settling.
    WindowCapped {
        /// About how long the response takes to settle, s.
        needed_s: f64,
        /// The limit the window stops at, s.
        limit_s: f64,
    },
    /// A discrete response cut at the automatic sample budget before it settled.
    SamplesCapped {
        /// Samples shown.
        samples: usize,
        /// The time they cover, s.
        shown_s: f64,
    },
    /// A final time that is not a whole number of time steps: the response ends before it.
    NotWholeSteps {
        /// The final time asked for, s.
        t_final_s: f64,
        /// The time step, s.
        dt_s: f64,
        /// Where the response ends, s.
        ends_at_s: f64,
    },
    /// No step metrics exist: the model is marginally stable.
    NoMetricsMarginal,
    /// No step metrics exist: the model is unstable.
    NoMetricsUnstable,
    /// No step metrics exist: the final value is not finite.
    NoMetricsFinalValue,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::Marginal => f.write_str(
                "the system is marginally stable (poles on the imaginary axis): the oscillation never dies out, so the plot shows ten periods",
            ),
            Warning::Integrator => f.write_str(
                "the system has an integrator: its response grows without bound, so the plot shows a fixed window",
            ),
            Warning::Unstable { growth_rate, shown_until_s } => write!(
                f,
                "the system is unstable (a pole with real part {}): the response grows without bound, so it is shown only up to {} s",
                num(growth_rate),
                num(shown_until_s)
            ),
            Warning::WindowCapped { needed_s, limit_s } => write!(
                f,
                "the response would need about {} s to settle, longer than the automatic limit of {} s (a day), so it is cut off there; give a final time to see more",
                num(needed_s),
                num(limit_s)
            ),
            Warning::SamplesCapped { samples, shown_s } => write!(
                f,
                "the response is shown for {samples} samples ({} s); it has not settled yet by then",
                num(shown_s)
            ),
            Warning::NotWholeSteps { t_final_s, dt_s, ends_at_s } => write!(
                f,
                "{} s is not a whole number of {} s steps, so the response ends at {} s, the last whole step before it",
                num(t_final_s),
                num(dt_s),
                num(ends_at_s)
            ),
            Warning::NoMetricsMarginal => f.write_str(
                "the system is marginally stable (a pole on the stability boundary): its step response never settles, so it has no rise time, settling time, overshoot or peak",
            ),
            Warning::NoMetricsUnstable => f.write_str(
                "the system is unstable: its step response grows without bound, so it has no rise time, settling time, overshoot or peak",
            ),
            Warning::NoMetricsFinalValue => {
                f.write_str("the final value is not finite, so the step metrics do not exist")
            }
        }
    }
}
