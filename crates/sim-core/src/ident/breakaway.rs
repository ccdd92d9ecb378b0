//! The breakaway voltage of a motor held by static friction: the input at which a slow ramp
//! first sets the shaft turning, one value per direction. On the bench these two values are the
//! dead zone, and the friction feed-forward of every later experiment.
//!
//! ## Method
//! 1. The speed's noise at rest is the RMS of the speed over the samples where the input is
//!    between 5 % and 10 % of its largest magnitude (early in the ramp, well inside the dead
//!    zone, after the very start, when the shaft may still coast from an earlier run), leaving
//!    out samples above four robust standard deviations (1.4826 × the median of |ω|).
//! 2. The shaft is *moving* where the speed, in the ramp's direction, is above the threshold:
//!    [`BreakawayOptions::threshold_rad_s`], or by default the larger of four times the noise
//!    and 2 % of the largest speed in the record. It has *broken away* at the first sample from
//!    which it keeps moving for [`BreakawayOptions::hold_s`] (a single encoder count, or a jolt
//!    that friction stops again at once, does not count).
//! 3. The breakaway is dated back to the sample after the shaft was last at rest (speed at or
//!    below the noise): the speed lags the shaft through the measurement filter, and on a slow
//!    ramp the input at the threshold crossing would overstate the breakaway.
//!
//! ```
//! use sim_core::ident::{BreakawayOptions, find_breakaway};
//! // A 0.2 V/s ramp; the shaft breaks away at 0.32 V and then turns at 2.42 (u − 0.28) rad/s.
//! let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.005).collect();
//! let u: Vec<f64> = t.iter().map(|t| 0.2 * t).collect();
//! let w: Vec<f64> = u.iter().map(|&u| if u < 0.32 { 0.0 } else { 2.42 * (u - 0.28) }).collect();
//! let b = find_breakaway(&t, &u, &w, &BreakawayOptions::default()).unwrap();
//! assert!((b.u - 0.32).abs() < 0.002 && b.direction == 1.0);
//! ```

use super::IdentError;

/// Choices for [`find_breakaway`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BreakawayOptions {
    /// Speed above which the shaft counts as moving, rad/s, in the ramp's direction. `None`:
    /// the larger of four times the noise at rest and 2 % of the largest speed recorded.
    pub threshold_rad_s: Option<f64>,
    /// How long the shaft must keep moving for the motion to count, s.
    pub hold_s: f64,
}

impl Default for BreakawayOptions {
    fn default() -> Self {
        Self { threshold_rad_s: None, hold_s: 0.05 }
    }
}

/// Where a ramp set the shaft turning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breakaway {
    /// The input at the breakaway, in the input's unit (V); negative for a negative ramp.
    pub u: f64,
    /// When, s.
    pub t_s: f64,
    /// The sample of the breakaway.
    pub index: usize,
    /// The ramp's direction: 1 or −1.
    pub direction: f64,
    /// The speed threshold used, rad/s.
    pub threshold_rad_s: f64,
    /// The speed's RMS at rest, rad/s.
    pub noise_rad_s: f64,
}

fn check(t: &[f64], u: &[f64], w: &[f64]) -> Result<(), IdentError> {
    if t.len() != u.len() {
        return Err(IdentError::LengthMismatch { t: t.len(), y: u.len() });
    }
    if t.len() != w.len() {
        return Err(IdentError::LengthMismatch { t: t.len(), y: w.len() });
    }
    if t.len() < 10 {
        return Err(IdentError::TooFewSamples { have: t.len(), need: 10 });
    }
    for (what, col) in [("time", t), ("input", u), ("output", w)] {
        if let Some(index) = col.iter().position(|v| !v.is_finite()) {
            return Err(IdentError::NonFinite { what, index });
        }
    }
    if let Some(i) = t.windows(2).position(|p| !matches!(p, [a, b] if b > a)) {
        return Err(IdentError::TimeNotIncreasing { index: i + 1 });
    }
    Ok(())
}

/// Finds the input at which a ramp from rest first sets the shaft turning (module doc).
///
/// # Errors
/// [`IdentError`] for columns that differ in length, hold a non-finite value, fewer than 10
/// samples, times that do not increase, a negative or non-finite hold or threshold, an input
/// that never leaves 0 ([`IdentError::ZeroStep`]), and a shaft that never breaks away
/// ([`IdentError::NoBreakaway`]).
pub fn find_breakaway(
    t_s: &[f64],
    u: &[f64],
    w: &[f64],
    opts: &BreakawayOptions,
) -> Result<Breakaway, IdentError> {
    check(t_s, u, w)?;
    if !(opts.hold_s.is_finite() && opts.hold_s >= 0.0) {
        return Err(IdentError::NonFiniteArgument {
            what: "the hold time",
            value: crate::fmt::num(opts.hold_s),
        });
    }
    if let Some(th) = opts.threshold_rad_s
        && !(th.is_finite() && th > 0.0)
    {
        return Err(IdentError::NonFiniteArgument {
            what: "the speed threshold",
            value: crate::fmt::num(th),
        });
    }
    // The end of the ramp: the input of largest magnitude, whose sign is the direction.
    let u_peak = u.iter().copied().fold(0.0_f64, |a, b| if b.abs() > a.abs() { b } else { a });
    if u_peak == 0.0 {
        return Err(IdentError::ZeroStep { u: 0.0 });
    }
    let direction = u_peak.signum();
    let at_rest: Vec<f64> = u
        .iter()
        .zip(w)
        .filter(|(uk, _)| (0.05..=0.1).contains(&(uk.abs() / u_peak.abs())))
        .map(|(_, wk)| *wk)
        .collect();
    let noise = robust_rms(&at_rest);
    let w_peak = w.iter().fold(0.0_f64, |a, b| a.max(direction * b));
    let threshold = opts.threshold_rad_s.unwrap_or((4.0 * noise).max(0.02 * w_peak));
    let moving = |k: usize| matches!((u.get(k), w.get(k)), (Some(uk), Some(wk)) if direction * uk > 0.0 && direction * wk > threshold);
    let t_last = t_s.last().copied().unwrap_or(0.0);
    let mut found = None;
    let mut k = 0;
    while let Some(&tk) = t_s.get(k) {
        if tk + opts.hold_s > t_last {
            break;
        }
        if moving(k) {
            // Keeps moving through the hold?
            let end =
                t_s.iter().skip(k).position(|&t| t > tk + opts.hold_s).map_or(t_s.len(), |p| p + k);
            match (k..end).find(|&j| !moving(j)) {
                None => {
                    found = Some(k);
                    break;
                }
                Some(stop) => k = stop + 1,
            }
        } else {
            k += 1;
        }
    }
    let Some(first) = found else {
        return Err(IdentError::NoBreakaway { u_peak, threshold_rad_s: threshold });
    };
    // Back to the sample after the last one at rest.
    let mut start = first;
    while start > 0 {
        let at_rest = w.get(start - 1).is_none_or(|wk| direction * wk <= noise);
        let same_side = u.get(start - 1).is_some_and(|uk| direction * uk > 0.0);
        if at_rest || !same_side {
            break;
        }
        start -= 1;
    }
    match (u.get(start), t_s.get(start)) {
        (Some(&ub), Some(&tb)) => Ok(Breakaway {
            u: ub,
            t_s: tb,
            index: start,
            direction,
            threshold_rad_s: threshold,
            noise_rad_s: noise,
        }),
        _ => Err(IdentError::NoBreakaway { u_peak, threshold_rad_s: threshold }),
    }
}

/// The RMS of a speed that is zero on average, after leaving out the samples above four
/// robust standard deviations (1.4826 × the median of |ω|): noise and encoder steps stay in,
/// a shaft still coasting from an earlier run for part of the window does not. A plain RMS
/// would raise the threshold by the coasting speed and date the breakaway late.
fn robust_rms(w: &[f64]) -> f64 {
    let mut abs: Vec<f64> = w.iter().map(|x| x.abs()).collect();
    abs.sort_by(f64::total_cmp);
    let n = abs.len();
    let median = match (abs.get(n.saturating_sub(1) / 2), abs.get(n / 2)) {
        (Some(a), Some(b)) => 0.5 * (a + b),
        _ => return 0.0,
    };
    let cut = 4.0 * 1.4826 * median;
    let (sum, count) =
        abs.iter().filter(|&&x| x <= cut).fold((0.0, 0usize), |(s, c), x| (s + x * x, c + 1));
    if count == 0 { 0.0 } else { (sum / count as f64).sqrt() }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;

    /// A ramp at `rate` V/s into a motor that breaks away at `stiction` and then runs on
    /// Coulomb friction `coulomb`, measured through the bench's 0.05 s filter at 200 Hz.
    fn ramp(
        rate: f64,
        stiction: f64,
        coulomb: f64,
        seconds: f64,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let ts = 0.005;
        let n = (seconds / ts) as usize;
        let (k, tau, filt) = (2.42, 0.0705, 0.05);
        let (mut x, mut y, mut moving) = (0.0_f64, 0.0_f64, false);
        let (mut t, mut u, mut w) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..n {
            let ti = i as f64 * ts;
            let ui = rate * ti;
            if !moving && ui.abs() >= stiction {
                moving = true;
            }
            let drive = if moving { ui - coulomb * ui.signum() } else { 0.0 };
            // Exact first-order steps of the motor and of the filter over one sample.
            let a = (-ts / tau).exp();
            x = a * x + (1.0 - a) * k * drive;
            let b = (-ts / filt).exp();
            y = b * y + (1.0 - b) * x;
            t.push(ti);
            u.push(ui);
            w.push(y);
        }
        (t, u, w)
    }

    #[test]
    fn the_bench_dead_zone_is_found_in_both_directions() {
        // Analytic: the model breaks away at its stiction, 0.32 V, at either sign.
        for rate in [0.1, -0.1, 0.25, -0.25] {
            let (t, u, w) = ramp(rate, 0.32, 0.28, 6.0);
            let b = find_breakaway(&t, &u, &w, &BreakawayOptions::default()).unwrap();
            assert_eq!(b.direction, rate.signum());
            // Within two samples of the ramp.
            assert!((b.u.abs() - 0.32).abs() <= 2.0 * 0.005 * rate.abs() + 1e-12, "{rate}: {b:?}");
        }
    }

    #[test]
    fn a_shaft_still_coasting_from_an_earlier_run_does_not_delay_the_breakaway() {
        // The motor test ends at −12 V and the forward ramp starts at once: for the first few
        // tenths of a second the speed decays from −28 rad/s (τ = 0.0705 s, through the filter)
        // while the ramp is still far inside the dead zone. The breakaway stays at 0.32 V.
        let (t, u, mut w) = ramp(0.1, 0.32, 0.28, 10.0);
        let (tau, filt) = (0.0705_f64, 0.05_f64);
        for (ti, wi) in t.iter().zip(w.iter_mut()) {
            // The coasting speed seen through the filter (difference of the two decays).
            let coast =
                -28.0 * (tau * (-ti / tau).exp() - filt * (-ti / filt).exp()) / (tau - filt);
            *wi += coast;
        }
        assert!(
            w[0] < -27.0 && w[100] < -0.05 && w[200].abs() < 1e-3,
            "the shaft coasts, then stops"
        );
        let b = find_breakaway(&t, &u, &w, &BreakawayOptions::default()).unwrap();
        // Within 5 mV (the lab asks for 0.05 V); a plain RMS of that window said 0.46 V.
        assert!((b.u - 0.32).abs() <= 0.005, "{b:?}");
    }

    #[test]
    fn noise_and_a_lone_jolt_are_not_a_breakaway() {
        let (t, u, mut w) = ramp(0.1, 0.32, 0.28, 6.0);
        // Deterministic ±0.01 rad/s noise, and a one-sample jolt at 0.15 V.
        for (i, wi) in w.iter_mut().enumerate() {
            *wi += if i % 2 == 0 { 0.01 } else { -0.01 };
        }
        w[300] = 1.0;
        let b = find_breakaway(&t, &u, &w, &BreakawayOptions::default()).unwrap();
        // Late by the time the filtered speed takes to rise out of the noise (about 40 ms at
        // 0.1 V/s), well inside the 0.05 V the lab asks for.
        assert!(b.u >= 0.32 && b.u - 0.32 <= 0.005, "{b:?}");
        assert!((b.noise_rad_s - 0.01).abs() < 0.002, "{b:?}");
    }

    #[test]
    fn a_shaft_that_never_turns_is_said_so() {
        let (t, u, w) = ramp(0.05, 0.32, 0.28, 5.0); // reaches 0.25 V only
        let e = find_breakaway(&t, &u, &w, &BreakawayOptions::default()).unwrap_err();
        assert!(matches!(e, IdentError::NoBreakaway { .. }), "{e}");
        assert!(e.to_string().contains("reaches 0.24975"), "{e}");
        let zeros = vec![0.0; t.len()];
        assert_eq!(
            find_breakaway(&t, &zeros, &w, &BreakawayOptions::default()),
            Err(IdentError::ZeroStep { u: 0.0 })
        );
    }

    #[test]
    fn bad_columns_are_typed_errors() {
        let (t, u, w) = ramp(0.1, 0.32, 0.28, 1.0);
        let o = BreakawayOptions::default();
        assert!(matches!(
            find_breakaway(&t[..5], &u[..5], &w[..5], &o),
            Err(IdentError::TooFewSamples { .. })
        ));
        assert!(matches!(
            find_breakaway(&t, &u[..50], &w, &o),
            Err(IdentError::LengthMismatch { .. })
        ));
        let mut bad = w.clone();
        bad[7] = f64::NAN;
        assert_eq!(
            find_breakaway(&t, &u, &bad, &o),
            Err(IdentError::NonFinite { what: "output", index: 7 })
        );
        let mut back = t.clone();
        back[20] = back[19];
        assert_eq!(
            find_breakaway(&back, &u, &w, &o),
            Err(IdentError::TimeNotIncreasing { index: 20 })
        );
        let neg = BreakawayOptions { hold_s: -1.0, ..o };
        assert!(find_breakaway(&t, &u, &w, &neg).is_err());
        let zero = BreakawayOptions { threshold_rad_s: Some(0.0), ..o };
        assert!(find_breakaway(&t, &u, &w, &zero).is_err());
    }
}
