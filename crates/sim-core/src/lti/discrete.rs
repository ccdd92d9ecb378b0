//! Discretisation: `c2d`, and the exact sampled matrices that every time response uses.
//!
//! Zero-order hold samples `x' = Ax + Bu` exactly for piecewise-constant input with
//! `expm([[A, B], [0, 0]]·T)`. First-order hold (input linear between samples, the default of
//! `scipy.signal.lsim` and MATLAB `lsim`) uses the three-block exponential
//! `expm([[A·T, B·T, 0], [0, 0, I], [0, 0, 0]])`, exactly as scipy does.

use nalgebra::{DMatrix, DVector};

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
pub(crate) fn expm(m: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let norm = m.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    if !norm.is_finite() {
        return Err(SimError::NonFinite {
            what: "the model matrices".into(),
            value: "NaN or infinite".into(),
        });
    }
    if norm > MAX_EXP_NORM {
        return Err(SimError::InvalidArgument(format!(
            "the time step is far too long for this model's fastest dynamics (‖A·dt‖ = {norm:.3e}); use a smaller dt"
        )));
    }
    let e = m.exp();
    if e.iter().all(|v| v.is_finite()) {
        Ok(e)
    } else {
        Err(SimError::InvalidArgument(
            "the response overflows over one time step; use a smaller dt".into(),
        ))
    }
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
        let e = expm(&m)?;
        let ad = e.view((0, 0), (n, n)).into_owned();
        let bd1: DVector<f64> = e.view((0, n + 1), (n, 1)).column(0).into_owned();
        let bd0: DVector<f64> = e.view((0, n), (n, 1)).column(0).into_owned() - &bd1;
        Ok(Sampled { ad, bd0, bd1 })
    } else {
        let size = n + 1;
        let mut m = DMatrix::<f64>::zeros(size, size);
        m.view_mut((0, 0), (n, n)).copy_from(&(&sys.a * dt));
        m.view_mut((0, n), (n, 1)).copy_from(&(&sys.b * dt));
        let e = expm(&m)?;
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
}

/// Zero-order-hold discretisation, accurate to rounding in every coefficient.
///
/// The usual route (realise, `expm`, then `ss2tf` as `poly(Ad − Bd·Cd) − poly(Ad)`) loses the
/// numerator to cancellation: for a sampling much faster than the dynamics the numerator
/// coefficients are of order `T^r` (`r` the relative degree) and come out as differences of
/// numbers of order 1. scipy's `cont2discrete` is off by 7·10⁻¹⁰ (relative) on
/// `40/((s+1)(s+2)(s+5))` at `T = 5 ms`. Here instead:
/// - time is rescaled so that the sample time is 1 (`s = σ/T`), so every entry of the sampled
///   matrices is of order 1 and computed to full relative precision;
/// - the denominator is `Π(z − e^{pᵢT})` over the continuous poles (exact: ZOH maps each pole
///   through the exponential);
/// - the numerator comes from the Markov parameters `hₖ = C·Ad^{k−1}·Bd` of the sampled model
///   (`h₀ = D`) convolved with the denominator, `bₘ = Σⱼ aⱼ·h_{m−j}`, which needs no
///   subtraction of nearly equal polynomials.
fn c2d_zoh(g: &TransferFunction, ts: f64, domain: Domain) -> Result<TransferFunction> {
    let den = g.den();
    let n = den.len() - 1;
    let mut num = vec![0.0; (n + 1).saturating_sub(g.num().len())];
    num.extend_from_slice(g.num());
    // G(σ/T): coefficient k (of σ^(n−k)) times T^k, for numerator and (monic) denominator.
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
    let scaled = TransferFunction::new(scale(&num), scale(den), Domain::Continuous)?;
    let sys = scaled.to_ss()?;
    let sampled = sample(&sys, 1.0, false)?;
    // Markov parameters h_0 … h_n.
    let mut h = Vec::with_capacity(n + 1);
    h.push(sys.d);
    let mut v = sampled.bd0.clone();
    for _ in 0..n {
        h.push((&sys.c * &v).get(0).copied().unwrap_or(0.0));
        v = &sampled.ad * v;
    }
    let poles = crate::poly::roots(den)?;
    let mapped: Vec<num_complex::Complex64> = poles.iter().map(|p| (p * ts).exp()).collect();
    let den_d = crate::poly::from_roots(&mapped, 1.0);
    let num_d: Vec<f64> = (0..=n)
        .map(|m| {
            den_d
                .iter()
                .take(m + 1)
                .enumerate()
                .map(|(j, a)| a * h.get(m - j).copied().unwrap_or(0.0))
                .sum()
        })
        .collect();
    TransferFunction::new(num_d, den_d, domain)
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
    TransferFunction::new(map(&num), map(den), domain)
}

fn singular_tustin(ts: f64) -> SimError {
    SimError::InvalidArgument(format!(
        "the Tustin map is singular: the model has a pole at s = 2/T = {}; choose another sample time",
        2.0 / ts
    ))
}
