//! Zero-pole-gain form `k·Π(s − zᵢ)/Π(s − pⱼ)`.

use num_complex::Complex64;

use super::{Domain, TransferFunction};
use crate::error::{Result, SimError};

/// Zeros, poles and gain. Complex zeros and poles must come in conjugate pairs so that the
/// model has real coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct Zpk {
    /// Zeros.
    pub zeros: Vec<Complex64>,
    /// Poles.
    pub poles: Vec<Complex64>,
    /// Gain `k` (the leading coefficient ratio, not the DC gain).
    pub gain: f64,
    /// Continuous or discrete.
    pub domain: Domain,
}

/// A continuous-time transfer function from zeros, poles and gain.
pub fn zpk(zeros: &[Complex64], poles: &[Complex64], gain: f64) -> Result<TransferFunction> {
    Zpk::new(zeros.to_vec(), poles.to_vec(), gain, Domain::Continuous)?.to_tf()
}

impl Zpk {
    /// Checks the roots (finite, conjugate pairs) and builds the form.
    pub fn new(
        zeros: Vec<Complex64>,
        poles: Vec<Complex64>,
        gain: f64,
        domain: Domain,
    ) -> Result<Self> {
        crate::error::finite("the zpk gain", gain)?;
        for (what, list) in [("zero", &zeros), ("pole", &poles)] {
            for r in list.iter() {
                if !(r.re.is_finite() && r.im.is_finite()) {
                    return Err(SimError::NonFinite {
                        what: format!("every {what}"),
                        value: format!("{r}"),
                    });
                }
                if r.im != 0.0 {
                    let pair = list
                        .iter()
                        .filter(|q| (**q - r.conj()).norm() <= 1e-9 * r.norm().max(1.0))
                        .count();
                    let same = list
                        .iter()
                        .filter(|q| (**q - *r).norm() <= 1e-9 * r.norm().max(1.0))
                        .count();
                    if pair < same {
                        return Err(SimError::InvalidArgument(format!(
                            "the complex {what} {} has no conjugate partner: add {} too so the model has real coefficients",
                            fmt_c(*r),
                            fmt_c(r.conj())
                        )));
                    }
                }
            }
        }
        Ok(Zpk { zeros, poles, gain, domain })
    }
}

fn fmt_c(z: Complex64) -> String {
    crate::fmt::complex(z)
}
