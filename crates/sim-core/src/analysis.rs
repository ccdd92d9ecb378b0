//! Poles, zeros, DC gain, damping and stability.

use num_complex::Complex64;
use serde::Serialize;

use crate::error::Result;
use crate::lti::{Domain, RootSet, TransferFunction};
use crate::poly;

/// The poles: eigenvalues of the realisation's A matrix (the roots of the denominator), with an
/// iteration cap so that a hard case is an error, never a hang.
/// Computed factor by factor where the model was built from factors (see
/// [`TransferFunction`]).
pub fn poles(g: &TransferFunction) -> Result<Vec<Complex64>> {
    sorted(g.pole_roots()?.roots)
}

/// The zeros (roots of the numerator). A zero numerator has no zeros.
pub fn zeros(g: &TransferFunction) -> Result<Vec<Complex64>> {
    sorted(g.zero_roots()?.roots)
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

/// Where a root lies relative to the stability boundary (the imaginary axis, or the unit circle
/// for discrete models).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Region {
    /// Strictly inside the stability region: `Re s < 0` or `|z| < 1`.
    Inside,
    /// On the boundary, within rounding (see [`root_tolerances`]).
    Boundary,
    /// Outside: `Re s > 0` or `|z| > 1`.
    Outside,
}

/// Stability of a model, decided from its poles with a tolerance that scales with them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// Every pole strictly inside the stability region.
    Stable,
    /// No pole outside, and simple (non-repeated) poles on the boundary: an integrator or an
    /// undamped oscillation. Such a response never settles, and it does not grow either (for
    /// an integrator, the step response grows, but not the free response).
    Marginal,
    /// A pole outside, or a repeated pole on the boundary (`1/s²`, `1/(s²+1)²`).
    Unstable,
}

/// How far from where it was computed each root of `p` may truly lie, from the rounding of
/// the coefficients alone: `64·n·ε·(κ + S)`, where `κ` is the root's condition number
/// `Σ|aₖ||r|ᵏ / |p′(r)|` (for a verified multiple root of multiplicity `m`, the same quantity
/// for the `(m−1)`-th derivative, whose simple root it is) and `S` the roots' scale (the
/// largest magnitude; at least 1 for discrete models, whose boundary is the unit circle).
///
/// A root closer than this to the stability boundary, or to `s = 0` / `z = 1`, is taken as
/// lying on it. Scaling with the roots and their conditioning is what separates a slow pole
/// from an integrator: the four poles of `1/(1000s+1)^4` at −10⁻³ are 10¹³ tolerances away
/// from the origin; the pole at `z = 1` of a sampled integrator, computed 3·10⁻¹³ away from
/// it because its neighbours at 0.95 and 0.90 make it ill-conditioned, is within its
/// tolerance of 7·10⁻¹¹.
pub fn root_tolerances(p: &[f64], roots: &[Complex64], domain: Domain) -> Vec<f64> {
    let largest = roots.iter().map(|r| r.norm()).fold(0.0_f64, f64::max);
    let scale = match domain {
        Domain::Continuous => largest,
        Domain::Discrete { .. } => largest.max(1.0),
    };
    let n = roots.len().max(1) as f64;
    roots
        .iter()
        .map(|r| {
            let m = roots.iter().filter(|q| *q == r).count().max(1);
            let mut d = p.to_vec();
            for _ in 1..m {
                d = poly::derivative(&d);
            }
            let slope = poly::eval(&poly::derivative(&d), *r).norm();
            let size: f64 =
                d.iter().rev().enumerate().map(|(k, c)| c.abs() * r.norm().powi(k as i32)).sum();
            let kappa = if slope > 0.0 { size / slope } else { f64::INFINITY };
            let t = 64.0 * n * f64::EPSILON * (kappa + scale);
            if t.is_finite() { t } else { scale }
        })
        .collect()
}

/// The boundary point where integrators sit: `s = 0`, or `z = 1`.
fn origin(domain: Domain) -> Complex64 {
    match domain {
        Domain::Continuous => Complex64::new(0.0, 0.0),
        Domain::Discrete { .. } => Complex64::new(1.0, 0.0),
    }
}

/// The region of each root of a set.
pub fn regions(set: &RootSet, domain: Domain) -> Vec<Region> {
    set.roots
        .iter()
        .zip(&set.tolerances)
        .map(|(r, &t)| {
            let d = match domain {
                Domain::Continuous => r.re,
                Domain::Discrete { .. } => r.norm() - 1.0,
            };
            if d.abs() <= t {
                Region::Boundary
            } else if d < 0.0 {
                Region::Inside
            } else {
                Region::Outside
            }
        })
        .collect()
}

/// Which roots of a set lie at the boundary point `s = 0` (or `z = 1`), within their
/// tolerances.
pub fn at_origin(set: &RootSet, domain: Domain) -> Vec<bool> {
    let o = origin(domain);
    set.tolerances.iter().zip(&set.roots).map(|(t, r)| (r - o).norm() <= *t).collect()
}

/// Stable, marginally stable or unstable, from the poles.
pub fn stability(g: &TransferFunction) -> Result<Stability> {
    Ok(stability_of(&g.pole_roots()?, g.domain()))
}

/// [`stability`] of a set of poles.
pub fn stability_of(p: &RootSet, domain: Domain) -> Stability {
    let regions = regions(p, domain);
    if regions.contains(&Region::Outside) {
        return Stability::Unstable;
    }
    let on: Vec<(Complex64, f64)> = p
        .roots
        .iter()
        .zip(&regions)
        .zip(&p.tolerances)
        .filter(|((_, r), _)| **r == Region::Boundary)
        .map(|((z, _), t)| (*z, *t))
        .collect();
    if on.is_empty() {
        return Stability::Stable;
    }
    // Repeated boundary poles grow like t^(m−1): unstable.
    let repeated = on.iter().enumerate().any(|(i, (a, ta))| {
        on.iter().enumerate().any(|(j, (b, tb))| i != j && (a - b).norm() <= ta.max(*tb))
    });
    if repeated { Stability::Unstable } else { Stability::Marginal }
}

/// The steady-state gain `G(0)` (continuous) or `G(1)` (discrete).
///
/// Whether a pole or zero sits at the boundary point is decided from the roots, with a
/// tolerance that scales with them ([`root_tolerances`]), never from the size of one
/// coefficient: `1/(1000s+1)^4` has DC gain 1, although its denominator at `s = 0` is 10⁻¹².
/// Common factors there (a pole–zero cancellation at `s = 0`, as in `s/(s(s+1))`) are removed
/// first, so the answer is the limit, never NaN. A model with more integrators than
/// differentiators has an infinite DC gain (returned as `±∞`, with the sign of the gain as
/// `s → 0⁺` or `z → 1⁺`).
///
/// Continuous models are evaluated from their coefficients (`num(0)/den(0)` is the ratio of the
/// last coefficients, exact). Discrete models are evaluated as `num(1)/Π(1 − pᵢ)` over the
/// poles: a slow discrete pole sits close to `z = 1`, where the expanded denominator loses every
/// digit to cancellation but the factored form keeps them.
pub fn dcgain(g: &TransferFunction) -> Result<f64> {
    let domain = g.domain();
    if poly::is_zero(g.num()) {
        return Ok(0.0);
    }
    let zeros = g.zero_roots()?;
    let pole_set = g.pole_roots()?;
    let nz = at_origin(&zeros, domain).iter().filter(|b| **b).count();
    let pole_at_origin = at_origin(&pole_set, domain);
    let np = pole_at_origin.iter().filter(|b| **b).count();
    let x = origin(domain).re;
    let cancel = nz.min(np);
    let mut num = g.num().to_vec();
    for _ in 0..nz {
        num = deflate(&num, x);
    }
    let nn = poly::eval_real(&num, x);
    if nz > np {
        return Ok(0.0);
    }
    let dd = match domain {
        Domain::Continuous => {
            let mut den = g.den().to_vec();
            for _ in 0..np {
                den = deflate(&den, x);
            }
            poly::eval_real(&den, x)
        }
        Domain::Discrete { .. } => {
            // Leave out the poles at z = 1 and multiply the rest.
            let mut acc = Complex64::new(1.0, 0.0);
            for (p, at_one) in pole_set.roots.iter().zip(&pole_at_origin) {
                if !at_one {
                    acc *= 1.0 - p;
                }
            }
            acc.re
        }
    };
    if np > cancel {
        let sign = if nn == 0.0 || dd == 0.0 { 1.0 } else { (nn / dd).signum() };
        return Ok(sign * f64::INFINITY);
    }
    Ok(nn / dd)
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

/// True when every pole is strictly inside the stability region (Re s < 0, or |z| < 1), beyond
/// rounding: a pole on the boundary makes the model marginally stable at best, never stable.
pub fn is_stable(g: &TransferFunction) -> Result<bool> {
    Ok(stability(g)? == Stability::Stable)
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
