//! State-space models `x' = A x + B u, y = C x + D u` (or `x[k+1] = …` in discrete time).

use nalgebra::{DMatrix, DVector, RowDVector};

use super::Domain;
use crate::error::{Result, SimError};

/// A SISO state-space model.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix, n×n.
    pub a: DMatrix<f64>,
    /// Input column, n×1.
    pub b: DVector<f64>,
    /// Output row, 1×n.
    pub c: RowDVector<f64>,
    /// Feedthrough.
    pub d: f64,
    /// Continuous or discrete.
    pub domain: Domain,
}

/// A continuous-time state-space model from row-major `a` (n×n), `b` (n), `c` (n) and `d`.
pub fn ss(a: &[f64], b: &[f64], c: &[f64], d: f64) -> Result<StateSpace> {
    StateSpace::from_slices(a, b, c, d, Domain::Continuous)
}

impl StateSpace {
    /// Builds a model from slices (row-major `a`), checking every dimension and value.
    pub fn from_slices(a: &[f64], b: &[f64], c: &[f64], d: f64, domain: Domain) -> Result<Self> {
        let n = b.len();
        if a.len() != n * n || c.len() != n {
            return Err(SimError::InvalidArgument(format!(
                "state-space sizes do not agree: A has {} entries, B has {} and C has {}; with n states A needs n·n entries and B and C n each",
                a.len(),
                b.len(),
                c.len()
            )));
        }
        let sys = StateSpace {
            a: DMatrix::from_row_slice(n, n, a),
            b: DVector::from_column_slice(b),
            c: RowDVector::from_row_slice(c),
            d,
            domain,
        };
        sys.check()?;
        Ok(sys)
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.b.len()
    }

    fn check(&self) -> Result<()> {
        let finite = self.a.iter().chain(self.b.iter()).chain(self.c.iter()).all(|v| v.is_finite())
            && self.d.is_finite();
        if finite {
            Ok(())
        } else {
            Err(SimError::NonFinite {
                what: "every state-space entry".into(),
                value: "NaN or infinite".into(),
            })
        }
    }

    /// A similarity transform `x = T z`: returns `(T⁻¹AT, T⁻¹B, CT, D)`.
    pub fn transform(&self, t: &DMatrix<f64>) -> Result<Self> {
        let n = self.order();
        if t.nrows() != n || t.ncols() != n {
            return Err(SimError::InvalidArgument("the transform must be n×n".into()));
        }
        let t_inv = t.clone().try_inverse().ok_or_else(|| {
            SimError::InvalidArgument("the similarity transform is singular".into())
        })?;
        Ok(StateSpace {
            a: &t_inv * &self.a * t,
            b: &t_inv * &self.b,
            c: &self.c * t,
            d: self.d,
            domain: self.domain,
        })
    }

    /// Diagonal (power-of-two) balancing of A, with B and C transformed to match. The
    /// input–output behaviour is unchanged; the matrix exponential becomes better conditioned.
    pub fn balanced(&self) -> Self {
        let mut a = self.a.clone();
        let dvec = crate::poly::balance(&mut a);
        let b = self.b.component_div(&dvec);
        let c = self.c.component_mul(&dvec.transpose());
        StateSpace { a, b, c, d: self.d, domain: self.domain }
    }
}
