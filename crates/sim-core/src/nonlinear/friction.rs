//! Friction with correct stick–slip: Coulomb, static (breakaway), viscous and Stribeck terms on
//! a body `m·v̇ = F(t, x, v) − friction`, `ẋ = v`, integrated by [`Dopri5`] with events.
//!
//! The body is in one of three modes, and only the events change it, so a stuck body stays
//! stuck while the applied force is below the breakaway force and never chatters around
//! `v = 0` (a smooth `sign(v)` or a tiny step does):
//! - **sliding forwards** (`v > 0`) or **backwards**: the friction opposes the motion with
//!   `F_c + (F_s − F_c)·e^(−(v/v_s)²) + b·v` (Stribeck with speed `v_s`; without it, `F_c`);
//!   the event is `v` reaching 0;
//! - **stuck** (`v = 0`, `x` held): friction balances the applied force; the event is |F|
//!   reaching `F_s`.
//!
//! At `v = 0` while sliding, the body sticks if |F(t, x, 0)| ≤ F_s and slides on in the
//! direction of F otherwise.

use super::super::ode::{Crossing, Dopri5, Dopri5Options, Events, Integrator, OdeError, Reached};

/// The friction of a body, in the units of its force (N or N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// Coulomb (kinetic) friction while sliding.
    pub coulomb: f64,
    /// The breakaway force of a stuck body (at least `coulomb`).
    pub stiction: f64,
    /// Viscous friction per unit speed.
    pub viscous: f64,
    /// Stribeck speed: how fast the friction falls from `stiction` to `coulomb` as the body
    /// speeds up (`None`: at once).
    pub stribeck_speed: Option<f64>,
}

impl Friction {
    /// The friction's magnitude while sliding at speed `v` (without the viscous part's sign).
    pub(crate) fn sliding_force(&self, v: f64) -> f64 {
        let extra = match self.stribeck_speed {
            Some(vs) => (self.stiction - self.coulomb) * (-(v / vs).powi(2)).exp(),
            None => 0.0,
        };
        self.coulomb + extra
    }

    /// The friction opposing a body sliding at speed `v` (signed: positive for `v > 0`), the
    /// Coulomb, Stribeck and viscous parts together; 0 at `v = 0`, where a stuck body's friction
    /// is whatever balances the applied force, up to the breakaway value [`Self::stiction`].
    pub fn force(&self, v: f64) -> f64 {
        if v == 0.0 || !v.is_finite() {
            return 0.0;
        }
        v.signum() * self.sliding_force(v.abs()) + self.viscous * v
    }

    /// Whether the parameters describe a friction (non-negative, finite, breakaway at least
    /// the Coulomb value, a positive Stribeck speed), with the reason in words when not.
    ///
    /// # Errors
    /// The first parameter that is wrong.
    pub fn validate(&self) -> Result<(), String> {
        self.check().map_err(|e| e.to_string())
    }

    fn check(&self) -> Result<(), OdeError> {
        for (what, v) in [
            ("the Coulomb friction", self.coulomb),
            ("the breakaway friction", self.stiction),
            ("the viscous friction", self.viscous),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(OdeError::BadArgument {
                    what,
                    value: crate::fmt::num(v),
                    positive: false,
                });
            }
        }
        if self.stiction < self.coulomb {
            return Err(OdeError::BadArgument {
                what: "the breakaway friction (it must be at least the Coulomb friction)",
                value: crate::fmt::num(self.stiction),
                positive: false,
            });
        }
        if let Some(vs) = self.stribeck_speed
            && !(vs.is_finite() && vs > 0.0)
        {
            return Err(OdeError::BadArgument {
                what: "the Stribeck speed",
                value: crate::fmt::num(vs),
                positive: true,
            });
        }
        Ok(())
    }
}

/// The mode of a body with friction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// Sliding with positive speed.
    Forwards,
    /// Sliding with negative speed.
    Backwards,
    /// At rest, held by static friction.
    Stuck,
}

/// A run of a body with friction.
#[derive(Debug, Clone, PartialEq)]
pub struct StickSlip {
    /// The output times, s.
    pub t: Vec<f64>,
    /// Position at each time.
    pub x: Vec<f64>,
    /// Speed at each time.
    pub v: Vec<f64>,
    /// The mode at each time.
    pub motion: Vec<Motion>,
    /// Every change of mode: when, and into which mode.
    pub changes: Vec<(f64, Motion)>,
}

struct ModeEvents<'a> {
    motion: Motion,
    force: &'a dyn Fn(f64, f64, f64) -> f64,
    stiction: f64,
}

impl Events for ModeEvents<'_> {
    fn count(&self) -> usize {
        1
    }
    fn eval(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        let (p, v) = (x.first().copied().unwrap_or(0.0), x.get(1).copied().unwrap_or(0.0));
        if let Some(g0) = g.first_mut() {
            *g0 = match self.motion {
                Motion::Forwards | Motion::Backwards => v,
                Motion::Stuck => (self.force)(t, p, 0.0).abs() - self.stiction,
            };
        }
    }
    fn crossing(&self, _i: usize) -> Crossing {
        match self.motion {
            Motion::Forwards => Crossing::Falling,
            Motion::Backwards => Crossing::Rising,
            Motion::Stuck => Crossing::Rising,
        }
    }
}

/// Simulates `m·v̇ = force(t, x, v) − friction`, `ẋ = v` from `(x0, v0)` at `t_out[0]`, with
/// the outputs at the times of `t_out` (increasing).
///
/// # Errors
/// A non-positive mass, friction values that are negative or not finite, a breakaway below the
/// Coulomb friction, and what the integrator refuses.
pub fn stick_slip(
    mass: f64,
    friction: Friction,
    force: impl Fn(f64, f64, f64) -> f64,
    (x0, v0): (f64, f64),
    t_out: &[f64],
    opts: Dopri5Options,
) -> Result<StickSlip, OdeError> {
    if !(mass.is_finite() && mass > 0.0) {
        return Err(OdeError::BadArgument {
            what: "the mass",
            value: crate::fmt::num(mass),
            positive: true,
        });
    }
    friction.check()?;
    let (Some(&t0), Some(&t_end)) = (t_out.first(), t_out.last()) else {
        return Err(OdeError::BadArgument {
            what: "the list of output times",
            value: "empty".into(),
            positive: false,
        });
    };
    let choose = |f: f64, v: f64| {
        if v > 0.0 {
            Motion::Forwards
        } else if v < 0.0 {
            Motion::Backwards
        } else if f.abs() > friction.stiction {
            if f > 0.0 { Motion::Forwards } else { Motion::Backwards }
        } else {
            Motion::Stuck
        }
    };
    let mut motion = choose(force(t0, x0, v0), v0);
    let mut it = Dopri5::new(t0, &[x0, if motion == Motion::Stuck { 0.0 } else { v0 }], opts)?;
    let mut run = StickSlip {
        t: Vec::new(),
        x: Vec::new(),
        v: Vec::new(),
        motion: Vec::new(),
        changes: Vec::new(),
    };
    let record = |run: &mut StickSlip, t: f64, s: &[f64], m: Motion| {
        run.t.push(t);
        run.x.push(s.first().copied().unwrap_or(0.0));
        run.v.push(s.get(1).copied().unwrap_or(0.0));
        run.motion.push(m);
    };
    record(&mut run, t0, it.x(), motion);
    let rest = t_out.get(1..).unwrap_or(&[]);
    // Each mode change is an event; a body cannot change mode more often than the integrator
    // can step, but a bound keeps a pathological force from looping.
    for _ in 0..1_000_000 {
        let m = motion;
        let mut f = |t: f64, s: &[f64], ds: &mut [f64]| {
            let (p, v) = (s.first().copied().unwrap_or(0.0), s.get(1).copied().unwrap_or(0.0));
            let (dx, dv) = match m {
                Motion::Stuck => (0.0, 0.0),
                Motion::Forwards => {
                    (v, (force(t, p, v) - friction.sliding_force(v) - friction.viscous * v) / mass)
                }
                Motion::Backwards => {
                    (v, (force(t, p, v) + friction.sliding_force(v) - friction.viscous * v) / mass)
                }
            };
            if let [a, b, ..] = ds {
                *a = dx;
                *b = dv;
            }
        };
        let mut outs: Vec<(f64, [f64; 2])> = Vec::new();
        let mut ev = ModeEvents { motion: m, force: &force, stiction: friction.stiction };
        let reached = it.advance_to(&mut f, t_end, &mut ev, rest, &mut |t, s| {
            outs.push((t, [s.first().copied().unwrap_or(0.0), s.get(1).copied().unwrap_or(0.0)]));
        })?;
        for (t, s) in outs {
            record(&mut run, t, &s, m);
        }
        match reached {
            Reached::Time => return Ok(run),
            Reached::Event { t, .. } => {
                let p = it.x().first().copied().unwrap_or(0.0);
                let next = match m {
                    Motion::Forwards | Motion::Backwards => choose(force(t, p, 0.0), 0.0),
                    Motion::Stuck => {
                        if force(t, p, 0.0) > 0.0 {
                            Motion::Forwards
                        } else {
                            Motion::Backwards
                        }
                    }
                };
                it.restart(&[p, 0.0])?;
                motion = next;
                run.changes.push((t, next));
            }
        }
    }
    Err(OdeError::TooManySteps { t: it.t(), max_steps: 1_000_000 })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;

    fn opts() -> Dopri5Options {
        Dopri5Options { rtol: 1e-11, atol: 1e-13, ..Dopri5Options::default() }
    }

    #[test]
    fn a_coulomb_damped_oscillator_loses_4f_over_k_per_cycle_and_stops_in_the_band() {
        // Analytic: m ẍ + k x + F sign(ẋ) = 0 swings between turning points whose magnitude
        // falls by 2F/k every half period π√(m/k), and stops at the first turning point with
        // |x| ≤ F/k (the spring cannot overcome the static friction there). From 1.01 with
        // F/k = 0.02: turning points 1.01 − 0.04 n, stuck after n = 25 at −0.01.
        let (m, k, f) = (1.0, 100.0, 2.0);
        let fr = Friction { coulomb: f, stiction: f, viscous: 0.0, stribeck_speed: None };
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
        let run = stick_slip(m, fr, |_, x, _| -k * x, (1.01, 0.0), &t, opts()).unwrap();
        let half = std::f64::consts::PI * (m / k).sqrt();
        assert_eq!(run.changes.len(), 25, "{:?}", run.changes);
        for (n, &(tc, motion)) in run.changes.iter().enumerate() {
            assert!((tc - (n + 1) as f64 * half).abs() < 1e-9, "turn {n} at {tc}");
            let want = if n == 24 {
                Motion::Stuck
            } else if n % 2 == 0 {
                Motion::Forwards
            } else {
                Motion::Backwards
            };
            assert_eq!(motion, want, "turn {n}");
        }
        // The turning points, read where each half cycle ends.
        for n in 1..=25 {
            let tn = n as f64 * half;
            let i = t.iter().position(|&x| x >= tn).unwrap();
            let sign = if n % 2 == 1 { -1.0 } else { 1.0 };
            let want = sign * (1.01 - 0.04 * n as f64);
            // Between the sample and the turn the body moves by at most ½·a·Δt².
            assert!((run.x[i] - want).abs() < 0.5 * k * 1.1 * 0.01 * 0.01 + 1e-9, "n = {n}");
        }
        // Stuck from then on, exactly where it stopped: no chatter, no creep.
        let stop = t.iter().position(|&x| x > 25.0 * half).unwrap();
        assert!(run.x[stop..].iter().all(|&x| (x + 0.01).abs() < 1e-9));
        assert!(run.v[stop..].iter().all(|&v| v == 0.0));
        assert!(run.motion[stop..].iter().all(|&m| m == Motion::Stuck));
    }

    #[test]
    fn a_stuck_body_breaks_loose_exactly_at_the_breakaway_force() {
        // A force ramp 0.5·t N against 1 N of static and 0.8 N of Coulomb friction, 2 kg:
        // stuck until t = 2 s, then v = ∫(0.5 τ − 0.8)/2 dτ from 2 s (the friction drops to
        // Coulomb at once): v(t) = (0.25 (t² − 4) − 0.8 (t − 2))/2.
        let fr = Friction { coulomb: 0.8, stiction: 1.0, viscous: 0.0, stribeck_speed: None };
        let t: Vec<f64> = (0..=400).map(|i| i as f64 * 0.01).collect();
        let run = stick_slip(2.0, fr, |t, _, _| 0.5 * t, (0.0, 0.0), &t, opts()).unwrap();
        assert_eq!(run.changes.len(), 1);
        assert!((run.changes[0].0 - 2.0).abs() < 1e-12 && run.changes[0].1 == Motion::Forwards);
        for (i, &ti) in t.iter().enumerate() {
            let want =
                if ti <= 2.0 { 0.0 } else { (0.25 * (ti * ti - 4.0) - 0.8 * (ti - 2.0)) / 2.0 };
            assert!((run.v[i] - want).abs() < 1e-9, "t = {ti}: {} vs {want}", run.v[i]);
        }
    }

    #[test]
    fn below_the_breakaway_a_body_never_moves_and_stribeck_friction_falls_with_speed() {
        let fr = Friction { coulomb: 0.3, stiction: 0.5, viscous: 0.01, stribeck_speed: Some(0.1) };
        let t: Vec<f64> = (0..=100).map(|i| i as f64 * 0.05).collect();
        // A force that oscillates below 0.5 N: nothing happens.
        let run = stick_slip(1.0, fr, |t, _, _| 0.49 * t.sin(), (0.0, 0.0), &t, opts()).unwrap();
        assert!(run.changes.is_empty() && run.x.iter().all(|&x| x == 0.0));
        assert!(
            (fr.sliding_force(0.0) - 0.5).abs() < 1e-15
                && (fr.sliding_force(1.0) - 0.3).abs() < 1e-12
        );
        // Refused settings.
        let bad = Friction { stiction: 0.2, ..fr };
        assert!(stick_slip(1.0, bad, |_, _, _| 0.0, (0.0, 0.0), &t, opts()).is_err());
        assert!(stick_slip(0.0, fr, |_, _, _| 0.0, (0.0, 0.0), &t, opts()).is_err());
    }
}
