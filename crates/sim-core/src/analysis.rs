//! Poles, zeros, DC gain, damping and stability.

use num_complex::Complex64;
use serde::Serialize;

use crate::error::Result;
use crate::lti::{Domain, TransferFunction};
use crate::poly;

/// The poles: eigenvalues of the realisation's A matrix (the roots of the denominator), with an
/// iteration cap so that a hard case is an error, never a hang.
pub fn poles(g: &TransferFunction) -> Result<Vec<Complex64>> {
    sorted(poly::roots(g.den())?)
}

/// The zeros (roots of the numerator). A zero numerator has no zeros.
pub fn zeros(g: &TransferFunction) -> Result<Vec<Complex64>> {
    if poly::is_zero(g.num()) {
        return Ok(Vec::new());
    }
    sorted(poly::roots(g.num())?)
}

fn sorted(mut r: Vec<Complex64>) -> Result<Vec<Complex64>> {
    // Clean the tiny imaginary parts of real roots, then order by real part, then imaginary.
    for z in r.iter_mut() {
        if z.im.abs() <= 1e-14 * z.re.abs().max(1e-300) {
            z.im = 0.0;
        }
    }
    // Unstable is enough (equal keys are equal values) and compiles to much less code.
    r.sort_unstable_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Ok(r)
}

/// The steady-state gain `G(0)` (continuous) or `G(1)` (discrete).
///
/// Common factors at the boundary point (a pole–zero cancellation at `s = 0`, as in
/// `s/(s(s+1))`) are removed first, so the answer is the limit, never NaN. A model with more
/// integrators than differentiators has an infinite DC gain (returned as `±∞`).
pub fn dcgain(g: &TransferFunction) -> Result<f64> {
    let x = match g.domain() {
        Domain::Continuous => 0.0,
        Domain::Discrete { .. } => 1.0,
    };
    if poly::is_zero(g.num()) {
        return Ok(0.0);
    }
    // Divide out (s - x) from both polynomials as often as it divides both exactly (synthetic
    // division), then evaluate.
    let mut num = g.num().to_vec();
    let mut den = g.den().to_vec();
    loop {
        let nn = poly::eval_real(&num, x);
        let dd = poly::eval_real(&den, x);
        let scale_n = num.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
        let scale_d = den.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
        let n_zero = nn.abs() <= 1e-12 * scale_n;
        let d_zero = dd.abs() <= 1e-12 * scale_d;
        match (n_zero, d_zero) {
            (true, true) if num.len() > 1 && den.len() > 1 => {
                num = deflate(&num, x);
                den = deflate(&den, x);
            }
            (_, true) => {
                let sign = if nn == 0.0 { 1.0 } else { nn.signum() };
                return Ok(sign * f64::INFINITY);
            }
            (true, false) => return Ok(0.0),
            (false, false) => return Ok(nn / dd),
        }
    }
}

/// Divides `p` by `(s − x)`, dropping the (near-zero) remainder.
fn deflate(p: &[f64], x: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(p.len().saturating_sub(1));
    let mut acc = 0.0;
    for &c in p.iter().take(p.len().saturating_sub(1)) {
        acc = acc * x + c;
        out.push(acc);
    }
    poly::trim(&out)
}

/// Natural frequency and damping of one pole.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Damping {
    /// The pole (in `s`, or in `z` for discrete models).
    pub pole: Complex64,
    /// Natural frequency ωn in rad/s.
    pub wn: f64,
    /// Damping ratio ζ (negative for unstable poles).
    pub zeta: f64,
}

/// ωn and ζ of every pole, as MATLAB `damp` and python-control `damp` define them. Discrete
/// poles are mapped to `s = ln(z)/Ts` first.
pub fn damp(g: &TransferFunction) -> Result<Vec<Damping>> {
    Ok(poles(g)?
        .into_iter()
        .map(|p| {
            let s = match g.domain() {
                Domain::Continuous => p,
                Domain::Discrete { ts } => p.ln() / ts,
            };
            let wn = s.norm();
            // MATLAB's convention for a pole at the origin: ζ = -1.
            let zeta = if wn == 0.0 { -1.0 } else { -s.re / wn };
            Damping { pole: p, wn, zeta }
        })
        .collect())
}

/// True when every pole is strictly inside the stability region (Re s < 0, or |z| < 1).
pub fn is_stable(g: &TransferFunction) -> Result<bool> {
    let p = poles(g)?;
    Ok(match g.domain() {
        Domain::Continuous => p.iter().all(|z| z.re < 0.0),
        Domain::Discrete { .. } => p.iter().all(|z| z.norm() < 1.0),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::lti::tf;

    #[test]
    fn dcgain_of_cancellation_at_origin_is_the_limit() {
        // python-control #640: s/(s(s+1)) must give 1, not NaN.
        let g = tf(&[1.0, 0.0], &[1.0, 1.0, 0.0]).unwrap();
        assert_eq!(dcgain(&g).unwrap(), 1.0);
        assert_eq!(dcgain(&tf(&[1.0], &[1.0, 0.0]).unwrap()).unwrap(), f64::INFINITY);
        assert_eq!(dcgain(&tf(&[-2.0], &[1.0, 1.0, 0.0]).unwrap()).unwrap(), f64::NEG_INFINITY);
        assert_eq!(dcgain(&tf(&[3.0, 0.0], &[1.0, 1.0]).unwrap()).unwrap(), 0.0);
    }

    #[test]
    fn damping_of_second_order() {
        // s^2 + 2ζωn s + ωn^2 with ωn = 2, ζ = 0.25.
        let g = tf(&[4.0], &[1.0, 1.0, 4.0]).unwrap();
        for d in damp(&g).unwrap() {
            assert!((d.wn - 2.0).abs() < 1e-12 && (d.zeta - 0.25).abs() < 1e-12);
        }
        assert!(is_stable(&g).unwrap());
        assert!(!is_stable(&tf(&[1.0], &[1.0, 0.0, 0.0]).unwrap()).unwrap());
    }
}
