//! Block-diagram connections.

use super::TransferFunction;
use crate::error::{Result, SimError};
use crate::poly;

/// `G1·G2` (blocks in cascade).
pub fn series(g1: &TransferFunction, g2: &TransferFunction) -> Result<TransferFunction> {
    g1.mul(g2)
}

/// `G1 + G2` (blocks side by side, outputs summed).
pub fn parallel(g1: &TransferFunction, g2: &TransferFunction) -> Result<TransferFunction> {
    g1.add(g2)
}

/// The closed loop of `G` with `H` in the feedback path: `G/(1 − sign·G·H)`.
/// `sign = -1.0` is negative feedback (the usual case), `+1.0` positive. Computed as
/// python-control does: `num = n_G·d_H`, `den = d_G·d_H − sign·n_G·n_H`.
pub fn feedback(g: &TransferFunction, h: &TransferFunction, sign: f64) -> Result<TransferFunction> {
    if sign != 1.0 && sign != -1.0 {
        return Err(SimError::InvalidArgument(format!(
            "the feedback sign must be -1 (negative feedback) or +1 (positive), not {}",
            crate::fmt::num(sign)
        )));
    }
    let domain = g.domain().join(h.domain())?;
    let num = poly::mul(g.num(), h.den());
    let den =
        poly::sub(&poly::mul(g.den(), h.den()), &poly::scale(&poly::mul(g.num(), h.num()), sign));
    if poly::is_zero(&den) {
        return Err(SimError::SingularFeedback);
    }
    TransferFunction::new(num, den, domain)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::lti::tf;

    #[test]
    fn unity_feedback_of_first_order() {
        // K/(τs+1) with unity feedback: K/(τs+1+K); K = 10, τ = 0.5 -> 20/(s+22).
        let g = tf(&[10.0], &[0.5, 1.0]).unwrap();
        let one = tf(&[1.0], &[1.0]).unwrap();
        let cl = feedback(&g, &one, -1.0).unwrap();
        assert_eq!(cl.num(), &[20.0]);
        assert_eq!(cl.den(), &[1.0, 22.0]);
    }

    #[test]
    fn singular_loop_is_reported() {
        let g = tf(&[1.0], &[1.0]).unwrap();
        let h = tf(&[-1.0], &[1.0]).unwrap();
        assert_eq!(feedback(&g, &h, -1.0), Err(SimError::SingularFeedback));
    }
}
