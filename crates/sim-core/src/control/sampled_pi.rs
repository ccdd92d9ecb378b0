//! PI design on the exact sampled-data loop of the bench: the plant `K/(τs + 1)` under the
//! firmware's discrete PI (forward-Euler integral, output limit with conditional integration),
//! its input held over each sample (ZOH), the speed read through the measurement filter
//! `1/(T_f s + 1)`. A continuous design misses what the samples, the filter and the limit do;
//! here the step response is computed sample by sample in closed form, so the overshoot the
//! student will see on the recorded (filtered) speed is what the design targets.
//!
//! [`iso_overshoot`] gives, for each Kp of a grid, the Ki whose step overshoots by the target
//! (the family a figure draws as a curve in the (Kp, Ki) plane), and [`design_sampled_pi`]
//! picks the point of that curve that settles fastest.

use super::{Pid, PidConfig};
use crate::error::{Result, SimError};

/// The loop around which the PI is designed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledPlant {
    /// Plant gain, rad/s per V.
    pub k: f64,
    /// Plant time constant, s.
    pub tau_s: f64,
    /// Measurement filter time constant, s (0: none).
    pub filter_s: f64,
    /// Sample time, s.
    pub ts: f64,
    /// Output limit, V (symmetric; `f64::INFINITY` for none).
    pub u_max: f64,
}

impl SampledPlant {
    fn check(&self) -> Result<()> {
        for (what, v) in [
            ("the plant gain", self.k),
            ("the time constant", self.tau_s),
            ("the sample time", self.ts),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimError::InvalidArgument(format!(
                    "{what} must be a positive number, not {}",
                    crate::fmt::num(v)
                )));
            }
        }
        if !(self.filter_s.is_finite() && self.filter_s >= 0.0) {
            return Err(SimError::InvalidArgument(
                "the filter time constant must be 0 or positive".into(),
            ));
        }
        if self.u_max.is_nan() || self.u_max <= 0.0 {
            return Err(SimError::InvalidArgument("the output limit must be positive".into()));
        }
        Ok(())
    }
}

/// The measured (filtered) speed at each sample of a step of the reference to `r` from rest,
/// for `n` samples: exact for the held input (two first-order lags in series, in closed form).
///
/// # Errors
/// A plant that is not physical (non-positive K, τ or Ts, a negative filter), and gains the
/// PID refuses.
pub fn sampled_step(plant: &SampledPlant, kp: f64, ki: f64, r: f64, n: usize) -> Result<Vec<f64>> {
    plant.check()?;
    let mut pid = Pid::new(PidConfig {
        kp,
        ki,
        ts: plant.ts,
        u_min: -plant.u_max,
        u_max: plant.u_max,
        ..PidConfig::default()
    })?;
    let (t, tau, tf) = (plant.ts, plant.tau_s, plant.filter_s);
    let a1 = (-t / tau).exp();
    let a2 = if tf > 0.0 { (-t / tf).exp() } else { 0.0 };
    // How much of the speed's initial distance to its target reaches the filter over a step.
    let c = if tf == 0.0 {
        0.0
    } else if (tau - tf).abs() <= 1e-12 * tau {
        (t / tau) * a1
    } else {
        tau * (a1 - a2) / (tau - tf)
    };
    let (mut w, mut y) = (0.0_f64, 0.0_f64);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let meas = if tf > 0.0 { y } else { w };
        out.push(meas);
        let u = pid.update(r, meas);
        let target = plant.k * u;
        if tf > 0.0 {
            y = a2 * y + (1.0 - a2) * target + (w - target) * c;
        }
        w = target + (w - target) * a1;
    }
    Ok(out)
}

/// Overshoot in percent of the measured step, and the 2 % settling time (s), over a horizon
/// of `n` samples (`None`: it does not settle inside it).
fn metrics(y: &[f64], r: f64, ts: f64) -> (f64, Option<f64>) {
    let peak = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let over = ((peak - r) / r * 100.0).max(0.0);
    let band = 0.02 * r.abs();
    let last_out = y.iter().rposition(|v| (v - r).abs() > band);
    let settle = match last_out {
        None => Some(0.0),
        Some(k) if k + 1 < y.len() => Some((k + 1) as f64 * ts),
        Some(_) => None,
    };
    (over, settle)
}

/// The overshoot (%) of the measured step with gains (kp, ki), to the reference `r`.
///
/// # Errors
/// As [`sampled_step`].
pub fn sampled_overshoot(plant: &SampledPlant, kp: f64, ki: f64, r: f64) -> Result<f64> {
    let n = horizon(plant);
    Ok(metrics(&sampled_step(plant, kp, ki, r, n)?, r, plant.ts).0)
}

fn horizon(plant: &SampledPlant) -> usize {
    ((40.0 * (plant.tau_s + plant.filter_s) / plant.ts).ceil() as usize).clamp(200, 200_000)
}

/// A point of the iso-overshoot family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsoPoint {
    /// Proportional gain.
    pub kp: f64,
    /// The integral gain that gives the target overshoot with `kp` (`None`: no Ki up to
    /// `ki_max` reaches it, or every Ki overshoots more).
    pub ki: Option<f64>,
    /// The 2 % settling time there, s.
    pub settling_s: Option<f64>,
}

/// For each Kp of `kp_grid`, the Ki in (0, `ki_max`] at which the measured step to `r`
/// overshoots by `target_pct` (bisection: the overshoot grows with Ki on this loop).
///
/// # Errors
/// A target that is not a positive percentage, a non-positive `ki_max`, and what
/// [`sampled_step`] refuses.
pub fn iso_overshoot(
    plant: &SampledPlant,
    target_pct: f64,
    r: f64,
    kp_grid: &[f64],
    ki_max: f64,
) -> Result<Vec<IsoPoint>> {
    plant.check()?;
    if !(target_pct.is_finite() && target_pct > 0.0) {
        return Err(SimError::InvalidArgument(
            "the overshoot target must be a positive percentage".into(),
        ));
    }
    if !(ki_max.is_finite() && ki_max > 0.0 && r.is_finite() && r != 0.0) {
        return Err(SimError::InvalidArgument(
            "Ki's upper bound and the reference must be non-zero numbers".into(),
        ));
    }
    let n = horizon(plant);
    let over = |kp: f64, ki: f64| -> Result<(f64, Option<f64>)> {
        Ok(metrics(&sampled_step(plant, kp, ki, r, n)?, r, plant.ts))
    };
    let mut out = Vec::with_capacity(kp_grid.len());
    for &kp in kp_grid {
        let (lo_over, _) = over(kp, ki_max * 1e-9)?;
        let (hi_over, _) = over(kp, ki_max)?;
        if lo_over > target_pct || hi_over < target_pct {
            out.push(IsoPoint { kp, ki: None, settling_s: None });
            continue;
        }
        let (mut lo, mut hi) = (ki_max * 1e-9, ki_max);
        for _ in 0..60 {
            let mid = (lo * hi).sqrt();
            if over(kp, mid)?.0 < target_pct {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi / lo - 1.0 < 1e-9 {
                break;
            }
        }
        let ki = 0.5 * (lo + hi);
        out.push(IsoPoint { kp, ki: Some(ki), settling_s: over(kp, ki)?.1 });
    }
    Ok(out)
}

/// The point of the iso-overshoot family over `kp_grid` that settles fastest.
///
/// # Errors
/// As [`iso_overshoot`], and no point of the grid that reaches the target and settles.
pub fn design_sampled_pi(
    plant: &SampledPlant,
    target_pct: f64,
    r: f64,
    kp_grid: &[f64],
    ki_max: f64,
) -> Result<IsoPoint> {
    iso_overshoot(plant, target_pct, r, kp_grid, ki_max)?
        .into_iter()
        .filter(|p| p.ki.is_some() && p.settling_s.is_some())
        .min_by(|a, b| a.settling_s.unwrap_or(f64::INFINITY).total_cmp(&b.settling_s.unwrap_or(f64::INFINITY)))
        .ok_or_else(|| SimError::InvalidArgument("no gains on this grid reach that overshoot and settle: widen the Kp grid or raise Ki's bound".into()))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::nonlinear::sampled_loop;
    use crate::ode::Dopri5Options;

    fn bench() -> SampledPlant {
        SampledPlant { k: 2.42, tau_s: 0.0705, filter_s: 0.05, ts: 0.005, u_max: 12.0 }
    }

    #[test]
    fn the_closed_form_step_is_the_integrated_loop() {
        // The same loop integrated by the ODE solver with the plant and the filter as states.
        let p = bench();
        let y = sampled_step(&p, 0.5, 12.0, 15.0, 400).unwrap();
        let mut pid = Pid::new(PidConfig {
            kp: 0.5,
            ki: 12.0,
            ts: 0.005,
            u_min: -12.0,
            u_max: 12.0,
            ..PidConfig::default()
        })
        .unwrap();
        let opts = Dopri5Options { rtol: 1e-12, atol: 1e-14, ..Dopri5Options::default() };
        let run = sampled_loop(
            |_t, x, u, dx| {
                dx[0] = (2.42 * u - x[0]) / 0.0705;
                dx[1] = (x[0] - x[1]) / 0.05;
            },
            &[0.0, 0.0],
            0.005,
            400,
            |_k, _t, x| pid.update(15.0, x[1]),
            opts,
        )
        .unwrap();
        for (k, s) in run.iter().enumerate() {
            assert!((s.x[1] - y[k]).abs() < 1e-9, "k = {k}: {} vs {}", s.x[1], y[k]);
        }
    }

    #[test]
    fn the_iso_overshoot_family_hits_its_target_and_the_design_is_on_it() {
        let p = bench();
        let grid: Vec<f64> = (1..=12).map(|k| 0.1 * k as f64).collect();
        let family = iso_overshoot(&p, 10.0, 15.0, &grid, 200.0).unwrap();
        let found: Vec<&IsoPoint> = family.iter().filter(|q| q.ki.is_some()).collect();
        assert!(found.len() >= 6, "{family:?}");
        for q in &found {
            let os = sampled_overshoot(&p, q.kp, q.ki.unwrap(), 15.0).unwrap();
            assert!((os - 10.0).abs() < 1e-3, "Kp {}: {os} %", q.kp);
        }
        let best = design_sampled_pi(&p, 10.0, 15.0, &grid, 200.0).unwrap();
        assert!(
            found.iter().all(|q| q.settling_s.unwrap_or(f64::INFINITY) >= best.settling_s.unwrap())
        );
        // The measurement filter matters: without it the same Kp needs another Ki for the
        // same overshoot (the reason to design on the loop as the bench has it).
        let bare = SampledPlant { filter_s: 0.0, ..p };
        let with = iso_overshoot(&p, 10.0, 15.0, &[0.5], 200.0).unwrap()[0].ki.unwrap();
        let without = iso_overshoot(&bare, 10.0, 15.0, &[0.5], 200.0).unwrap()[0].ki.unwrap();
        assert!((with / without - 1.0).abs() > 0.05, "{with} vs {without}");
        assert!(iso_overshoot(&p, -1.0, 15.0, &grid, 200.0).is_err());
    }
}
