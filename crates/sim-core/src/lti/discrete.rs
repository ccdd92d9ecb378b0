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
    let sys = g.to_ss()?.balanced();
    let n = sys.order();
    let (ad, bd, cd, dd) = match method {
        Discretization::Zoh => {
            let s = sample(&sys, ts, false)?;
            (s.ad, s.bd0, sys.c.clone(), sys.d)
        }
        Discretization::Tustin => {
            // scipy.signal.cont2discrete(method='bilinear'), alpha = 1/2.
            let eye = DMatrix::<f64>::identity(n, n);
            let ima = &eye - &sys.a * (0.5 * ts);
            let lu = ima.clone().lu();
            let ad = lu.solve(&(&eye + &sys.a * (0.5 * ts))).ok_or_else(|| singular_tustin(ts))?;
            let bd = lu.solve(&(&sys.b * ts)).ok_or_else(|| singular_tustin(ts))?;
            let cd = ima
                .transpose()
                .lu()
                .solve(&sys.c.transpose())
                .ok_or_else(|| singular_tustin(ts))?
                .transpose();
            let dd = sys.d + 0.5 * (&sys.c * &bd).get(0).copied().unwrap_or(0.0);
            (ad, bd, cd, dd)
        }
    };
    StateSpace { a: ad, b: bd, c: cd, d: dd, domain }.to_tf()
}

fn singular_tustin(ts: f64) -> SimError {
    SimError::InvalidArgument(format!(
        "the Tustin map is singular: the model has a pole at s = 2/T = {}; choose another sample time",
        2.0 / ts
    ))
}
