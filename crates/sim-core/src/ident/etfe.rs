//! Frequency-response points from one broadband record (a chirp): the empirical transfer
//! function estimate `G(jω) ≈ Y(ω)/U(ω)`, the ratio of the Fourier transforms of output and
//! input evaluated at chosen frequencies.
//!
//! For a linear system that starts at rest, the ratio is exact when the record holds the whole
//! response; a chirp that sweeps the band once gives every frequency in it enough input. Two
//! choices keep the estimate clean on a bench record:
//! - The frequencies lie on the record's own grid `2πn/T` (T the record's length,
//!   [`chirp_frequencies`] rounds to it). A constant in either signal (an offset of the speed,
//!   friction's bias) then adds nothing to the transform at those frequencies: over whole
//!   periods a constant integrates to zero.
//! - The transforms are sums over the samples with each sample's own interval as its weight, so
//!   a record with a few irregular sample times still gives a sensible estimate.
//!
//! The transforms are evaluated directly at each chosen frequency (`O(N)` per frequency, a few
//! tens of frequencies), not by an FFT: the frequencies are few and chosen by the analysis, and
//! an FFT's grid and padding would add nothing but a dependency.

use num_complex::Complex64;
use serde::Serialize;

use super::IdentError;

/// One estimated point of a frequency response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrfPoint {
    /// Frequency, rad/s.
    pub w_rad_s: f64,
    /// The estimate `Y(ω)/U(ω)`.
    pub response: Complex64,
    /// Its magnitude.
    pub gain: f64,
    /// The magnitude in dB.
    pub gain_db: f64,
    /// Its phase, degrees in (−270, 90] (as [`super::FreqPoint::phase_deg`]).
    pub phase_deg: f64,
    /// The lag as a time, `−phase/ω`, s.
    pub delay_s: f64,
}

impl FrfPoint {
    /// The point of `response` at `w_rad_s`.
    pub fn new(w_rad_s: f64, response: Complex64) -> FrfPoint {
        let gain = response.norm();
        let mut phase = response.arg().to_degrees().rem_euclid(360.0);
        if phase > 90.0 {
            phase -= 360.0;
        }
        FrfPoint {
            w_rad_s,
            response,
            gain,
            gain_db: 20.0 * gain.log10(),
            phase_deg: phase,
            delay_s: -phase.to_radians() / w_rad_s,
        }
    }
}

fn check_record(t_s: &[f64], u: &[f64], y: &[f64]) -> Result<(), IdentError> {
    for col in [u, y] {
        if col.len() != t_s.len() {
            return Err(IdentError::LengthMismatch { t: t_s.len(), y: col.len() });
        }
    }
    for (what, col) in [("time", t_s), ("input", u), ("output", y)] {
        if let Some(index) = col.iter().position(|v| !v.is_finite()) {
            return Err(IdentError::NonFinite { what, index });
        }
    }
    if let Some(i) = t_s.windows(2).position(|p| matches!(*p, [a, b] if b <= a)) {
        return Err(IdentError::TimeNotIncreasing { index: i + 1 });
    }
    if t_s.len() < 16 {
        return Err(IdentError::TooFewSamples { have: t_s.len(), need: 16 });
    }
    Ok(())
}

/// The record's mean sample interval and its length `T` as the transform sees it (the span of
/// the samples plus one interval: `N` samples cover `N` intervals).
fn span(t_s: &[f64]) -> (f64, f64) {
    let (first, last) = (t_s.first().copied().unwrap_or(0.0), t_s.last().copied().unwrap_or(0.0));
    let n = t_s.len().max(2);
    let dt = (last - first) / (n - 1) as f64;
    (dt, dt * n as f64)
}

/// `count` frequencies from `w_lo` to `w_hi` rad/s, spaced evenly on a log scale and each moved
/// to the nearest point of the record's grid `2πn/T` (n ≥ 1), ascending, without repeats.
///
/// # Errors
/// A band that is empty, not positive or above the record's Nyquist frequency, or one so narrow
/// for the record's length that fewer than two grid points lie in it.
pub fn chirp_frequencies(
    t_s: &[f64],
    w_lo: f64,
    w_hi: f64,
    count: usize,
) -> Result<Vec<f64>, IdentError> {
    if t_s.len() < 16 {
        return Err(IdentError::TooFewSamples { have: t_s.len(), need: 16 });
    }
    let (dt, len) = span(t_s);
    let nyquist = std::f64::consts::PI / dt;
    if !(w_lo.is_finite() && w_hi.is_finite() && w_lo > 0.0 && w_hi > w_lo && w_hi <= nyquist) {
        return Err(IdentError::OutOfRange {
            what: "the frequency band",
            value: format!("{} to {} rad/s", crate::fmt::num(w_lo), crate::fmt::num(w_hi)),
            allowed: "a positive band with its upper end below the record's Nyquist frequency π/Δt",
        });
    }
    let step = std::f64::consts::TAU / len;
    let count = count.max(2);
    let ratio = (w_hi / w_lo).ln() / (count - 1) as f64;
    let mut ws: Vec<f64> = Vec::with_capacity(count);
    for k in 0..count {
        let target = w_lo * (ratio * k as f64).exp();
        let n = (target / step).round().max(1.0);
        let w = n * step;
        if w >= w_lo * (1.0 - 1e-12)
            && w <= w_hi * (1.0 + 1e-12)
            && ws.last().is_none_or(|&p| w > p * (1.0 + 1e-12))
        {
            ws.push(w);
        }
    }
    if ws.len() < 2 {
        return Err(IdentError::TooFewPoints { have: ws.len(), need: 2 });
    }
    Ok(ws)
}

/// The empirical transfer function estimate `Y(ω)/U(ω)` of input `u` and output `y` at each of
/// `ws` (rad/s). Use frequencies from [`chirp_frequencies`] so that constant offsets drop out.
///
/// ```
/// use sim_core::ident::{chirp_frequencies, etfe};
/// // y = 2·u delayed by nothing: the estimate is 2 at every frequency the input reaches.
/// let t: Vec<f64> = (0..2000).map(|k| k as f64 * 0.005).collect();
/// let u: Vec<f64> = t.iter().map(|t| (std::f64::consts::TAU * (0.5 * t + 0.25 * t * t)).sin()).collect();
/// let y: Vec<f64> = u.iter().map(|u| 2.0 * u + 3.0).collect();
/// let ws = chirp_frequencies(&t, 5.0, 25.0, 6).unwrap();
/// for p in etfe(&t, &u, &y, &ws).unwrap() {
///     assert!((p.gain - 2.0).abs() < 1e-9 && p.phase_deg.abs() < 1e-7);
/// }
/// ```
///
/// # Errors
/// A record that is not one (lengths, non-finite samples, times that do not increase, fewer than
/// 16 samples), a frequency that is not positive or lies above the Nyquist frequency, or one at
/// which the input has almost nothing (the chirp does not pass it).
pub fn etfe(t_s: &[f64], u: &[f64], y: &[f64], ws: &[f64]) -> Result<Vec<FrfPoint>, IdentError> {
    check_record(t_s, u, y)?;
    let (dt, _) = span(t_s);
    let nyquist = std::f64::consts::PI / dt;
    let t0 = t_s.first().copied().unwrap_or(0.0);
    // Each sample's weight: the interval to the next sample (the last one repeats its own).
    let weights: Vec<f64> = (0..t_s.len())
        .map(|i| match (t_s.get(i), t_s.get(i + 1), i.checked_sub(1).and_then(|j| t_s.get(j))) {
            (Some(a), Some(b), _) => b - a,
            (Some(a), None, Some(p)) => a - p,
            _ => dt,
        })
        .collect();
    let energy: f64 = u.iter().zip(&weights).map(|(v, w)| v.abs() * w).sum();
    let mut out = Vec::with_capacity(ws.len());
    for (index, &w) in ws.iter().enumerate() {
        if !(w.is_finite() && w > 0.0 && w < nyquist) {
            return Err(IdentError::OutOfRange {
                what: "each frequency of the estimate",
                value: crate::fmt::num(w),
                allowed: "a positive number of rad/s below the record's Nyquist frequency π/Δt",
            });
        }
        let (mut uu, mut yy) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
        for ((tk, wk), (uk, yk)) in t_s.iter().zip(&weights).zip(u.iter().zip(y)) {
            let e = Complex64::from_polar(*wk, -w * (tk - t0));
            uu += e * uk;
            yy += e * yk;
        }
        if uu.norm() <= 1e-6 * energy {
            return Err(IdentError::BadPoint {
                index,
                reason: "has almost no input: the signal does not pass this frequency, so choose frequencies inside the chirp's band",
            });
        }
        out.push(FrfPoint::new(w, yy / uu));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::lti::tf;
    use crate::response::{Hold, lsim};
    use std::f64::consts::TAU;

    /// A linear chirp of amplitude `a` from `f0` to `f1` Hz over `len` s at `dt`, as the
    /// firmware generates it (`docs/protocol.md`, signal 4), then `tail` s of 0.
    fn chirp(a: f64, f0: f64, f1: f64, len: f64, tail: f64, dt: f64) -> (Vec<f64>, Vec<f64>) {
        let n = ((len + tail) / dt).round() as usize;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let u = t.iter().map(|&t| {
            if t < len { a * (TAU * (f0 * t + (f1 - f0) * t * t / (2.0 * len))).sin() } else { 0.0 }
        });
        (t.clone(), u.collect())
    }

    #[test]
    fn the_estimate_of_a_simulated_motor_is_its_frequency_response() {
        // HexaMotor K/(τs+1) seen through the 1/(0.05s+1) velocity filter; reference: the
        // transfer function's own value at jω (the closed form).
        let (k, tau, tf_s) = (2.42, 0.0705, 0.05);
        let g = tf(&[k], &[tau * tf_s, tau + tf_s, 1.0]).unwrap();
        // A second after the chirp lets the response die out, so the record holds all of it.
        let (t, u) = chirp(7.0, 0.2, 6.0, 20.0, 1.0, 0.005);
        let y = lsim(&g, &t, &u, Hold::Foh).unwrap().y;
        let ws = chirp_frequencies(&t, 2.0, 30.0, 10).unwrap();
        assert!(ws.len() >= 8, "{ws:?}");
        let mut worst = (0.0f64, 0.0f64);
        for p in etfe(&t, &u, &y, &ws).unwrap() {
            let exact = g.eval(Complex64::new(0.0, p.w_rad_s));
            let db = (p.gain_db - 20.0 * exact.norm().log10()).abs();
            let deg = (p.response / exact).arg().to_degrees().abs();
            worst = (worst.0.max(db), worst.1.max(deg));
        }
        // What remains is the sampling: the samples of a response to a linearly interpolated
        // input, ≈ (ωΔt)²/12 of gain, 0.016 dB at 30 rad/s and 200 Hz.
        assert!(worst.0 < 0.025 && worst.1 < 0.01, "worst error {worst:?} (dB, °)");
    }

    #[test]
    fn constant_offsets_drop_out_on_the_grid() {
        let (t, u) = chirp(7.0, 0.2, 6.0, 10.0, 0.0, 0.005);
        let g = tf(&[2.42], &[0.0705, 1.0]).unwrap();
        let y = lsim(&g, &t, &u, Hold::Foh).unwrap().y;
        let ws = chirp_frequencies(&t, 2.0, 30.0, 8).unwrap();
        let clean = etfe(&t, &u, &y, &ws).unwrap();
        let biased: Vec<f64> = y.iter().map(|v| v + 4.0).collect();
        let shifted: Vec<f64> = u.iter().map(|v| v - 0.3).collect();
        let other = etfe(&t, &shifted, &biased, &ws).unwrap();
        for (a, b) in clean.iter().zip(&other) {
            assert!((a.response - b.response).norm() < 1e-9 * a.gain, "{a:?} {b:?}");
        }
    }

    #[test]
    fn frequencies_lie_on_the_grid_inside_the_band() {
        let t: Vec<f64> = (0..4000).map(|k| k as f64 * 0.005).collect();
        let ws = chirp_frequencies(&t, 2.0, 30.0, 7).unwrap();
        let step = TAU / 20.0;
        for w in &ws {
            assert!((w / step - (w / step).round()).abs() < 1e-9 && (2.0..=30.0).contains(w));
        }
        assert!(ws.windows(2).all(|p| p[1] > p[0]));
        assert!(matches!(chirp_frequencies(&t, 30.0, 2.0, 7), Err(IdentError::OutOfRange { .. })));
        assert!(chirp_frequencies(&t, 2.0, 1000.0, 7).is_err(), "above Nyquist (628 rad/s)");
        assert!(matches!(chirp_frequencies(&t, 2.0, 2.1, 7), Err(IdentError::TooFewPoints { .. })));
    }

    #[test]
    fn a_frequency_the_input_never_reaches_is_refused() {
        let t: Vec<f64> = (0..2000).map(|k| k as f64 * 0.005).collect();
        let u: Vec<f64> = t.iter().map(|t| (TAU * t).sin()).collect();
        let w = 40.0 * TAU / 10.0;
        let e = etfe(&t, &u, &u, &[w]).unwrap_err();
        assert!(e.to_string().contains("does not pass this frequency"), "{e}");
        assert!(etfe(&t, &u, &u[..10], &[w]).is_err());
        assert!(etfe(&t, &u, &u, &[0.0]).is_err());
    }
}
