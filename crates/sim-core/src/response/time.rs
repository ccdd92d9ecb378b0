//! Exact time responses through the matrix exponential. No Euler, no ODE stepping: the sampled
//! response equals the continuous one at every sample time (up to rounding), whatever the
//! stiffness, because each step applies `e^{A·dt}` exactly.

use nalgebra::DVector;

use super::Warning;
use crate::analysis;
use crate::error::{Result, SimError};
use crate::lti::discrete::{Sampled, sample};
use crate::lti::{Domain, StateSpace, TransferFunction};

/// How the input behaves between samples in [`lsim`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hold {
    /// Piecewise linear between samples (first-order hold): scipy's and MATLAB's default.
    #[default]
    Foh,
    /// Piecewise constant (zero-order hold).
    Zoh,
}

/// Which time vector a response uses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum TimeSpec {
    /// Chosen from the model's poles (see [`auto_time`]).
    #[default]
    Auto,
    /// From 0 to `t_final`, with a step chosen from the poles.
    Final(f64),
    /// `0, dt, 2·dt, …` up to `t_final`: `round(t_final/dt) + 1` points.
    Uniform {
        /// Final time in s.
        t_final: f64,
        /// Step in s.
        dt: f64,
    },
}

/// A simulated response.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeResponse {
    /// Sample times in s.
    pub t: Vec<f64>,
    /// Output at each sample time.
    pub y: Vec<f64>,
    /// Things a student should know, e.g. that an unstable response was cut off.
    pub warnings: Vec<Warning>,
}

/// Largest number of samples a response may have (guards memory in the browser).
pub const MAX_SAMPLES: usize = 20_000_000;

/// A model sampled once for a fixed step: the cache behind repeated simulations (a figure that
/// re-simulates on every slider move with the same model keeps one of these).
#[derive(Debug, Clone)]
pub struct Simulator {
    n: usize,
    /// Row-major Ad.
    ad: Vec<f64>,
    bd0: Vec<f64>,
    bd1: Vec<f64>,
    c: Vec<f64>,
    d: f64,
    dt: f64,
}

impl Simulator {
    /// Samples `sys` with step `dt` and the given hold. Discrete models ignore `hold` and need
    /// `dt` equal to their sample time.
    pub fn new(sys: &StateSpace, dt: f64, hold: Hold) -> Result<Self> {
        check_dt(dt)?;
        let n = sys.order();
        let sampled = match sys.domain {
            Domain::Continuous => sample(sys, dt, hold == Hold::Foh)?,
            Domain::Discrete { ts } => {
                if (ts - dt).abs() > 1e-9 * ts {
                    return Err(SimError::InvalidArgument(format!(
                        "this discrete system has sample time {} s, so its input must be sampled every {} s, not every {} s",
                        crate::fmt::num(ts),
                        crate::fmt::num(ts),
                        crate::fmt::num(dt)
                    )));
                }
                Sampled { ad: sys.a.clone(), bd0: sys.b.clone(), bd1: DVector::zeros(n) }
            }
        };
        let ad = sampled.ad.transpose().as_slice().to_vec(); // row-major
        Ok(Simulator {
            n,
            ad,
            bd0: sampled.bd0.as_slice().to_vec(),
            bd1: sampled.bd1.as_slice().to_vec(),
            c: sys.c.iter().copied().collect(),
            d: sys.d,
            dt,
        })
    }

    /// The step this simulator was built for.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.n
    }

    /// Runs the recurrence over the input samples `u` from state `x0` (zeros when `None`),
    /// writing `y[k] = C·x[k] + D·u[k]` into `y` (resized to `u.len()`).
    pub fn run_into(&self, u: &[f64], x0: Option<&[f64]>, y: &mut Vec<f64>) -> Result<()> {
        y.resize(u.len(), 0.0);
        self.run_slice(u, x0, y)
    }

    /// As [`run_into`](Self::run_into), returning a new vector. (A fresh zeroed allocation comes
    /// from the allocator already zeroed, so the output is written once, not cleared first.)
    pub fn run(&self, u: &[f64], x0: Option<&[f64]>) -> Result<Vec<f64>> {
        let mut y = vec![0.0; u.len()];
        self.run_slice(u, x0, &mut y)?;
        Ok(y)
    }

    /// The recurrence into `y`, which must be as long as `u`.
    fn run_slice(&self, u: &[f64], x0: Option<&[f64]>, y: &mut [f64]) -> Result<()> {
        let mut x = vec![0.0; self.n];
        if let Some(x0) = x0 {
            if x0.len() != self.n {
                return Err(SimError::InvalidArgument(format!(
                    "the initial state has {} entries but the model has {} states",
                    x0.len(),
                    self.n
                )));
            }
            x.copy_from_slice(x0);
        }
        match self.n {
            0 => y.iter_mut().zip(u).for_each(|(yk, &v)| *yk = self.d * v),
            1 => self.run_fixed::<1>(u, &x, y),
            2 => self.run_fixed::<2>(u, &x, y),
            3 => self.run_fixed::<3>(u, &x, y),
            4 => self.run_fixed::<4>(u, &x, y),
            _ => self.run_dyn(u, x, y),
        }
        Ok(())
    }

    /// The recurrence with the state in fixed-size arrays, so the compiler keeps it in
    /// registers and unrolls the small products: this is the hot loop of every figure.
    fn run_fixed<const N: usize>(&self, u: &[f64], x0: &[f64], y: &mut [f64]) {
        let mut ad = [[0.0; N]; N];
        for (row, src) in ad.iter_mut().zip(self.ad.chunks_exact(N)) {
            row.copy_from_slice(src);
        }
        let arr = |v: &[f64]| {
            let mut a = [0.0; N];
            a.iter_mut().zip(v).for_each(|(d, s)| *d = *s);
            a
        };
        let (b0, b1, c, mut x) = (arr(&self.bd0), arr(&self.bd1), arr(&self.c), arr(x0));
        let d = self.d;
        // Writing into a pre-sized slice (no push, so no possible reallocation call in the
        // loop) lets the compiler keep the state in registers across iterations.
        let Some((last_y, body_y)) = y.split_last_mut() else {
            return;
        };
        for (yk, (&uk, &un)) in body_y.iter_mut().zip(u.iter().zip(u.iter().skip(1))) {
            *yk = dot(&c, &x) + d * uk;
            let mut xn = [0.0; N];
            for ((xi, row), (p, q)) in xn.iter_mut().zip(ad.iter()).zip(b0.iter().zip(b1.iter())) {
                // The input terms do not depend on the state, so they are summed first and the
                // state products join last: the loop-carried chain is one product and adds.
                *xi = (p * uk + q * un) + dot(row, &x);
            }
            x = xn;
        }
        *last_y = dot(&c, &x) + d * u.last().copied().unwrap_or(0.0);
    }

    fn run_dyn(&self, u: &[f64], mut x: Vec<f64>, y: &mut [f64]) {
        let n = self.n;
        let mut xn = vec![0.0; n];
        let Some((last_y, body_y)) = y.split_last_mut() else {
            return;
        };
        for (yk, (&uk, &un)) in body_y.iter_mut().zip(u.iter().zip(u.iter().skip(1))) {
            *yk = dot(&self.c, &x) + self.d * uk;
            for ((xi, row), (p, q)) in
                xn.iter_mut().zip(self.ad.chunks_exact(n)).zip(self.bd0.iter().zip(&self.bd1))
            {
                *xi = (p * uk + q * un) + dot(row, &x);
            }
            std::mem::swap(&mut x, &mut xn);
        }
        *last_y = dot(&self.c, &x) + self.d * u.last().copied().unwrap_or(0.0);
    }
}

/// `a·b`. Starting from the first product instead of `0.0` keeps one addition off the
/// recurrence's critical path (`0.0 + x` cannot be folded away in IEEE arithmetic).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).reduce(|x, y| x + y).unwrap_or(0.0)
}

fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidArgument(format!(
            "the time step must be a positive number of seconds, not {}",
            crate::fmt::num(dt)
        )))
    }
}

/// Builds `0, dt, …` for a spec, with warnings for automatic choices that had to be bounded.
fn grid(g: &TransferFunction, spec: &TimeSpec) -> Result<(Vec<f64>, Vec<Warning>)> {
    let (t_final, dt, warnings) = match *spec {
        TimeSpec::Uniform { t_final, dt } => {
            check_dt(dt)?;
            if let Some(ts) = g.domain().ts()
                && (ts - dt).abs() > 1e-9 * ts
            {
                return Err(SimError::InvalidArgument(format!(
                    "this discrete system has sample time {} s; use dt = {}",
                    crate::fmt::num(ts),
                    crate::fmt::num(ts)
                )));
            }
            (t_final, dt, Vec::new())
        }
        TimeSpec::Final(t_final) => {
            let (_, dt, w) = auto_time(g)?;
            let dt = match g.domain() {
                Domain::Discrete { ts } => ts,
                // A whole number of steps, so that the last sample is exactly t_final.
                Domain::Continuous => {
                    let steps = (t_final / dt).ceil().clamp(100.0, 100_000.0);
                    if steps.is_finite() && t_final > 0.0 { t_final / steps } else { dt }
                }
            };
            (t_final, dt, w)
        }
        TimeSpec::Auto => auto_time(g)?,
    };
    let mut warnings = warnings;
    if !(t_final.is_finite() && t_final >= 0.0) {
        return Err(SimError::InvalidArgument(format!(
            "the final time must be a non-negative number of seconds, not {}",
            crate::fmt::num(t_final)
        )));
    }
    // Whole steps up to t_final, never beyond it (as MATLAB's 0:dt:T); a final time that is
    // not a whole number of steps (within rounding of the decimal input) is said so.
    let ratio = t_final / dt;
    let steps = (ratio * (1.0 + 1e-9)).floor();
    let samples = steps + 1.0;
    if samples > MAX_SAMPLES as f64 {
        return Err(SimError::InvalidArgument(format!(
            "{} s in steps of {} s is {} samples, more than the limit of {MAX_SAMPLES}; use a larger time step or a shorter final time",
            crate::fmt::num(t_final),
            crate::fmt::num(dt),
            if samples < 1e15 {
                format!("{samples:.0}")
            } else if samples.is_finite() {
                crate::fmt::num(samples)
            } else {
                "far too many".into()
            }
        )));
    }
    if (ratio - steps).abs() > 1e-9 * ratio.max(1.0) {
        warnings.push(Warning::NotWholeSteps {
            t_final_s: t_final,
            dt_s: dt,
            ends_at_s: steps * dt,
        });
    }
    let n = steps as usize + 1;
    Ok(((0..n).map(|k| k as f64 * dt).collect(), warnings))
}

/// The automatic time vector for a unit step with the default 2 % settling band; see
/// [`auto_window`]. Returns `(t_final, dt, warnings)`.
pub fn auto_time(g: &TransferFunction) -> Result<(f64, f64, Vec<Warning>)> {
    auto_window(g, 0.02)
}

/// Longest automatic window, s: a day. (An automatic window of 3·10¹⁵ s is a known bug
/// elsewhere.)
pub const AUTO_T_MAX: f64 = 86_400.0;

/// The automatic time vector: long enough that the step response of a stable model has entered
/// and stays within the settling `band` (a fraction of the final value, 0.02 = 2 %) by at most
/// 70 % of the window, with a step that resolves the fastest mode where the sample budget
/// allows (500 to 5000 samples). Returns `(t_final, dt, warnings)`.
///
/// The window starts from the slowest decay rate, lengthened for poles clustered near it
/// (`1/(s+1)^3` settles at 7.5 s, later than the 3.9 s of `1/(s+1)`), and is then checked on
/// the response itself and doubled until the response has settled; stiff models (a fast
/// electrical pole next to a slow mechanical one) are covered to their slow pole. Unstable and
/// marginally stable models get a bounded window and a warning, as does any window that the
/// [`AUTO_T_MAX`] cap shortens.
pub fn auto_window(g: &TransferFunction, band: f64) -> Result<(f64, f64, Vec<Warning>)> {
    const POINTS_MIN: f64 = 500.0;
    const POINTS_MAX: f64 = 5000.0;
    let mut warnings = Vec::new();
    let domain = g.domain();
    let ts = domain.ts();
    let pole_set = g.pole_roots()?;
    let regions = analysis::regions(&pole_set, domain);
    let stability = analysis::stability_of(&pole_set, domain);
    let at_origin = analysis::at_origin(&pole_set, domain);
    let poles = pole_set.roots;
    // Poles as continuous-time rates (discrete poles mapped through ln(z)/Ts; a pole at z = 0
    // is a one-sample delay with no dynamics of its own).
    let rate = |p: &num_complex::Complex64| match ts {
        Some(ts) => p.ln() / ts,
        None => *p,
    };
    let mut slow = f64::INFINITY; // slowest decay rate of the modes inside the region
    let mut fast: f64 = 0.0; // fastest dynamics (rad/s)
    let mut grow: f64 = 0.0; // fastest growth rate
    let mut osc_marginal: f64 = 0.0; // slowest undamped oscillation
    let mut integrator = false;
    let mut inside_rates: Vec<f64> = Vec::new();
    for ((p, region), &origin) in poles.iter().zip(&regions).zip(&at_origin) {
        if ts.is_some() && p.norm() == 0.0 {
            continue;
        }
        let r = rate(p);
        fast = fast.max(r.norm());
        match region {
            analysis::Region::Inside => {
                slow = slow.min(-r.re);
                inside_rates.push(-r.re);
            }
            analysis::Region::Outside => grow = grow.max(r.re),
            analysis::Region::Boundary => {
                if origin {
                    integrator = true;
                } else {
                    let w = r.im.abs();
                    osc_marginal = if osc_marginal == 0.0 { w } else { osc_marginal.min(w) };
                }
            }
        }
    }
    let mut t_final = if slow.is_finite() && slow > 0.0 {
        // Poles whose decay is within 1.5× of the slowest behave like a repeated pole: each one
        // adds a factor t to the slowest envelope.
        let cluster = inside_rates.iter().filter(|&&r| r <= 1.5 * slow).count().max(1);
        (7.0 + 2.5 * (cluster - 1) as f64) / slow
    } else {
        10.0
    };
    if osc_marginal > 0.0 {
        t_final = t_final.max(10.0 * 2.0 * std::f64::consts::PI / osc_marginal);
        warnings.push(Warning::Marginal);
    }
    if integrator {
        warnings.push(Warning::Integrator);
    }
    if grow > 0.0 {
        // Enough to see the growth clearly (about e^6 ≈ 400×), never astronomically long.
        t_final = t_final.min(6.0 / grow);
        warnings.push(Warning::Unstable { growth_rate: grow, shown_until_s: t_final });
    }
    if stability != analysis::Stability::Stable && fast > 0.0 {
        // No settling to wait for: never more than a million of the fastest time constants.
        t_final = t_final.min(1e6 / fast);
    }
    let wanted = t_final;
    t_final = t_final.clamp(1e-9, AUTO_T_MAX);
    if stability == analysis::Stability::Stable && wanted <= AUTO_T_MAX {
        t_final = settled_window(g, t_final, band, &mut warnings);
    } else if wanted > AUTO_T_MAX {
        warnings.push(cap_warning(wanted));
    }
    let dt = match ts {
        Some(ts) => {
            let n = (t_final / ts).ceil().clamp(10.0, 100_000.0);
            if t_final / ts > 100_000.0 {
                warnings.push(Warning::SamplesCapped { samples: 100_000, shown_s: n * ts });
            }
            t_final = n * ts;
            ts
        }
        None => {
            let want = if fast > 0.0 { t_final * fast / 0.5 } else { POINTS_MIN };
            let points = want.clamp(POINTS_MIN, POINTS_MAX).round();
            t_final / points
        }
    };
    Ok((t_final, dt, warnings))
}

fn cap_warning(wanted: f64) -> Warning {
    Warning::WindowCapped { needed_s: wanted, limit_s: AUTO_T_MAX }
}

/// Lengthens `t` (doubling, up to [`AUTO_T_MAX`]) until the step response of the stable model
/// `g` has stayed within `band` of its final value from at most 70 % of the window on.
fn settled_window(g: &TransferFunction, t: f64, band: f64, warnings: &mut Vec<Warning>) -> f64 {
    const CHECK_POINTS: f64 = 4000.0;
    let Ok(y_final) = analysis::dcgain(g) else { return t };
    if !y_final.is_finite() || g.require_proper("step response").is_err() {
        return t;
    }
    let mut t = t;
    // Each round lengthens the window at least 1.25-fold; twelve rounds cover any model whose
    // slowest pole set the first guess (one or two rounds are the rule).
    for _ in 0..12 {
        let dt = match g.domain().ts() {
            Some(ts) => ts,
            None => t / CHECK_POINTS,
        };
        if t / dt > 200_000.0 {
            return t;
        }
        let Ok(r) = step(g, &TimeSpec::Uniform { t_final: t, dt }) else { return t };
        // The band is relative to the final value, or to the largest excursion when the final
        // value is 0 (a model with a zero at s = 0).
        let scale = if y_final != 0.0 {
            y_final.abs()
        } else {
            r.y.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
        };
        if scale == 0.0 || !scale.is_finite() {
            return t;
        }
        let last_out = r.y.iter().rposition(|v| (v - y_final).abs() > band * scale);
        let settled_at = match last_out {
            None => 0.0,
            Some(k) => r.t.get(k + 1).copied().unwrap_or(f64::INFINITY),
        };
        if settled_at <= 0.7 * t {
            return t;
        }
        let next = if settled_at.is_finite() { (settled_at / 0.7).max(1.25 * t) } else { 2.0 * t };
        if next > AUTO_T_MAX {
            if t < AUTO_T_MAX {
                warnings.push(cap_warning(next));
            }
            return AUTO_T_MAX;
        }
        t = next;
    }
    t
}

fn realise(g: &TransferFunction, response: &'static str) -> Result<StateSpace> {
    g.require_proper(response)?;
    Ok(g.to_ss()?.balanced())
}

/// The unit step response from rest.
pub fn step(g: &TransferFunction, spec: &TimeSpec) -> Result<TimeResponse> {
    let sys = realise(g, "step response")?;
    let (t, warnings) = grid(g, spec)?;
    let dt = dt_of(&t, g);
    let u = vec![1.0; t.len()];
    let y = Simulator::new(&sys, dt, Hold::Zoh)?.run(&u, None)?;
    Ok(TimeResponse { t, y, warnings })
}

/// The impulse response from rest. Continuous time: `y(t) = C·e^{At}·B` (the `D·δ(t)` term is
/// left out, as in MATLAB and python-control). Discrete time: the response to a unit-area pulse
/// (`u[0] = 1/Ts`), as python-control defines it.
pub fn impulse(g: &TransferFunction, spec: &TimeSpec) -> Result<TimeResponse> {
    let sys = realise(g, "impulse response")?;
    let (t, warnings) = grid(g, spec)?;
    let dt = dt_of(&t, g);
    let sim = Simulator::new(&sys, dt, Hold::Zoh)?;
    let y = match g.domain() {
        Domain::Continuous => {
            // x(0⁺) = B, then free decay; the output is C·x.
            let x0: Vec<f64> = sys.b.iter().copied().collect();
            sim.run(&vec![0.0; t.len()], Some(&x0))?
        }
        Domain::Discrete { ts } => {
            let mut u = vec![0.0; t.len()];
            if let Some(first) = u.first_mut() {
                *first = 1.0 / ts;
            }
            sim.run(&u, None)?
        }
    };
    Ok(TimeResponse { t, y, warnings })
}

/// The free response from the initial state `x0` of the model's controllable canonical
/// realisation (the same realisation `scipy.signal.tf2ss` builds).
pub fn initial(g: &TransferFunction, x0: &[f64], spec: &TimeSpec) -> Result<TimeResponse> {
    g.require_proper("initial-condition response")?;
    let sys = g.to_ss()?;
    let (t, warnings) = grid(g, spec)?;
    let dt = dt_of(&t, g);
    let y = Simulator::new(&sys, dt, Hold::Zoh)?.run(&vec![0.0; t.len()], Some(x0))?;
    Ok(TimeResponse { t, y, warnings })
}

fn dt_of(t: &[f64], g: &TransferFunction) -> f64 {
    match (t.get(1), g.domain().ts()) {
        (Some(&t1), _) => t1,
        (None, Some(ts)) => ts,
        (None, None) => 1.0,
    }
}

/// The response to an arbitrary input `u` sampled at evenly spaced times `t` (the first time
/// may be non-zero; the model starts at rest there).
pub fn lsim(g: &TransferFunction, t: &[f64], u: &[f64], hold: Hold) -> Result<TimeResponse> {
    lsim_owned(g, t.to_vec(), u, hold)
}

/// As [`lsim`], taking ownership of the time vector, which becomes the response's `t`: for a
/// caller that already owns it (the CLI reading a file), this saves copying it.
pub fn lsim_owned(
    g: &TransferFunction,
    t: Vec<f64>,
    u: &[f64],
    hold: Hold,
) -> Result<TimeResponse> {
    let t_ref: &[f64] = &t;
    let sys = realise(g, "simulated response")?;
    if t.len() != u.len() {
        return Err(SimError::InvalidArgument(format!(
            "the time and input columns differ in length ({} and {})",
            t.len(),
            u.len()
        )));
    }
    if t.is_empty() {
        return Err(SimError::InvalidArgument("the input has no samples".into()));
    }
    // A plain all-finite scan first (it vectorises); the position only when it fails.
    for (col, data) in [("t", t_ref), ("u", u)] {
        if !data.iter().all(|v| v.is_finite())
            && let Some((row, v)) = data.iter().enumerate().find(|(_, v)| !v.is_finite())
        {
            return Err(SimError::NonFinite {
                what: format!("{col} in data row {}", row + 1),
                value: crate::fmt::num(*v),
            });
        }
    }
    let dt = uniform_step(t_ref)?;
    let dt = match (dt, g.domain().ts()) {
        (Some(dt), _) => dt,
        (None, Some(ts)) => ts,
        (None, None) => 1.0,
    };
    let y = Simulator::new(&sys, dt, hold)
        .map_err(|e| e.in_context(crate::error::StepContext::InputSampling))?
        .run(u, None)?;
    Ok(TimeResponse { t, y, warnings: Vec::new() })
}

/// The step of an evenly spaced time vector (`None` for a single sample).
pub(crate) fn uniform_step(t: &[f64]) -> Result<Option<f64>> {
    let (Some(&t0), Some(&t1)) = (t.first(), t.get(1)) else {
        return Ok(None);
    };
    let n = t.len() - 1;
    let tn = t.last().copied().unwrap_or(t0);
    let dt = (tn - t0) / n as f64;
    if dt.is_nan() || dt <= 0.0 {
        return Err(SimError::InvalidArgument(
            "the time column must increase from row to row".into(),
        ));
    }
    // Each step must match the first one; the mean step (more precise for printed decimals)
    // is what the simulation uses.
    let first = t1 - t0;
    let tol = 1e-6 * first.abs() + 4.0 * f64::EPSILON * tn.abs().max(t0.abs());
    for (k, pair) in t.windows(2).enumerate() {
        if let [a, b] = *pair
            && ((b - a) - first).abs() > tol
        {
            return Err(SimError::UnevenTime { row: k + 2, actual: b - a, expected: first });
        }
    }
    Ok(Some(dt))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::lti::tf;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn step_of_first_order_is_analytic() {
        // 1/(s+1): y = 1 - e^-t.
        let g = tf(&[1.0], &[1.0, 1.0]).unwrap();
        let r = step(&g, &TimeSpec::Uniform { t_final: 5.0, dt: 0.05 }).unwrap();
        assert_eq!(r.t.len(), 101);
        for (t, y) in r.t.iter().zip(&r.y) {
            assert!(close(*y, 1.0 - (-t).exp(), 1e-13), "t={t} y={y}");
        }
    }

    #[test]
    fn repeated_pole_and_integrators_are_analytic() {
        // 1/(s+1)^2: y = 1 - (1+t) e^-t; 1/s: y = t; 1/s^2: y = t^2/2.
        let g = tf(&[1.0], &[1.0, 2.0, 1.0]).unwrap();
        let r = step(&g, &TimeSpec::Uniform { t_final: 8.0, dt: 0.1 }).unwrap();
        for (t, y) in r.t.iter().zip(&r.y) {
            assert!(close(*y, 1.0 - (1.0 + t) * (-t).exp(), 1e-12));
        }
        let r =
            step(&tf(&[1.0], &[1.0, 0.0]).unwrap(), &TimeSpec::Uniform { t_final: 3.0, dt: 0.5 })
                .unwrap();
        for (t, y) in r.t.iter().zip(&r.y) {
            assert!(close(*y, *t, 1e-13));
        }
        let r = step(
            &tf(&[1.0], &[1.0, 0.0, 0.0]).unwrap(),
            &TimeSpec::Uniform { t_final: 3.0, dt: 0.5 },
        )
        .unwrap();
        for (t, y) in r.t.iter().zip(&r.y) {
            assert!(close(*y, t * t / 2.0, 1e-13));
        }
    }

    #[test]
    fn triple_pole_impulse_is_analytic() {
        // 1/(s+1)^3: impulse response t^2 e^-t / 2.
        let g = tf(&[1.0], &[1.0, 3.0, 3.0, 1.0]).unwrap();
        let r = impulse(&g, &TimeSpec::Uniform { t_final: 10.0, dt: 0.1 }).unwrap();
        for (t, y) in r.t.iter().zip(&r.y) {
            assert!((y - t * t * (-t).exp() / 2.0).abs() < 1e-13);
        }
    }

    #[test]
    fn stiff_plant_is_exact() {
        // Poles at -3e4 and -1e-2 (ratio 3e6): G = 300/((s+3e4)(s+1e-2)); the step response is
        // analytic: y = K(1 + (p2 e^{p1 t} - p1 e^{p2 t})/(p1 - p2)) with K = 300/(3e4·1e-2).
        let (a, b) = (3e4, 1e-2);
        let g = tf(&[300.0], &[1.0, a + b, a * b]).unwrap();
        let r = step(&g, &TimeSpec::Uniform { t_final: 500.0, dt: 0.5 }).unwrap();
        let k = 300.0 / (a * b);
        let (p1, p2) = (-a, -b);
        for (t, y) in r.t.iter().zip(&r.y) {
            let exact = k * (1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2));
            assert!(close(*y, exact, 1e-9), "t={t}: {y} vs {exact}");
        }
    }

    #[test]
    fn foh_is_exact_for_a_ramp() {
        // 1/(s+1) driven by u = t: y = t - 1 + e^-t (exact under first-order hold).
        let g = tf(&[1.0], &[1.0, 1.0]).unwrap();
        let t: Vec<f64> = (0..=40).map(|k| k as f64 * 0.25).collect();
        let r = lsim(&g, &t, &t, Hold::Foh).unwrap();
        for (t, y) in r.t.iter().zip(&r.y) {
            assert!(close(*y, t - 1.0 + (-t).exp(), 1e-12));
        }
    }

    #[test]
    fn uneven_time_is_reported_with_its_row() {
        let g = tf(&[1.0], &[1.0, 1.0]).unwrap();
        let err = lsim(&g, &[0.0, 0.1, 0.2, 0.35], &[1.0; 4], Hold::Foh).unwrap_err();
        assert!(matches!(err, SimError::UnevenTime { row: 4, .. }), "{err}");
    }

    #[test]
    fn improper_model_is_an_error() {
        let g = tf(&[1.0, 0.0, 0.0], &[1.0, 1.0]).unwrap();
        assert!(matches!(step(&g, &TimeSpec::Auto), Err(SimError::Improper { .. })));
    }

    #[test]
    fn auto_time_is_bounded_for_marginal_loops() {
        // python-control #384: the automatic window of a marginally stable loop ran to 3e15 s.
        let g = tf(&[1.0], &[1.0, 0.0, 1.0]).unwrap();
        let (t_final, _, w) = auto_time(&g).unwrap();
        assert!(t_final > 30.0 && t_final < 100.0, "{t_final}");
        assert!(!w.is_empty());
        let (t_final, _, w) = auto_time(&tf(&[1.0], &[1.0, -2.0]).unwrap()).unwrap();
        assert!(t_final <= 3.0 && !w.is_empty());
        let (t_final, _, _) = auto_time(&tf(&[1.0], &[0.5, 1.0]).unwrap()).unwrap();
        assert!(close(t_final, 3.5, 1e-12));
    }
}
