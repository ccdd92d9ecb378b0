//! `K/(τs + 1)`, optionally with a delay, fitted to measured frequency-response points: the
//! step of the lab that builds a frequency-response data set from the table (gain and phase per
//! frequency) and estimates a first-order transfer function from it.
//!
//! ## Conventions
//! - Frequencies `w_rad_s` in rad/s, positive; gains as plain ratios (output unit per input
//!   unit, rad/s per V on the bench), never dB; phases in degrees, negative for a lag. The
//!   points need not be sorted or evenly spaced.
//! - The measured response is modelled as
//!
//!   ```text
//!   H(jω) = F(jω) · K·e^(−jωθ) / (τ·jω + 1)
//!   ```
//!
//!   where `F` is a **known** factor ([`FrfFitOptions::known_factor`]) that is divided out of the
//!   data, not fitted: on the bench, the velocity filter `1/(0.05 s + 1)` through which every
//!   speed is measured. `θ ≥ 0` is a pure delay, fitted only when [`FrfFitOptions::fit_delay`]
//!   is set (otherwise it is 0).
//! - The fit minimises the sum of squared **relative** complex residuals
//!   `r_i = (M(jω_i) − G_i)/|G_i|`, with `G_i = H_i/F(jω_i)` the plant's point and `M` the model,
//!   so that a point at 30 rad/s with a gain of 0.5 weighs as much as one at 1 rad/s with a gain
//!   of 2.4: decades weigh alike, as on a Bode plot. A relative error of 1 % in gain and 0.6° in
//!   phase each make `|r| ≈ 0.01`.
//!
//! ## Method
//! 1. Start: Levy's linear least squares. Multiplying the model by its denominator gives
//!    `K − τ·jω·G_i = G_i`, linear in `(K, τ)`; each equation is divided by `|G_i|` (the same
//!    relative weighting) and the real and imaginary parts solved together. With a delay, the
//!    start alternates this with the delay that best explains the remaining phase.
//! 2. Levenberg–Marquardt on the complex residuals (real and imaginary parts stacked), with
//!    Marquardt's scaling by the diagonal of `JᵀJ` and `τ` kept positive, as for the step fit.
//! 3. Standard errors from the Jacobian at the optimum: `cov = s²·(JᵀJ)⁻¹`, with
//!    `s² = Σ|r_i|²/(2N − p)` (2N real residuals, p parameters). They assume independent errors
//!    of equal relative size at every point, which is what the relative weighting models.
//!    The cutoff `ω_c = 1/τ` gets `σ_τ/τ²` (first-order propagation).
//!
//! ```
//! use sim_core::Complex64;
//! use sim_core::ident::{FrfFitOptions, fit_first_order_frf};
//! use sim_core::lti::tf;
//! // Points of 2.42/(0.0705 s + 1) seen through the bench's velocity filter 1/(0.05 s + 1).
//! let filter = tf(&[1.0], &[0.05, 1.0]).unwrap();
//! let w = [1.0, 3.0, 6.0, 10.0, 14.0, 20.0, 30.0];
//! let h: Vec<Complex64> = w
//!     .iter()
//!     .map(|&w| {
//!         let s = Complex64::new(0.0, w);
//!         2.42 / (0.0705 * s + 1.0) / (0.05 * s + 1.0)
//!     })
//!     .collect();
//! let opts = FrfFitOptions { known_factor: Some(filter), ..Default::default() };
//! let fit = fit_first_order_frf(&w, &h, &opts).unwrap();
//! assert!((fit.k - 2.42).abs() < 1e-9 && (fit.tau_s - 0.0705).abs() < 1e-9);
//! assert!((fit.w_cutoff_rad_s - 1.0 / 0.0705).abs() < 1e-6);
//! ```

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use num_complex::Complex64;

use super::{FreqPoint, IdentError};
use crate::error::Result as SimResult;
use crate::lti::{TransferFunction, tf};

const MAX_ITERATIONS: usize = 200;
/// Alternations of Levy's fit and the delay estimate in the start.
const DELAY_START_ROUNDS: usize = 4;

/// Choices for [`fit_first_order_frf`].
#[derive(Debug, Clone, Default)]
pub struct FrfFitOptions {
    /// A factor of the measured response that is known and divided out before fitting (the
    /// bench's velocity filter `1/(0.05 s + 1)`). `None`: the points are the plant's own.
    pub known_factor: Option<TransferFunction>,
    /// Also fit a pure delay `e^(−jωθ)`. Off by default: `θ = 0`.
    pub fit_delay: bool,
}

/// Where the iteration started (Levy's linear fit; the delay from the remaining phase).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfGuess {
    /// Gain.
    pub k: f64,
    /// Time constant, s.
    pub tau_s: f64,
    /// Delay, s (0 when no delay is fitted).
    pub delay_s: f64,
}

/// A first-order model fitted to frequency-response points.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfFit {
    /// Gain `K`, output unit per input unit.
    pub k: f64,
    /// Time constant `τ`, s.
    pub tau_s: f64,
    /// Delay `θ`, s (0 when not fitted).
    pub delay_s: f64,
    /// Cutoff frequency `1/τ`, rad/s: where the plant's gain is 3 dB below `K`.
    pub w_cutoff_rad_s: f64,
    /// Standard error of `K` (`None` when the points do not determine it).
    pub k_std: Option<f64>,
    /// Standard error of `τ`, s.
    pub tau_std_s: Option<f64>,
    /// Standard error of `θ`, s (`None` when no delay is fitted).
    pub delay_std_s: Option<f64>,
    /// Standard error of the cutoff, rad/s.
    pub w_cutoff_std_rad_s: Option<f64>,
    /// Root-mean-square of the relative residuals `|r_i|` (0.01: the model misses the points by
    /// about 1 %).
    pub rms_relative: f64,
    /// The plant's points `G_i = H_i/F(jω_i)`, in the order given: what a Bode plot of the plant
    /// marks.
    pub plant_points: Vec<Complex64>,
    /// The relative residuals `r_i = (M(jω_i) − G_i)/|G_i|`, in the order given.
    pub residuals: Vec<Complex64>,
    /// Where the iteration started.
    pub guess: FrfGuess,
    /// Points used.
    pub points: usize,
    /// Levenberg–Marquardt iterations done.
    pub iterations: usize,
}

impl FrfFit {
    /// The fitted plant's response `K·e^(−jωθ)/(τ·jω + 1)` at `w_rad_s` (without the known
    /// factor: multiply by `F(jω)` to compare with the measured points).
    pub fn response(&self, w_rad_s: f64) -> Complex64 {
        model(self.k, self.tau_s, self.delay_s, w_rad_s)
    }

    /// `K/(τs + 1)`. A transfer function holds no delay: with [`FrfFit::delay_s`] > 0 this is
    /// the fit without it.
    ///
    /// # Errors
    /// Only if the fitted numbers are not finite, which a successful fit never returns.
    pub fn transfer_function(&self) -> SimResult<TransferFunction> {
        tf(&[self.k], &[self.tau_s, 1.0])
    }
}

/// Complex gains `gain·e^(j·phase)` from a table's gain (plain ratio) and phase (degrees)
/// columns, for [`fit_first_order_frf`].
///
/// # Errors
/// [`IdentError::LengthMismatch`], [`IdentError::NonFinite`], and [`IdentError::BadPoint`] for a
/// gain that is not positive (a gain in dB must be converted first: `10^(dB/20)`).
///
/// ```
/// use sim_core::ident::frd_points;
/// let h = frd_points(&[2.0], &[-90.0]).unwrap();
/// assert!(h[0].re.abs() < 1e-15 && (h[0].im + 2.0).abs() < 1e-15);
/// ```
pub fn frd_points(gain: &[f64], phase_deg: &[f64]) -> Result<Vec<Complex64>, IdentError> {
    if gain.len() != phase_deg.len() {
        return Err(IdentError::LengthMismatch { t: gain.len(), y: phase_deg.len() });
    }
    for (what, col) in [("gain", gain), ("phase", phase_deg)] {
        if let Some(index) = col.iter().position(|v| !v.is_finite()) {
            return Err(IdentError::NonFinite { what, index });
        }
    }
    gain.iter()
        .zip(phase_deg)
        .enumerate()
        .map(|(index, (&g, &p))| {
            if g > 0.0 {
                Ok(Complex64::from_polar(g, p.to_radians()))
            } else {
                Err(IdentError::BadPoint {
                    index,
                    reason: "has a gain that is not positive: give the gain as a plain ratio (output amplitude over input amplitude), not in dB",
                })
            }
        })
        .collect()
}

impl FreqPoint {
    /// The measured complex gain `gain·e^(j·phase)` of this table row.
    pub fn response(&self) -> Complex64 {
        Complex64::from_polar(self.gain, self.phase_deg.to_radians())
    }
}

fn model(k: f64, tau: f64, delay: f64, w: f64) -> Complex64 {
    let jw = Complex64::new(0.0, w);
    k * (-jw * delay).exp() / (tau * jw + 1.0)
}

/// The plant's points and their weights `1/|G_i|`, checked.
pub(super) fn plant_points(
    w: &[f64],
    h: &[Complex64],
    known: Option<&TransferFunction>,
) -> Result<Vec<Complex64>, IdentError> {
    if w.len() != h.len() {
        return Err(IdentError::LengthMismatch { t: w.len(), y: h.len() });
    }
    if let Some(index) = w.iter().position(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite { what: "frequency", index });
    }
    if let Some(index) = h.iter().position(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(IdentError::NonFinite { what: "frequency-response", index });
    }
    w.iter()
        .zip(h)
        .enumerate()
        .map(|(index, (&wk, &hk))| {
            if wk <= 0.0 {
                return Err(IdentError::BadPoint {
                    index,
                    reason: "has a frequency that is not positive: frequencies are in rad/s and above 0 (the DC gain is the fit's K)",
                });
            }
            if hk.norm() == 0.0 {
                return Err(IdentError::BadPoint {
                    index,
                    reason: "has a gain of 0: the output did not move, so the point cannot be fitted; measure it again or leave it out",
                });
            }
            let f = known.map_or(Complex64::new(1.0, 0.0), |f| f.freq_point(wk));
            let g = hk / f;
            if f.norm() == 0.0 || !(g.re.is_finite() && g.im.is_finite()) || g.norm() == 0.0 {
                return Err(IdentError::BadPoint {
                    index,
                    reason: "is where the known factor is 0 or infinite, so it cannot be divided out: check the factor",
                });
            }
            Ok(g)
        })
        .collect()
}

/// Levy's relative-weighted linear fit of `(K, τ)` to `G_i·e^(jω_iθ)`.
fn levy(w: &[f64], g: &[Complex64], delay: f64) -> Option<(f64, f64)> {
    let mut a = Matrix2::<f64>::zeros();
    let mut b = Vector2::<f64>::zeros();
    for (&wk, &gk) in w.iter().zip(g) {
        let gd = gk * Complex64::new(0.0, wk * delay).exp();
        let s = 1.0 / gk.norm();
        // K + τ·ω·Im G = Re G and −τ·ω·Re G = Im G, each divided by |G|.
        let rows = [
            (Vector2::new(s, s * wk * gd.im), s * gd.re),
            (Vector2::new(0.0, -s * wk * gd.re), s * gd.im),
        ];
        for (row, rhs) in rows {
            a += row * row.transpose();
            b += row * rhs;
        }
    }
    let x = a.lu().solve(&b)?;
    (x.x.is_finite() && x.y.is_finite()).then_some((x.x, x.y))
}

/// The delay that best explains the phase the model `(K, τ)` leaves: `arg(G_i/M_i) ≈ −ω_i·θ`.
fn delay_from_phase(w: &[f64], g: &[Complex64], k: f64, tau: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (&wk, &gk) in w.iter().zip(g) {
        let phi = (gk / model(k, tau, 0.0, wk)).arg();
        num -= wk * phi;
        den += wk * wk;
    }
    let d = num / den;
    if d.is_finite() { d.max(0.0) } else { 0.0 }
}

fn initial_guess(w: &[f64], g: &[Complex64], fit_delay: bool) -> Result<FrfGuess, IdentError> {
    let mut delay = 0.0;
    let mut kt = levy(w, g, 0.0);
    if fit_delay {
        for _ in 0..DELAY_START_ROUNDS {
            let Some((k, tau)) = kt.filter(|(_, tau)| *tau > 0.0) else { break };
            delay = delay_from_phase(w, g, k, tau);
            kt = levy(w, g, delay).or(kt);
        }
    }
    let (k, tau) = match kt {
        Some((k, tau)) if tau > 0.0 && k != 0.0 => (k, tau),
        // Levy's fit can return τ ≤ 0 for points that do not fall off with frequency: start
        // from the inverse of the geometric mean frequency and the lowest point's gain instead.
        _ => {
            let mean_log = w.iter().map(|v| v.ln()).sum::<f64>() / w.len().max(1) as f64;
            let tau = 1.0 / mean_log.exp();
            let (w0, g0) = w
                .iter()
                .zip(g)
                .min_by(|a, b| a.0.total_cmp(b.0))
                .map_or((1.0, Complex64::new(1.0, 0.0)), |(a, b)| (*a, *b));
            let k = g0.norm() * (1.0 + (w0 * tau).powi(2)).sqrt() * g0.re.signum();
            (k, tau)
        }
    };
    if !(k.is_finite() && tau.is_finite() && tau > 0.0) {
        return Err(IdentError::NotIdentifiable {
            what: "a first-order model",
            hint: "the points are degenerate; measure at several different frequencies",
        });
    }
    Ok(FrfGuess { k, tau_s: tau, delay_s: delay })
}

/// Residuals and Jacobian rows (real and imaginary parts) for `p = (K, τ, θ)`.
struct Problem<'a> {
    w: &'a [f64],
    g: &'a [Complex64],
    fit_delay: bool,
}

impl Problem<'_> {
    fn residuals(&self, p: &Vector3<f64>) -> impl Iterator<Item = Complex64> + '_ {
        let p = *p;
        self.w.iter().zip(self.g).map(move |(&wk, &gk)| (model(p.x, p.y, p.z, wk) - gk) / gk.norm())
    }

    fn cost(&self, p: &Vector3<f64>) -> f64 {
        self.residuals(p).map(|r| r.norm_sqr()).sum()
    }

    /// Cost, `JᵀJ` and `−Jᵀr` (the right-hand side of the Gauss–Newton step).
    fn normal_equations(&self, p: &Vector3<f64>) -> (f64, Matrix3<f64>, Vector3<f64>) {
        let (k, tau, delay) = (p.x, p.y, p.z);
        let mut cost = 0.0;
        let mut a = Matrix3::zeros();
        let mut rhs = Vector3::zeros();
        for (&wk, &gk) in self.w.iter().zip(self.g) {
            let s = 1.0 / gk.norm();
            let jw = Complex64::new(0.0, wk);
            let base = (-jw * delay).exp() / (tau * jw + 1.0);
            let m = k * base;
            let r = (m - gk) * s;
            let dk = base * s;
            let dtau = -m * jw / (tau * jw + 1.0) * s;
            let dtheta = if self.fit_delay { -jw * m * s } else { Complex64::new(0.0, 0.0) };
            cost += r.norm_sqr();
            for (row, res) in [
                (Vector3::new(dk.re, dtau.re, dtheta.re), r.re),
                (Vector3::new(dk.im, dtau.im, dtheta.im), r.im),
            ] {
                a += row * row.transpose();
                rhs -= row * res;
            }
        }
        (cost, a, rhs)
    }
}

/// Fits `K·e^(−jωθ)/(τs + 1)` to measured complex gains `h` at `w_rad_s`, after dividing out the
/// known factor (module doc for the model, the weighting and the method).
///
/// # Errors
/// [`IdentError`] for points that cannot be fitted: mismatched or non-finite columns, too few
/// points (2, or 3 with a delay), a frequency that is not positive, a zero gain, a known factor
/// that is 0 or infinite at a point, degenerate points, or an iteration that does not converge.
pub fn fit_first_order_frf(
    w_rad_s: &[f64],
    h: &[Complex64],
    opts: &FrfFitOptions,
) -> Result<FrfFit, IdentError> {
    let params: usize = if opts.fit_delay { 3 } else { 2 };
    // At least two more real residuals than parameters, so that the noise can be estimated.
    let need = (params + 2).div_ceil(2);
    if w_rad_s.len() < need || h.len() < need {
        return Err(IdentError::TooFewPoints { have: w_rad_s.len().min(h.len()), need });
    }
    let g = plant_points(w_rad_s, h, opts.known_factor.as_ref())?;
    let guess = initial_guess(w_rad_s, &g, opts.fit_delay)?;
    let problem = Problem { w: w_rad_s, g: &g, fit_delay: opts.fit_delay };
    let mut p = Vector3::new(guess.k, guess.tau_s, guess.delay_s);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    let (mut cost, mut a, mut rhs) = problem.normal_equations(&p);
    let fix_delay = |m: &mut Matrix3<f64>, r: &mut Vector3<f64>| {
        if !opts.fit_delay {
            m.set_row(2, &Vector3::new(0.0, 0.0, 1.0).transpose());
            m.set_column(2, &Vector3::new(0.0, 0.0, 1.0));
            r.z = 0.0;
        }
    };
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        if cost == 0.0 {
            converged = true;
            break;
        }
        let diag_max = a.diagonal().max().max(f64::MIN_POSITIVE);
        let mut accepted = None;
        while lambda <= 1e16 {
            let damping = a.diagonal().map(|d| lambda * d.max(1e-12 * diag_max));
            let mut m = a + Matrix3::from_diagonal(&damping);
            let mut r = rhs;
            fix_delay(&mut m, &mut r);
            let step = m.lu().solve(&r).filter(|d| d.iter().all(|v| v.is_finite()));
            if let Some(delta) = step {
                let candidate = p + delta;
                if candidate.y > 0.0 {
                    let c = problem.cost(&candidate);
                    if c.is_finite() && c < cost {
                        accepted = Some((candidate, delta, c));
                        break;
                    }
                }
            }
            lambda *= 10.0;
        }
        let Some((candidate, delta, new_cost)) = accepted else {
            // No step lowers the cost any more: the minimum is reached to working precision.
            converged = true;
            break;
        };
        lambda = (lambda / 10.0).max(1e-12);
        let small_step =
            delta.iter().zip(candidate.iter()).all(|(d, v)| d.abs() <= 1e-12 * (v.abs() + 1e-12));
        let small_gain = cost - new_cost <= 1e-15 * cost;
        p = candidate;
        (cost, a, rhs) = problem.normal_equations(&p);
        if small_step || small_gain {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(IdentError::NoConvergence { iterations });
    }
    let n = g.len();
    let dof = (2 * n).saturating_sub(params).max(1) as f64;
    let s2 = cost / dof;
    let mut m = a;
    let mut unused = Vector3::zeros();
    fix_delay(&mut m, &mut unused);
    let cov = m.try_inverse().filter(|c| c.iter().all(|v| v.is_finite()));
    let std = |i: usize| {
        cov.as_ref()
            .and_then(|c| c.get((i, i)).copied())
            .filter(|v| *v >= 0.0)
            .map(|v| (s2 * v).sqrt())
    };
    let (k, tau, delay) = (p.x, p.y, if opts.fit_delay { p.z } else { 0.0 });
    let tau_std = std(1);
    Ok(FrfFit {
        k,
        tau_s: tau,
        delay_s: delay,
        w_cutoff_rad_s: 1.0 / tau,
        k_std: std(0),
        tau_std_s: tau_std,
        delay_std_s: if opts.fit_delay { std(2) } else { None },
        w_cutoff_std_rad_s: tau_std.map(|s| s / (tau * tau)),
        rms_relative: (cost / n as f64).sqrt(),
        residuals: problem.residuals(&p).collect(),
        plant_points: g,
        guess,
        points: n,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;

    const K: f64 = 2.42;
    const TAU: f64 = 0.0705;
    const W: [f64; 8] = [1.0, 2.0, 4.0, 7.0, 10.0, 14.0, 20.0, 30.0];

    fn filter() -> TransferFunction {
        tf(&[1.0], &[0.05, 1.0]).unwrap()
    }

    fn measured(delay: f64) -> Vec<Complex64> {
        let f = filter();
        W.iter().map(|&w| model(K, TAU, delay, w) * f.freq_point(w)).collect()
    }

    #[test]
    fn exact_points_through_the_filter_are_recovered() {
        // Analytic: the points are the model times the known filter.
        let opts = FrfFitOptions { known_factor: Some(filter()), ..Default::default() };
        let fit = fit_first_order_frf(&W, &measured(0.0), &opts).unwrap();
        assert!((fit.k - K).abs() < 1e-12 && (fit.tau_s - TAU).abs() < 1e-12, "{fit:?}");
        assert!(fit.rms_relative < 1e-12);
        assert_eq!(fit.delay_s, 0.0);
        assert_eq!(fit.delay_std_s, None);
        // The start is already exact: Levy's equations hold exactly for exact points.
        assert!((fit.guess.k - K).abs() < 1e-9 && (fit.guess.tau_s - TAU).abs() < 1e-9);
        for (g, w) in fit.plant_points.iter().zip(W) {
            assert!((g - fit.response(w)).norm() < 1e-12);
        }
    }

    #[test]
    fn forgetting_the_filter_makes_tau_absorb_it() {
        // Without dividing the filter out, the first-order fit has to explain its lag too.
        let fit = fit_first_order_frf(&W, &measured(0.0), &FrfFitOptions::default()).unwrap();
        assert!(fit.tau_s > TAU + 0.03, "{fit:?}");
        assert!(fit.rms_relative > 0.01, "{fit:?}");
    }

    #[test]
    fn a_delay_is_recovered_when_asked_for() {
        let opts = FrfFitOptions { known_factor: Some(filter()), fit_delay: true };
        let fit = fit_first_order_frf(&W, &measured(0.0075), &opts).unwrap();
        assert!((fit.k - K).abs() < 1e-9 && (fit.tau_s - TAU).abs() < 1e-9, "{fit:?}");
        assert!((fit.delay_s - 0.0075).abs() < 1e-10, "{fit:?}");
        assert!(fit.delay_std_s.is_some());
    }

    #[test]
    fn table_columns_become_complex_gains() {
        let f = filter();
        let h = measured(0.0);
        let gain: Vec<f64> = h.iter().map(|c| c.norm()).collect();
        let phase: Vec<f64> = h.iter().map(|c| c.arg().to_degrees()).collect();
        let pts = frd_points(&gain, &phase).unwrap();
        for (a, b) in pts.iter().zip(&h) {
            assert!((a - b).norm() < 1e-14);
        }
        let opts = FrfFitOptions { known_factor: Some(f), ..Default::default() };
        let fit = fit_first_order_frf(&W, &pts, &opts).unwrap();
        assert!((fit.k - K).abs() < 1e-9);
    }

    #[test]
    fn bad_points_are_typed_errors() {
        let h = measured(0.0);
        let o = FrfFitOptions::default();
        assert_eq!(
            fit_first_order_frf(&W[..1], &h[..1], &o),
            Err(IdentError::TooFewPoints { have: 1, need: 2 })
        );
        let with_delay = FrfFitOptions { fit_delay: true, ..Default::default() };
        assert_eq!(
            fit_first_order_frf(&W[..2], &h[..2], &with_delay),
            Err(IdentError::TooFewPoints { have: 2, need: 3 })
        );
        assert_eq!(
            fit_first_order_frf(&W, &h[..3], &o),
            Err(IdentError::LengthMismatch { t: 8, y: 3 })
        );
        let mut w0 = W;
        w0[2] = 0.0;
        assert!(matches!(
            fit_first_order_frf(&w0, &h, &o),
            Err(IdentError::BadPoint { index: 2, .. })
        ));
        let mut hz = h.clone();
        hz[5] = Complex64::new(0.0, 0.0);
        let e = fit_first_order_frf(&W, &hz, &o).unwrap_err();
        assert!(matches!(e, IdentError::BadPoint { index: 5, .. }));
        assert!(e.to_string().contains("gain of 0"), "{e}");
        let mut hn = h.clone();
        hn[1] = Complex64::new(f64::NAN, 0.0);
        assert_eq!(
            fit_first_order_frf(&W, &hn, &o),
            Err(IdentError::NonFinite { what: "frequency-response", index: 1 })
        );
        assert!(matches!(
            frd_points(&[1.0, -3.0], &[0.0, 0.0]),
            Err(IdentError::BadPoint { index: 1, .. })
        ));
        assert!(frd_points(&[1.0], &[0.0, 1.0]).is_err());
        // An integrator's factor is infinite at no positive frequency, but a zero at 5 rad/s is
        // 0 at 5 rad/s.
        let notch = tf(&[1.0, 0.0, 25.0], &[1.0, 2.0, 25.0]).unwrap();
        let mut w5 = W;
        w5[3] = 5.0;
        let opts = FrfFitOptions { known_factor: Some(notch), ..Default::default() };
        assert!(matches!(
            fit_first_order_frf(&w5, &h, &opts),
            Err(IdentError::BadPoint { index: 3, .. })
        ));
    }
}
