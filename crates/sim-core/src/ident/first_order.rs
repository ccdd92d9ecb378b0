//! `K/(τs + 1)` from a step record, by Levenberg–Marquardt (conventions in the module doc).

use nalgebra::{Matrix3, Vector3};

use super::IdentError;
use crate::error::Result as SimResult;
use crate::lti::{TransferFunction, tf};

/// Fewest samples at or after the step that the fit accepts (three parameters, and enough
/// samples to see a curve rather than a line).
const MIN_AFTER_STEP: usize = 8;
const MAX_ITERATIONS: usize = 200;
/// 1 − e⁻¹: the fraction of its change a first-order response reaches after one τ.
const ONE_TAU: f64 = 0.632_120_558_828_557_7;

/// A step record: samples of the output and the step that produced them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepData<'a> {
    /// Sample times, s, strictly increasing.
    pub t_s: &'a [f64],
    /// Output samples, one per time.
    pub y: &'a [f64],
    /// Time of the step, s (inside the record).
    pub t_step_s: f64,
    /// Input before the step.
    pub u_initial: f64,
    /// Input from the step on.
    pub u_final: f64,
}

/// Choices for [`fit_first_order`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepFitOptions {
    /// The output before the step, when it is known (for example 0 for a motor at rest).
    /// `None` estimates it with `K` and `τ`.
    pub y0: Option<f64>,
}

/// The initial guess, taken from the data alone (63.2 % point and end values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstOrderGuess {
    /// Output before the step.
    pub y0: f64,
    /// Gain, output unit per input unit.
    pub k: f64,
    /// Time constant, s.
    pub tau_s: f64,
}

/// A fitted first-order model `K/(τs + 1)` with its offset and step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstOrderFit {
    /// Gain, output unit per input unit (rad/s per V on the bench).
    pub k: f64,
    /// Time constant, s.
    pub tau_s: f64,
    /// Output before the step.
    pub y0: f64,
    /// Time of the step, s.
    pub t_step_s: f64,
    /// Input before the step.
    pub u_initial: f64,
    /// Input after the step.
    pub u_final: f64,
    /// Where the iteration started.
    pub guess: FirstOrderGuess,
    /// Root-mean-square residual over the samples used, in the output's unit.
    pub rms_residual: f64,
    /// Samples used by the fit.
    pub samples: usize,
    /// Levenberg–Marquardt iterations done.
    pub iterations: usize,
    /// Recorded time after the step in units of the fitted τ. Below about 4 the record ends
    /// before the response has settled, and `K` rests on an extrapolation.
    pub time_constants_recorded: f64,
}

impl FirstOrderFit {
    /// The model's output at time `t_s` (the fitted step response, offset included).
    pub fn predict(&self, t_s: f64) -> f64 {
        model(self.y0, self.k, self.tau_s, self.u_final - self.u_initial, t_s - self.t_step_s)
    }

    /// The final value of the model's output, `y0 + K·Δu`.
    pub fn y_final(&self) -> f64 {
        self.y0 + self.k * (self.u_final - self.u_initial)
    }

    /// The identified transfer function `K/(τs + 1)`.
    ///
    /// # Errors
    /// Only if the fitted numbers are not finite, which a successful fit never returns.
    pub fn transfer_function(&self) -> SimResult<TransferFunction> {
        tf(&[self.k], &[self.tau_s, 1.0])
    }
}

fn model(y0: f64, k: f64, tau: f64, du: f64, s: f64) -> f64 {
    if s < 0.0 { y0 } else { y0 + k * du * (1.0 - (-s / tau).exp()) }
}

fn finite_arg(what: &'static str, v: f64) -> Result<f64, IdentError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(IdentError::NonFiniteArgument { what, value: format!("{v}") })
    }
}

fn mean(v: &[f64]) -> Option<f64> {
    if v.is_empty() { None } else { Some(v.iter().sum::<f64>() / v.len() as f64) }
}

fn std_dev(v: &[f64]) -> f64 {
    match mean(v) {
        Some(m) if v.len() > 1 => {
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
        }
        _ => 0.0,
    }
}

/// The samples the fit uses, split at the step.
struct Window {
    /// Times relative to the step (negative before it).
    s: Vec<f64>,
    y: Vec<f64>,
    /// Index in `s`/`y` of the first sample at or after the step.
    first_after: usize,
}

fn checked_window(data: &StepData<'_>) -> Result<Window, IdentError> {
    let StepData { t_s, y, .. } = *data;
    if t_s.len() != y.len() {
        return Err(IdentError::LengthMismatch { t: t_s.len(), y: y.len() });
    }
    let t_step = finite_arg("the step time", data.t_step_s)?;
    finite_arg("the initial input", data.u_initial)?;
    finite_arg("the final input", data.u_final)?;
    if let Some(index) = t_s.iter().position(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite { what: "time", index });
    }
    if let Some(index) = y.iter().position(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite { what: "output", index });
    }
    if let Some(i) = t_s.windows(2).position(|w| matches!(w, [a, b] if b <= a)) {
        return Err(IdentError::TimeNotIncreasing { index: i + 1 });
    }
    if data.u_final == data.u_initial {
        return Err(IdentError::ZeroStep { u: data.u_initial });
    }
    let (Some(&t_first), Some(&t_last)) = (t_s.first(), t_s.last()) else {
        return Err(IdentError::TooFewSamples { have: 0, need: MIN_AFTER_STEP });
    };
    if t_step < t_first || t_step > t_last {
        return Err(IdentError::StepOutsideRecord {
            t_step_s: t_step,
            t_first_s: t_first,
            t_last_s: t_last,
        });
    }
    let split = t_s.partition_point(|&t| t < t_step);
    let after = t_s.len() - split;
    if after < MIN_AFTER_STEP {
        return Err(IdentError::TooFewSamples { have: after, need: MIN_AFTER_STEP });
    }
    // The last half of the samples before the step: the first half may still hold the
    // transient that led to y0.
    let from = split - split / 2;
    let s: Vec<f64> = t_s.iter().skip(from).map(|t| t - t_step).collect();
    let yw: Vec<f64> = y.iter().skip(from).copied().collect();
    Ok(Window { s, y: yw, first_after: split - from })
}

fn initial_guess(
    w: &Window,
    du: f64,
    y0_fixed: Option<f64>,
) -> Result<FirstOrderGuess, IdentError> {
    let before = w.y.get(..w.first_after).unwrap_or_default();
    let after_y = w.y.get(w.first_after..).unwrap_or_default();
    let after_s = w.s.get(w.first_after..).unwrap_or_default();
    let first_after = after_y.first().copied().unwrap_or(0.0);
    let y0 = y0_fixed.or_else(|| mean(before)).unwrap_or(first_after);
    let tail = (after_y.len() / 10).max(1);
    let y_final = mean(after_y.get(after_y.len() - tail..).unwrap_or_default()).unwrap_or(y0);
    let change = y_final - y0;
    let noise = std_dev(before);
    if change == 0.0 || change.abs() <= 3.0 * noise {
        return Err(IdentError::NoResponse { change: change.abs(), noise });
    }
    let span = after_s.last().copied().unwrap_or(0.0);
    let dt_min = after_s
        .windows(2)
        .filter_map(|p| match p {
            [a, b] => Some(b - a),
            _ => None,
        })
        .fold(f64::INFINITY, f64::min);
    let floor = if dt_min.is_finite() { dt_min.max(span * 1e-4) } else { span * 1e-2 };
    let tau = after_s
        .iter()
        .zip(after_y)
        .find(|(_, y)| (*y - y0) / change >= ONE_TAU)
        .map_or(span / 3.0, |(s, _)| *s)
        .max(floor);
    let tau = if tau > 0.0 && tau.is_finite() { tau } else { 1.0 };
    Ok(FirstOrderGuess { y0, k: change / du, tau_s: tau })
}

/// Cost (sum of squared residuals), normal matrix `JᵀJ` and gradient `Jᵀr` at `p = (y0, K, τ)`.
fn normal_equations(w: &Window, du: f64, p: &Vector3<f64>) -> (f64, Matrix3<f64>, Vector3<f64>) {
    let (y0, k, tau) = (p.x, p.y, p.z);
    let mut cost = 0.0;
    let mut a = Matrix3::zeros();
    let mut g = Vector3::zeros();
    for (&s, &y) in w.s.iter().zip(&w.y) {
        let (f, j) = if s < 0.0 {
            (y0, Vector3::new(1.0, 0.0, 0.0))
        } else {
            let e = (-s / tau).exp();
            (
                y0 + k * du * (1.0 - e),
                Vector3::new(1.0, du * (1.0 - e), -k * du * e * s / (tau * tau)),
            )
        };
        let r = y - f;
        cost += r * r;
        a += j * j.transpose();
        g += j * r;
    }
    (cost, a, g)
}

fn cost_at(w: &Window, du: f64, p: &Vector3<f64>) -> f64 {
    w.s.iter().zip(&w.y).map(|(&s, &y)| (y - model(p.x, p.y, p.z, du, s)).powi(2)).sum()
}

/// Fits `y0 + K·Δu·(1 − exp(−(t − t_step)/τ))` to a step record (module doc for the method).
///
/// # Errors
/// [`IdentError`] for data that cannot be fitted: mismatched or non-finite columns, times that
/// do not increase, a zero step, a step outside the record, fewer than 8 samples after the step,
/// an output that does not respond, or an iteration that does not converge.
pub fn fit_first_order(
    data: &StepData<'_>,
    opts: &StepFitOptions,
) -> Result<FirstOrderFit, IdentError> {
    let w = checked_window(data)?;
    let y0_fixed = match opts.y0 {
        Some(v) => Some(finite_arg("the initial output y0", v)?),
        None => None,
    };
    let du = data.u_final - data.u_initial;
    let guess = initial_guess(&w, du, y0_fixed)?;
    let mut p = Vector3::new(guess.y0, guess.k, guess.tau_s);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    let (mut cost, mut a, mut g) = normal_equations(&w, du, &p);
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let diag_max = a.diagonal().max().max(f64::MIN_POSITIVE);
        let mut accepted = None;
        while lambda <= 1e16 {
            let damping = a.diagonal().map(|d| lambda * d.max(1e-12 * diag_max));
            let mut m = a + Matrix3::from_diagonal(&damping);
            let mut rhs = g;
            if y0_fixed.is_some() {
                m.set_row(0, &Vector3::new(1.0, 0.0, 0.0).transpose());
                m.set_column(0, &Vector3::new(1.0, 0.0, 0.0));
                rhs.x = 0.0;
            }
            let step = m.lu().solve(&rhs).filter(|d| d.iter().all(|v| v.is_finite()));
            if let Some(delta) = step {
                let candidate = p + delta;
                if candidate.z > 0.0 {
                    let c = cost_at(&w, du, &candidate);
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
            delta.iter().zip(candidate.iter()).all(|(d, v)| d.abs() <= 1e-10 * (v.abs() + 1e-12));
        let small_gain = cost - new_cost <= 1e-14 * cost;
        p = candidate;
        (cost, a, g) = normal_equations(&w, du, &p);
        if small_step || small_gain {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(IdentError::NoConvergence { iterations });
    }
    let samples = w.s.len();
    let span = w.s.last().copied().unwrap_or(0.0);
    Ok(FirstOrderFit {
        k: p.y,
        tau_s: p.z,
        y0: p.x,
        t_step_s: data.t_step_s,
        u_initial: data.u_initial,
        u_final: data.u_final,
        guess,
        rms_residual: (cost / samples.max(1) as f64).sqrt(),
        samples,
        iterations,
        time_constants_recorded: span / p.z,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;

    // The HexaMotor rig's model (docs: NOTES "Reference behaviour of that rig").
    const K: f64 = 2.42;
    const TAU: f64 = 0.0705;

    fn record(y0: f64, du: f64, t_step: f64, t_end: f64, dt: f64) -> (Vec<f64>, Vec<f64>) {
        let n = (t_end / dt).round() as usize;
        let t: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
        let y = t.iter().map(|&t| model(y0, K, TAU, du, t - t_step)).collect();
        (t, y)
    }

    /// A small deterministic generator (xorshift64*), for noise with a fixed seed.
    struct Noise(u64);
    impl Noise {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        }
        /// Approximately normal, zero mean, unit variance (sum of 12 uniforms).
        fn normal(&mut self) -> f64 {
            (0..12).map(|_| self.uniform()).sum::<f64>() - 6.0
        }
    }

    fn fit(
        t: &[f64],
        y: &[f64],
        t_step: f64,
        u0: f64,
        u1: f64,
    ) -> Result<FirstOrderFit, IdentError> {
        let data = StepData { t_s: t, y, t_step_s: t_step, u_initial: u0, u_final: u1 };
        fit_first_order(&data, &StepFitOptions::default())
    }

    #[test]
    fn exact_step_from_rest_is_recovered() {
        // Analytic: the data are the model itself, so the fit must return its parameters.
        let (t, y) = record(0.0, 7.0, 1.0, 5.0, 0.005);
        let f = fit(&t, &y, 1.0, 0.0, 7.0).unwrap();
        assert!((f.k - K).abs() < 1e-9 * K, "{f:?}");
        assert!((f.tau_s - TAU).abs() < 1e-9 * TAU, "{f:?}");
        assert!(f.y0.abs() < 1e-9);
        assert!(f.rms_residual < 1e-9);
        assert!(f.time_constants_recorded > 50.0);
        assert!((f.y_final() - K * 7.0).abs() < 1e-8);
        assert!((f.predict(1.0 + TAU) - K * 7.0 * ONE_TAU).abs() < 1e-8);
    }

    #[test]
    fn exact_step_with_an_initial_offset_is_recovered() {
        // 2 → 9 V: the motor already turns at K·2 before the step.
        let (t, y) = record(2.0 * K, 7.0, 1.0, 4.0, 0.005);
        let f = fit(&t, &y, 1.0, 2.0, 9.0).unwrap();
        assert!((f.k - K).abs() < 1e-9 * K, "{f:?}");
        assert!((f.tau_s - TAU).abs() < 1e-9 * TAU, "{f:?}");
        assert!((f.y0 - 2.0 * K).abs() < 1e-9);
    }

    #[test]
    fn a_negative_step_gives_a_positive_gain() {
        let (t, y) = record(9.0 * K, -7.0, 0.5, 3.0, 0.01);
        let f = fit(&t, &y, 0.5, 9.0, 2.0).unwrap();
        assert!((f.k - K).abs() < 1e-9 * K && (f.tau_s - TAU).abs() < 1e-9 * TAU, "{f:?}");
    }

    #[test]
    fn a_record_without_pre_step_samples_still_fits() {
        let (t, y) = record(0.0, 7.0, 0.0, 2.0, 0.005);
        let f = fit(&t, &y, 0.0, 0.0, 7.0).unwrap();
        assert!((f.k - K).abs() < 1e-9 * K && (f.tau_s - TAU).abs() < 1e-9 * TAU, "{f:?}");
    }

    #[test]
    fn a_fixed_offset_is_kept() {
        let (t, y) = record(0.0, 7.0, 1.0, 3.0, 0.005);
        let data = StepData { t_s: &t, y: &y, t_step_s: 1.0, u_initial: 0.0, u_final: 7.0 };
        let f = fit_first_order(&data, &StepFitOptions { y0: Some(0.0) }).unwrap();
        assert_eq!(f.y0, 0.0);
        assert!((f.k - K).abs() < 1e-9 * K && (f.tau_s - TAU).abs() < 1e-9 * TAU, "{f:?}");
    }

    #[test]
    fn noisy_steps_are_recovered() {
        // Gaussian noise of 0.5 rad/s (3 % of the 17 rad/s change), five fixed seeds. About
        // 600 samples pin the gain; only the dozen samples of the rise carry τ, so its bound is
        // wider (about three standard deviations of the estimate).
        for seed in [1_u64, 2, 3, 42, 2024] {
            let mut noise = Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
            let (t, y) = record(0.0, 7.0, 1.0, 4.0, 0.005);
            let y: Vec<f64> = y.iter().map(|v| v + 0.5 * noise.normal()).collect();
            let f = fit(&t, &y, 1.0, 0.0, 7.0).unwrap();
            assert!((f.k - K).abs() < 0.01 * K, "seed {seed}: {f:?}");
            assert!((f.tau_s - TAU).abs() < 0.06 * TAU, "seed {seed}: {f:?}");
            assert!((f.rms_residual - 0.5).abs() < 0.1, "seed {seed}: {f:?}");
        }
    }

    #[test]
    fn encoder_quantised_velocity_is_recovered_within_two_percent() {
        // The bench measures velocity as a difference quotient of whole encoder counts
        // (979.62 counts/rev, 200 Hz: one count is 1.28 rad/s), stamped at the midpoint of each
        // interval as the module doc asks. θ(s) is the exact integral of the model's step.
        let (cpr, dt, t_step, du) = (979.62, 0.005, 1.0, 7.0);
        let theta = |t: f64| {
            let s = t - t_step;
            if s < 0.0 { 0.0 } else { K * du * (s - TAU * (1.0 - (-s / TAU).exp())) }
        };
        let counts: Vec<f64> = (0..=800)
            .map(|k| (theta(k as f64 * dt) * cpr / std::f64::consts::TAU).floor())
            .collect();
        let t: Vec<f64> = (1..=800).map(|k| (k as f64 - 0.5) * dt).collect();
        let y: Vec<f64> =
            counts.windows(2).map(|c| (c[1] - c[0]) * std::f64::consts::TAU / cpr / dt).collect();
        let f = fit(&t, &y, t_step, 0.0, du).unwrap();
        assert!((f.k - K).abs() < 0.02 * K, "{f:?}");
        assert!((f.tau_s - TAU).abs() < 0.02 * TAU, "{f:?}");
    }

    #[test]
    fn noisy_offset_step_is_recovered() {
        let mut noise = Noise(77);
        let (t, y) = record(2.0 * K, 7.0, 1.0, 4.0, 0.005);
        let y: Vec<f64> = y.iter().map(|v| v + 0.5 * noise.normal()).collect();
        let f = fit(&t, &y, 1.0, 2.0, 9.0).unwrap();
        assert!((f.k - K).abs() < 0.01 * K && (f.tau_s - TAU).abs() < 0.06 * TAU, "{f:?}");
        // The guess was already close: it comes from the 63.2 % point.
        assert!((f.guess.tau_s - TAU).abs() < 0.5 * TAU, "{:?}", f.guess);
    }

    #[test]
    fn uneven_sampling_is_fine() {
        let mut t = Vec::new();
        let mut tk = 0.0;
        for k in 0..600 {
            t.push(tk);
            tk += if k % 3 == 0 { 0.004 } else { 0.006 };
        }
        let y: Vec<f64> = t.iter().map(|&t| model(0.0, K, TAU, 7.0, t - 0.8)).collect();
        let f = fit(&t, &y, 0.8, 0.0, 7.0).unwrap();
        assert!((f.k - K).abs() < 1e-9 * K && (f.tau_s - TAU).abs() < 1e-9 * TAU, "{f:?}");
    }

    #[test]
    fn a_short_record_says_it_has_not_settled() {
        let (t, y) = record(0.0, 7.0, 1.0, 1.12, 0.005);
        let f = fit(&t, &y, 1.0, 0.0, 7.0).unwrap();
        assert!(f.time_constants_recorded < 2.0, "{f:?}");
        assert!((f.k - K).abs() < 1e-6 * K, "{f:?}");
    }

    #[test]
    fn bad_data_is_a_typed_error() {
        let (t, y) = record(0.0, 7.0, 1.0, 2.0, 0.01);
        assert_eq!(
            fit(&t, &y[..10], 1.0, 0.0, 7.0),
            Err(IdentError::LengthMismatch { t: 201, y: 10 })
        );
        assert_eq!(fit(&t, &y, 1.0, 7.0, 7.0), Err(IdentError::ZeroStep { u: 7.0 }));
        assert!(matches!(fit(&t, &y, 3.0, 0.0, 7.0), Err(IdentError::StepOutsideRecord { .. })));
        assert!(matches!(
            fit(&t, &y, f64::NAN, 0.0, 7.0),
            Err(IdentError::NonFiniteArgument { .. })
        ));
        assert_eq!(
            fit(&t, &y, 1.96, 0.0, 7.0),
            Err(IdentError::TooFewSamples { have: 5, need: 8 })
        );
        assert_eq!(
            fit(&[], &[], 0.0, 0.0, 7.0),
            Err(IdentError::TooFewSamples { have: 0, need: 8 })
        );
        let mut y_nan = y.clone();
        y_nan[150] = f64::NAN;
        assert_eq!(
            fit(&t, &y_nan, 1.0, 0.0, 7.0),
            Err(IdentError::NonFinite { what: "output", index: 150 })
        );
        let mut t_back = t.clone();
        t_back[40] = t_back[39];
        assert_eq!(
            fit(&t_back, &y, 1.0, 0.0, 7.0),
            Err(IdentError::TimeNotIncreasing { index: 40 })
        );
        let flat = vec![3.0; t.len()];
        assert!(matches!(fit(&t, &flat, 1.0, 0.0, 7.0), Err(IdentError::NoResponse { .. })));
        // Noise alone is not a response either.
        let mut noise = Noise(5);
        let hiss: Vec<f64> = t.iter().map(|_| noise.normal()).collect();
        assert!(matches!(fit(&t, &hiss, 1.0, 0.0, 7.0), Err(IdentError::NoResponse { .. })));
    }

    #[test]
    fn errors_read_as_advice() {
        let e = IdentError::TooFewSamples { have: 3, need: 8 };
        assert!(e.to_string().contains("record for longer"));
        let e = IdentError::NoResponse { change: 0.1, noise: 0.5 };
        assert!(e.to_string().contains("armed"));
    }

    #[test]
    fn the_transfer_function_is_k_over_tau_s_plus_one() {
        let (t, y) = record(0.0, 7.0, 1.0, 3.0, 0.005);
        let g = fit(&t, &y, 1.0, 0.0, 7.0).unwrap().transfer_function().unwrap();
        let dc = crate::analysis::dcgain(&g).unwrap();
        assert!((dc - K).abs() < 1e-6, "{dc}");
    }
}
