//! Linear least squares: models whose equation is linear in the unknowns, fitted to recorded
//! signals with the covariance of the estimate, so that a result comes with its confidence.
//!
//! - [`least_squares`]: `y ≈ Φ θ` by the SVD (rank-deficient regressors are refused with the
//!   column that cannot be told apart, not silently given a minimum-norm answer);
//! - [`arx`]: the ARX model `A(q) y = B(q) u + e` of chosen orders and input delay, the
//!   discrete transfer function it gives, as MATLAB's `arx(data, [na nb nk])`;
//! - [`dc_motor`]: the DC motor's physical parameters from recorded voltage, current and speed
//!   (`V = R i + L di/dt + K ω`, `K i = J dω/dt + b ω + T_c sign ω`), the regression of the
//!   gimbal thesis.

use nalgebra::{DMatrix, DVector};

use super::IdentError;
use crate::lti::{Domain, TransferFunction};

/// A least-squares estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearFit {
    /// The parameters.
    pub theta: Vec<f64>,
    /// Their standard errors, `σ √diag((ΦᵀΦ)⁻¹)` with σ² the residual variance.
    pub std_err: Vec<f64>,
    /// The residuals' RMS.
    pub residual_rms: f64,
    /// The parameters' covariance, `σ² (ΦᵀΦ)⁻¹`, row by row.
    pub covariance: Vec<Vec<f64>>,
}

/// Solves `y ≈ Φ θ` in the least-squares sense; `phi` holds one row per equation.
///
/// # Errors
/// Rows of different lengths, non-finite values, fewer equations than unknowns plus one, and
/// regressors that do not determine every parameter ([`IdentError::NotIdentifiable`]).
pub fn least_squares(phi: &[Vec<f64>], y: &[f64]) -> Result<LinearFit, IdentError> {
    let n = phi.first().map_or(0, Vec::len);
    if phi.len() != y.len() {
        return Err(IdentError::LengthMismatch { t: phi.len(), y: y.len() });
    }
    if n == 0 || phi.len() < n + 1 {
        return Err(IdentError::TooFewSamples { have: phi.len(), need: n + 1 });
    }
    if let Some(index) = phi.iter().position(|r| r.len() != n || r.iter().any(|v| !v.is_finite())) {
        return Err(IdentError::NonFinite { what: "regressor", index });
    }
    if let Some(index) = y.iter().position(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite { what: "output", index });
    }
    let m = phi.len();
    let a =
        DMatrix::from_fn(m, n, |i, j| phi.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0));
    let b = DVector::from_column_slice(y);
    // Columns scaled to unit norm, so that the rank test does not depend on units.
    let scale: Vec<f64> = (0..n).map(|j| a.column(j).norm().max(f64::MIN_POSITIVE)).collect();
    let a_s = DMatrix::from_fn(m, n, |i, j| {
        a.get((i, j)).copied().unwrap_or(0.0) / scale.get(j).copied().unwrap_or(1.0)
    });
    let svd = a_s.clone().svd(true, true);
    let s_max = svd.singular_values.iter().copied().fold(0.0, f64::max);
    if svd.singular_values.iter().any(|&s| s <= 1e-10 * s_max) {
        return Err(IdentError::NotIdentifiable {
            what: "every parameter",
            hint: "two regressors move together in this record (or one is zero): excite the system with a richer input, such as steps of both signs or a sweep",
        });
    }
    let theta_s = svd.solve(&b, 0.0).map_err(|_| IdentError::NotIdentifiable {
        what: "the parameters",
        hint: "the regressor matrix is singular",
    })?;
    let theta: Vec<f64> = (0..n)
        .map(|j| theta_s.get(j).copied().unwrap_or(0.0) / scale.get(j).copied().unwrap_or(1.0))
        .collect();
    let resid = &b - &a * DVector::from_column_slice(&theta);
    let dof = (m - n) as f64;
    let sigma2 = resid.norm_squared() / dof;
    // (ΦᵀΦ)⁻¹ from the SVD of the scaled matrix: V Σ⁻² Vᵀ, unscaled.
    let v_t =
        svd.v_t.ok_or(IdentError::NotIdentifiable { what: "the covariance", hint: "no SVD" })?;
    let mut cov = vec![vec![0.0; n]; n];
    for (i, row) in cov.iter_mut().enumerate() {
        for (j, c) in row.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (k, s) in svd.singular_values.iter().enumerate() {
                let (vi, vj) = (v_t.get((k, i)), v_t.get((k, j)));
                acc += vi.copied().unwrap_or(0.0) * vj.copied().unwrap_or(0.0) / (s * s);
            }
            *c = sigma2 * acc
                / (scale.get(i).copied().unwrap_or(1.0) * scale.get(j).copied().unwrap_or(1.0));
        }
    }
    let std_err =
        (0..n).map(|i| cov.get(i).and_then(|r| r.get(i)).copied().unwrap_or(0.0).sqrt()).collect();
    Ok(LinearFit {
        theta,
        std_err,
        residual_rms: (resid.norm_squared() / m as f64).sqrt(),
        covariance: cov,
    })
}

/// An ARX model `y[k] + a₁ y[k−1] + … + a_na y[k−na] = b₁ u[k−nk] + … + b_nb u[k−nk−nb+1] + e[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Arx {
    /// `a₁ … a_na`.
    pub a: Vec<f64>,
    /// `b₁ … b_nb`.
    pub b: Vec<f64>,
    /// The estimate behind them (θ = [a…, b…]).
    pub fit: LinearFit,
    /// `B(z)/A(z)` with sample time `ts`: `z^(−nk)(b₁ + b₂ z⁻¹ + …)/(1 + a₁ z⁻¹ + …)`.
    pub model: TransferFunction,
}

/// Fits an ARX model of orders `na`, `nb` and input delay `nk` (samples) to evenly sampled
/// `u`, `y` with sample time `ts`.
///
/// # Errors
/// Columns of different lengths, `nb = 0`, a non-positive `ts`, too few samples, and data that
/// do not determine the model.
pub fn arx(
    u: &[f64],
    y: &[f64],
    (na, nb, nk): (usize, usize, usize),
    ts: f64,
) -> Result<Arx, IdentError> {
    if u.len() != y.len() {
        return Err(IdentError::LengthMismatch { t: u.len(), y: y.len() });
    }
    if nb == 0 {
        return Err(IdentError::OutOfRange {
            what: "nb",
            value: "0".into(),
            allowed: "at least 1",
        });
    }
    if !(ts.is_finite() && ts > 0.0) {
        return Err(IdentError::OutOfRange {
            what: "the sample time",
            value: crate::fmt::num(ts),
            allowed: "a positive number of seconds",
        });
    }
    let start = na.max(nk + nb - 1);
    let mut phi = Vec::new();
    let mut rhs = Vec::new();
    for k in start..y.len() {
        let mut row = Vec::with_capacity(na + nb);
        for i in 1..=na {
            row.push(-y.get(k - i).copied().unwrap_or(0.0));
        }
        for j in 0..nb {
            row.push(u.get(k - nk - j).copied().unwrap_or(0.0));
        }
        phi.push(row);
        rhs.push(y.get(k).copied().unwrap_or(0.0));
    }
    let fit = least_squares(&phi, &rhs)?;
    let a: Vec<f64> = fit.theta.get(..na).unwrap_or(&[]).to_vec();
    let b: Vec<f64> = fit.theta.get(na..).unwrap_or(&[]).to_vec();
    // In powers of z: multiply through by z^(n) with n = max(na, nk + nb − 1).
    let n = na.max(nk + nb - 1);
    let mut den = vec![1.0];
    den.extend(&a);
    den.resize(n + 1, 0.0);
    let mut num = vec![0.0; nk];
    num.extend(&b);
    num.resize(n + 1, 0.0);
    let model = TransferFunction::new(num, den, Domain::Discrete { ts }).map_err(|_| {
        IdentError::NotIdentifiable {
            what: "a transfer function",
            hint: "the fitted denominator is zero",
        }
    })?;
    Ok(Arx { a, b, fit, model })
}

/// A DC motor's physical parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorParams {
    /// Armature resistance, Ω.
    pub r: f64,
    /// Armature inductance, H.
    pub l: f64,
    /// Back-EMF constant, V·s/rad (= the torque constant in SI units).
    pub k: f64,
    /// Rotor inertia, kg·m².
    pub j: f64,
    /// Viscous friction, N·m·s/rad.
    pub b: f64,
    /// Coulomb friction torque, N·m.
    pub coulomb: f64,
    /// The electrical equation's fit ([R, L, K]).
    pub electrical: LinearFit,
    /// The mechanical equation's fit ([J, b, T_c]).
    pub mechanical: LinearFit,
}

/// The DC motor's parameters from evenly sampled voltage `v`, current `i` and speed `w`
/// (sample time `ts`), in two regressions: `V = R i + L di/dt + K ω` gives R, L and K, then
/// `K i = J dω/dt + b ω + T_c sign ω` gives J, b and T_c with that K. Derivatives are central
/// differences, so the record must be sampled well above the motor's time constants; samples
/// next to a jump of the voltage are left out.
///
/// # Errors
/// Columns of different lengths or with non-finite values, too few samples, a non-positive
/// `ts`, and a record that does not excite every term (a constant speed cannot separate R from
/// K: record a step or a sweep).
pub fn dc_motor(v: &[f64], i: &[f64], w: &[f64], ts: f64) -> Result<MotorParams, IdentError> {
    if v.len() != i.len() || v.len() != w.len() {
        return Err(IdentError::LengthMismatch { t: v.len(), y: i.len().min(w.len()) });
    }
    if !(ts.is_finite() && ts > 0.0) {
        return Err(IdentError::OutOfRange {
            what: "the sample time",
            value: crate::fmt::num(ts),
            allowed: "a positive number of seconds",
        });
    }
    if v.len() < 10 {
        return Err(IdentError::TooFewSamples { have: v.len(), need: 10 });
    }
    let d = |x: &[f64], k: usize| match (x.get(k + 1), x.get(k - 1)) {
        (Some(a), Some(b)) => (a - b) / (2.0 * ts),
        _ => 0.0,
    };
    let at = |x: &[f64], k: usize| x.get(k).copied().unwrap_or(0.0);
    // Where the voltage jumps (a PWM edge, a step), the central difference straddles the jump
    // and the equation does not hold: those samples are left out.
    let ks: Vec<usize> = (1..v.len() - 1)
        .filter(|&k| at(v, k - 1) == at(v, k) && at(v, k) == at(v, k + 1))
        .collect();
    let phi_e: Vec<Vec<f64>> = ks.iter().map(|&k| vec![at(i, k), d(i, k), at(w, k)]).collect();
    let y_e: Vec<f64> = ks.iter().map(|&k| at(v, k)).collect();
    let electrical = least_squares(&phi_e, &y_e)?;
    let (r, l, k) = match electrical.theta.as_slice() {
        [r, l, k] => (*r, *l, *k),
        _ => {
            return Err(IdentError::NotIdentifiable {
                what: "R, L and K",
                hint: "the regression failed",
            });
        }
    };
    let phi_m: Vec<Vec<f64>> =
        ks.iter().map(|&n| vec![d(w, n), at(w, n), at(w, n).signum()]).collect();
    let y_m: Vec<f64> = ks.iter().map(|&n| k * at(i, n)).collect();
    let mechanical = least_squares(&phi_m, &y_m)?;
    let (j, b, coulomb) = match mechanical.theta.as_slice() {
        [j, b, c] => (*j, *b, *c),
        _ => {
            return Err(IdentError::NotIdentifiable {
                what: "J, b and the friction",
                hint: "the regression failed",
            });
        }
    };
    Ok(MotorParams { r, l, k, j, b, coulomb, electrical, mechanical })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::noise::Noise;

    #[test]
    fn an_arx_model_is_recovered_within_its_confidence() {
        // A known second-order system y[k] = 1.5 y[k−1] − 0.7 y[k−2] + 0.5 u[k−1] + 0.25 u[k−2]
        // + e[k], driven by random ±1 steps, with white equation noise (the ARX assumption).
        let mut noise = Noise::new(11);
        let n = 4000;
        let mut u = vec![0.0; n];
        let mut y = vec![0.0; n];
        let mut level = 1.0;
        for k in 0..n {
            if k % 20 == 0 && noise.uniform() < 0.5 {
                level = -level;
            }
            u[k] = level;
            if k >= 2 {
                y[k] = 1.5 * y[k - 1] - 0.7 * y[k - 2]
                    + 0.5 * u[k - 1]
                    + 0.25 * u[k - 2]
                    + noise.gaussian(0.05);
            }
        }
        let m = arx(&u, &y, (2, 2, 1), 0.01).unwrap();
        let truth = [-1.5, 0.7, 0.5, 0.25];
        for (i, (&got, &want)) in m.fit.theta.iter().zip(&truth).enumerate() {
            let se = m.fit.std_err[i];
            assert!((got - want).abs() < 4.0 * se, "θ{i} = {got} ± {se}, true {want}");
            assert!(se > 0.0 && se < 0.02);
        }
        assert!((m.fit.residual_rms - 0.05).abs() < 0.003, "{}", m.fit.residual_rms);
        // The model's DC gain is B(1)/A(1) = 0.75/0.2.
        let dc = m.model.eval(sim_core_one()).re;
        assert!((dc - 3.75).abs() < 0.1, "{dc}");
        assert_eq!(m.model.domain(), Domain::Discrete { ts: 0.01 });
    }

    fn sim_core_one() -> crate::Complex64 {
        crate::Complex64::new(1.0, 0.0)
    }

    #[test]
    fn the_motor_regression_recovers_the_thesis_motor() {
        // The gimbal motor (R 2.6 Ω, L 8.6e-5 H, K 3.1e-4 V·s/rad, J 1e-7 kg·m², b 5.3e-7,
        // Coulomb 3.3e-5 N·m), simulated under a square-wave voltage of ±1.5 V with a 1 µs
        // fixed step and sampled every 4 µs (the electrical time constant is 33 µs).
        let (r, l, k, j, b, tc) = (2.6, 8.6e-5, 3.1e-4, 1e-7, 5.3e-7, 3.3e-5);
        let h = 1e-6;
        let (mut i, mut w) = (0.0_f64, 0.0_f64);
        let (mut vs, mut is, mut ws) = (Vec::new(), Vec::new(), Vec::new());
        let steps = 400_000;
        for n in 0..steps {
            let t = n as f64 * h;
            let v = if (t / 0.1).floor() as i64 % 2 == 0 { 1.5 } else { -1.5 };
            if n % 4 == 0 {
                vs.push(v);
                is.push(i);
                ws.push(w);
            }
            // RK2 (midpoint) on the smooth part; the friction's sign is held over the step.
            let s = if w == 0.0 { 0.0 } else { w.signum() };
            let f = |i: f64, w: f64| ((v - r * i - k * w) / l, (k * i - b * w - tc * s) / j);
            let (di1, dw1) = f(i, w);
            let (di2, dw2) = f(i + 0.5 * h * di1, w + 0.5 * h * dw1);
            i += h * di2;
            w += h * dw2;
        }
        let p = dc_motor(&vs, &is, &ws, 4.0 * h).unwrap();
        for (name, got, want) in [
            ("R", p.r, r),
            ("L", p.l, l),
            ("K", p.k, k),
            ("J", p.j, j),
            ("b", p.b, b),
            ("Tc", p.coulomb, tc),
        ] {
            assert!((got / want - 1.0).abs() < 0.02, "{name}: {got} vs {want}");
        }
        // A constant speed cannot separate the terms.
        let flat = vec![1.0; 100];
        assert!(matches!(
            dc_motor(&flat, &flat, &flat, 1e-3),
            Err(IdentError::NotIdentifiable { .. })
        ));
    }
}
