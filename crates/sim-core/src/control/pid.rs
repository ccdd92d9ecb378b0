//! The discrete PID of `docs/pid.md`, and the continuous `pid` transfer function.
//!
//! The difference equations, in the order they run at each sample `k` (the firmware runs the
//! very same ones; shared vectors in `tests/vectors/` keep the two in step):
//!
//! ```text
//! e = r − y                                  (e_prev = e on the first update: no derivative kick)
//! p = kp·e
//! d = (tf·d + kd·(e − e_prev)) / (tf + ts)   (backward Euler of kd·s/(tf·s + 1))
//! v = p + i + d                              (unsaturated)
//! u = clamp(v, u_min, u_max)
//! i ← i                 if (v > u_max and ki·e > 0) or (v < u_min and ki·e < 0)   (anti-windup)
//! i ← i + ki·ts·e       otherwise
//! i ← clamp(i, u_min, u_max);  e_prev = e
//! ```

use crate::error::{Result, SimError};
use crate::lti::{Domain, TransferFunction};

/// Gains, filter, sample time and limits of a [`Pid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidConfig {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain (1/s).
    pub ki: f64,
    /// Derivative gain (s).
    pub kd: f64,
    /// Derivative filter time constant, s (0 for a pure difference).
    pub tf: f64,
    /// Sample time, s.
    pub ts: f64,
    /// Lower output limit (may be −∞).
    pub u_min: f64,
    /// Upper output limit (may be +∞).
    pub u_max: f64,
}

impl Default for PidConfig {
    fn default() -> Self {
        PidConfig {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            tf: 0.0,
            ts: 0.005,
            u_min: f64::NEG_INFINITY,
            u_max: f64::INFINITY,
        }
    }
}

/// A discrete PID controller with derivative filter, output limits and anti-windup.
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    cfg: PidConfig,
    i: f64,
    d: f64,
    e_prev: Option<f64>,
}

impl Pid {
    /// Checks the configuration and builds a controller at rest.
    pub fn new(cfg: PidConfig) -> Result<Self> {
        check(&cfg)?;
        Ok(Pid { cfg, i: 0.0, d: 0.0, e_prev: None })
    }

    /// New gains, filter, sample time or limits while running, the way the firmware's
    /// `Pid::set_gains` takes them: the integral contribution `i`, the filtered derivative `d`
    /// and the previous error are kept, so a change of `ki` moves the output only through the
    /// integration that follows, and a change of `kp` only by `Δkp·e`. (The integral is stored
    /// as its contribution to the output, not as ∫e, which is what makes that so.) An integral
    /// outside new, narrower limits is clamped by the next update, as in the firmware. A refused
    /// configuration changes nothing.
    pub fn retune(&mut self, cfg: PidConfig) -> Result<()> {
        check(&cfg)?;
        self.cfg = cfg;
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> &PidConfig {
        &self.cfg
    }

    /// Back to rest: integral and derivative states cleared.
    pub fn reset(&mut self) {
        self.i = 0.0;
        self.d = 0.0;
        self.e_prev = None;
    }

    /// The integral contribution (for plots of the controller's internals).
    pub fn integral(&self) -> f64 {
        self.i
    }

    /// One sample: reference `r`, measurement `y`; returns the saturated output.
    pub fn update(&mut self, r: f64, y: f64) -> f64 {
        let c = &self.cfg;
        let e = r - y;
        let e_prev = self.e_prev.unwrap_or(e);
        let p = c.kp * e;
        self.d = (c.tf * self.d + c.kd * (e - e_prev)) / (c.tf + c.ts);
        let v = p + self.i + self.d;
        let u = v.max(c.u_min).min(c.u_max);
        let hold = (v > c.u_max && c.ki * e > 0.0) || (v < c.u_min && c.ki * e < 0.0);
        let i_next = if hold { self.i } else { self.i + c.ki * c.ts * e };
        self.i = i_next.max(c.u_min).min(c.u_max);
        self.e_prev = Some(e);
        u
    }
}

/// The checks of [`Pid::new`] and [`Pid::retune`].
fn check(cfg: &PidConfig) -> Result<()> {
    for (name, v) in
        [("kp", cfg.kp), ("ki", cfg.ki), ("kd", cfg.kd), ("tf", cfg.tf), ("ts", cfg.ts)]
    {
        crate::error::finite(name, v)?;
    }
    if cfg.ts <= 0.0 {
        return Err(SimError::InvalidArgument(format!(
            "the PID sample time must be positive, not {} s",
            crate::fmt::num(cfg.ts)
        )));
    }
    if cfg.tf < 0.0 {
        return Err(SimError::InvalidArgument(format!(
            "the derivative filter time constant cannot be negative ({} s); use 0 for no filter",
            crate::fmt::num(cfg.tf)
        )));
    }
    if cfg.u_min.is_nan() || cfg.u_max.is_nan() || cfg.u_min >= cfg.u_max {
        return Err(SimError::InvalidArgument(format!(
            "the output limits need u_min < u_max, not {} and {}",
            crate::fmt::num(cfg.u_min),
            crate::fmt::num(cfg.u_max)
        )));
    }
    Ok(())
}

/// The continuous parallel PID `kp + ki/s + kd·s/(tf·s + 1)`.
///
/// With `kd ≠ 0` and `tf = 0` the result is improper (a pure differentiator): it can be
/// analysed and combined, but responses of loops containing it need `tf > 0`.
///
/// ```
/// use sim_core::control::pid;
/// let c = pid(2.0, 3.0, 0.0, 0.0).unwrap(); // (2s + 3)/s
/// assert_eq!(c.num(), &[2.0, 3.0]);
/// assert_eq!(c.den(), &[1.0, 0.0]);
/// ```
pub fn pid(kp: f64, ki: f64, kd: f64, tf: f64) -> Result<TransferFunction> {
    for (name, v) in [("Kp", kp), ("Ki", ki), ("Kd", kd), ("Tf", tf)] {
        crate::error::finite(name, v)?;
    }
    if tf < 0.0 {
        return Err(SimError::InvalidArgument(format!(
            "the derivative filter time constant Tf cannot be negative ({}); use 0 for none",
            crate::fmt::num(tf)
        )));
    }
    let dom = Domain::Continuous;
    let mut c = TransferFunction::gain(kp, dom)?;
    if ki != 0.0 {
        c = c.add(&TransferFunction::new(vec![ki], vec![1.0, 0.0], dom)?)?;
    }
    if kd != 0.0 {
        c = c.add(&TransferFunction::new(vec![kd, 0.0], vec![tf, 1.0], dom)?)?;
    }
    Ok(c)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn proportional_only_is_a_gain() {
        let mut c = Pid::new(PidConfig { kp: 2.0, ..Default::default() }).unwrap();
        assert_eq!(c.update(1.0, 0.25), 1.5);
    }

    #[test]
    fn integral_accumulates_one_sample_late() {
        // ki = 10, ts = 0.1, e = 1: u = 0, 1, 2, … (forward Euler).
        let mut c = Pid::new(PidConfig { ki: 10.0, ts: 0.1, ..Default::default() }).unwrap();
        let u: Vec<f64> = (0..4).map(|_| c.update(1.0, 0.0)).collect();
        for (k, v) in u.iter().enumerate() {
            assert!((v - k as f64).abs() < 1e-12);
        }
    }

    #[test]
    fn anti_windup_stops_integrating_into_the_limit() {
        let mut c = Pid::new(PidConfig {
            kp: 1.0,
            ki: 100.0,
            ts: 0.01,
            u_min: -1.0,
            u_max: 1.0,
            ..Default::default()
        })
        .unwrap();
        for _ in 0..1000 {
            assert!(c.update(5.0, 0.0) <= 1.0);
        }
        // The integral stopped at the limit, so the output recovers at once when e reverses.
        assert!(c.integral() <= 1.0);
        assert!(c.update(-5.0, 0.0) < 0.0);
    }

    #[test]
    fn bad_configuration_is_refused() {
        assert!(Pid::new(PidConfig { ts: 0.0, ..Default::default() }).is_err());
        assert!(Pid::new(PidConfig { kp: f64::NAN, ..Default::default() }).is_err());
        assert!(Pid::new(PidConfig { u_min: 1.0, u_max: -1.0, ..Default::default() }).is_err());
    }
}
