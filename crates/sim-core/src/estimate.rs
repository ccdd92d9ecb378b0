//! State estimation: the discrete Kalman filter (time-varying, and steady state through the
//! discrete algebraic Riccati equation) and the complementary filter of an IMU's tilt angle.
//!
//! The model is `x[k+1] = A x[k] + B u[k] + w[k]`, `y[k] = C x[k] + v[k]`, with white noises of
//! covariances `Q` (process) and `R` (measurement).

use nalgebra::DMatrix;

use crate::error::{Result, SimError};

fn bad(m: String) -> SimError {
    SimError::InvalidArgument(m)
}

fn finite(what: &str, m: &DMatrix<f64>) -> Result<()> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(bad(format!("{what} holds a value that is not a finite number")))
    }
}

/// The stabilising solution `X` of the discrete algebraic Riccati equation
/// `X = AᵀXA − AᵀXB (R + BᵀXB)⁻¹ BᵀXA + Q`, as `scipy.linalg.solve_discrete_are(a, b, q, r)`
/// returns it, by the structured doubling algorithm (Chu, Fan & Lin 2005), which converges
/// quadratically.
///
/// # Errors
/// Sizes that do not fit (A n×n, B n×m, Q n×n, R m×m), non-finite values, an R that cannot be
/// inverted, and a pair (A, B) for which no stabilising solution exists (the iteration then
/// does not converge).
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) || n == 0 {
        return Err(bad(format!(
            "the Riccati equation needs A n×n, B n×m, Q n×n and R m×m; got A {}×{}, B {}×{}, Q {}×{}, R {}×{}",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols(),
            q.nrows(),
            q.ncols(),
            r.nrows(),
            r.ncols()
        )));
    }
    for (what, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        finite(what, mat)?;
    }
    let r_inv = r
        .clone()
        .try_inverse()
        .ok_or_else(|| bad("R cannot be inverted: every measurement needs some noise".into()))?;
    let eye = DMatrix::<f64>::identity(n, n);
    let mut ak = a.clone();
    let mut gk = b * r_inv * b.transpose();
    let mut hk = q.clone();
    for _ in 0..100 {
        let w = (&eye + &gk * &hk)
            .try_inverse()
            .ok_or_else(|| bad("the Riccati iteration met a singular matrix: check that (A, B) can be stabilised".into()))?;
        let a_next = &ak * &w * &ak;
        let g_next = &gk + &ak * &w * &gk * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &w * &ak;
        let change = (&h_next - &hk).norm();
        let scale = h_next.norm().max(f64::MIN_POSITIVE);
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if !hk.iter().all(|v| v.is_finite()) {
            break;
        }
        if change <= 1e-14 * scale {
            // Symmetric by construction up to rounding.
            let x = (&hk + hk.transpose()) * 0.5;
            return stabilising(a, b, r, x);
        }
    }
    Err(bad(
        "the Riccati equation has no stabilising solution here: an unstable mode that the input (or, for a filter, the measurement) cannot reach".into(),
    ))
}

/// `x` if it is the stabilising solution: `A − B K` with `K = (R + BᵀXB)⁻¹ BᵀXA` has every
/// eigenvalue inside the unit circle. A doubling iteration that "converges" on an unreachable
/// unstable mode grows without bound instead, and is refused here.
fn stabilising(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let no = || {
        bad("the Riccati equation has no stabilising solution here: an unstable mode that the input (or, for a filter, the measurement) cannot reach".into())
    };
    let s = r + b.transpose() * &x * b;
    let k = s.try_inverse().ok_or_else(no)? * b.transpose() * &x * a;
    let closed = a - b * k;
    let radius = closed.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
    if x.iter().all(|v| v.is_finite()) && radius < 1.0 { Ok(x) } else { Err(no()) }
}

/// A discrete Kalman filter.
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    /// The estimate.
    x: DMatrix<f64>,
    /// Its error covariance.
    p: DMatrix<f64>,
}

impl Kalman {
    /// A filter for the model (A, B, C, Q, R) starting at estimate `x0` with covariance `p0`.
    ///
    /// # Errors
    /// Sizes that do not fit, and non-finite values.
    pub fn new(
        (a, b, c): (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
        (q, r): (DMatrix<f64>, DMatrix<f64>),
        x0: &[f64],
        p0: DMatrix<f64>,
    ) -> Result<Kalman> {
        let n = a.nrows();
        if a.ncols() != n
            || b.nrows() != n
            || c.ncols() != n
            || q.shape() != (n, n)
            || r.shape() != (c.nrows(), c.nrows())
            || p0.shape() != (n, n)
            || x0.len() != n
        {
            return Err(bad("the Kalman filter's matrices do not fit together (A n×n, B n×m, C p×n, Q n×n, R p×p, x0 of n, P0 n×n)".into()));
        }
        for (what, m) in [("A", &a), ("B", &b), ("C", &c), ("Q", &q), ("R", &r), ("P0", &p0)] {
            finite(what, m)?;
        }
        let x = DMatrix::from_column_slice(n, 1, x0);
        finite("x0", &x)?;
        Ok(Kalman { a, b, c, q, r, x, p: p0 })
    }

    /// The estimate.
    pub fn x(&self) -> &[f64] {
        self.x.as_slice()
    }

    /// The estimate's error covariance.
    pub fn p(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// The time update with input `u`: `x ← A x + B u`, `P ← A P Aᵀ + Q`.
    ///
    /// # Errors
    /// An input of the wrong length.
    pub fn predict(&mut self, u: &[f64]) -> Result<()> {
        if u.len() != self.b.ncols() {
            return Err(bad(format!(
                "the filter takes {} inputs, not {}",
                self.b.ncols(),
                u.len()
            )));
        }
        let u = DMatrix::from_column_slice(u.len(), 1, u);
        self.x = &self.a * &self.x + &self.b * u;
        self.p = &self.a * &self.p * self.a.transpose() + &self.q;
        Ok(())
    }

    /// The measurement update with `y`; returns the innovation `y − C x` before the update.
    ///
    /// # Errors
    /// A measurement of the wrong length, or an innovation covariance that cannot be inverted.
    pub fn update(&mut self, y: &[f64]) -> Result<Vec<f64>> {
        if y.len() != self.c.nrows() {
            return Err(bad(format!(
                "the filter takes {} measurements, not {}",
                self.c.nrows(),
                y.len()
            )));
        }
        let y = DMatrix::from_column_slice(y.len(), 1, y);
        let innovation = &y - &self.c * &self.x;
        let s = &self.c * &self.p * self.c.transpose() + &self.r;
        let s_inv = s
            .try_inverse()
            .ok_or_else(|| bad("the innovation covariance cannot be inverted".into()))?;
        let k = &self.p * self.c.transpose() * s_inv;
        self.x += &k * &innovation;
        let eye = DMatrix::<f64>::identity(self.p.nrows(), self.p.nrows());
        // Joseph form: stays symmetric and positive in floating point.
        let ikc = &eye - &k * &self.c;
        self.p = &ikc * &self.p * ikc.transpose() + &k * &self.r * k.transpose();
        Ok(innovation.as_slice().to_vec())
    }
}

/// The steady-state Kalman filter of (A, C, Q, R): the predicted covariance `P` (the solution
/// of the filter's Riccati equation, `dare(Aᵀ, Cᵀ, Q, R)`), the gain `K = P Cᵀ (C P Cᵀ + R)⁻¹`
/// and the updated covariance `(I − K C) P`.
///
/// # Errors
/// What [`dare`] refuses (a mode that is unstable and not seen by the measurement).
pub fn steady_state(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    let p = dare(&a.transpose(), &c.transpose(), q, r)?;
    let s = c * &p * c.transpose() + r;
    let s_inv = s
        .try_inverse()
        .ok_or_else(|| bad("the innovation covariance cannot be inverted".into()))?;
    let k = &p * c.transpose() * s_inv;
    let eye = DMatrix::<f64>::identity(p.nrows(), p.nrows());
    let p_upd = (&eye - &k * c) * &p;
    Ok((p, k, p_upd))
}

/// The complementary filter of a tilt angle: the gyro's rate integrated, pulled towards the
/// accelerometer's angle with time constant `tau`: `θ ← α (θ + ω dt) + (1 − α) θ_acc`,
/// `α = τ / (τ + dt)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Complementary {
    /// The blend time constant, s.
    pub tau: f64,
    /// The estimate, rad.
    pub angle: f64,
}

impl Complementary {
    /// One sample: gyro rate (rad/s), accelerometer angle (rad), sample time (s).
    pub fn update(&mut self, rate: f64, accel_angle: f64, dt: f64) -> f64 {
        let alpha = self.tau / (self.tau + dt);
        self.angle = alpha * (self.angle + rate * dt) + (1.0 - alpha) * accel_angle;
        self.angle
    }
}

/// A tilt estimation experiment on simulated IMU data: a body tilting with rate
/// `rate_amplitude·sin(rate_omega·t)`, a gyro with a bias that drifts as a random walk, and an
/// accelerometer angle with white noise; the Kalman filter of the angle and the gyro's bias
/// against the complementary filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltCase {
    /// Sample time, s.
    pub dt: f64,
    /// Process noise of the angle, rad²/s (the model's `Q_angle`).
    pub q_angle: f64,
    /// Process noise of the gyro bias, (rad/s)²/s (`Q_bias`).
    pub q_bias: f64,
    /// Variance of the accelerometer angle, rad² (`R`).
    pub r: f64,
    /// The complementary filter's time constant, s.
    pub tau: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// The gyro's bias at the start, rad/s.
    pub bias: f64,
    /// Amplitude of the tilt rate, rad/s.
    pub rate_amplitude: f64,
    /// Its frequency, rad/s.
    pub rate_omega: f64,
    /// The noise generator's seed.
    pub seed: u64,
}

/// What [`tilt_run`] gives: every sample's true angle, accelerometer angle and both estimates,
/// and the error variances over the second half (after the filters have converged).
#[derive(Debug, Clone, PartialEq)]
pub struct TiltRun {
    /// Times, s.
    pub t: Vec<f64>,
    /// The true angle, rad.
    pub angle: Vec<f64>,
    /// The accelerometer's angle, rad.
    pub accel: Vec<f64>,
    /// The Kalman filter's angle, rad.
    pub kalman: Vec<f64>,
    /// The complementary filter's angle, rad.
    pub complementary: Vec<f64>,
    /// The Kalman filter's error variance, rad².
    pub kalman_var: f64,
    /// The variance the Kalman filter predicts for its own error in steady state, rad².
    pub kalman_predicted_var: f64,
    /// The complementary filter's error variance, rad².
    pub complementary_var: f64,
}

/// Simulates [`TiltCase`] and runs both filters on the same data. The Kalman filter's model is
/// the simulation's: `θ[k+1] = θ[k] + dt·(gyro[k] − b[k])`, `b[k+1] = b[k]`, process noise
/// `diag(Q_angle, Q_bias)·dt`, measurement `θ_acc = θ + v`, `var v = R`.
///
/// # Errors
/// A case that is not one (a non-positive sample time, duration, variance or τ, or more than
/// 2 000 000 samples).
pub fn tilt_run(c: &TiltCase) -> Result<TiltRun> {
    for (what, v) in [
        ("the sample time", c.dt),
        ("the duration", c.duration),
        ("Q_angle", c.q_angle),
        ("Q_bias", c.q_bias),
        ("R", c.r),
        ("the complementary filter's τ", c.tau),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(format!(
                "{what} must be a positive number, not {}",
                crate::fmt::num(v)
            )));
        }
    }
    for (what, v) in [("the bias", c.bias), ("the rate", c.rate_amplitude), ("ω", c.rate_omega)] {
        if !v.is_finite() {
            return Err(bad(format!("{what} must be a finite number")));
        }
    }
    let n = (c.duration / c.dt).round() as usize + 1;
    if n > 2_000_000 {
        return Err(bad(
            "more than 2 000 000 samples: raise the sample time or shorten the run".into()
        ));
    }
    let dt = c.dt;
    let a = DMatrix::from_row_slice(2, 2, &[1.0, -dt, 0.0, 1.0]);
    let b = DMatrix::from_row_slice(2, 1, &[dt, 0.0]);
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let q = DMatrix::from_row_slice(2, 2, &[c.q_angle * dt, 0.0, 0.0, c.q_bias * dt]);
    let r = DMatrix::from_element(1, 1, c.r);
    let (_, _, p_upd) = steady_state(&a, &cm, &q, &r)?;
    let mut kf = Kalman::new((a, b, cm), (q, r), &[0.0, 0.0], DMatrix::identity(2, 2))?;
    let mut comp = Complementary { tau: c.tau, angle: 0.0 };
    let mut noise = crate::noise::Noise::new(c.seed);
    let (mut angle, mut bias) = (0.0_f64, c.bias);
    let mut run = TiltRun {
        t: Vec::with_capacity(n),
        angle: Vec::with_capacity(n),
        accel: Vec::with_capacity(n),
        kalman: Vec::with_capacity(n),
        complementary: Vec::with_capacity(n),
        kalman_var: 0.0,
        kalman_predicted_var: p_upd.get((0, 0)).copied().unwrap_or(f64::NAN),
        complementary_var: 0.0,
    };
    let skip = n / 2;
    for k in 0..n {
        let t = k as f64 * dt;
        let gyro = c.rate_amplitude * (c.rate_omega * t).sin() + bias;
        angle += dt * (gyro - bias) + noise.gaussian((c.q_angle * dt).sqrt());
        bias += noise.gaussian((c.q_bias * dt).sqrt());
        let accel = angle + noise.gaussian(c.r.sqrt());
        kf.predict(&[gyro])?;
        kf.update(&[accel])?;
        let est = kf.x().first().copied().unwrap_or(f64::NAN);
        let cf = comp.update(gyro, accel, dt);
        if k >= skip {
            run.kalman_var += (est - angle).powi(2);
            run.complementary_var += (cf - angle).powi(2);
        }
        run.t.push(t);
        run.angle.push(angle);
        run.accel.push(accel);
        run.kalman.push(est);
        run.complementary.push(cf);
    }
    let m = (n - skip).max(1) as f64;
    run.kalman_var /= m;
    run.complementary_var /= m;
    Ok(run)
}

#[cfg(test)]
mod tilt_tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The gimbal thesis's noise figures (Q 0.001/0.003, R 0.03) at 200 Hz.
    fn case() -> TiltCase {
        TiltCase {
            dt: 0.005,
            q_angle: 0.001,
            q_bias: 0.003,
            r: 0.03,
            tau: 0.5,
            duration: 400.0,
            bias: 0.02,
            rate_amplitude: 0.8,
            rate_omega: 0.5,
            seed: 7,
        }
    }

    #[test]
    fn the_kalman_filter_meets_its_own_prediction_and_beats_the_complementary_one() {
        let run = tilt_run(&case()).unwrap();
        assert_eq!(run.t.len(), 80_001);
        let ratio = run.kalman_var / run.kalman_predicted_var;
        assert!((ratio - 1.0).abs() < 0.1, "{} vs {}", run.kalman_var, run.kalman_predicted_var);
        assert!(run.complementary_var > run.kalman_var);
    }

    #[test]
    fn bad_cases_are_refused_in_words() {
        let e = tilt_run(&TiltCase { r: 0.0, ..case() }).unwrap_err();
        assert!(e.to_string().contains("R must be a positive number"), "{e}");
        assert!(tilt_run(&TiltCase { duration: 1e9, ..case() }).is_err());
    }
}
