//! Discretisation: `c2d`, and the exact sampled matrices that every time response uses.
//!
//! Zero-order hold samples `x' = Ax + Bu` exactly for piecewise-constant input with
//! `expm([[A, B], [0, 0]]·T)`. First-order hold (input linear between samples, the default of
//! `scipy.signal.lsim` and MATLAB `lsim`) uses the three-block exponential
//! `expm([[A·T, B·T, 0], [0, 0, I], [0, 0, 0]])`, exactly as scipy does.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::{Domain, StateSpace, TransferFunction};
use crate::error::{Result, SimError};

/// How `c2d` maps a continuous model to discrete time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretization {
    /// Zero-order hold on the input (exact for staircase inputs).
    Zoh,
    /// Bilinear (Tustin) substitution `s = (2/T)(z − 1)/(z + 1)`.
    Tustin,
}

/// Largest ‖A·T‖₁ accepted by the matrix exponential. Beyond it the model's fastest mode decays
/// by more than e^(10¹²) within one sample, which no lab asks for and which would overflow.
const MAX_EXP_NORM: f64 = 1e12;

/// `expm(m)`, refusing matrices that would overflow or contain NaN (nalgebra's Padé solver
/// would otherwise be handed a singular system).
pub(crate) fn expm(m: &DMatrix<f64>, dt: f64) -> Result<DMatrix<f64>> {
    let norm = m.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    if !norm.is_finite() {
        return Err(SimError::NonFinite {
            what: "the model matrices".into(),
            value: "NaN or infinite".into(),
        });
    }
    let too_long = SimError::StepTooLong { dt, context: crate::error::StepContext::Simulation };
    if norm > MAX_EXP_NORM {
        return Err(too_long);
    }
    let e = m.exp();
    if e.iter().all(|v| v.is_finite()) { Ok(e) } else { Err(too_long) }
}

/// Sampled matrices for `x[k+1] = Ad·x[k] + Bd0·u[k] + Bd1·u[k+1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    /// State transition over one step.
    pub ad: DMatrix<f64>,
    /// Input weight of the sample at the start of the step.
    pub bd0: DVector<f64>,
    /// Input weight of the sample at the end of the step (zero for ZOH).
    pub bd1: DVector<f64>,
}

/// Exact sampling of a continuous model with step `dt`, for ZOH (`foh = false`) or FOH.
pub fn sample(sys: &StateSpace, dt: f64, foh: bool) -> Result<Sampled> {
    let n = sys.order();
    if foh {
        let size = n + 2;
        let mut m = DMatrix::<f64>::zeros(size, size);
        m.view_mut((0, 0), (n, n)).copy_from(&(&sys.a * dt));
        m.view_mut((0, n), (n, 1)).copy_from(&(&sys.b * dt));
        if let Some(e) = m.get_mut((n, n + 1)) {
            *e = 1.0;
        }
        let e = expm(&m, dt)?;
        let ad = e.view((0, 0), (n, n)).into_owned();
        let bd1: DVector<f64> = e.view((0, n + 1), (n, 1)).column(0).into_owned();
        let bd0: DVector<f64> = e.view((0, n), (n, 1)).column(0).into_owned() - &bd1;
        Ok(Sampled { ad, bd0, bd1 })
    } else {
        let size = n + 1;
        let mut m = DMatrix::<f64>::zeros(size, size);
        m.view_mut((0, 0), (n, n)).copy_from(&(&sys.a * dt));
        m.view_mut((0, n), (n, 1)).copy_from(&(&sys.b * dt));
        let e = expm(&m, dt)?;
        Ok(Sampled {
            ad: e.view((0, 0), (n, n)).into_owned(),
            bd0: e.view((0, n), (n, 1)).column(0).into_owned(),
            bd1: DVector::zeros(n),
        })
    }
}

/// Discretises a continuous transfer function with sample time `ts`.
///
/// ```
/// use sim_core::lti::{tf, c2d, Discretization};
/// // 1/(s+1) with ZOH at T = 0.1: (1 - e^-0.1)/(z - e^-0.1)
/// let g = c2d(&tf(&[1.0], &[1.0, 1.0]).unwrap(), 0.1, Discretization::Zoh).unwrap();
/// let a = (-0.1f64).exp();
/// assert!((g.den()[1] + a).abs() < 1e-12 && (g.num()[0] - (1.0 - a)).abs() < 1e-12);
/// ```
pub fn c2d(g: &TransferFunction, ts: f64, method: Discretization) -> Result<TransferFunction> {
    let domain = Domain::discrete(ts)?;
    if !g.domain().is_continuous() {
        return Err(SimError::InvalidArgument(
            "c2d needs a continuous-time system, but this one is already discrete".into(),
        ));
    }
    g.require_proper("discretisation")?;
    if g.is_static() {
        return Ok(g.with_domain(domain));
    }
    match method {
        Discretization::Zoh => c2d_zoh(g, ts, domain),
        Discretization::Tustin => c2d_tustin(g, ts, domain),
    }
    .map_err(|e| e.in_context(crate::error::StepContext::Discretisation))
}

/// Zero-order-hold discretisation, accurate to rounding in every coefficient that the double
/// coefficients of the model determine.
///
/// The usual route (realise, `expm`, then `ss2tf` as `poly(Ad − Bd·Cd) − poly(Ad)`) loses the
/// numerator to cancellation: for a sampling much faster than the dynamics the numerator
/// coefficients are of order `T^r` (`r` the relative degree) and come out as differences of
/// numbers of order 1. scipy's `cont2discrete` is off by 8·10⁻¹⁰ (relative) on
/// `40/((s+1)(s+2)(s+5))` at `T = 5 ms`, and by 5·10⁻³ on some fast-sampled fourth-order
/// models. Here the denominator is `Π(z − e^{pᵢT})` over the continuous poles (ZOH maps each
/// pole through the exponential), and each numerator coefficient is taken from whichever of two
/// computations has the smaller rounding-error bound for it:
/// - **the δ form in scaled time** (accurate when sampling fast): time is rescaled so that the
///   sample time is 1 (`s = σ/T`), so every entry of the sampled matrices is of order 1, and
///   the model is written in `w = z − 1`, where nothing near 1 is subtracted from 1 (see
///   [`zoh_delta`]);
/// - **the modal form** (accurate when sampling slowly, where tiny coefficients are products of
///   tiny `e^{pT}`): `G(z) = D + Σᵢ cᵢ·(e^{pᵢT} − 1)/pᵢ / (z − e^{pᵢT})` with the residues
///   `cᵢ = N(pᵢ)/D′(pᵢ)`, for distinct poles only.
///
/// `tests/tests/c2d_exact.rs` checks both against 50-digit references.
fn c2d_zoh(g: &TransferFunction, ts: f64, domain: Domain) -> Result<TransferFunction> {
    let den = g.den();
    let n = den.len() - 1;
    let mut num = vec![0.0; (n + 1).saturating_sub(g.num().len())];
    num.extend_from_slice(g.num());
    let poles = g.pole_roots()?.roots;
    let mapped: Vec<Complex64> = poles.iter().map(|p| (p * ts).exp()).collect();
    let den_d = crate::poly::from_roots(&mapped, 1.0);
    let mut candidates = vec![zoh_delta(&num, den, &poles, ts)?];
    if let Some(modal) = zoh_modal(&num, den, &poles, &mapped, ts) {
        candidates.push(modal);
    }
    let num_d: Vec<f64> = (0..=n)
        .map(|k| {
            candidates
                .iter()
                .filter_map(|(v, e)| Some((*v.get(k)?, *e.get(k)?)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(0.0, |(v, _)| v)
        })
        .collect();
    // ZOH maps each pole through the exponential, so the poles are known exactly; the zeros
    // (sampling zeros among them) only through the numerator.
    TransferFunction::with_factors(
        num_d.clone(),
        den_d,
        domain,
        super::tf::Factors {
            num: vec![super::tf::Factor::Poly(num_d)],
            den: vec![super::tf::Factor::Roots(mapped)],
        },
    )
}

/// The numerator through the δ form `w = z − 1` in scaled time, with a rounding-error bound
/// per coefficient (see [`c2d_zoh`]): `Ad − I = Ã·φ₁(Ã)` and `Bd = φ₁(Ã)·B̃` come from one
/// exponential of `[[Ã, I], [0, 0]]` without subtracting 1 from numbers near 1, the
/// denominator in `w` has the roots `e^{pᵢT} − 1` (by `expm1`), and the numerator in `w` is
/// shifted back to powers of `z` at the end.
fn zoh_delta(
    num: &[f64],
    den: &[f64],
    poles: &[Complex64],
    ts: f64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = den.len() - 1;
    let scale = |p: &[f64]| -> Vec<f64> {
        let mut f = 1.0;
        p.iter()
            .map(|&c| {
                let v = c * f;
                f *= ts;
                v
            })
            .collect()
    };
    let scaled = TransferFunction::new(scale(num), scale(den), Domain::Continuous)?;
    let sys = scaled.to_ss()?;
    let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&sys.a);
    m.view_mut((0, n), (n, n)).copy_from(&DMatrix::<f64>::identity(n, n));
    let e = expm(&m, ts).map_err(|e| match e {
        SimError::StepTooLong { context, .. } => SimError::StepTooLong { dt: ts, context },
        other => other,
    })?;
    let phi = e.view((0, n), (n, n)).into_owned();
    let ead = &sys.a * &phi; // Ad − I
    let bd: DVector<f64> = &phi * &sys.b;
    let (ead_abs, c_abs) = (ead.abs(), sys.c.abs());
    let mut eta = vec![sys.d];
    let mut eta_size = vec![sys.d.abs()];
    let (mut v, mut v_size) = (bd.clone(), bd.abs());
    for _ in 0..n {
        eta.push((&sys.c * &v).get(0).copied().unwrap_or(0.0));
        eta_size.push((&c_abs * &v_size).get(0).copied().unwrap_or(0.0));
        v = &ead * v;
        v_size = &ead_abs * v_size;
    }
    let shifted: Vec<Complex64> = poles.iter().map(|p| expm1(p * ts)).collect();
    let den_w = crate::poly::from_roots(&shifted, 1.0);
    let eps = f64::EPSILON * (n + 2) as f64;
    // Numerator in w, with the size of what each coefficient was summed from.
    let mut beta = Vec::with_capacity(n + 1);
    let mut beta_size = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let (mut sum, mut size) = (0.0, 0.0);
        for (j, a) in den_w.iter().take(k + 1).enumerate() {
            let (h, hs) = (
                eta.get(k - j).copied().unwrap_or(0.0),
                eta_size.get(k - j).copied().unwrap_or(0.0),
            );
            sum += a * h;
            size += a.abs() * (h.abs() + hs);
        }
        beta.push(sum);
        beta_size.push(size);
    }
    // Back to z: Σ βₖ (z − 1)^{n−k}, with |βₖ| (z + 1)^{n−k} bounding the terms.
    let mut out = vec![0.0; n + 1];
    let mut err = vec![0.0; n + 1];
    let mut power = vec![1.0]; // (z − 1)^{n−k}, built from k = n down
    let mut power_abs = vec![1.0];
    for k in (0..=n).rev() {
        let (b, bs) =
            (beta.get(k).copied().unwrap_or(0.0), beta_size.get(k).copied().unwrap_or(0.0));
        let off = (n + 1).saturating_sub(power.len());
        for (i, (p, pa)) in power.iter().zip(&power_abs).enumerate() {
            if let (Some(o), Some(e)) = (out.get_mut(off + i), err.get_mut(off + i)) {
                *o += b * p;
                *e += (b.abs() + bs) * pa;
            }
        }
        power = crate::poly::mul(&power, &[1.0, -1.0]);
        power_abs = crate::poly::mul(&power_abs, &[1.0, 1.0]);
    }
    Ok((out, err.iter().map(|e| e * eps).collect()))
}

/// The numerator in modal form, with a rounding-error bound per coefficient, for distinct
/// poles (see [`c2d_zoh`]); `None` when two poles are too close for their residues to be
/// accurate.
fn zoh_modal(
    num: &[f64],
    den: &[f64],
    poles: &[Complex64],
    mapped: &[Complex64],
    ts: f64,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = poles.len();
    let scale = poles.iter().map(|p| p.norm()).fold(0.0_f64, f64::max).max(f64::MIN_POSITIVE);
    for (i, a) in poles.iter().enumerate() {
        if poles.iter().skip(i + 1).any(|b| (a - b).norm() <= 1e-6 * scale) {
            return None;
        }
    }
    let d = num.first().copied().unwrap_or(0.0);
    let dden = crate::poly::derivative(den);
    // Weight of each mode: cᵢ·(e^{pᵢT} − 1)/pᵢ, the second factor as T·φ₁(pᵢT) (→ T at p = 0).
    let mut weights = Vec::with_capacity(n);
    let mut weight_err = Vec::with_capacity(n);
    for p in poles {
        let slope = crate::poly::eval(&dden, *p);
        if slope.norm() == 0.0 {
            return None;
        }
        let c = crate::poly::eval(num, *p) / slope;
        let x = p * ts;
        let phi = if x.norm() < 1e-300 { Complex64::new(ts, 0.0) } else { expm1(x) / p };
        weights.push(c * phi);
        // The residue is as accurate as the pole: relative error about ε·κ, with κ the
        // pole's condition number Σ|aₖ||p|ᵏ / |D′(p)|.
        let size: f64 =
            den.iter().rev().enumerate().map(|(k, a)| a.abs() * p.norm().powi(k as i32)).sum();
        weight_err.push((c * phi).norm() * (1.0 + size / slope.norm() / p.norm().max(1e-300)));
    }
    let mut out = vec![0.0; n + 1];
    let mut err = vec![0.0; n + 1];
    // D·Π(z − aⱼ).
    let all = crate::poly::from_roots(mapped, 1.0);
    let all_abs = abs_product(mapped, None);
    for ((o, e), (c, ca)) in out.iter_mut().zip(err.iter_mut()).zip(all.iter().zip(&all_abs)) {
        *o += d * c;
        *e += d.abs() * ca;
    }
    for (i, (w, we)) in weights.iter().zip(&weight_err).enumerate() {
        let others: Vec<Complex64> =
            mapped.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, a)| *a).collect();
        let prod = complex_from_roots(&others);
        let prod_abs = abs_product(mapped, Some(i));
        for (k, (c, ca)) in prod.iter().zip(&prod_abs).enumerate() {
            if let (Some(o), Some(e)) = (out.get_mut(k + 1), err.get_mut(k + 1)) {
                *o += (w * c).re;
                *e += w.norm() * ca + we * ca;
            }
        }
    }
    let eps = f64::EPSILON * (n + 2) as f64;
    Some((out, err.iter().map(|e| e * eps).collect()))
}

/// `e^x − 1` for complex `x`, without cancellation for small `x`.
fn expm1(x: Complex64) -> Complex64 {
    let (re, im) = (x.re, x.im);
    let half = (0.5 * im).sin();
    Complex64::new(re.exp_m1() * im.cos() - 2.0 * half * half, re.exp() * im.sin())
}

/// Coefficients of `Π(z − rⱼ)` in complex arithmetic.
fn complex_from_roots(roots: &[Complex64]) -> Vec<Complex64> {
    let mut acc = vec![Complex64::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex64::new(0.0, 0.0); acc.len() + 1];
        for (i, c) in acc.iter().enumerate() {
            if let Some(slot) = next.get_mut(i) {
                *slot += c;
            }
            if let Some(slot) = next.get_mut(i + 1) {
                *slot -= c * r;
            }
        }
        acc = next;
    }
    acc
}

/// Coefficients of `Π(z + |rⱼ|)` over the roots except `skip`: bounds on the magnitudes of
/// what the coefficients of `Π(z − rⱼ)` are summed from.
fn abs_product(roots: &[Complex64], skip: Option<usize>) -> Vec<f64> {
    let mut acc = vec![1.0];
    for (j, r) in roots.iter().enumerate() {
        if Some(j) == skip {
            continue;
        }
        acc = crate::poly::mul(&acc, &[1.0, r.norm()]);
    }
    acc
}

/// Bilinear (Tustin) discretisation by substituting `s = (2/T)(z − 1)/(z + 1)` into the
/// polynomials: `N(s)/D(s)` becomes `Σ bₖ (2/T)^{n−k} (z−1)^{n−k} (z+1)^k` over the same
/// sum for `D`. This is scipy's `cont2discrete(method='bilinear')` without the detour through
/// a state-space realisation.
fn c2d_tustin(g: &TransferFunction, ts: f64, domain: Domain) -> Result<TransferFunction> {
    let den = g.den();
    let n = den.len() - 1;
    let mut num = vec![0.0; (n + 1).saturating_sub(g.num().len())];
    num.extend_from_slice(g.num());
    let c = 2.0 / ts;
    // A pole at s = 2/T maps to z = ∞: the discrete model would lose an order.
    if crate::poly::eval_real(den, c).abs() <= 1e-12 * den.iter().map(|a| a.abs()).sum::<f64>() {
        return Err(singular_tustin(ts));
    }
    // Powers (z − 1)^i and (z + 1)^j for i, j ≤ n.
    let powers = |root: f64| {
        let mut out = vec![vec![1.0]];
        for k in 1..=n {
            let prev = out.get(k - 1).cloned().unwrap_or_else(|| vec![1.0]);
            out.push(crate::poly::mul(&prev, &[1.0, -root]));
        }
        out
    };
    let minus = powers(1.0);
    let plus = powers(-1.0);
    let map = |p: &[f64]| -> Vec<f64> {
        let mut acc = vec![0.0; n + 1];
        for (k, &b) in p.iter().enumerate() {
            let (Some(zm), Some(zp)) = (minus.get(n - k), plus.get(k)) else { continue };
            let term = crate::poly::mul(zm, zp);
            let w = b * c.powi((n - k) as i32);
            let pad = (n + 1).saturating_sub(term.len());
            for (slot, t) in acc.iter_mut().skip(pad).zip(&term) {
                *slot += w * t;
            }
        }
        acc
    };
    // The bilinear map sends each root to (1 + rT/2)/(1 − rT/2), and each zero at infinity to
    // z = −1: the roots are known exactly from the continuous ones.
    let bilinear = |r: &Complex64| (1.0 + r * (0.5 * ts)) / (1.0 - r * (0.5 * ts));
    let poles: Vec<Complex64> = g.pole_roots()?.roots.iter().map(bilinear).collect();
    let mut zeros: Vec<Complex64> = g.zero_roots()?.roots.iter().map(bilinear).collect();
    let factors = if crate::poly::is_zero(g.num()) {
        None
    } else {
        zeros.extend(std::iter::repeat_n(Complex64::new(-1.0, 0.0), n.saturating_sub(zeros.len())));
        Some(super::tf::Factors {
            num: vec![super::tf::Factor::Roots(zeros)],
            den: vec![super::tf::Factor::Roots(poles)],
        })
    };
    match factors {
        Some(f) => TransferFunction::with_factors(map(&num), map(den), domain, f),
        None => TransferFunction::new(map(&num), map(den), domain),
    }
}

fn singular_tustin(ts: f64) -> SimError {
    SimError::InvalidArgument(format!(
        "the Tustin map is singular: the model has a pole at s = 2/T = {}; choose another sample time",
        crate::fmt::num(2.0 / ts)
    ))
}
