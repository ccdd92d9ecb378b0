//! Initial-value problems `ẋ = f(t, x)`: the adaptive Dormand–Prince 5(4) pair with error
//! control, its continuous extension (dense output) and event location, and the classical
//! fixed-step Runge–Kutta method of order 4 for speed comparisons.
//!
//! Both integrators are steppers that keep their state between calls, which is what the
//! simulation of sampled-data and switching systems needs:
//! - [`Integrator::advance_to`] integrates up to a time and lands **exactly** on it (the last
//!   step is shortened), so a discrete controller can update its output at its sample instant
//!   and the held input changes there, never inside a step;
//! - an [`Events`] value names functions `g(t, x)` whose zero crossings end the advance at the
//!   crossing, located on the dense output to near machine precision (a friction force that
//!   changes sign, a saturation that switches, a rotor that breaks loose), so a caller can
//!   change the model there and continue with [`Integrator::restart`];
//! - requested output times inside a step are filled from the dense output, not by shortening
//!   steps.
//!
//! [`solve`] is the one-call form: a whole span, outputs at given times, no events.
//!
//! Written here rather than taken from a crate: the solvers on crates.io either have no event
//! location (`ode_solvers`) or bring a generic framework whose size would land in every lab
//! page module that draws a nonlinear figure (`differential-equations`), and none promises to
//! return typed errors instead of panicking on a student's model; the method itself is the
//! published one (Dormand & Prince 1980, with Shampine's dense output as in Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, and scipy's `RK45`), checked against scipy's `solve_ivp`.

mod dopri5;
mod rk4;

pub use dopri5::{Dopri5, Dopri5Options};
pub use rk4::Rk4;

use thiserror::Error;

/// The right-hand side `ẋ = f(t, x)`. Closures `FnMut(f64, &[f64], &mut [f64])` are one.
pub trait Rhs {
    /// Writes `f(t, x)` into `dx` (same length as `x`).
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
}

impl<F: FnMut(f64, &[f64], &mut [f64])> Rhs for F {
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self(t, x, dx);
    }
}

/// Which zero crossings of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossing {
    /// From negative to zero or positive.
    Rising,
    /// From positive to zero or negative.
    Falling,
    /// Either.
    Either,
}

/// Event functions `g_i(t, x)`; an advance ends where one crosses zero.
pub trait Events {
    /// How many functions.
    fn count(&self) -> usize;
    /// Writes every `g_i(t, x)` into `g` (length [`Events::count`]).
    fn eval(&mut self, t: f64, x: &[f64], g: &mut [f64]);
    /// Which crossings of `g_i` count (default: either way).
    fn crossing(&self, _i: usize) -> Crossing {
        Crossing::Either
    }
}

/// No events.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoEvents;

impl Events for NoEvents {
    fn count(&self) -> usize {
        0
    }
    fn eval(&mut self, _t: f64, _x: &[f64], _g: &mut [f64]) {}
}

/// Where an advance stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reached {
    /// The requested time.
    Time,
    /// A zero crossing of event `index` at time `t` (the state is there, just past the
    /// crossing, so the function has its new sign).
    Event {
        /// Which event function.
        index: usize,
        /// When, s.
        t: f64,
    },
}

/// Work done, for benchmarks and for checking that events cost what they should.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Evaluations of the right-hand side.
    pub evals: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error too large).
    pub rejected: usize,
}

/// Why an integration could not go on.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum OdeError {
    /// A setting or an initial value that is not a finite number (or not positive).
    #[error("{what} must be a finite{} number, not {value}", if *positive { " positive" } else { "" })]
    BadArgument {
        /// Which setting.
        what: &'static str,
        /// Its value, as text.
        value: String,
        /// Whether it must also be positive.
        positive: bool,
    },
    /// Times asked for that go backwards.
    #[error("the times must increase: {t} s comes after {previous} s")]
    TimeBackwards {
        /// The time asked for.
        t: f64,
        /// The time already reached (or the one before it in a list).
        previous: f64,
    },
    /// The model returned NaN or infinity.
    #[error(
        "the model's derivative is not a finite number at t = {t} s (state {index}): check it for a division by zero, or a state that grows without bound"
    )]
    NonFiniteDerivative {
        /// When.
        t: f64,
        /// Which state.
        index: usize,
    },
    /// The step size became too small for the tolerances: the solution is probably singular
    /// (it escapes to infinity) or the model is stiff.
    #[error(
        "the step size fell to {h:e} s at t = {t} s: the solution may blow up there, or the model may be too stiff for this solver (loosen the tolerances or check the model)"
    )]
    StepTooSmall {
        /// When.
        t: f64,
        /// The step size, s.
        h: f64,
    },
    /// The work limit was reached.
    #[error(
        "the integration needed more than {max_steps} steps and was stopped at t = {t} s: shorten the time span or loosen the tolerances"
    )]
    TooManySteps {
        /// When it stopped.
        t: f64,
        /// The limit.
        max_steps: usize,
    },
    /// A state of the wrong length.
    #[error("the state has {got} values, but the model has {want}")]
    WrongLength {
        /// Given.
        got: usize,
        /// Expected.
        want: usize,
    },
}

/// Result with [`OdeError`].
pub type Result<T> = std::result::Result<T, OdeError>;

/// An integrator that advances a state in time.
pub trait Integrator {
    /// The time reached, s.
    fn t(&self) -> f64;
    /// The state at [`Integrator::t`].
    fn x(&self) -> &[f64];
    /// Work so far.
    fn stats(&self) -> Stats;
    /// Continues from a new state at the current time (after a discontinuity: a mode change,
    /// an impulse). Derivatives and the step history computed for the old state are dropped.
    ///
    /// # Errors
    /// A state of another length, or with a non-finite value.
    fn restart(&mut self, x: &[f64]) -> Result<()>;
    /// Integrates to `t_end`, landing exactly on it, unless an event crosses zero first. Each
    /// time of `outputs` (increasing, within the span covered) is passed to `out` with the
    /// state there; times at or before the current time are skipped, and times after where
    /// the advance stopped are left for the next call. Returns where it stopped.
    ///
    /// # Errors
    /// [`OdeError`]: a time before the current one, a non-finite derivative, a step size
    /// too small for the tolerances, or the work limit.
    fn advance_to(
        &mut self,
        f: &mut dyn Rhs,
        t_end: f64,
        events: &mut dyn Events,
        outputs: &[f64],
        out: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<Reached>;
}

/// A whole solution at given times.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The output times, s.
    pub t: Vec<f64>,
    /// The state at each output time.
    pub x: Vec<Vec<f64>>,
    /// Work done.
    pub stats: Stats,
}

/// Which integrator [`solve`] uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4).
    Dopri5(Dopri5Options),
    /// Classical RK4 with a fixed step, s.
    Rk4 {
        /// The step, s.
        h: f64,
    },
}

/// Integrates `f` from `x0` at `t_eval[0]` to the last time of `t_eval`, and returns the state
/// at every time of `t_eval` (which must increase).
///
/// ```
/// use sim_core::ode::{Dopri5Options, Method, solve};
/// // ẋ = −x from 1: e^(−t).
/// let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = -x[0];
/// let t: Vec<f64> = (0..=10).map(|k| k as f64 * 0.1).collect();
/// let s = solve(&mut f, &[1.0], &t, Method::Dopri5(Dopri5Options::default())).unwrap();
/// assert!((s.x[10][0] - (-1.0f64).exp()).abs() < 1e-6);
/// ```
///
/// # Errors
/// What the integrator refuses, an empty `t_eval`, and times that do not increase.
pub fn solve(f: &mut dyn Rhs, x0: &[f64], t_eval: &[f64], method: Method) -> Result<Solution> {
    let (Some(&t0), Some(&t1)) = (t_eval.first(), t_eval.last()) else {
        return Err(OdeError::BadArgument {
            what: "the list of output times",
            value: "empty".into(),
            positive: false,
        });
    };
    if let Some(w) = t_eval.windows(2).find(|w| matches!(w, [a, b] if b <= a)) {
        let (a, b) = (w.first().copied().unwrap_or(0.0), w.get(1).copied().unwrap_or(0.0));
        return Err(OdeError::TimeBackwards { t: b, previous: a });
    }
    let mut it: Box<dyn Integrator> = match method {
        Method::Dopri5(o) => Box::new(Dopri5::new(t0, x0, o)?),
        Method::Rk4 { h } => Box::new(Rk4::new(t0, x0, h)?),
    };
    let mut t = vec![t0];
    let mut x = vec![x0.to_vec()];
    let rest = t_eval.get(1..).unwrap_or(&[]);
    it.advance_to(f, t1, &mut NoEvents, rest, &mut |tk, xk| {
        t.push(tk);
        x.push(xk.to_vec());
    })?;
    Ok(Solution { t, x, stats: it.stats() })
}

/// Checks a state: length `n` (when given) and finite values.
fn check_state(x: &[f64], n: Option<usize>) -> Result<()> {
    if let Some(want) = n
        && x.len() != want
    {
        return Err(OdeError::WrongLength { got: x.len(), want });
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(OdeError::BadArgument {
            what: "every initial value",
            value: crate::fmt::num(*v),
            positive: false,
        });
    }
    Ok(())
}

/// Evaluates `f` and checks the result.
fn eval(f: &mut dyn Rhs, t: f64, x: &[f64], dx: &mut [f64], stats: &mut Stats) -> Result<()> {
    f.eval(t, x, dx);
    stats.evals += 1;
    match dx.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(OdeError::NonFiniteDerivative { t, index }),
        None => Ok(()),
    }
}

/// What both integrators keep for events and outputs between steps: the event functions'
/// values at the current point and scratch space.
#[derive(Debug, Clone, Default)]
struct Tracker {
    /// The event values at the current point, when `have_g`.
    g0: Vec<f64>,
    g1: Vec<f64>,
    g_buf: Vec<f64>,
    x_buf: Vec<f64>,
    have_g: bool,
}

/// What an accepted step ended in.
enum StepEnd {
    /// No event: the step's end is the new point.
    Through,
    /// Event `index` at `t_stop`; `x` is the state there.
    Event { index: usize, t_stop: f64, x: Vec<f64> },
}

impl Tracker {
    fn new(n: usize) -> Tracker {
        Tracker { x_buf: vec![0.0; n], ..Tracker::default() }
    }

    /// Before an advance from `(t, x)` to `t_end`: checks `t_end`, computes the event values
    /// at the current point if not known, and returns the first output still to come.
    fn start(
        &mut self,
        events: &mut dyn Events,
        (t, x): (f64, &[f64]),
        t_end: f64,
        outputs: &[f64],
    ) -> Result<usize> {
        if !t_end.is_finite() {
            return Err(OdeError::BadArgument {
                what: "the end time",
                value: crate::fmt::num(t_end),
                positive: false,
            });
        }
        if t_end < t {
            return Err(OdeError::TimeBackwards { t: t_end, previous: t });
        }
        let ne = events.count();
        if ne > 0 && !self.have_g {
            self.g0.resize(ne, 0.0);
            events.eval(t, x, &mut self.g0);
            self.have_g = true;
        }
        self.g1.resize(ne, 0.0);
        self.g_buf.resize(ne, 0.0);
        Ok(outputs.partition_point(|&to| to <= t))
    }

    /// After an accepted step from `t` to `t_new` (size `h`, end state `x_new`, the state
    /// inside it given by `at(θ)`): locates the first event, passes the outputs up to where
    /// the step stops to `out` (advancing `next_out`), and says where it stopped.
    #[allow(clippy::too_many_arguments)]
    fn finish_step(
        &mut self,
        events: &mut dyn Events,
        (t, t_new, h): (f64, f64, f64),
        x_new: &[f64],
        at: &mut dyn FnMut(f64, &mut [f64]),
        outputs: &[f64],
        next_out: &mut usize,
        out: &mut dyn FnMut(f64, &[f64]),
    ) -> StepEnd {
        let mut stop = None;
        if events.count() > 0 {
            events.eval(t_new, x_new, &mut self.g1);
            stop = locate(
                events,
                &self.g0,
                &self.g1,
                (t, t_new),
                at,
                &mut self.x_buf,
                &mut self.g_buf,
            );
        }
        let t_stop = stop.map_or(t_new, |(_, th)| t + th * h);
        while let Some(&to) = outputs.get(*next_out) {
            if to > t_stop {
                break;
            }
            at((to - t) / h, &mut self.x_buf);
            out(to, &self.x_buf);
            *next_out += 1;
        }
        match stop {
            Some((index, th)) => {
                let mut x = vec![0.0; x_new.len()];
                at(th, &mut x);
                events.eval(t_stop, &x, &mut self.g0);
                self.have_g = true;
                StepEnd::Event { index, t_stop, x }
            }
            None => {
                std::mem::swap(&mut self.g0, &mut self.g1);
                StepEnd::Through
            }
        }
    }
}

/// Where inside a step the event functions are sampled, besides its ends: a function that
/// leaves zero and comes back within one step (a ball thrown up from the ground, whose flight
/// the integrator covers in one step because it is a parabola) is caught this way. Crossings
/// closer together than a quarter of a step can still be missed; `h_max` bounds the step.
const EVENT_SAMPLES: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// The first event to cross zero inside a step from `t0` (values `g0`) to `t1` (values `g1`),
/// located on `at(θ)`, the state at `t0 + θ (t1 − t0)`: `(index, θ)` with θ the right end of a
/// bracket narrower than machine precision in t, so that `g` has its new sign there.
fn locate(
    events: &mut dyn Events,
    g0: &[f64],
    g1: &[f64],
    (t0, t1): (f64, f64),
    at: &mut dyn FnMut(f64, &mut [f64]),
    x_buf: &mut [f64],
    g_buf: &mut [f64],
) -> Option<(usize, f64)> {
    let ne = g0.len();
    let h = t1 - t0;
    // The functions at the sample points of the step.
    let mut table: Vec<Vec<f64>> = Vec::with_capacity(EVENT_SAMPLES.len());
    for &th in &EVENT_SAMPLES {
        if th == 0.0 {
            table.push(g0.to_vec());
        } else if th == 1.0 {
            table.push(g1.to_vec());
        } else {
            at(th, x_buf);
            events.eval(t0 + th * h, x_buf, g_buf);
            table.push(g_buf.to_vec());
        }
    }
    let crosses = |c: Crossing, a: f64, b: f64| match c {
        Crossing::Rising => a < 0.0 && b >= 0.0,
        Crossing::Falling => a > 0.0 && b <= 0.0,
        Crossing::Either => (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0),
    };
    let tol = 4.0 * f64::EPSILON * t0.abs().max(t1.abs()).max(1.0) / h.abs().max(f64::MIN_POSITIVE);
    let mut best: Option<(usize, f64)> = None;
    for i in 0..ne {
        let c = events.crossing(i);
        let value = |m: usize| table.get(m).and_then(|r| r.get(i)).copied().unwrap_or(0.0);
        let Some(m) = (0..EVENT_SAMPLES.len() - 1).find(|&m| crosses(c, value(m), value(m + 1)))
        else {
            continue;
        };
        let (Some(&lo0), Some(&hi0)) = (EVENT_SAMPLES.get(m), EVENT_SAMPLES.get(m + 1)) else {
            continue;
        };
        if best.is_some_and(|(_, b)| b <= lo0) {
            continue;
        }
        let ga = value(m);
        // Illinois false position on [lo, hi], g(lo) of the old sign.
        let (mut lo, mut hi, mut f_lo, mut f_hi) = (lo0, hi0, ga, value(m + 1));
        let mut side = 0i8;
        for _ in 0..200 {
            if hi - lo <= tol {
                break;
            }
            let mut th = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
            if !(th > lo && th < hi) {
                th = 0.5 * (lo + hi);
            }
            at(th, x_buf);
            events.eval(t0 + th * h, x_buf, g_buf);
            let g = g_buf.get(i).copied().unwrap_or(0.0);
            if (g < 0.0) == (ga < 0.0) && g != 0.0 {
                lo = th;
                f_lo = g;
                if side == -1 {
                    f_hi *= 0.5;
                }
                side = -1;
            } else {
                hi = th;
                f_hi = g;
                if side == 1 {
                    f_lo *= 0.5;
                }
                side = 1;
            }
        }
        if best.is_none_or(|(_, b)| hi < b) {
            best = Some((i, hi));
        }
    }
    best
}
