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

/// Evaluates `p` at a complex point by Horner's rule. The result overflows to infinity (or
/// underflows to zero) only when the true value is outside f64's range; use [`eval_scaled`] when
/// the value itself may be out of range.
pub fn eval(p: &[f64], z: Complex64) -> Complex64 {
    eval_scaled(p, z).to_complex()
}

/// A complex number as `mantissa · 2^exp2`, so that values far beyond f64's range (the gain of
/// `1/(s+1)^60` at 10⁹ rad/s is 10⁻⁵⁴⁰) keep their magnitude and direction. Scaling by powers of
/// two is exact, so nothing is lost where plain arithmetic would not have overflowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaled {
    /// The mantissa; zero, or with its larger component in [1, 2) once normalised.
    pub mantissa: Complex64,
    /// The power of two.
    pub exp2: i64,
}

/// Mantissas are renormalised only when they leave this range, which keeps the common case
/// (no rescaling at all) as fast as plain Horner.
const RESCALE_ABOVE: f64 = 1.2676506002282294e30; // 2^100
const RESCALE_BELOW: f64 = 7.888609052210118e-31; // 2^-100

impl Scaled {
    /// Zero.
    pub const ZERO: Scaled = Scaled { mantissa: Complex64::new(0.0, 0.0), exp2: 0 };

    /// A finite complex number (non-finite parts are kept as they are, with exponent 0).
    pub fn new(z: Complex64) -> Self {
        Scaled { mantissa: z, exp2: 0 }.normalised()
    }

    fn normalised(self) -> Self {
        let big = self.mantissa.re.abs().max(self.mantissa.im.abs());
        if big == 0.0 || !big.is_finite() {
            return Scaled {
                mantissa: self.mantissa,
                exp2: if big == 0.0 { 0 } else { self.exp2 },
            };
        }
        let k = exponent_of(big);
        Scaled { mantissa: self.mantissa * pow2(-k), exp2: self.exp2 + k }
    }

    fn tidy(self) -> Self {
        let big = self.mantissa.re.abs().max(self.mantissa.im.abs());
        if (RESCALE_BELOW..=RESCALE_ABOVE).contains(&big) { self } else { self.normalised() }
    }

    /// True for zero.
    pub fn is_zero(&self) -> bool {
        self.mantissa.re == 0.0 && self.mantissa.im == 0.0
    }

    /// The value as an f64 complex number: infinite or zero only when it is out of range.
    pub fn to_complex(self) -> Complex64 {
        let (mut m, mut e) = (self.mantissa, self.exp2);
        // Apply the exponent in steps that each stay inside f64's exponent range.
        while e != 0 && !(m.re == 0.0 && m.im == 0.0) && m.is_finite() {
            let step = e.clamp(-1000, 1000);
            m *= pow2(step);
            e -= step;
        }
        m
    }

    /// `log10 |self|` (−∞ for zero), exact in range even where `|self|` is not representable.
    pub fn log10_abs(self) -> f64 {
        let n = self.normalised();
        n.mantissa.norm().log10() + n.exp2 as f64 * std::f64::consts::LOG10_2
    }

    /// The argument in radians.
    pub fn arg(self) -> f64 {
        self.mantissa.arg()
    }
}

impl std::ops::Mul for Scaled {
    type Output = Scaled;

    /// `self · other`.
    fn mul(self, other: Scaled) -> Scaled {
        Scaled { mantissa: self.mantissa * other.mantissa, exp2: self.exp2 + other.exp2 }.tidy()
    }
}

impl std::ops::Div for Scaled {
    type Output = Scaled;

    /// `self / other`; dividing by zero gives a non-finite mantissa, as f64 division would.
    fn div(self, other: Scaled) -> Scaled {
        if other.is_zero() {
            let inf = if self.is_zero() { f64::NAN } else { f64::INFINITY };
            return Scaled { mantissa: Complex64::new(inf, 0.0), exp2: 0 };
        }
        let (a, b) = (self.normalised(), other.normalised());
        Scaled { mantissa: a.mantissa / b.mantissa, exp2: a.exp2 - b.exp2 }.tidy()
    }
}

impl std::ops::Add for Scaled {
    type Output = Scaled;

    /// `self + other`.
    fn add(self, other: Scaled) -> Scaled {
        if other.is_zero() {
            return self;
        }
        if self.is_zero() {
            return other;
        }
        let e = self.exp2.max(other.exp2);
        let m = self.mantissa * pow2(self.exp2 - e) + other.mantissa * pow2(other.exp2 - e);
        Scaled { mantissa: m, exp2: e }.tidy()
    }
}

/// The binary exponent of a positive finite `x`: `2^k ≤ x < 2^(k+1)`.
fn exponent_of(x: f64) -> i64 {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    if biased == 0 {
        // Subnormal: scale into the normal range first.
        exponent_of(x * pow2(64)) - 64
    } else {
        biased - 1023
    }
}

/// `2^k` for `k` in f64's exponent range, saturating to 0 or ∞ beyond it.
fn pow2(k: i64) -> f64 {
    if k > 1023 {
        f64::INFINITY
    } else if k < -1074 {
        0.0
    } else if k < -1022 {
        // Subnormal powers of two.
        f64::from_bits(1u64 << (k + 1074))
    } else {
        f64::from_bits(((k + 1023) as u64) << 52)
    }
}

/// Evaluates `p` at `z` by Horner's rule on scaled numbers: the same operations as plain Horner
/// (so the same rounding) while the values stay in range, and no overflow or underflow beyond it.
pub fn eval_scaled(p: &[f64], z: Complex64) -> Scaled {
    let x = Scaled::new(z);
    let (xm, xe) = (x.mantissa, x.exp2);
    let (mut m, mut e) = (Complex64::new(0.0, 0.0), 0i64);
    for &c in p {
        m *= xm;
        e += xe;
        if c != 0.0 {
            if e >= 0 {
                m += c * pow2(-e);
            } else {
                // The accumulated value is below 1 in magnitude: bring it to exponent 0 (it can
                // only underflow where `c` dominates it anyway).
                m = m * pow2(e) + c;
                e = 0;
            }
        }
        let big = m.re.abs().max(m.im.abs());
        if big == 0.0 {
            e = 0;
        } else if !(RESCALE_BELOW..=RESCALE_ABOVE).contains(&big) && big.is_finite() {
            let k = exponent_of(big);
            m *= pow2(-k);
            e += k;
        }
    }
    Scaled { mantissa: m, exp2: e }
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
/// Trailing zero coefficients give exact roots at zero. Clusters that are a multiple root
/// (verified on the derivatives) are replaced by their centroid, which is accurate to rounding
/// where the individual eigenvalues are only accurate to `ε^(1/m)`: `(s+1)³` gives −1 three
/// times, not −1 ± 10⁻⁵.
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
    let monic: Vec<f64> = core.iter().map(|c| c / lead).collect();
    let mut companion = DMatrix::<f64>::zeros(n, n);
    for (j, &c) in monic.iter().skip(1).enumerate() {
        if let Some(e) = companion.get_mut((0, j)) {
            *e = -c;
        }
    }
    for i in 1..n {
        if let Some(e) = companion.get_mut((i, i - 1)) {
            *e = 1.0;
        }
    }
    let found = match eigenvalues(companion, "polynomial root") {
        Ok(r) => r,
        // nalgebra's Schur iteration can stall on some companion matrices; the Aberth–Ehrlich
        // iteration on the polynomial itself is the fallback.
        Err(SimError::NoConvergence { .. }) => aberth(&monic)?,
        Err(e) => return Err(e),
    };
    out.extend(merge_multiple_roots(&monic, found));
    // Every root is accounted for, finite: a polynomial of degree n has n roots, and a missing
    // one would be a wrong answer that looks right.
    if out.len() != p.len() - 1 || out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(SimError::NoConvergence { what: "polynomial root" });
    }
    Ok(out)
}

/// Simultaneous root finding by the Aberth–Ehrlich iteration (cubic convergence for simple
/// roots), started on a circle of the Cauchy bound's radius. `p` is monic, degree ≥ 1.
fn aberth(p: &[f64]) -> Result<Vec<Complex64>> {
    let n = p.len() - 1;
    let dp = derivative(p);
    let radius = 1.0 + p.iter().skip(1).fold(0.0_f64, |m, c| m.max(c.abs()));
    let mut z: Vec<Complex64> = (0..n)
        .map(|k| Complex64::from_polar(radius, 0.4 + std::f64::consts::TAU * k as f64 / n as f64))
        .collect();
    for _ in 0..1000 {
        let mut worst: f64 = 0.0;
        for k in 0..n {
            let Some(&zk) = z.get(k) else { continue };
            let ratio = eval(p, zk) / eval(&dp, zk);
            if !ratio.is_finite() {
                continue;
            }
            let sum: Complex64 = z
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != k)
                .map(|(_, &zj)| {
                    let d = zk - zj;
                    if d.norm() == 0.0 { Complex64::new(0.0, 0.0) } else { d.inv() }
                })
                .sum();
            let step = ratio / (Complex64::new(1.0, 0.0) - ratio * sum);
            if step.is_finite() {
                if let Some(slot) = z.get_mut(k) {
                    *slot -= step;
                }
                worst = worst.max(step.norm() / zk.norm().max(1e-300));
            }
        }
        if worst < 1e-15 {
            break;
        }
    }
    if z.iter().all(|r| r.is_finite()) {
        Ok(z)
    } else {
        Err(SimError::NoConvergence { what: "polynomial root" })
    }
}

/// Replaces each cluster of roots that is numerically one root of multiplicity `m` (the
/// polynomial and its first `m − 1` derivatives vanish at the centroid, to rounding) by `m`
/// copies of the centroid. Distinct close roots fail that test and are kept as they are.
fn merge_multiple_roots(p: &[f64], roots: Vec<Complex64>) -> Vec<Complex64> {
    let n = roots.len();
    if n < 2 {
        return roots;
    }
    let mut used = vec![false; n];
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        if used.get(i).copied().unwrap_or(true) {
            continue;
        }
        let Some(&ri) = roots.get(i) else { continue };
        let radius = 1e-3 * ri.norm().max(1e-6);
        let members: Vec<usize> = (i..n)
            .filter(|&j| {
                !used.get(j).copied().unwrap_or(true)
                    && roots.get(j).is_some_and(|rj| (rj - ri).norm() <= radius)
            })
            .collect();
        let m = members.len();
        let centroid: Complex64 =
            members.iter().filter_map(|&j| roots.get(j)).sum::<Complex64>() / m as f64;
        let mut centroid = centroid;
        if centroid.im.abs() <= 1e-12 * centroid.norm() {
            centroid.im = 0.0;
        }
        if m > 1 && is_multiple_root(p, centroid, m) {
            out.extend(std::iter::repeat_n(polish_multiple(p, centroid, m), m));
        } else {
            out.extend(members.iter().filter_map(|&j| roots.get(j)).copied());
        }
        for j in members {
            if let Some(u) = used.get_mut(j) {
                *u = true;
            }
        }
    }
    out
}

/// Newton steps on the `(m−1)`-th derivative of `p`, whose simple root a root of multiplicity
/// `m` is: the centroid of the perturbed cluster is only as accurate as the cluster is
/// symmetric, but this root is well-conditioned. A step is taken only while it shrinks the
/// residual.
fn polish_multiple(p: &[f64], x: Complex64, m: usize) -> Complex64 {
    let mut d = p.to_vec();
    for _ in 1..m {
        d = derivative(&d);
    }
    let dd = derivative(&d);
    let mut x = x;
    let mut residual = eval(&d, x).norm();
    for _ in 0..4 {
        let slope = eval(&dd, x);
        if slope.norm() == 0.0 || residual == 0.0 {
            break;
        }
        let step = eval(&d, x) / slope;
        let next = x - step;
        let r = eval(&d, next).norm();
        if !(step.is_finite() && step.norm() <= 1e-3 * x.norm().max(1e-300) && r < residual) {
            break;
        }
        x = next;
        residual = r;
    }
    if x.im.abs() <= 1e-12 * x.norm() {
        x.im = 0.0;
    }
    x
}

/// True when `p` and its derivatives of order 1 … m−1 vanish at `x` within a generous multiple
/// of their evaluation's rounding bound.
fn is_multiple_root(p: &[f64], x: Complex64, m: usize) -> bool {
    let mut d = p.to_vec();
    let n = p.len();
    for _ in 0..m {
        let value = eval(&d, x).norm();
        let bound: f64 =
            d.iter().rev().enumerate().map(|(k, c)| c.abs() * x.norm().powi(k as i32)).sum::<f64>()
                * f64::EPSILON
                * (n as f64)
                * 16.0;
        if value > bound {
            return false;
        }
        d = derivative(&d);
    }
    true
}

/// For a polynomial in ω whose odd (or even) coefficients are all zero, the polynomial in
/// `x = ω²` that remains (after dividing out one ω for an odd polynomial). Returns `None` when
/// `p` has both parities.
pub fn in_square(p: &[f64]) -> Option<Vec<f64>> {
    let p = trim(p);
    let n = p.len() - 1;
    let parity_of = |i: usize| (n - i) % 2;
    let odd_all_zero = p.iter().enumerate().all(|(i, c)| parity_of(i) == 0 || *c == 0.0);
    let even_all_zero = p.iter().enumerate().all(|(i, c)| parity_of(i) == 1 || *c == 0.0);
    let keep = if odd_all_zero {
        0
    } else if even_all_zero {
        1
    } else {
        return None;
    };
    let mut q: Vec<f64> =
        p.iter().enumerate().filter(|(i, _)| parity_of(*i) == keep).map(|(_, c)| *c).collect();
    if keep == 1 {
        // p = ω·q(ω²): the last kept coefficient belongs to ω¹, so nothing more to drop.
        q = trim(&q);
    }
    Some(trim(&q))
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
    balance(&mut m);
    let n = m.nrows();
    let max_iter = 100 * n.max(10);
    let schur = nalgebra::Schur::try_new(m, f64::EPSILON, max_iter)
        .ok_or(SimError::NoConvergence { what })?;
    // The eigenvalues are read off the quasi-triangular factor here rather than with
    // `complex_eigenvalues`, which returns NaN imaginary parts for a 2×2 block whose two
    // eigenvalues are equal (a double real pole, as in (0.11 s + 1)²·(184 s + 1)).
    let (_, t) = schur.unpack();
    let at = |i: usize, j: usize| t.get((i, j)).copied().unwrap_or(0.0);
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && at(i + 1, i) != 0.0 {
            let (a, b, c, d) = (at(i, i), at(i, i + 1), at(i + 1, i), at(i + 1, i + 1));
            let mean = 0.5 * (a + d);
            let half = 0.5 * (a - d);
            let disc = half * half + b * c;
            if disc >= 0.0 {
                // Real pair: the larger-magnitude root first, the other from the product
                // (no cancellation).
                let root = disc.sqrt();
                let big = if mean >= 0.0 { mean + root } else { mean - root };
                let det = a * d - b * c;
                let small = if big != 0.0 { det / big } else { mean };
                out.push(Complex64::new(big, 0.0));
                out.push(Complex64::new(small, 0.0));
            } else {
                let im = (-disc).sqrt();
                out.push(Complex64::new(mean, im));
                out.push(Complex64::new(mean, -im));
            }
            i += 2;
        } else {
            out.push(Complex64::new(at(i, i), 0.0));
            i += 1;
        }
    }
    if out.len() != n || out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(SimError::NoConvergence { what });
    }
    Ok(out)
}

/// Diagonal similarity balancing `D⁻¹·M·D` with powers of two (Parlett and Reinsch, as LAPACK
/// `dgebal` does it), returning the diagonal of `D`.
///
/// Written here instead of calling nalgebra's `balance_parlett_reinsch` because that one squares
/// the norms (they overflow for entries above ~1e154, as in `1/(1e-200 s² + s + 1)`) and has no
/// iteration cap, so it never returns on such input. This version uses 1-norms, first scales the
/// whole matrix by a power of two so its largest entry is near 1 (exact, and undone at the end),
/// and stops after a bounded number of sweeps.
pub fn balance(m: &mut DMatrix<f64>) -> nalgebra::DVector<f64> {
    let n = m.nrows();
    let mut d = nalgebra::DVector::from_element(n, 1.0);
    let largest = m.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    if n < 2 || largest == 0.0 || !largest.is_finite() {
        return d;
    }
    let pre = 2f64.powi(-(largest.log2().round() as i32));
    *m *= pre;
    const RADIX: f64 = 2.0;
    for _sweep in 0..64 {
        let mut changed = false;
        for i in 0..n {
            let col: f64 =
                (0..n).filter(|&k| k != i).filter_map(|k| m.get((k, i))).map(|v| v.abs()).sum();
            let row: f64 =
                (0..n).filter(|&k| k != i).filter_map(|k| m.get((i, k))).map(|v| v.abs()).sum();
            if col == 0.0 || row == 0.0 || !(col.is_finite() && row.is_finite()) {
                continue;
            }
            let mut f = 1.0;
            let (mut c, mut r) = (col, row);
            let total = c + r;
            let mut guard = 0;
            while c < r / RADIX && guard < 2100 {
                c *= RADIX;
                r /= RADIX;
                f *= RADIX;
                guard += 1;
            }
            while c >= r * RADIX && guard < 2100 {
                c /= RADIX;
                r *= RADIX;
                f /= RADIX;
                guard += 1;
            }
            if c + r < 0.95 * total && f.is_finite() && f > 0.0 {
                changed = true;
                if let Some(di) = d.get_mut(i) {
                    *di *= f;
                }
                m.column_mut(i).scale_mut(f);
                m.row_mut(i).scale_mut(1.0 / f);
            }
        }
        if !changed {
            break;
        }
    }
    *m /= pre;
    d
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
    fn multiple_roots_are_exact() {
        // (s+1)^3 and (s^2+2s+5)^2: numpy.roots is only accurate to 1e-5 and 1e-8 here.
        let r = roots(&[1.0, 3.0, 3.0, 1.0]).unwrap();
        assert!(r.iter().all(|z| (z + 1.0).norm() < 1e-12), "{r:?}");
        let q = mul(&[1.0, 2.0, 5.0], &[1.0, 2.0, 5.0]);
        let r = roots(&q).unwrap();
        assert!(
            r.iter().all(|z| (z - Complex64::new(-1.0, 2.0)).norm() < 1e-12
                || (z - Complex64::new(-1.0, -2.0)).norm() < 1e-12),
            "{r:?}"
        );
        // Distinct but close roots stay distinct: (s+1)(s+1.0001).
        let r = roots(&mul(&[1.0, 1.0], &[1.0, 1.0001])).unwrap();
        assert!(
            r.iter().any(|z| (z + 1.0).norm() < 1e-10)
                && r.iter().any(|z| (z + 1.0001).norm() < 1e-10)
        );
    }

    #[test]
    fn aberth_finds_what_schur_finds() {
        let p = [1.0, -2.0, 0.5, 3.0, -1.0, 0.25];
        let a = aberth(&p).unwrap();
        let b = roots(&p).unwrap();
        for z in &a {
            assert!(b.iter().any(|w| (w - z).norm() < 1e-10), "{z} not in {b:?}");
        }
    }

    #[test]
    fn squares_of_even_and_odd_polynomials() {
        // w^4 - 3 w^2 + 2 -> x^2 - 3x + 2 ; w^3 - 2w -> x - 2 ; mixed parity -> None.
        assert_eq!(in_square(&[1.0, 0.0, -3.0, 0.0, 2.0]), Some(vec![1.0, -3.0, 2.0]));
        assert_eq!(in_square(&[1.0, 0.0, -2.0, 0.0]), Some(vec![1.0, -2.0]));
        assert_eq!(in_square(&[1.0, 1.0, 1.0]), None);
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
