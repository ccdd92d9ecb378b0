//! Conversions between transfer-function, state-space and zero-pole-gain forms.

use nalgebra::{DMatrix, DVector, RowDVector};

use super::{StateSpace, TransferFunction, Zpk};
use crate::error::Result;
use crate::poly;

impl TransferFunction {
    /// The controllable canonical realisation, exactly as `scipy.signal.tf2ss` builds it:
    /// `A` has `-den[1..]` in its first row and ones on the sub-diagonal, `B = e₁`,
    /// `C = num[1..] - num[0]·den[1..]` (numerator padded to the denominator's length),
    /// `D = num[0]`. Fails for improper models.
    pub fn to_ss(&self) -> Result<StateSpace> {
        self.require_proper("state-space realisation")?;
        let den = self.den();
        let n = den.len() - 1;
        let mut num = vec![0.0; den.len().saturating_sub(self.num().len())];
        num.extend_from_slice(self.num());
        let d = num.first().copied().unwrap_or(0.0);
        let mut a = DMatrix::<f64>::zeros(n, n);
        for (j, &c) in den.iter().skip(1).enumerate() {
            if let Some(e) = a.get_mut((0, j)) {
                *e = -c;
            }
        }
        for i in 1..n {
            if let Some(e) = a.get_mut((i, i - 1)) {
                *e = 1.0;
            }
        }
        let mut b = DVector::<f64>::zeros(n);
        if let Some(e) = b.get_mut(0) {
            *e = 1.0;
        }
        let c: Vec<f64> =
            num.iter().skip(1).zip(den.iter().skip(1)).map(|(&nk, &dk)| nk - d * dk).collect();
        Ok(StateSpace { a, b, c: RowDVector::from_vec(c), d, domain: self.domain() })
    }

    /// Zeros, poles and gain.
    pub fn to_zpk(&self) -> Result<Zpk> {
        let zeros = self.zero_roots()?.roots;
        let poles = self.pole_roots()?.roots;
        Ok(Zpk {
            zeros,
            poles,
            gain: self.num().first().copied().unwrap_or(0.0),
            domain: self.domain(),
        })
    }
}

impl StateSpace {
    /// The transfer function, as `scipy.signal.ss2tf` computes it:
    /// `den = poly(A)`, `num = poly(A − B·C) + (D − 1)·den`.
    pub fn to_tf(&self) -> Result<TransferFunction> {
        let den = poly::from_roots(&poly::eigenvalues(self.a.clone(), "pole")?, 1.0);
        let abc = &self.a - &self.b * &self.c;
        let num_a = poly::from_roots(&poly::eigenvalues(abc, "zero")?, 1.0);
        let num = poly::add(&num_a, &poly::scale(&den, self.d - 1.0));
        // Values within rounding of zero in the leading position come from cancellation.
        let scale = num.iter().chain(den.iter()).fold(0.0_f64, |m, v| m.max(v.abs()));
        let num: Vec<f64> =
            num.iter().map(|&v| if v.abs() <= 1e-14 * scale { 0.0 } else { v }).collect();
        TransferFunction::new(num, den, self.domain)
    }
}

impl Zpk {
    /// The transfer function with real coefficients.
    pub fn to_tf(&self) -> Result<TransferFunction> {
        TransferFunction::with_factors(
            poly::from_roots(&self.zeros, self.gain),
            poly::from_roots(&self.poles, 1.0),
            self.domain,
            super::tf::Factors {
                num: vec![super::tf::Factor::Roots(self.zeros.clone())],
                den: vec![super::tf::Factor::Roots(self.poles.clone())],
            },
        )
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use crate::lti::tf;

    #[test]
    fn tf2ss_matches_scipy() {
        // scipy.signal.tf2ss([1, 3], [1, 3, 2]) -> A=[[-3,-2],[1,0]], B=[[1],[0]], C=[[1,3]], D=[[0]]
        let s = tf(&[1.0, 3.0], &[1.0, 3.0, 2.0]).unwrap().to_ss().unwrap();
        assert_eq!(s.a.as_slice(), &[-3.0, 1.0, -2.0, 0.0]); // column-major
        assert_eq!(s.b.as_slice(), &[1.0, 0.0]);
        assert_eq!(s.c.as_slice(), &[1.0, 3.0]);
        assert_eq!(s.d, 0.0);
        // biproper: scipy.signal.tf2ss([2, 1], [1, 4]) -> C = [[-7]], D = [[2]]
        let s = tf(&[2.0, 1.0], &[1.0, 4.0]).unwrap().to_ss().unwrap();
        assert_eq!(s.c.as_slice(), &[-7.0]);
        assert_eq!(s.d, 2.0);
    }

    #[test]
    fn round_trip_tf_ss_tf() {
        let g = tf(&[2.0, 5.0, 1.0], &[1.0, 3.0, 4.0, 2.0]).unwrap();
        let back = g.to_ss().unwrap().to_tf().unwrap();
        assert_eq!(back.den().len(), 4);
        for (a, b) in g.num().iter().zip(back.num().iter()) {
            assert!((a - b).abs() < 1e-10, "{:?} vs {:?}", g.num(), back.num());
        }
        for (a, b) in g.den().iter().zip(back.den().iter()) {
            assert!((a - b).abs() < 1e-10);
        }
    }
}
