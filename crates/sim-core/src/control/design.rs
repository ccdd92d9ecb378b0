//! Design helpers for the lab specifications.
//!
//! Standard second-order relations (Ogata, *Modern Control Engineering*, §5-3; Nise, *Control
//! Systems Engineering*, §4.6): for `ωn²/(s² + 2ζωn s + ωn²)`,
//! `%OS = 100·exp(−ζπ/√(1−ζ²))`, `Tp = π/(ωn√(1−ζ²))`, `Ts(2 %) ≈ 4/(ζωn)`.

use crate::error::{Result, SimError};

fn check_zeta(zeta: f64) -> Result<()> {
    if zeta.is_finite() && zeta > 0.0 && zeta < 1.0 {
        Ok(())
    } else {
        Err(SimError::InvalidArgument(format!(
            "the damping ratio ζ must be between 0 and 1 (exclusive) here, not {}",
            crate::fmt::num(zeta)
        )))
    }
}

fn positive(what: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SimError::InvalidArgument(format!("{what} must be a positive number, not {v}")))
    }
}

/// ζ that gives the percent overshoot `os_pct` (0 < %OS < 100): `ζ = −ln(OS)/√(π² + ln²(OS))`.
pub fn zeta_from_os(os_pct: f64) -> Result<f64> {
    if !(os_pct.is_finite() && os_pct > 0.0 && os_pct < 100.0) {
        return Err(SimError::InvalidArgument(format!(
            "the overshoot is a percentage between 0 and 100 (exclusive), not {}",
            crate::fmt::num(os_pct)
        )));
    }
    let l = (os_pct / 100.0).ln();
    Ok(-l / (std::f64::consts::PI.powi(2) + l * l).sqrt())
}

/// The percent overshoot of a second-order system with damping ζ.
pub fn os_from_zeta(zeta: f64) -> Result<f64> {
    check_zeta(zeta)?;
    Ok(100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp())
}

/// ωn for a peak time `tp` (s): `ωn = π/(tp·√(1−ζ²))`.
pub fn wn_from_tp(tp: f64, zeta: f64) -> Result<f64> {
    check_zeta(zeta)?;
    Ok(std::f64::consts::PI / (positive("the peak time", tp)? * (1.0 - zeta * zeta).sqrt()))
}

/// ωn for a 2 % settling time `ts` (s): `ωn = 4/(ζ·ts)`.
pub fn wn_from_ts(ts: f64, zeta: f64) -> Result<f64> {
    check_zeta(zeta)?;
    Ok(4.0 / (zeta * positive("the settling time", ts)?))
}

/// PI gains `(kp, ki)` that place the closed-loop poles of `C(s)·K/(τs+1)` with
/// `C = kp + ki/s` at `s² + 2ζωn s + ωn²`: the characteristic polynomial is
/// `τs² + (1 + K·kp)s + K·ki`, so `kp = (2ζωnτ − 1)/K` and `ki = ωn²τ/K`.
pub fn pi_first_order(k: f64, tau: f64, zeta: f64, wn: f64) -> Result<(f64, f64)> {
    if !(k.is_finite() && k != 0.0) {
        return Err(SimError::InvalidArgument(format!(
            "the plant gain K must be a non-zero number, not {}",
            crate::fmt::num(k)
        )));
    }
    let tau = positive("the time constant τ", tau)?;
    let wn = positive("ωn", wn)?;
    if !(zeta.is_finite() && zeta > 0.0) {
        return Err(SimError::InvalidArgument(format!(
            "ζ must be positive, not {}",
            crate::fmt::num(zeta)
        )));
    }
    Ok(((2.0 * zeta * wn * tau - 1.0) / k, wn * wn * tau / k))
}

/// PD gains `(kp, kd)` for the double integrator `b/s²` with `C = kp + kd·s`: the
/// characteristic polynomial is `s² + b·kd·s + b·kp`, so `kp = ωn²/b` and `kd = 2ζωn/b`
/// (the ball-and-beam design).
pub fn pd_double_integrator(b: f64, zeta: f64, wn: f64) -> Result<(f64, f64)> {
    if !(b.is_finite() && b != 0.0) {
        return Err(SimError::InvalidArgument(format!(
            "the plant gain b must be a non-zero number, not {b}"
        )));
    }
    let wn = positive("ωn", wn)?;
    if !(zeta.is_finite() && zeta > 0.0) {
        return Err(SimError::InvalidArgument(format!(
            "ζ must be positive, not {}",
            crate::fmt::num(zeta)
        )));
    }
    Ok((wn * wn / b, 2.0 * zeta * wn / b))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::analysis::damp;
    use crate::control::pid;
    use crate::lti::{feedback, tf};

    #[test]
    fn overshoot_and_zeta_invert_each_other() {
        // 15 % overshoot -> ζ ≈ 0.5169 (Nise, Table 4.x relation).
        let z = zeta_from_os(15.0).unwrap();
        assert!((z - 0.516_9).abs() < 1e-4);
        assert!((os_from_zeta(z).unwrap() - 15.0).abs() < 1e-10);
    }

    #[test]
    fn pi_design_places_the_poles() {
        let (k, tau, zeta, wn) = (2.42, 0.0705, 0.6, 20.0);
        let (kp, ki) = pi_first_order(k, tau, zeta, wn).unwrap();
        let cl = feedback(
            &pid(kp, ki, 0.0, 0.0).unwrap().mul(&tf(&[k], &[tau, 1.0]).unwrap()).unwrap(),
            &tf(&[1.0], &[1.0]).unwrap(),
            -1.0,
        )
        .unwrap();
        for d in damp(&cl).unwrap() {
            assert!((d.wn - wn).abs() < 1e-9 && (d.zeta - zeta).abs() < 1e-9, "{d:?}");
        }
    }

    #[test]
    fn pd_design_places_the_poles() {
        let (b, zeta, wn) = (0.419, 0.707, 2.0);
        let (kp, kd) = pd_double_integrator(b, zeta, wn).unwrap();
        let l = tf(&[kd * b, kp * b], &[1.0, 0.0, 0.0]).unwrap();
        let cl = feedback(&l, &tf(&[1.0], &[1.0]).unwrap(), -1.0).unwrap();
        for d in damp(&cl).unwrap() {
            assert!((d.wn - wn).abs() < 1e-9 && (d.zeta - zeta).abs() < 1e-9);
        }
    }
}
