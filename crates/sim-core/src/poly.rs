//! Real polynomials as coefficient vectors in **descending** powers (MATLAB and numpy order):
//! `[a0, a1, …, an]` is `a0·xⁿ + a1·xⁿ⁻¹ + … + an`.
//!
//! These few operations are written out here rather than taken from a crate because they are
//! short, must never panic, and must use exactly numpy's conventions (so results match
//! python-control coefficient for coefficient). Root finding is delegated to nalgebra.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{Result, SimError};

/// Removes leading zero coefficients, keeping at least one coefficient.
pub fn trim(p: &[f64]) -> Vec<f64> {
    let first = p.iter().position(|&c| c != 0.0);
    match first {
        Some(i) => p.get(i..).map(<[f64]>::to_vec).unwrap_or_else(|| vec![0.0]),
        None => vec![0.0],
    }
}

/// The degree of a trimmed polynomial (0 for constants, including the zero polynomial).
pub fn degree(p: &[f64]) -> usize {
    trim(p).len().saturating_sub(1)
}

/// True when every coefficient is zero.
pub fn is_zero(p: &[f64]) -> bool {
    p.iter().all(|&c| c == 0.0)
}

/// `a + b`.
pub fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut out = vec![0.0; n];
    for (o, &c) in out.iter_mut().rev().zip(a.iter().rev()) {
        *o += c;
    }
    for (o, &c) in out.iter_mut().rev().zip(b.iter().rev()) {
        *o += c;
    }
    trim(&out)
}

/// `a - b`.
pub fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    add(a, &scale(b, -1.0))
}

/// `k·a`.
pub fn scale(a: &[f64], k: f64) -> Vec<f64> {
    a.iter().map(|&c| c * k).collect()
}

/// `a·b` (convolution of the coefficient vectors).
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return vec![0.0];
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (o, &y) in out.iter_mut().skip(i).zip(b.iter()) {
            *o += x * y;
        }
    }
    trim(&out)
}

/// Evaluates `p` at a complex point by Horner's rule.
pub fn eval(p: &[f64], z: Complex64) -> Complex64 {
    p.iter().fold(Complex64::new(0.0, 0.0), |acc, &c| acc * z + c)
}

/// Evaluates `p` at a real point by Horner's rule.
pub fn eval_real(p: &[f64], x: f64) -> f64 {
    p.iter().fold(0.0, |acc, &c| acc * x + c)
}

/// The monic polynomial with the given roots, times `k`. Complex roots should come in conjugate
/// pairs; the imaginary residue of the product is discarded.
pub fn from_roots(roots: &[Complex64], k: f64) -> Vec<f64> {
    let mut acc: Vec<Complex64> = vec![Complex64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![Complex64::new(0.0, 0.0); acc.len() + 1];
        for (i, &c) in acc.iter().enumerate() {
            if let Some(slot) = next.get_mut(i) {
                *slot += c;
            }
            if let Some(slot) = next.get_mut(i + 1) {
                *slot -= c * r;
            }
        }
        acc = next;
    }
    acc.iter().map(|c| c.re * k).collect()
}

/// The roots of `p` (numpy's `roots`: eigenvalues of the companion matrix), in no particular order.
/// Trailing zero coefficients give exact roots at zero.
pub fn roots(p: &[f64]) -> Result<Vec<Complex64>> {
    let p = trim(p);
    let zeros_at_origin = p.iter().rev().take_while(|&&c| c == 0.0).count();
    let core = p.get(..p.len() - zeros_at_origin).unwrap_or(&[]);
    let mut out = vec![Complex64::new(0.0, 0.0); zeros_at_origin];
    let n = core.len().saturating_sub(1);
    if n == 0 {
        return Ok(out);
    }
    let lead = core.first().copied().unwrap_or(1.0);
    let mut companion = DMatrix::<f64>::zeros(n, n);
    for (j, &c) in core.iter().skip(1).enumerate() {
        if let Some(e) = companion.get_mut((0, j)) {
            *e = -c / lead;
        }
    }
    for i in 1..n {
        if let Some(e) = companion.get_mut((i, i - 1)) {
            *e = 1.0;
        }
    }
    out.extend(eigenvalues(companion, "polynomial root")?);
    Ok(out)
}

/// Eigenvalues of a real square matrix, after Parlett–Reinsch balancing, with an iteration cap so
/// that a hard matrix returns an error instead of hanging (nalgebra's unbounded Schur iteration
/// can loop forever on some companion matrices).
pub fn eigenvalues(mut m: DMatrix<f64>, what: &'static str) -> Result<Vec<Complex64>> {
    if m.nrows() == 0 {
        return Ok(Vec::new());
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(SimError::NonFinite {
            what: "every matrix entry".into(),
            value: "NaN or infinite".into(),
        });
    }
    if let (1, Some(&v)) = (m.nrows(), m.get((0, 0))) {
        return Ok(vec![Complex64::new(v, 0.0)]);
    }
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut m);
    let max_iter = 100 * m.nrows().max(10);
    let schur = nalgebra::Schur::try_new(m, f64::EPSILON, max_iter)
        .ok_or(SimError::NoConvergence { what })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// The derivative of `p`.
pub fn derivative(p: &[f64]) -> Vec<f64> {
    let n = p.len();
    if n <= 1 {
        return vec![0.0];
    }
    let out: Vec<f64> =
        p.iter().take(n - 1).enumerate().map(|(i, &c)| c * (n - 1 - i) as f64).collect();
    trim(&out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_matches_numpy_conventions() {
        // numpy.polymul([1, 2], [1, 3]) == [1, 5, 6]
        assert_eq!(mul(&[1.0, 2.0], &[1.0, 3.0]), vec![1.0, 5.0, 6.0]);
        // numpy.polyadd([1, 0, 0], [2, 1]) == [1, 2, 1]
        assert_eq!(add(&[1.0, 0.0, 0.0], &[2.0, 1.0]), vec![1.0, 2.0, 1.0]);
        assert_eq!(trim(&[0.0, 0.0, 3.0, 0.0]), vec![3.0, 0.0]);
        assert_eq!(derivative(&[1.0, 5.0, 6.0]), vec![2.0, 5.0]);
    }

    #[test]
    fn roots_of_known_polynomials() {
        // (s+1)(s+2)(s^2+2s+5): roots -1, -2, -1±2j (analytic).
        let p = mul(&mul(&[1.0, 1.0], &[1.0, 2.0]), &[1.0, 2.0, 5.0]);
        let r = roots(&p).unwrap();
        assert_eq!(r.len(), 4);
        for (re, im) in [(-2.0, 0.0), (-1.0, -2.0), (-1.0, 0.0), (-1.0, 2.0)] {
            let want = Complex64::new(re, im);
            assert!(r.iter().any(|z| (z - want).norm() < 1e-12), "{want} not in {r:?}");
        }
        // s^2 (s+3): exact zeros at the origin.
        let r = roots(&[1.0, 3.0, 0.0, 0.0]).unwrap();
        assert_eq!(r.iter().filter(|z| z.norm() == 0.0).count(), 2);
    }

    #[test]
    fn from_roots_inverts_roots() {
        let p = vec![2.0, -3.0, 0.5, 7.0];
        let r = roots(&p).unwrap();
        let q = from_roots(&r, 2.0);
        for (a, b) in p.iter().zip(q.iter()) {
            assert!((a - b).abs() < 1e-12, "{p:?} vs {q:?}");
        }
    }
}
