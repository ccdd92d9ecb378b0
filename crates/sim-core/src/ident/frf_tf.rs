//! A transfer function of chosen orders fitted to frequency-response points, with a known
//! factor (the bench's measurement filter) held fixed: MATLAB's `tfest(idfrd(...), np, nz)`.
//!
//! The model is `G(s) = (b₀ s^nb + … + b_nb)/(s^na + a₁ s^(na−1) + … + a_na)`, and the cost the
//! same relative one as the first-order fit: `Σ |G(jω_i) − G_i|² / |G_i|²` with the plant's
//! points `G_i = H_i / F(jω_i)`.
//!
//! Method: Sanathanan–Koerner iterations (the linearised problem `B − G_i A`, weighted by the
//! last denominator, starting from Levy's unweighted one) give a starting point close to the
//! minimum; Levenberg–Marquardt on the true cost then reaches it, and the Jacobian there gives
//! the parameters' standard errors.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::IdentError;
use super::frf::plant_points;
use super::regress::least_squares;
use crate::lti::{Domain, TransferFunction};

/// What [`fit_tf_frf`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct TfFit {
    /// The fitted plant (without the known factor).
    pub model: TransferFunction,
    /// Numerator coefficients, descending powers of s.
    pub num: Vec<f64>,
    /// Denominator coefficients, descending, monic (`den[0] = 1`).
    pub den: Vec<f64>,
    /// Standard errors of `num` (all) then `den[1..]`.
    pub std_err: Vec<f64>,
    /// RMS of the relative residuals.
    pub rms_relative: f64,
    /// The relative residuals `(G(jω_i) − G_i)/|G_i|`, in the order given.
    pub residuals: Vec<Complex64>,
}

fn horner(c: &[f64], s: Complex64) -> Complex64 {
    c.iter().fold(Complex64::new(0.0, 0.0), |acc, &x| acc * s + x)
}

fn split(p: &[f64], nb: usize) -> (Vec<f64>, Vec<f64>) {
    let num = p.get(..=nb).unwrap_or(&[]).to_vec();
    let mut den = vec![1.0];
    den.extend(p.get(nb + 1..).unwrap_or(&[]));
    (num, den)
}

fn residuals(p: &[f64], nb: usize, w: &[f64], g: &[Complex64]) -> Vec<Complex64> {
    let (num, den) = split(p, nb);
    w.iter()
        .zip(g)
        .map(|(&wk, &gk)| {
            let s = Complex64::new(0.0, wk);
            (horner(&num, s) / horner(&den, s) - gk) / gk.norm()
        })
        .collect()
}

fn cost(r: &[Complex64]) -> f64 {
    r.iter().map(Complex64::norm_sqr).sum()
}

/// Fits `G(s)` with numerator order `nb` and denominator order `na` to the points `h` measured
/// at `w_rad_s`, after dividing out `known_factor`.
///
/// # Errors
/// What the first-order fit refuses for the points (mismatched or non-finite columns, a zero
/// gain, a known factor that is zero at a point), `nb > na` (an improper model), too few points
/// for the parameters, and points that do not determine the model.
pub fn fit_tf_frf(
    w_rad_s: &[f64],
    h: &[Complex64],
    (nb, na): (usize, usize),
    known_factor: Option<&TransferFunction>,
) -> Result<TfFit, IdentError> {
    if nb > na {
        return Err(IdentError::OutOfRange {
            what: "the numerator order",
            value: nb.to_string(),
            allowed: "at most the denominator order (a proper model)",
        });
    }
    let params = nb + 1 + na;
    let need = (params + 2).div_ceil(2);
    if w_rad_s.len() < need || h.len() < need {
        return Err(IdentError::TooFewPoints { have: w_rad_s.len().min(h.len()), need });
    }
    let g = plant_points(w_rad_s, h, known_factor)?;
    // Sanathanan–Koerner, from Levy (A_prev = 1).
    let mut p = vec![0.0; params];
    let mut a_prev: Vec<f64> = vec![1.0; g.len()];
    for _ in 0..30 {
        let mut rows = Vec::with_capacity(2 * g.len());
        let mut rhs = Vec::with_capacity(2 * g.len());
        for ((&wk, &gk), &ap) in w_rad_s.iter().zip(&g).zip(&a_prev) {
            let s = Complex64::new(0.0, wk);
            let wt = 1.0 / (ap * gk.norm());
            let mut row: Vec<Complex64> = (0..=nb).rev().map(|k| s.powu(k as u32)).collect();
            row.extend((0..na).rev().map(|k| -gk * s.powu(k as u32)));
            let target = gk * s.powu(na as u32);
            rows.push(row.iter().map(|c| c.re * wt).collect::<Vec<f64>>());
            rhs.push(target.re * wt);
            rows.push(row.iter().map(|c| c.im * wt).collect::<Vec<f64>>());
            rhs.push(target.im * wt);
        }
        let fit = least_squares(&rows, &rhs)?;
        let change: f64 = fit
            .theta
            .iter()
            .zip(&p)
            .map(|(a, b)| (a - b).abs() / a.abs().max(1e-300))
            .fold(0.0, f64::max);
        p = fit.theta;
        let (_, den) = split(&p, nb);
        a_prev = w_rad_s
            .iter()
            .map(|&wk| horner(&den, Complex64::new(0.0, wk)).norm().max(f64::MIN_POSITIVE))
            .collect();
        if change < 1e-12 {
            break;
        }
    }
    // Levenberg–Marquardt on the relative cost, with a central-difference Jacobian.
    let jac = |p: &[f64]| -> DMatrix<f64> {
        let m = 2 * g.len();
        let mut j = DMatrix::zeros(m, params);
        for c in 0..params {
            let step = 1e-7 * p.get(c).map_or(1.0, |v| v.abs().max(1e-8));
            let (mut hi, mut lo) = (p.to_vec(), p.to_vec());
            if let (Some(a), Some(b)) = (hi.get_mut(c), lo.get_mut(c)) {
                *a += step;
                *b -= step;
            }
            let (rh, rl) = (residuals(&hi, nb, w_rad_s, &g), residuals(&lo, nb, w_rad_s, &g));
            for (i, (a, b)) in rh.iter().zip(&rl).enumerate() {
                let d = (a - b) / (2.0 * step);
                if let Some(x) = j.get_mut((2 * i, c)) {
                    *x = d.re;
                }
                if let Some(x) = j.get_mut((2 * i + 1, c)) {
                    *x = d.im;
                }
            }
        }
        j
    };
    let flat =
        |r: &[Complex64]| DVector::from_iterator(2 * r.len(), r.iter().flat_map(|c| [c.re, c.im]));
    let mut r = residuals(&p, nb, w_rad_s, &g);
    let mut c0 = cost(&r);
    let mut lambda = 1e-3;
    for _ in 0..200 {
        let j = jac(&p);
        let jtj = j.transpose() * &j;
        let jtr = j.transpose() * flat(&r);
        let mut improved = false;
        while lambda < 1e12 {
            let mut m = jtj.clone();
            for d in 0..params {
                if let Some(x) = m.get_mut((d, d)) {
                    *x *= 1.0 + lambda;
                }
            }
            let Some(delta) = m.lu().solve(&(-&jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let cand: Vec<f64> = p.iter().zip(delta.iter()).map(|(a, d)| a + d).collect();
            let rc = residuals(&cand, nb, w_rad_s, &g);
            let cc = cost(&rc);
            if cc.is_finite() && cc < c0 {
                let small = c0 - cc <= 1e-15 * c0;
                p = cand;
                r = rc;
                c0 = cc;
                lambda = (lambda / 10.0).max(1e-12);
                improved = !small;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let j = jac(&p);
    let dof = (2 * g.len()).saturating_sub(params).max(1) as f64;
    let sigma2 = c0 / dof;
    let cov = (j.transpose() * &j).try_inverse().ok_or(IdentError::NotIdentifiable {
        what: "every coefficient",
        hint: "the points do not determine a model of these orders: measure more frequencies, or lower the orders",
    })?;
    let std_err = (0..params)
        .map(|i| (sigma2 * cov.get((i, i)).copied().unwrap_or(0.0)).max(0.0).sqrt())
        .collect();
    let (num, den) = split(&p, nb);
    let model =
        TransferFunction::new(num.clone(), den.clone(), Domain::Continuous).map_err(|_| {
            IdentError::NotIdentifiable {
                what: "a transfer function",
                hint: "the fitted coefficients are not finite",
            }
        })?;
    let rms_relative = (c0 / g.len() as f64).sqrt();
    Ok(TfFit { model, num, den, std_err, rms_relative, residuals: r })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::ident::{FrfFitOptions, fit_first_order_frf};
    use crate::lti::tf;
    use crate::noise::Noise;

    /// Points of `g·F` at `w`, with relative gain noise `sd_gain` and phase noise `sd_deg`.
    fn measure(
        g: &TransferFunction,
        f: &TransferFunction,
        w: &[f64],
        sd: (f64, f64),
        seed: u64,
    ) -> Vec<Complex64> {
        let mut n = Noise::new(seed);
        w.iter()
            .map(|&wk| {
                let h = g.freq_point(wk) * f.freq_point(wk);
                Complex64::from_polar(
                    h.norm() * (1.0 + n.gaussian(sd.0)),
                    h.arg() + n.gaussian(sd.1).to_radians(),
                )
            })
            .collect()
    }

    fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n).map(|k| a * (b / a).powf(k as f64 / (n - 1) as f64)).collect()
    }

    #[test]
    fn a_second_order_plant_behind_the_filter_is_recovered_within_its_confidence() {
        // K ωn²/(s² + 2ζωn s + ωn²) with K = 2, ωn = 12 rad/s, ζ = 0.35, measured through
        // 1/(0.05 s + 1): num 288, den [1, 8.4, 144].
        let g = tf(&[288.0], &[1.0, 8.4, 144.0]).unwrap();
        let f = tf(&[1.0], &[0.05, 1.0]).unwrap();
        let w = logspace(1.0, 60.0, 15);
        let exact = fit_tf_frf(&w, &measure(&g, &f, &w, (0.0, 0.0), 1), (0, 2), Some(&f)).unwrap();
        for (got, want) in exact.num.iter().chain(&exact.den[1..]).zip([288.0, 8.4, 144.0]) {
            assert!((got / want - 1.0).abs() < 1e-8, "{got} vs {want}");
        }
        for seed in 1..=5 {
            let fit =
                fit_tf_frf(&w, &measure(&g, &f, &w, (0.01, 0.5), seed), (0, 2), Some(&f)).unwrap();
            let p: Vec<f64> = fit.num.iter().chain(&fit.den[1..]).copied().collect();
            for ((got, want), se) in p.iter().zip([288.0, 8.4, 144.0]).zip(&fit.std_err) {
                assert!((got - want).abs() < 4.0 * se, "seed {seed}: {got} ± {se}, true {want}");
            }
            assert!(fit.rms_relative > 0.003 && fit.rms_relative < 0.03, "{}", fit.rms_relative);
        }
    }

    #[test]
    fn a_first_order_fit_agrees_with_the_first_order_routine() {
        let g = tf(&[2.42], &[0.0705, 1.0]).unwrap();
        let f = tf(&[1.0], &[0.05, 1.0]).unwrap();
        let w = [2.0, 4.0, 7.0, 10.0, 15.0, 20.0, 30.0];
        let h = measure(&g, &f, &w, (0.02, 1.0), 9);
        let general = fit_tf_frf(&w, &h, (0, 1), Some(&f)).unwrap();
        let opts = FrfFitOptions { known_factor: Some(f), ..FrfFitOptions::default() };
        let first = fit_first_order_frf(&w, &h, &opts).unwrap();
        // b/(s + a) = K/(τs + 1) with K = b/a, τ = 1/a.
        let (k, tau) = (general.num[0] / general.den[1], 1.0 / general.den[1]);
        assert!(
            (k / first.k - 1.0).abs() < 1e-6 && (tau / first.tau_s - 1.0).abs() < 1e-6,
            "{k} {tau} vs {} {}",
            first.k,
            first.tau_s
        );
        assert!(matches!(fit_tf_frf(&w, &h, (2, 1), None), Err(IdentError::OutOfRange { .. })));
        assert!(matches!(
            fit_tf_frf(&w[..2], &h[..2], (1, 2), None),
            Err(IdentError::TooFewPoints { .. })
        ));
    }
}
