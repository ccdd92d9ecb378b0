//! Transfer functions `num(s)/den(s)` (or in `z` for discrete time).

use num_complex::Complex64;
use serde::Serialize;

use super::Domain;
use crate::error::{Result, SimError, finite};
use crate::poly;

/// A SISO transfer function. Coefficients are stored in descending powers, leading zeros removed,
/// and scaled so that the denominator is monic (its leading coefficient is 1).
///
/// Next to the coefficients, a model keeps its numerator and denominator as the factors it was
/// built from, where it was built from factors: `zpk` gives the roots themselves, a product
/// keeps the factors of both sides, `c2d` keeps the mapped poles. Roots are then computed per
/// factor (see [`TransferFunction::pole_roots`]), which is far better conditioned than from the
/// expanded coefficients: the poles of `(s+1)^59`, of a slow pole sampled fast (crowded at
/// z = 1), or of a model typed as zeros and poles stay where they are, where the roots of the
/// expanded polynomial scatter (Wilkinson). Sums and feedback loops have no such factors and are
/// one polynomial again.
///
/// ```
/// use sim_core::lti::tf;
/// let g = tf(&[2.0], &[0.5, 1.0]).unwrap(); // 2/(0.5 s + 1)
/// assert_eq!(g.num(), &[4.0]);
/// assert_eq!(g.den(), &[1.0, 2.0]);
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct TransferFunction {
    num: Vec<f64>,
    den: Vec<f64>,
    domain: Domain,
    #[serde(skip)]
    factors: Option<std::sync::Arc<Factors>>,
}

/// Two models are equal when their coefficients and domains are; how they were factored does
/// not matter.
impl PartialEq for TransferFunction {
    fn eq(&self, other: &Self) -> bool {
        self.num == other.num && self.den == other.den && self.domain == other.domain
    }
}

/// One factor of a numerator or denominator.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Factor {
    /// Roots known directly (typed as zeros and poles, or mapped by a discretisation).
    Roots(Vec<Complex64>),
    /// A polynomial (descending powers) whose roots are computed when they are asked for.
    Poly(Vec<f64>),
}

/// The factors of a numerator and a denominator.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Factors {
    pub(crate) num: Vec<Factor>,
    pub(crate) den: Vec<Factor>,
}

/// Roots with the distance within which each is known (see
/// [`analysis::root_tolerances`](crate::analysis::root_tolerances)).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RootSet {
    /// The roots.
    pub roots: Vec<Complex64>,
    /// How far from where it was computed each root may truly lie.
    pub tolerances: Vec<f64>,
}

/// A continuous-time transfer function from numerator and denominator coefficients (descending).
pub fn tf(num: &[f64], den: &[f64]) -> Result<TransferFunction> {
    TransferFunction::new(num.to_vec(), den.to_vec(), Domain::Continuous)
}

impl TransferFunction {
    /// Builds and normalises a transfer function, checking its coefficients.
    pub fn new(num: Vec<f64>, den: Vec<f64>, domain: Domain) -> Result<Self> {
        for &c in num.iter() {
            finite("every numerator coefficient", c)?;
        }
        for &c in den.iter() {
            finite("every denominator coefficient", c)?;
        }
        if num.is_empty() {
            return Err(SimError::InvalidArgument(
                "the numerator is empty: give at least one coefficient, e.g. tf([1], [1 1])".into(),
            ));
        }
        let den = poly::trim(&den);
        let lead = den.first().copied().unwrap_or(0.0);
        if lead == 0.0 {
            return Err(SimError::ZeroDenominator);
        }
        let num = poly::trim(&num);
        let num = poly::scale(&num, 1.0 / lead);
        let den = poly::scale(&den, 1.0 / lead);
        if let Some(bad) = num.iter().chain(den.iter()).find(|c| !c.is_finite()) {
            return Err(SimError::NonFinite {
                what: "a coefficient after normalising the denominator".into(),
                value: crate::fmt::num(*bad),
            });
        }
        Ok(TransferFunction { num, den, domain, factors: None })
    }

    /// As [`new`](Self::new), with the factors the polynomials were built from.
    pub(crate) fn with_factors(
        num: Vec<f64>,
        den: Vec<f64>,
        domain: Domain,
        factors: Factors,
    ) -> Result<Self> {
        let mut g = Self::new(num, den, domain)?;
        g.factors = Some(std::sync::Arc::new(factors));
        Ok(g)
    }

    /// The numerator's factors (the whole numerator when it was not built from factors).
    fn num_factors(&self) -> Vec<Factor> {
        match &self.factors {
            Some(f) => f.num.clone(),
            None => vec![Factor::Poly(self.num.clone())],
        }
    }

    /// The denominator's factors (the whole denominator when it was not built from factors).
    fn den_factors(&self) -> Vec<Factor> {
        match &self.factors {
            Some(f) => f.den.clone(),
            None => vec![Factor::Poly(self.den.clone())],
        }
    }

    /// The poles, computed factor by factor, each with its tolerance.
    pub fn pole_roots(&self) -> Result<RootSet> {
        root_set(&self.den_factors(), &self.den, self.domain)
    }

    /// The zeros, computed factor by factor, each with its tolerance (none for a zero
    /// numerator).
    pub fn zero_roots(&self) -> Result<RootSet> {
        if poly::is_zero(&self.num) {
            return Ok(RootSet::default());
        }
        root_set(&self.num_factors(), &self.num, self.domain)
    }

    /// A static gain `k`.
    pub fn gain(k: f64, domain: Domain) -> Result<Self> {
        Self::new(vec![k], vec![1.0], domain)
    }

    /// The Laplace variable `s` as a transfer function.
    pub fn s() -> Self {
        TransferFunction {
            num: vec![1.0, 0.0],
            den: vec![1.0],
            domain: Domain::Continuous,
            factors: Some(std::sync::Arc::new(Factors {
                num: vec![Factor::Roots(vec![Complex64::new(0.0, 0.0)])],
                den: Vec::new(),
            })),
        }
    }

    /// The shift variable `z` for sample time `ts`.
    pub fn z(ts: f64) -> Result<Self> {
        Ok(TransferFunction {
            num: vec![1.0, 0.0],
            den: vec![1.0],
            domain: Domain::discrete(ts)?,
            factors: Some(std::sync::Arc::new(Factors {
                num: vec![Factor::Roots(vec![Complex64::new(0.0, 0.0)])],
                den: Vec::new(),
            })),
        })
    }

    /// Numerator coefficients, descending powers.
    pub fn num(&self) -> &[f64] {
        &self.num
    }

    /// Denominator coefficients, descending powers, monic.
    pub fn den(&self) -> &[f64] {
        &self.den
    }

    /// Continuous or discrete (with its sample time).
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// Numerator order.
    pub fn num_order(&self) -> usize {
        poly::degree(&self.num)
    }

    /// Denominator order (the number of poles).
    pub fn den_order(&self) -> usize {
        poly::degree(&self.den)
    }

    /// True when the numerator order does not exceed the denominator order.
    pub fn is_proper(&self) -> bool {
        poly::is_zero(&self.num) || self.num_order() <= self.den_order()
    }

    /// Fails with [`SimError::Improper`] naming `response` unless the model is proper.
    pub fn require_proper(&self, response: &'static str) -> Result<()> {
        if self.is_proper() {
            Ok(())
        } else {
            Err(SimError::Improper {
                num_order: self.num_order(),
                den_order: self.den_order(),
                response,
            })
        }
    }

    /// True for a static gain (no dynamics).
    pub fn is_static(&self) -> bool {
        self.den_order() == 0 && self.num_order() == 0
    }

    /// `G(x)` at a complex point `x` (`s` or `z`). Numerator and denominator are evaluated on
    /// scaled numbers, so a high-order model far from its poles neither overflows nor is taken
    /// for zero: the result is infinite or zero only when the true value is out of f64's range.
    pub fn eval(&self, x: Complex64) -> Complex64 {
        self.eval_scaled(x).to_complex()
    }

    /// `G(x)` as a scaled number (see [`poly::Scaled`]): its magnitude in dB and its phase exist
    /// even where `|G|` itself is below the smallest f64.
    pub fn eval_scaled(&self, x: Complex64) -> poly::Scaled {
        poly::eval_scaled(&self.num, x) / poly::eval_scaled(&self.den, x)
    }

    /// `G(jω)` for continuous time, or `G(e^{jωTs})` for discrete time.
    pub fn freq_point(&self, w_rad_s: f64) -> Complex64 {
        self.eval(self.freq_var(w_rad_s))
    }

    /// `G(jω)` (or `G(e^{jωTs})`) as a scaled number.
    pub fn freq_point_scaled(&self, w_rad_s: f64) -> poly::Scaled {
        self.eval_scaled(self.freq_var(w_rad_s))
    }

    /// The point on the stability boundary that corresponds to frequency `w_rad_s`.
    pub fn freq_var(&self, w_rad_s: f64) -> Complex64 {
        match self.domain {
            Domain::Continuous => Complex64::new(0.0, w_rad_s),
            Domain::Discrete { ts } => Complex64::from_polar(1.0, w_rad_s * ts),
        }
    }

    fn with(&self, num: Vec<f64>, den: Vec<f64>, domain: Domain) -> Result<Self> {
        Self::new(num, den, domain)
    }

    /// `self + other`, as python-control does it: `(n1·d2 + n2·d1) / (d1·d2)`.
    pub fn add(&self, other: &Self) -> Result<Self> {
        let domain = self.domain.join(other.domain)?;
        let num = poly::add(&poly::mul(&self.num, &other.den), &poly::mul(&other.num, &self.den));
        self.with(num, poly::mul(&self.den, &other.den), domain)
    }

    /// `self - other`.
    pub fn sub(&self, other: &Self) -> Result<Self> {
        self.add(&other.neg())
    }

    /// `self · other`. The product keeps the factors of both.
    pub fn mul(&self, other: &Self) -> Result<Self> {
        let domain = self.domain.join(other.domain)?;
        let mut num = self.num_factors();
        num.extend(other.num_factors());
        let mut den = self.den_factors();
        den.extend(other.den_factors());
        // Constants carry no roots.
        let keep = |f: &Factor| !matches!(f, Factor::Poly(p) if p.len() <= 1);
        num.retain(keep);
        den.retain(keep);
        Self::with_factors(
            poly::mul(&self.num, &other.num),
            poly::mul(&self.den, &other.den),
            domain,
            Factors { num, den },
        )
    }

    /// `self / other`.
    pub fn div(&self, other: &Self) -> Result<Self> {
        if poly::is_zero(&other.num) {
            return Err(SimError::InvalidArgument(
                "division by zero: the divisor's numerator is zero".into(),
            ));
        }
        self.mul(&other.inv()?)
    }

    /// `1 / self`.
    pub fn inv(&self) -> Result<Self> {
        if poly::is_zero(&self.num) {
            return Err(SimError::InvalidArgument("cannot invert a zero transfer function".into()));
        }
        let mut g = self.with(self.den.clone(), self.num.clone(), self.domain)?;
        g.factors = self
            .factors
            .as_ref()
            .map(|f| std::sync::Arc::new(Factors { num: f.den.clone(), den: f.num.clone() }));
        Ok(g)
    }

    /// `-self`.
    pub fn neg(&self) -> Self {
        TransferFunction {
            num: poly::scale(&self.num, -1.0),
            den: self.den.clone(),
            domain: self.domain,
            factors: self.factors.clone(),
        }
    }

    /// `k · self`.
    pub fn scale(&self, k: f64) -> Result<Self> {
        finite("the gain", k)?;
        let mut g = self.with(poly::scale(&self.num, k), self.den.clone(), self.domain)?;
        if k != 0.0 {
            g.factors = self.factors.clone();
        }
        Ok(g)
    }

    /// `self^n` for an integer power (negative powers invert).
    pub fn powi(&self, n: i32) -> Result<Self> {
        if n.unsigned_abs() > 64 {
            return Err(SimError::InvalidArgument(format!(
                "the power {n} is too large: use a power between -64 and 64"
            )));
        }
        let base = if n < 0 { self.inv()? } else { self.clone() };
        let mut out =
            TransferFunction { num: vec![1.0], den: vec![1.0], domain: self.domain, factors: None };
        for _ in 0..n.unsigned_abs() {
            out = out.mul(&base)?;
        }
        Ok(out)
    }

    /// The same coefficients in another domain (used by c2d and the expression language).
    pub fn with_domain(&self, domain: Domain) -> Self {
        TransferFunction {
            num: self.num.clone(),
            den: self.den.clone(),
            domain,
            factors: self.factors.clone(),
        }
    }

    /// Cancels pole–zero pairs closer than `tol` (relative to the pole's magnitude, absolute
    /// near the origin), like MATLAB's and python-control's `minreal`.
    pub fn minreal(&self, tol: f64) -> Result<Self> {
        let zeros = self.zero_roots()?.roots;
        let poles = self.pole_roots()?.roots;
        let mut poles_left: Vec<Option<Complex64>> = poles.into_iter().map(Some).collect();
        let mut zeros_left = Vec::new();
        for z in zeros {
            let hit = poles_left
                .iter_mut()
                .filter_map(|slot| slot.map(|p| ((p - z).norm(), slot)))
                .filter(|(d, _)| *d <= tol * z.norm().max(1.0))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match hit {
                Some((_, slot)) => *slot = None,
                None => zeros_left.push(z),
            }
        }
        let poles_left: Vec<Complex64> = poles_left.into_iter().flatten().collect();
        let k = self.num.first().copied().unwrap_or(0.0);
        if poly::is_zero(&self.num) {
            return self.with(vec![0.0], vec![1.0], self.domain);
        }
        if poles_left.len() == self.den_order() {
            // Nothing cancels: keep the coefficients as they are (rebuilding them from the
            // roots would only add rounding).
            return Ok(self.clone());
        }
        Self::with_factors(
            poly::from_roots(&zeros_left, k),
            poly::from_roots(&poles_left, 1.0),
            self.domain,
            Factors { num: vec![Factor::Roots(zeros_left)], den: vec![Factor::Roots(poles_left)] },
        )
    }
}

/// The roots of a product of factors (descending coefficients `whole`), each with its
/// tolerance: for roots given directly, the rounding of their own computation; for a
/// polynomial factor, its roots' conditioning in that factor
/// ([`root_tolerances`](crate::analysis::root_tolerances)). Falls back to the whole
/// polynomial if the factors do not account for its degree.
fn root_set(factors: &[Factor], whole: &[f64], domain: Domain) -> Result<RootSet> {
    let mut out = RootSet::default();
    for f in factors {
        match f {
            Factor::Roots(r) => out.roots.extend(r.iter().copied()),
            Factor::Poly(p) => {
                let r = poly::roots(p)?;
                out.tolerances.extend(crate::analysis::root_tolerances(p, &r, domain));
                out.roots.extend(r);
                continue;
            }
        }
        // Tolerances of given roots are filled in below, once the scale is known.
        out.tolerances.resize(out.roots.len(), f64::NAN);
    }
    if out.roots.len() != poly::degree(whole) {
        let r = poly::roots(whole)?;
        let t = crate::analysis::root_tolerances(whole, &r, domain);
        return Ok(RootSet { roots: r, tolerances: t });
    }
    let largest = out.roots.iter().map(|r| r.norm()).fold(0.0_f64, f64::max);
    let scale = if domain.is_continuous() { largest } else { largest.max(1.0) };
    let given = 64.0 * out.roots.len().max(1) as f64 * f64::EPSILON * scale;
    for t in out.tolerances.iter_mut() {
        if t.is_nan() {
            *t = given;
        }
    }
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn normalises_to_monic_and_trims() {
        let g = tf(&[0.0, 2.0, 4.0], &[0.0, 2.0, 2.0]).unwrap();
        assert_eq!(g.num(), &[1.0, 2.0]);
        assert_eq!(g.den(), &[1.0, 1.0]);
    }

    #[test]
    fn zero_denominator_is_a_typed_error() {
        assert_eq!(tf(&[1.0], &[0.0, 0.0]), Err(SimError::ZeroDenominator));
        assert!(matches!(tf(&[f64::NAN], &[1.0]), Err(SimError::NonFinite { .. })));
    }

    #[test]
    fn arithmetic_matches_python_control() {
        // python-control 0.10.2: tf(1,[1,1]) + tf(1,[1,2]) -> (2s+3)/(s^2+3s+2)
        let a = tf(&[1.0], &[1.0, 1.0]).unwrap();
        let b = tf(&[1.0], &[1.0, 2.0]).unwrap();
        let c = a.add(&b).unwrap();
        assert_eq!(c.num(), &[2.0, 3.0]);
        assert_eq!(c.den(), &[1.0, 3.0, 2.0]);
        let d = a.div(&b).unwrap();
        assert_eq!(d.num(), &[1.0, 2.0]);
        assert_eq!(d.den(), &[1.0, 1.0]);
    }

    #[test]
    fn mixing_domains_is_an_error() {
        let a = tf(&[1.0], &[1.0, 1.0]).unwrap();
        let b = TransferFunction::new(vec![1.0], vec![1.0, -0.5], Domain::Discrete { ts: 0.1 })
            .unwrap();
        assert_eq!(a.add(&b), Err(SimError::DomainMismatch { ts: 0.1 }));
    }

    #[test]
    fn minreal_cancels_common_factor() {
        // s/(s(s+1)) -> 1/(s+1)
        let g = tf(&[1.0, 0.0], &[1.0, 1.0, 0.0]).unwrap().minreal(1e-8).unwrap();
        assert_eq!(g.den_order(), 1);
        assert!((g.num()[0] - 1.0).abs() < 1e-12 && (g.den()[1] - 1.0).abs() < 1e-12);
    }
}
