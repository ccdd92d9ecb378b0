//! Frequency-response points from sine records: a least-squares phasor fit of input and output
//! at the known frequency, and from it the row of a frequency-response table.
//!
//! The fit models a record over whole periods as `y(t) ≈ c + a·cos(ωt) + b·sin(ωt)`, i.e.
//! `c + A·sin(ωt + φ)` with `A = √(a² + b²)` and `φ = atan2(a, b)`. Over whole periods the three
//! basis functions are nearly orthogonal, so the fit is well conditioned, and it uses every
//! sample: far less sensitive to noise and quantisation than reading a peak and a zero crossing
//! off the plot (what the table's "max velocity" and "time delay" columns record by eye).

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::IdentError;

/// A sine fitted to a record: `offset + amplitude·sin(ω·t + phase_rad)` over `[t_start, t_end]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SineFit {
    /// Frequency, rad/s (given).
    pub w_rad_s: f64,
    /// Amplitude, in the record's unit.
    pub amplitude: f64,
    /// Phase of `sin(ωt + φ)` at t = 0, radians in (−π, π].
    pub phase_rad: f64,
    /// Mean value.
    pub offset: f64,
    /// Root-mean-square of what the sine does not explain (noise, harmonics, a drift).
    pub residual_rms: f64,
    /// The samples' time span used, s.
    pub t_start: f64,
    /// End of that span, s.
    pub t_end: f64,
    /// Samples used.
    pub samples: usize,
}

/// Least-squares sine of frequency `w_rad_s` through the samples with `t` in `window`
/// (`None`: all of them).
pub fn fit_sine(
    t: &[f64],
    y: &[f64],
    w_rad_s: f64,
    window: Option<(f64, f64)>,
) -> Result<SineFit, IdentError> {
    check(t, y, w_rad_s)?;
    let (lo, hi) = window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let idx: Vec<usize> =
        (0..t.len()).filter(|&i| t.get(i).is_some_and(|v| *v >= lo && *v <= hi)).collect();
    let period = std::f64::consts::TAU / w_rad_s;
    let (Some(&first), Some(&last)) = (idx.first(), idx.last()) else {
        return Err(IdentError::TooFewSamples { have: 0, need: 8 });
    };
    let (t0, t1) = (t.get(first).copied().unwrap_or(0.0), t.get(last).copied().unwrap_or(0.0));
    let per_period = idx.len() as f64 * period / (t1 - t0).max(f64::MIN_POSITIVE);
    if idx.len() < 8 || per_period < 4.0 {
        return Err(IdentError::SineUnderSampled { w_rad_s, samples_per_period: per_period });
    }
    // Normal equations of the three basis functions (1, cos ωt, sin ωt): over whole periods
    // they are nearly orthogonal, so the 3×3 system is well conditioned.
    let mut ata = Matrix3::<f64>::zeros();
    let mut atb = Vector3::<f64>::zeros();
    let row = |i: usize| {
        let (ti, yi) = (t.get(i).copied().unwrap_or(0.0), y.get(i).copied().unwrap_or(0.0));
        let x = w_rad_s * ti;
        (Vector3::new(1.0, x.cos(), x.sin()), yi)
    };
    for &i in &idx {
        let (r, yi) = row(i);
        ata += r * r.transpose();
        atb += r * yi;
    }
    let coef = ata.lu().solve(&atb).ok_or(IdentError::NoConvergence { iterations: 0 })?;
    let (c, ac, bs) = (coef.x, coef.y, coef.z);
    let sq: f64 = idx
        .iter()
        .map(|&i| {
            let (r, yi) = row(i);
            let e = yi - r.dot(&coef);
            e * e
        })
        .sum();
    let rms = (sq / idx.len() as f64).sqrt();
    Ok(SineFit {
        w_rad_s,
        amplitude: (ac * ac + bs * bs).sqrt(),
        phase_rad: ac.atan2(bs),
        offset: c,
        residual_rms: rms,
        t_start: t0,
        t_end: t1,
        samples: idx.len(),
    })
}

fn check(t: &[f64], y: &[f64], w: f64) -> Result<(), IdentError> {
    if t.len() != y.len() {
        return Err(IdentError::LengthMismatch { t: t.len(), y: y.len() });
    }
    if !(w.is_finite() && w > 0.0) {
        return Err(IdentError::NonFiniteArgument {
            what: "the frequency (rad/s, positive)",
            value: crate::fmt::num(w),
        });
    }
    for (what, col) in [("time", t), ("value", y)] {
        if let Some(index) = col.iter().position(|v| !v.is_finite()) {
            return Err(IdentError::NonFinite { what, index });
        }
    }
    if let Some(i) = t.windows(2).position(|p| matches!(*p, [a, b] if b <= a)) {
        return Err(IdentError::TimeNotIncreasing { index: i + 1 });
    }
    Ok(())
}

/// Which part of a record the measurement uses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SineOptions {
    /// Whole periods to fit, ending at the last sample. `None`: as many whole periods as fit in
    /// the second half of the record (the first half is left to the transient), at least one.
    pub periods: Option<usize>,
}

/// One row of a frequency-response table, measured from input and output records at `w`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FreqPoint {
    /// Frequency, rad/s.
    pub w_rad_s: f64,
    /// Input amplitude (from the fit).
    pub amp_in: f64,
    /// Output amplitude (from the fit).
    pub amp_out: f64,
    /// Largest output sample in the window (the table's "max velocity").
    pub max_out: f64,
    /// Output amplitude over input amplitude.
    pub gain: f64,
    /// The gain in dB.
    pub gain_db: f64,
    /// Output phase minus input phase, degrees in (−270, 90]: lags up to 270° (a first-order
    /// plant with a measurement filter and a delay) and leads up to 90°. Across a sweep,
    /// [`unwrap_phase_deg`] makes the column continuous.
    pub phase_deg: f64,
    /// The lag as a time, `−phase/ω`, s.
    pub delay_s: f64,
    /// The input's fit.
    pub input: SineFit,
    /// The output's fit.
    pub output: SineFit,
}

/// Fits input and output at `w_rad_s` over the same whole periods (see [`SineOptions`]) and
/// returns the table row.
///
/// ```
/// use sim_core::ident::{measure_sine, SineOptions};
/// // y is u through K/(τs+1) in steady state: gain K/√(1+(ωτ)²), phase −atan(ωτ).
/// let (k, tau, w) = (2.42, 0.0705, 10.0);
/// let t: Vec<f64> = (0..4000).map(|i| i as f64 * 0.005).collect();
/// let u: Vec<f64> = t.iter().map(|t| 7.0 * (w * t).sin()).collect();
/// let g = k / (1.0 + (w * tau).powi(2)).sqrt();
/// let y: Vec<f64> = t.iter().map(|t| 7.0 * g * (w * t - (w * tau).atan()).sin()).collect();
/// let p = measure_sine(&t, &u, &y, w, &SineOptions::default()).unwrap();
/// assert!((p.gain - g).abs() < 1e-9 && (p.phase_deg + (w * tau).atan().to_degrees()).abs() < 1e-7);
/// ```
pub fn measure_sine(
    t: &[f64],
    u: &[f64],
    y: &[f64],
    w_rad_s: f64,
    opts: &SineOptions,
) -> Result<FreqPoint, IdentError> {
    check(t, u, w_rad_s)?;
    check(t, y, w_rad_s)?;
    let (Some(&t_first), Some(&t_last)) = (t.first(), t.last()) else {
        return Err(IdentError::TooFewSamples { have: 0, need: 8 });
    };
    let period = std::f64::consts::TAU / w_rad_s;
    let whole = match opts.periods {
        Some(n) => n,
        None => ((t_last - t_first) / 2.0 / period).floor() as usize,
    };
    if whole == 0 || whole as f64 * period > (t_last - t_first) * (1.0 + 1e-9) {
        return Err(IdentError::SineTooShort {
            w_rad_s,
            record_s: t_last - t_first,
            needed_s: period * whole.max(1) as f64 * if opts.periods.is_some() { 1.0 } else { 2.0 },
        });
    }
    // Half a sample's slack so that a window of whole periods ending at the last sample keeps
    // its first sample.
    let dt = (t_last - t_first) / (t.len().max(2) - 1) as f64;
    let window = (t_last - whole as f64 * period - 0.5 * dt, t_last);
    let input = fit_sine(t, u, w_rad_s, Some(window))?;
    let output = fit_sine(t, y, w_rad_s, Some(window))?;
    if input.amplitude == 0.0 {
        return Err(IdentError::ZeroStep { u: input.offset });
    }
    let gain = output.amplitude / input.amplitude;
    // A lag of up to 270°, a lead of up to 90°.
    let mut phase = (output.phase_rad - input.phase_rad).to_degrees().rem_euclid(360.0);
    if phase > 90.0 {
        phase -= 360.0;
    }
    let max_out = t
        .iter()
        .zip(y)
        .filter(|(tk, _)| **tk >= window.0)
        .map(|(_, v)| *v)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(FreqPoint {
        w_rad_s,
        amp_in: input.amplitude,
        amp_out: output.amplitude,
        max_out,
        gain,
        gain_db: 20.0 * gain.log10(),
        phase_deg: phase,
        delay_s: -phase.to_radians() / w_rad_s,
        input,
        output,
    })
}

/// Makes phases (degrees, in frequency order) continuous: each is moved by whole turns to lie
/// within 180° of the one before it, starting from the first as it is.
pub fn unwrap_phase_deg(phases: &mut [f64]) {
    let mut prev: Option<f64> = None;
    for p in phases.iter_mut() {
        if let Some(q) = prev {
            *p -= 360.0 * ((*p - q) / 360.0).round();
        }
        prev = Some(*p);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn a_noisy_sine_is_fitted_within_its_noise() {
        // 3 + 2 sin(5t + 0.7) with a deterministic ±0.05 pseudo-noise, 50 samples a period.
        let w = 5.0;
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.025).collect();
        let noise = |i: usize| 0.05 * (((i * 7919) % 1000) as f64 / 500.0 - 1.0);
        let y: Vec<f64> =
            t.iter().enumerate().map(|(i, t)| 3.0 + 2.0 * (w * t + 0.7).sin() + noise(i)).collect();
        let f = fit_sine(&t, &y, w, None).unwrap();
        assert!((f.amplitude - 2.0).abs() < 5e-3, "{f:?}");
        assert!((f.phase_rad - 0.7).abs() < 5e-3, "{f:?}");
        assert!((f.offset - 3.0).abs() < 5e-3, "{f:?}");
        assert!(f.residual_rms > 0.02 && f.residual_rms < 0.04, "{f:?}");
    }

    #[test]
    fn the_phase_is_a_lag_beyond_minus_180() {
        // A lag of 200°: reported as −200°, the delay as 200/360 of a period.
        let w = 2.0;
        let t: Vec<f64> = (0..3000).map(|i| i as f64 * 0.01).collect();
        let u: Vec<f64> = t.iter().map(|t| (w * t).sin()).collect();
        let y: Vec<f64> = t.iter().map(|t| 0.5 * (w * t - 200f64.to_radians()).sin()).collect();
        let p = measure_sine(&t, &u, &y, w, &SineOptions::default()).unwrap();
        assert!((p.phase_deg + 200.0).abs() < 1e-9, "{p:?}");
        assert!((p.delay_s - 200.0 / 360.0 * std::f64::consts::TAU / w).abs() < 1e-9);
        assert!((p.gain_db - 20.0 * 0.5f64.log10()).abs() < 1e-9);
    }

    #[test]
    fn records_too_short_or_too_coarse_are_refused() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let u: Vec<f64> = t.iter().map(|t| (t * 1.0).sin()).collect();
        assert!(matches!(
            measure_sine(&t, &u, &u, 1.0, &SineOptions::default()),
            Err(IdentError::SineTooShort { .. })
        ));
        let coarse: Vec<f64> = (0..100).map(|i| i as f64 * 1.0).collect();
        let v: Vec<f64> = coarse.iter().map(|t| (t * 3.0).sin()).collect();
        assert!(matches!(
            fit_sine(&coarse, &v, 3.0, None),
            Err(IdentError::SineUnderSampled { .. })
        ));
        assert!(fit_sine(&t, &u, f64::NAN, None).is_err());
    }

    #[test]
    fn phases_unwrap_along_the_frequencies() {
        let mut p = vec![-10.0, -80.0, -170.0, 170.0, 100.0];
        unwrap_phase_deg(&mut p);
        assert_eq!(p, vec![-10.0, -80.0, -170.0, -190.0, -260.0]);
    }
}
