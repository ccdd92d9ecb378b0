//! Step-response metrics with MATLAB's definitions:
//! - rise time: from 10 % to 90 % of the change (limits settable);
//! - settling time: from which on `|y − y_final|` stays within 2 % of the change (settable);
//! - overshoot and undershoot: in percent of the change;
//! - peak: the largest `|y|`, and the time it happens.
//!
//! "The change" is `y_final − y_init`. For a model, `y_final` is its DC gain (not the last
//! sample) and `y_init` is 0, the output at rest; for measured data they default to the last
//! and first samples, so a 2 → 9 V step measured from a spinning motor works. Threshold
//! crossings are interpolated linearly between samples.
//!
//! A metric that does not exist is `None`: the response of an unstable model, one that leaves
//! the band at the end of the record (never settles), or one that never reaches 90 %.

use serde::Serialize;

use super::Warning;
use super::time::{TimeSpec, step, uniform_step};
use crate::analysis;
use crate::error::{Result, SimError};
use crate::lti::TransferFunction;

/// The metrics; `None` means "does not exist" (see the module docs).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct StepInfo {
    /// 10 → 90 % rise time, s.
    pub rise_time: Option<f64>,
    /// When the response first reaches the low rise limit (10 %), s: where a plot marks the
    /// start of the rise.
    pub rise_start_time: Option<f64>,
    /// When it first reaches the high rise limit (90 %), s.
    pub rise_end_time: Option<f64>,
    /// When it first covers 63.2 % (1 − e⁻¹) of the change, s: the time constant of a
    /// first-order response (from the step, so a plot marks it at `t_step + this`).
    pub time_63_percent: Option<f64>,
    /// 2 % settling time, s.
    pub settling_time: Option<f64>,
    /// Overshoot, % of the change.
    pub overshoot_pct: Option<f64>,
    /// When the response is furthest past its final value in the direction of the change (where
    /// the overshoot is measured; the sample time, not interpolated), s.
    pub overshoot_time: Option<f64>,
    /// Undershoot, % of the change.
    pub undershoot_pct: Option<f64>,
    /// Largest |y|.
    pub peak: Option<f64>,
    /// Time of the peak, s.
    pub peak_time: Option<f64>,
    /// The final value used.
    pub steady_state: Option<f64>,
    /// The value before the step used.
    pub initial_value: Option<f64>,
    /// Smallest y after the rise.
    pub settling_min: Option<f64>,
    /// Largest y after the rise.
    pub settling_max: Option<f64>,
    /// Why metrics are missing, or what bounded the computation (an automatic window cut off
    /// at its limit), for the student to read.
    pub warnings: Vec<Warning>,
}

/// Thresholds and overrides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfoOptions {
    /// Settling band as a fraction of the change (0.02 = 2 %).
    pub settling_threshold: f64,
    /// Rise-time limits as fractions of the change.
    pub rise_limits: (f64, f64),
    /// The final value (default: DC gain for a model, last sample for data).
    pub y_final: Option<f64>,
    /// The value before the step (default: 0 for a model, first sample for data).
    pub y_init: Option<f64>,
    /// The time vector for a model's step response.
    pub time: TimeSpec,
}

impl Default for StepInfoOptions {
    fn default() -> Self {
        StepInfoOptions {
            settling_threshold: 0.02,
            rise_limits: (0.1, 0.9),
            y_final: None,
            y_init: None,
            time: TimeSpec::Auto,
        }
    }
}

impl StepInfoOptions {
    fn check(&self) -> Result<()> {
        let (lo, hi) = self.rise_limits;
        if !(self.settling_threshold > 0.0 && self.settling_threshold < 1.0) {
            return Err(SimError::InvalidArgument(format!(
                "the settling threshold is a fraction between 0 and 1 (0.02 means 2 %), not {}",
                crate::fmt::num(self.settling_threshold)
            )));
        }
        if !(lo >= 0.0 && lo < hi && hi <= 1.0) {
            return Err(SimError::InvalidArgument(format!(
                "the rise-time limits must satisfy 0 ≤ low < high ≤ 1 (e.g. 0.1 and 0.9), not {} and {}",
                crate::fmt::num(lo),
                crate::fmt::num(hi)
            )));
        }
        Ok(())
    }
}

/// Metrics of a model's unit step response.
pub fn stepinfo(g: &TransferFunction, opts: &StepInfoOptions) -> Result<StepInfo> {
    opts.check()?;
    g.require_proper("step response")?;
    let reduced = g.minreal(1e-9)?;
    let y_final = match opts.y_final {
        Some(v) => v,
        None => analysis::dcgain(&reduced)?,
    };
    let stability = analysis::stability(&reduced)?;
    if stability != analysis::Stability::Stable || !y_final.is_finite() {
        let why = match stability {
            analysis::Stability::Marginal => Warning::NoMetricsMarginal,
            analysis::Stability::Unstable => Warning::NoMetricsUnstable,
            analysis::Stability::Stable => Warning::NoMetricsFinalValue,
        };
        return Ok(StepInfo { warnings: vec![why], ..StepInfo::default() });
    }
    let mut warnings = Vec::new();
    let spec = match opts.time {
        TimeSpec::Auto => {
            // A finer grid than a plot needs: metrics are interpolated between samples anyway.
            let (t_final, dt, w) =
                super::time::auto_window(&reduced, opts.settling_threshold.min(0.02))?;
            warnings = w;
            match reduced.domain().ts() {
                Some(_) => TimeSpec::Uniform { t_final, dt },
                None => TimeSpec::Uniform { t_final, dt: (t_final / 20_000.0).min(dt) },
            }
        }
        other => other,
    };
    let r = step(g, &spec)?;
    warnings.extend(r.warnings);
    let mut info = metrics(&r.t, &r.y, y_final, opts.y_init.unwrap_or(0.0), opts);
    info.warnings = warnings;
    Ok(info)
}

/// Metrics of measured data `(t, y)`; `t` must increase (it need not be evenly spaced).
pub fn stepinfo_data(t: &[f64], y: &[f64], opts: &StepInfoOptions) -> Result<StepInfo> {
    opts.check()?;
    if t.len() != y.len() {
        return Err(SimError::InvalidArgument(format!(
            "the time and output columns differ in length ({} and {})",
            t.len(),
            y.len()
        )));
    }
    if t.len() < 2 {
        return Err(SimError::InvalidArgument("stepinfo needs at least two samples".into()));
    }
    if let Some((i, v)) = t.iter().chain(y.iter()).enumerate().find(|(_, v)| !v.is_finite()) {
        let (col, row) = if i < t.len() { ("t", i) } else { ("y", i - t.len()) };
        return Err(SimError::NonFinite {
            what: format!("{col} in data row {}", row + 1),
            value: crate::fmt::num(*v),
        });
    }
    if t.windows(2).any(|w| matches!(*w, [a, b] if b <= a)) {
        // Evenly spaced data gets the precise message; otherwise a general one.
        uniform_step(t)?;
        return Err(SimError::InvalidArgument(
            "the time column must increase from row to row".into(),
        ));
    }
    let y_final = opts.y_final.or_else(|| y.last().copied()).unwrap_or(0.0);
    let y_init = opts.y_init.or_else(|| y.first().copied()).unwrap_or(0.0);
    Ok(metrics(t, y, y_final, y_init, opts))
}

fn metrics(t: &[f64], y: &[f64], y_final: f64, y_init: f64, opts: &StepInfoOptions) -> StepInfo {
    let mut info = StepInfo {
        steady_state: Some(y_final),
        initial_value: Some(y_init),
        ..StepInfo::default()
    };
    // Peak: largest |y| (first occurrence).
    if let Some((k, v)) =
        y.iter().map(|v| v.abs()).enumerate().fold(None, |best: Option<(usize, f64)>, (k, v)| {
            match best {
                Some((_, b)) if b >= v => best,
                _ => Some((k, v)),
            }
        })
    {
        info.peak = Some(v);
        info.peak_time = t.get(k).copied();
    }
    let change = y_final - y_init;
    if change == 0.0 || !change.is_finite() {
        return info;
    }
    // Normalised response: 0 before the step, 1 at the final value.
    let z: Vec<f64> = y.iter().map(|v| (v - y_init) / change).collect();
    let (lo, hi) = opts.rise_limits;
    let t_lo = first_crossing(t, &z, lo);
    let t_hi = first_crossing(t, &z, hi);
    if let (Some(a), Some(b)) = (t_lo, t_hi) {
        info.rise_time = Some(b - a);
    }
    info.rise_start_time = t_lo;
    info.rise_end_time = t_hi;
    info.time_63_percent = first_crossing(t, &z, 1.0 - (-1.0f64).exp());
    // Settling: after the last sample outside the band.
    let band = opts.settling_threshold;
    let outside = |zk: f64| (zk - 1.0).abs() > band;
    info.settling_time = match z.iter().rposition(|&zk| outside(zk)) {
        None => t.first().copied(),
        Some(k) if k + 1 >= z.len() => None,
        Some(k) => match (t.get(k), t.get(k + 1), z.get(k), z.get(k + 1)) {
            (Some(&ta), Some(&tb), Some(&za), Some(&zb)) => {
                // Interpolate where |z − 1| comes back to the band edge.
                let edge = if za > 1.0 { 1.0 + band } else { 1.0 - band };
                Some(interp(ta, tb, za, zb, edge))
            }
            _ => None,
        },
    };
    let zmax = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    info.overshoot_time = z.iter().position(|&v| v == zmax).and_then(|k| t.get(k).copied());
    let zmin = z.iter().copied().fold(f64::INFINITY, f64::min);
    info.overshoot_pct = Some(if zmax > 1.0 { 100.0 * (zmax - 1.0) } else { 0.0 });
    info.undershoot_pct = Some(if zmin < 0.0 { -100.0 * zmin } else { 0.0 });
    if let Some(k) = z.iter().position(|&zk| zk >= hi) {
        let tail = y.get(k..).unwrap_or(&[]);
        info.settling_min = tail.iter().copied().reduce(f64::min).map(|m| m.min(y_final));
        info.settling_max = tail.iter().copied().reduce(f64::max).map(|m| m.max(y_final));
    }
    info
}

/// First time `z` reaches `level` (interpolated), or `None`.
fn first_crossing(t: &[f64], z: &[f64], level: f64) -> Option<f64> {
    let k = z.iter().position(|&v| v >= level)?;
    if k == 0 {
        return t.first().copied();
    }
    let (ta, tb, za, zb) = (*t.get(k - 1)?, *t.get(k)?, *z.get(k - 1)?, *z.get(k)?);
    Some(interp(ta, tb, za, zb, level))
}

fn interp(ta: f64, tb: f64, za: f64, zb: f64, level: f64) -> f64 {
    if zb == za { tb } else { ta + (level - za) / (zb - za) * (tb - ta) }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::lti::tf;

    #[test]
    fn first_order_metrics_are_analytic() {
        // 1/(τs+1): rise = τ ln 9, 2 % settling = τ ln 50, no overshoot.
        let tau = 0.0705;
        let g = tf(&[2.42], &[tau, 1.0]).unwrap();
        let i = stepinfo(&g, &StepInfoOptions::default()).unwrap();
        assert!((i.rise_time.unwrap() - tau * 9f64.ln()).abs() < 1e-5);
        assert!((i.settling_time.unwrap() - tau * 50f64.ln()).abs() < 1e-5);
        assert_eq!(i.overshoot_pct, Some(0.0));
        assert!((i.steady_state.unwrap() - 2.42).abs() < 1e-12);
    }

    #[test]
    fn fourth_order_matches_python_control_and_matlab() {
        // The MATLAB stepinfo help example, sys = tf([1 5 5],[1 1.65 5 6.5 2]).
        // Reference: python-control 0.10.2 step_info on T = linspace(0, 60, 600001) gives
        // RiseTime 3.8434, SettlingTime 27.9801, Overshoot 7.512989, Peak 2.6878247,
        // PeakTime 8.0839 (grid step 1e-4, so times agree within two steps).
        // MATLAB's help page prints 3.8456 / 27.9762 / 7.4915 / 2.6873 / 8.0530 from its
        // coarser automatic grid; those agree to within that grid's step.
        let g = tf(&[1.0, 5.0, 5.0], &[1.0, 1.65, 5.0, 6.5, 2.0]).unwrap();
        let i = stepinfo(&g, &StepInfoOptions::default()).unwrap();
        assert!((i.rise_time.unwrap() - 3.8434).abs() < 2e-4, "{i:?}");
        assert!((i.settling_time.unwrap() - 27.9801).abs() < 2e-4, "{i:?}");
        assert!((i.overshoot_pct.unwrap() - 7.512989).abs() < 1e-4, "{i:?}");
        assert!((i.peak.unwrap() - 2.6878247).abs() < 1e-6, "{i:?}");
        assert!((i.peak_time.unwrap() - 8.0839).abs() < 2e-2, "{i:?}");
        assert!((i.rise_time.unwrap() - 3.8456).abs() < 1e-2);
        assert!((i.overshoot_pct.unwrap() - 7.4915).abs() < 0.05);
    }

    #[test]
    fn unstable_and_integrating_models_have_no_metrics() {
        // python-control #564 returned numbers for 1/(s(s+1)); here they do not exist.
        let i =
            stepinfo(&tf(&[1.0], &[1.0, 1.0, 0.0]).unwrap(), &StepInfoOptions::default()).unwrap();
        assert_eq!(i, StepInfo { warnings: i.warnings.clone(), ..StepInfo::default() });
        assert_eq!(i.warnings, vec![Warning::NoMetricsMarginal]);
        let i = stepinfo(&tf(&[1.0], &[1.0, -1.0]).unwrap(), &StepInfoOptions::default()).unwrap();
        assert_eq!(i.settling_time, None);
    }

    #[test]
    fn offset_data_is_measured_from_its_initial_value() {
        // A 2 → 9 step of a first-order lag sampled from y = 2 + 7(1 − e^{−t/τ}).
        let tau = 0.1;
        let t: Vec<f64> = (0..=2000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 + 7.0 * (1.0 - (-t / tau).exp())).collect();
        let i =
            stepinfo_data(&t, &y, &StepInfoOptions { y_final: Some(9.0), ..Default::default() })
                .unwrap();
        assert!((i.rise_time.unwrap() - tau * 9f64.ln()).abs() < 1e-5, "{i:?}");
        assert!((i.settling_time.unwrap() - tau * 50f64.ln()).abs() < 1e-5);
        assert_eq!(i.overshoot_pct, Some(0.0));
    }

    #[test]
    fn never_settling_data_says_so() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
        let i =
            stepinfo_data(&t, &y, &StepInfoOptions { y_final: Some(0.5), ..Default::default() })
                .unwrap();
        assert_eq!(i.settling_time, None);
    }
}
