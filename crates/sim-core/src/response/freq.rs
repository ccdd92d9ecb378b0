//! Frequency responses: `G(jω)` (or `G(e^{jωTs})`), Bode data, stability margins and bandwidth.
//!
//! Phase convention: degrees, continuous along the frequency grid (no ±180° jumps except at a
//! pole or zero exactly on the boundary), and anchored at low frequency by the model's type:
//! `−90°` per integrator, `+90°` per differentiator, and `−180°` more when the low-frequency gain
//! is negative. So `1/s³` starts at −270°, not +90° (python-control #467).
//!
//! Margins follow MATLAB `margin` and python-control `stability_margins`: among all crossings
//! the one closest to instability is reported; the gain margin is in **dB**; a margin that does
//! not exist (no crossing, or infinite) is `None`.

use num_complex::Complex64;
use serde::Serialize;

use crate::analysis;
use crate::error::{Result, SimError};
use crate::lti::{Domain, TransferFunction};
use crate::poly;

/// `n` log-spaced frequencies from `w_min` to `w_max` inclusive (both exact), rad/s.
pub fn logspace(w_min: f64, w_max: f64, n: usize) -> Result<Vec<f64>> {
    if !(w_min.is_finite() && w_max.is_finite() && w_min > 0.0 && w_max > w_min) {
        return Err(SimError::InvalidArgument(format!(
            "the frequency range needs 0 < w_min < w_max (rad/s), not {} to {}",
            crate::fmt::num(w_min),
            crate::fmt::num(w_max)
        )));
    }
    if !(2..=1_000_000).contains(&n) {
        return Err(SimError::InvalidArgument(format!(
            "the number of frequency points must be between 2 and 1000000, not {n}"
        )));
    }
    let (a, b) = (w_min.log10(), w_max.log10());
    let mut w: Vec<f64> =
        (0..n).map(|k| 10f64.powf(a + (b - a) * k as f64 / (n - 1) as f64)).collect();
    if let Some(first) = w.first_mut() {
        *first = w_min;
    }
    if let Some(last) = w.last_mut() {
        *last = w_max;
    }
    Ok(w)
}

fn check_w(w: &[f64]) -> Result<()> {
    match w.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        Some(v) => Err(SimError::InvalidArgument(format!(
            "frequencies must be non-negative numbers in rad/s, not {}",
            crate::fmt::num(v)
        ))),
        None => Ok(()),
    }
}

/// The complex frequency response at each `w` (rad/s).
pub fn freqresp(g: &TransferFunction, w: &[f64]) -> Result<Vec<Complex64>> {
    check_w(w)?;
    Ok(w.iter().map(|&wk| g.freq_point(wk)).collect())
}

/// Bode data. `mag` is |G|, `mag_db` is 20·log10|G|, `phase_deg` as in the module docs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bode {
    /// Frequencies, rad/s.
    pub w: Vec<f64>,
    /// |G(jω)|.
    pub mag: Vec<f64>,
    /// 20·log10 |G(jω)|.
    pub mag_db: Vec<f64>,
    /// Phase in degrees, continuous and anchored.
    pub phase_deg: Vec<f64>,
}

/// Magnitude and phase over `w`.
///
/// `mag_db` is computed from the scaled value, so it stays exact where `|G|` is beyond f64's
/// range: `1/(s+1)^60` at 10⁹ rad/s has `mag_db` −10 800 while its `mag` underflows to 0.
/// Both are infinite (−∞ dB, or +∞) only at a zero or a pole on the stability boundary.
pub fn bode(g: &TransferFunction, w: &[f64]) -> Result<Bode> {
    check_w(w)?;
    let h: Vec<poly::Scaled> = w.iter().map(|&wk| g.freq_point_scaled(wk)).collect();
    let mag: Vec<f64> = h.iter().map(|c| c.to_complex().norm()).collect();
    let mag_db = h
        .iter()
        .map(|c| {
            if c.is_zero() {
                f64::NEG_INFINITY
            } else if !c.mantissa.is_finite() {
                f64::INFINITY
            } else {
                20.0 * c.log10_abs()
            }
        })
        .collect();
    Ok(Bode { w: w.to_vec(), mag, mag_db, phase_deg: phase_deg(g, w)? })
}

/// The continuous, anchored phase in degrees at each `w`. Each value is `arg G(jω)` (from the
/// evaluated response, so it agrees with any other tool modulo 360°), placed on the branch
/// given by the sum of the angles of the individual pole and zero factors, which is
/// continuous in ω by construction.
pub fn phase_deg(g: &TransferFunction, w: &[f64]) -> Result<Vec<f64>> {
    check_w(w)?;
    let zpk = g.to_zpk()?;
    let domain = g.domain();
    let at_origin = |r: &Complex64| match domain {
        Domain::Continuous => r.norm() == 0.0,
        Domain::Discrete { .. } => (r - 1.0).norm() == 0.0,
    };
    let boundary = |wk: f64| g.freq_var(wk);
    // Factor-angle sum (radians), continuous in ω.
    let factor_sum = |x: Complex64| -> f64 {
        let mut a = if zpk.gain < 0.0 { std::f64::consts::PI } else { 0.0 };
        for z in &zpk.zeros {
            a += (x - z).arg();
        }
        for p in &zpk.poles {
            a -= (x - p).arg();
        }
        a
    };
    // Limit of the factor sum as ω → 0+: roots at the boundary point contribute ±90° each.
    let n_int = zpk.poles.iter().filter(|r| at_origin(r)).count() as f64;
    let n_diff = zpk.zeros.iter().filter(|r| at_origin(r)).count() as f64;
    let mut phi0 = if zpk.gain < 0.0 { std::f64::consts::PI } else { 0.0 };
    let origin = boundary(0.0);
    for z in zpk.zeros.iter().filter(|r| !at_origin(r)) {
        phi0 += (origin - z).arg();
    }
    for p in zpk.poles.iter().filter(|r| !at_origin(r)) {
        phi0 -= (origin - p).arg();
    }
    phi0 += std::f64::consts::FRAC_PI_2 * (n_diff - n_int);
    // The anchor: type and sign of the low-frequency gain.
    let dc_sign = low_frequency_sign(g)?;
    let anchor = -std::f64::consts::FRAC_PI_2 * (n_int - n_diff)
        + if dc_sign < 0.0 { -std::f64::consts::PI } else { 0.0 };
    let tau = 2.0 * std::f64::consts::PI;
    let shift = tau * ((anchor - phi0) / tau).round();
    Ok(w.iter()
        .map(|&wk| {
            let x = boundary(wk);
            let branch = factor_sum(x) + shift;
            let h = g.eval_scaled(x);
            let raw = h.arg();
            let value = if h.mantissa.is_finite() && !h.is_zero() {
                raw + tau * ((branch - raw) / tau).round()
            } else {
                branch
            };
            value.to_degrees()
        })
        .collect())
}

/// The sign of the low-frequency asymptote `k·s^m`: the ratio of the lowest non-zero
/// coefficients (continuous), or of the deflated polynomials at z = 1 (discrete).
fn low_frequency_sign(g: &TransferFunction) -> Result<f64> {
    let sign = match g.domain() {
        Domain::Continuous => {
            let last_nz = |p: &[f64]| p.iter().rev().find(|c| **c != 0.0).copied().unwrap_or(1.0);
            (last_nz(g.num()) / last_nz(g.den())).signum()
        }
        Domain::Discrete { .. } => {
            // Deflate (z − 1) factors and compare signs at z = 1 (dcgain does exactly that,
            // giving ±∞ for integrators, whose sign is still right).
            let d = analysis::dcgain(g)?;
            if d == 0.0 {
                // Differentiators: the sign of the gain with the (z − 1) factors left out.
                let zpk = g.to_zpk()?;
                let one = Complex64::new(1.0, 0.0);
                let mut k = zpk.gain;
                for z in zpk.zeros.iter().filter(|z| (*z - 1.0).norm() != 0.0) {
                    k *= (one - z).re;
                }
                for p in zpk.poles.iter().filter(|p| (*p - 1.0).norm() != 0.0) {
                    k /= (one - p).re;
                }
                k.signum()
            } else {
                d.signum()
            }
        }
    };
    Ok(sign)
}

/// Gain and phase margins with their crossover frequencies.
///
/// `w_gain_crossover` is where |L| = 1 (the phase margin is measured there) and
/// `w_phase_crossover` is where the phase crosses −180° (the gain margin is measured there).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Margins {
    /// Gain margin in dB (`None`: infinite, no phase crossover).
    pub gain_margin_db: Option<f64>,
    /// Phase margin in degrees (`None`: no gain crossover).
    pub phase_margin_deg: Option<f64>,
    /// Gain-crossover frequency, rad/s.
    pub w_gain_crossover: Option<f64>,
    /// Phase-crossover frequency, rad/s.
    pub w_phase_crossover: Option<f64>,
}

/// Stability margins of the loop transfer function `L`.
pub fn margin(l: &TransferFunction) -> Result<Margins> {
    let Boundary { num, den, to_w } = Boundary::of(l);
    let (nr, ni) = split_jw(&num);
    let (dr, di) = split_jw(&den);
    let eval_w = |v: f64| {
        let x = Complex64::new(0.0, v);
        (poly::eval_scaled(&num, x) / poly::eval_scaled(&den, x)).to_complex()
    };
    // Phase crossings: Im(N·conj(D)) = Ni·Dr − Nr·Di = 0, with Re G ≤ 0.
    let im_poly = poly::sub(&poly::mul(&ni, &dr), &poly::mul(&nr, &di));
    let mut gm: Option<(f64, f64)> = None; // (gain margin, frequency)
    for v in axis_roots(&im_poly)? {
        let h = eval_w(v);
        if h.re > 0.0 || h.re.is_nan() || h.norm() == 0.0 || !h.norm().is_finite() {
            continue;
        }
        let g = 1.0 / h.norm();
        if gm.is_none_or(|(best, _)| g.ln().abs() < best.ln().abs()) {
            gm = Some((g, v));
        }
    }
    // The ends of the frequency axis are phase crossovers too when the response is real and
    // negative there: ω = 0 for every loop with a negative DC gain (−2/((s+1)(s+2)(s+3)) is
    // destabilised by a gain of 3), and ω = π/Ts, where z = −1, for discrete loops. The
    // crossing polynomial above has ω = 0 as a root of its odd part, which is divided out.
    let mut ends: Vec<(f64, f64)> = Vec::new(); // (L at the end, frequency in rad/s)
    let dc = analysis::dcgain(l)?;
    if dc.is_finite() && dc < 0.0 {
        ends.push((dc, 0.0));
    }
    if let Domain::Discrete { ts } = l.domain() {
        let h = l.eval(Complex64::new(-1.0, 0.0));
        if h.re.is_finite() && h.re < 0.0 {
            ends.push((h.re, std::f64::consts::PI / ts));
        }
    }
    let mut gm_w: Option<(f64, f64)> = gm.map(|(g, v)| (g, to_w(v)));
    for (h, w) in ends {
        let g = 1.0 / h.abs();
        if gm_w.is_none_or(|(best, _)| g.ln().abs() < best.ln().abs()) {
            gm_w = Some((g, w));
        }
    }
    // Gain crossings: |N|² − |D|² = 0.
    let mag_poly = poly::sub(
        &poly::add(&poly::mul(&nr, &nr), &poly::mul(&ni, &ni)),
        &poly::add(&poly::mul(&dr, &dr), &poly::mul(&di, &di)),
    );
    let mut pm: Option<(f64, f64)> = None;
    if !poly::is_zero(&mag_poly) {
        for v in axis_roots(&mag_poly)? {
            let h = eval_w(v);
            let p = h.arg().to_degrees().rem_euclid(360.0) - 180.0;
            if pm.is_none_or(|(best, _)| p.abs() < best.abs()) {
                pm = Some((p, v));
            }
        }
    }
    Ok(Margins {
        gain_margin_db: gm_w.map(|(g, _)| 20.0 * g.log10()),
        phase_margin_deg: pm.map(|(p, _)| p),
        w_gain_crossover: pm.map(|(_, v)| to_w(v)),
        w_phase_crossover: gm_w.map(|(_, w)| w),
    })
}

/// The first frequency (rad/s) at which the gain has dropped 3 dB below the DC gain, or `None`
/// when it never does or the DC gain is infinite or zero.
pub fn bandwidth(g: &TransferFunction) -> Result<Option<f64>> {
    let dc = analysis::dcgain(g)?;
    if !dc.is_finite() || dc == 0.0 {
        return Ok(None);
    }
    let target = dc.abs() * 10f64.powf(-3.0 / 20.0);
    let Boundary { num, den, to_w } = Boundary::of(g);
    let (nr, ni) = split_jw(&num);
    let (dr, di) = split_jw(&den);
    let p = poly::sub(
        &poly::add(&poly::mul(&nr, &nr), &poly::mul(&ni, &ni)),
        &poly::scale(&poly::add(&poly::mul(&dr, &dr), &poly::mul(&di, &di)), target * target),
    );
    let roots = axis_roots(&p)?;
    Ok(roots.into_iter().reduce(f64::min).map(to_w))
}

/// A model on the imaginary axis: continuous models as they are, discrete ones mapped to the
/// w-plane, with the map from the axis variable back to ω in rad/s.
struct Boundary {
    num: Vec<f64>,
    den: Vec<f64>,
    to_w: Box<dyn Fn(f64) -> f64>,
}

impl Boundary {
    fn of(g: &TransferFunction) -> Self {
        match g.domain() {
            Domain::Continuous => {
                Boundary { num: g.num().to_vec(), den: g.den().to_vec(), to_w: Box::new(|v| v) }
            }
            Domain::Discrete { ts } => {
                let (num, den) = w_plane(g);
                Boundary { num, den, to_w: Box::new(move |v: f64| 2.0 * v.atan() / ts) }
            }
        }
    }
}

/// Splits `p(jω)` into real and imaginary polynomials in ω (descending powers).
fn split_jw(p: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = p.len();
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    for (i, ((&c, r), m)) in p.iter().zip(re.iter_mut()).zip(im.iter_mut()).enumerate() {
        // j^power cycles through 1, j, −1, −j.
        match (n - 1 - i) % 4 {
            0 => *r = c,
            1 => *m = c,
            2 => *r = -c,
            _ => *m = -c,
        }
    }
    (poly::trim(&re), poly::trim(&im))
}

/// Maps a discrete model to the w-plane with `z = (1 + v)/(1 − v)`: the unit circle
/// `z = e^{jωTs}` becomes the imaginary axis `v = j·tan(ωTs/2)`, so the continuous-time crossing
/// polynomials apply unchanged.
fn w_plane(g: &TransferFunction) -> (Vec<f64>, Vec<f64>) {
    let n = g.den().len().max(g.num().len()) - 1;
    let map = |p: &[f64]| {
        let deg = p.len() - 1;
        let mut acc = vec![0.0];
        for (i, &c) in p.iter().enumerate() {
            let k = deg - i; // power of z
            let mut term = vec![c];
            for _ in 0..k {
                term = poly::mul(&term, &[1.0, 1.0]);
            }
            for _ in 0..(n - k) {
                term = poly::mul(&term, &[-1.0, 1.0]);
            }
            acc = poly::add(&acc, &term);
        }
        acc
    };
    (map(g.num()), map(g.den()))
}

/// Positive real roots in ω of a crossing polynomial. For real models these polynomials are even
/// (or odd) in ω, so they are solved in `x = ω²`: half the degree, and no ± root pairs for the
/// eigenvalue iteration to stall on.
fn axis_roots(p: &[f64]) -> Result<Vec<f64>> {
    match poly::in_square(p) {
        Some(q) => {
            let mut w: Vec<f64> = positive_real_roots(&q)?.into_iter().map(f64::sqrt).collect();
            w.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs());
            Ok(w)
        }
        None => positive_real_roots(p),
    }
}

/// Positive real roots of `p`, polished with Newton steps on `p` itself.
fn positive_real_roots(p: &[f64]) -> Result<Vec<f64>> {
    if poly::is_zero(p) || poly::degree(p) == 0 {
        return Ok(Vec::new());
    }
    let dp = poly::derivative(p);
    let mut out: Vec<f64> = Vec::new();
    for r in poly::roots(p)? {
        if r.re <= 0.0 || r.im.abs() > 1e-7 * r.norm() {
            continue;
        }
        let mut x = r.re;
        for _ in 0..4 {
            let d = poly::eval_real(&dp, x);
            if d == 0.0 {
                break;
            }
            let step = poly::eval_real(p, x) / d;
            if !step.is_finite() || step.abs() > 1e-3 * x {
                break;
            }
            x -= step;
        }
        if x > 0.0 && !out.iter().any(|&y| (y - x).abs() <= 1e-12 * x) {
            out.push(x);
        }
    }
    out.sort_unstable_by(f64::total_cmp);
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::lti::{Discretization, c2d, tf};

    #[test]
    fn triple_integrator_phase_starts_at_minus_270() {
        // python-control #467 showed +90°.
        let g = tf(&[1.0], &[1.0, 0.0, 0.0, 0.0]).unwrap();
        let b = bode(&g, &[0.1, 1.0, 10.0]).unwrap();
        for p in &b.phase_deg {
            assert!((p + 270.0).abs() < 1e-9, "{p}");
        }
        assert!((b.mag_db[1]).abs() < 1e-12);
    }

    #[test]
    fn phase_is_continuous_through_minus_180() {
        // 1/(s+1)^4 goes from 0 to −360° without a wrap.
        let g = tf(&[1.0], &[1.0, 4.0, 6.0, 4.0, 1.0]).unwrap();
        let w = logspace(1e-3, 1e3, 400).unwrap();
        let p = phase_deg(&g, &w).unwrap();
        assert!(p[0].abs() < 1.0 && (p[399] + 360.0).abs() < 1.0);
        for pair in p.windows(2) {
            assert!((pair[1] - pair[0]).abs() < 5.0);
        }
        // Analytic: −4·atan(ω).
        for (wk, pk) in w.iter().zip(&p) {
            assert!((pk + 4.0 * wk.atan().to_degrees()).abs() < 1e-9);
        }
    }

    #[test]
    fn negative_gain_is_anchored_at_minus_180() {
        let g = tf(&[-2.0], &[1.0, 1.0]).unwrap();
        let p = phase_deg(&g, &[1e-4]).unwrap();
        assert!((p[0] + 180.0).abs() < 0.01, "{p:?}");
    }

    #[test]
    fn margins_of_a_textbook_loop() {
        // L = 1/(s(s+1)(s+2)): phase crossover at ω = √2 with |L| = 1/6, so GM = 20·log10(6)
        // dB (analytic); the gain crossover solves ω²(ω²+1)(ω²+4) = 1.
        let l = tf(&[1.0], &[1.0, 3.0, 2.0, 0.0]).unwrap();
        let m = margin(&l).unwrap();
        assert!((m.gain_margin_db.unwrap() - 20.0 * 6f64.log10()).abs() < 1e-9);
        assert!((m.w_phase_crossover.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        let wc = m.w_gain_crossover.unwrap();
        assert!((wc * wc * (wc * wc + 1.0) * (wc * wc + 4.0) - 1.0).abs() < 1e-10);
        let pm = 180.0 - 90.0 - wc.atan().to_degrees() - (wc / 2.0).atan().to_degrees();
        assert!((m.phase_margin_deg.unwrap() - pm).abs() < 1e-9);
    }

    #[test]
    fn first_order_has_infinite_gain_margin() {
        let m = margin(&tf(&[10.0], &[1.0, 1.0]).unwrap()).unwrap();
        assert_eq!(m.gain_margin_db, None);
        assert!(m.phase_margin_deg.unwrap() > 90.0);
        let m = margin(&tf(&[0.5], &[1.0, 1.0]).unwrap()).unwrap();
        assert_eq!(m.phase_margin_deg, None);
    }

    #[test]
    fn bandwidth_matches_python_control_docstring() {
        // python-control 0.10.2 `bandwidth` docstring: 1/(s+1) -> 0.9976283451102316;
        // 0.1/(s+0.1) · 1/(s²+0.002s+1) -> 0.10184838823897456.
        let g = tf(&[1.0], &[1.0, 1.0]).unwrap();
        assert!((bandwidth(&g).unwrap().unwrap() - 0.9976283451102316).abs() < 1e-12);
        let g1 = tf(&[0.1], &[1.0, 0.1]).unwrap();
        let g2 = tf(&[1.0], &[1.0, 0.002, 1.0]).unwrap();
        let bw = bandwidth(&g1.mul(&g2).unwrap()).unwrap().unwrap();
        assert!((bw - 0.10184838823897456).abs() < 1e-6, "{bw}");
        assert_eq!(bandwidth(&tf(&[1.0], &[1.0, 0.0]).unwrap()).unwrap(), None);
    }

    #[test]
    fn discrete_margins_agree_with_the_unit_circle() {
        let l = tf(&[1.0], &[1.0, 3.0, 2.0, 0.0]).unwrap();
        let ld = c2d(&l, 0.05, Discretization::Zoh).unwrap();
        let m = margin(&ld).unwrap();
        let wpc = m.w_phase_crossover.unwrap();
        let h = ld.freq_point(wpc);
        assert!(h.im.abs() < 1e-9 * h.norm() && h.re < 0.0);
        let wgc = m.w_gain_crossover.unwrap();
        assert!((ld.freq_point(wgc).norm() - 1.0).abs() < 1e-9);
    }
}
