//! Reference signals `r(t)` of `docs/protocol.md` section 5.2, and the device's checks of
//! section 6 on them.

use core::f64::consts::{PI, TAU as TWO_PI};

use loopbook_protocol::{NackReason, Signal, codes};

/// The generator of the current mode: `r` at tick `k` after the mode was accepted is
/// `r(k·Ts)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Generator {
    signal: Signal,
    ts_s: f64,
    tick: u64,
}

impl Generator {
    /// A generator that starts at `t = 0` on its next [`Generator::sample`].
    pub fn new(signal: Signal, ts_s: f64) -> Self {
        Self { signal, ts_s, tick: 0 }
    }

    /// The signal.
    pub const fn signal(&self) -> &Signal {
        &self.signal
    }

    /// `r(t)` for this tick, then moves on by one sample period.
    pub fn sample(&mut self) -> f64 {
        let t = self.tick as f64 * self.ts_s;
        self.tick = self.tick.saturating_add(1);
        value(&self.signal, t)
    }
}

/// `r(t)` of a signal (the table of section 5.2).
pub fn value(signal: &Signal, t: f64) -> f64 {
    match *signal {
        Signal::Constant { level } => f64::from(level),
        Signal::Step { initial, final_value, t_step_s } => {
            if t < f64::from(t_step_s) {
                f64::from(initial)
            } else {
                f64::from(final_value)
            }
        }
        Signal::Sine { amplitude, w_rad_s, offset } => {
            f64::from(offset) + f64::from(amplitude) * (f64::from(w_rad_s) * t).sin()
        }
        Signal::Square { amplitude, period_s, width_s, delay_s } => {
            let (period, width, delay) =
                (f64::from(period_s), f64::from(width_s), f64::from(delay_s));
            // Compare in µs-rounded time so that a pulse of exactly `width` seconds covers
            // exactly width/Ts ticks, as on the device.
            if t + 1e-9 >= delay && period > 0.0 && ((t - delay + 1e-9) % period) < width - 1e-9 {
                f64::from(amplitude)
            } else {
                0.0
            }
        }
        Signal::Chirp { amplitude, f0_hz, f1_hz, duration_s } => {
            let (f0, f1, d) = (f64::from(f0_hz), f64::from(f1_hz), f64::from(duration_s));
            if t < d && d > 0.0 {
                f64::from(amplitude) * (TWO_PI * (f0 * t + (f1 - f0) * t * t / (2.0 * d))).sin()
            } else {
                0.0
            }
        }
    }
}

/// The checks of section 6, steps 1–3, for a signal in a loop whose reference bound is `bound`
/// at loop rate `rate_hz`. `Err((reason, field))` names the first failure; `p0` is field 2.
pub fn check(signal: &Signal, bound: f32, rate_hz: u16) -> Result<(), (NackReason, u8)> {
    let p = signal.params();
    let field = |i: usize| codes::set_mode_field::P0 + u8::try_from(i).unwrap_or(0);
    // Step 1: every parameter that is used is finite.
    for (i, v) in p.iter().enumerate().take(signal.param_count()) {
        if !v.is_finite() {
            return Err((NackReason::NotFinite, field(i)));
        }
    }
    let out = |i: usize| Err((NackReason::OutOfRange, field(i)));
    // Step 2: the ranges of section 5.2.
    match *signal {
        Signal::Constant { .. } => {}
        Signal::Step { t_step_s, .. } => {
            if t_step_s < 0.0 {
                return out(2);
            }
        }
        Signal::Sine { w_rad_s, .. } => {
            if w_rad_s < 0.0 {
                return out(1);
            }
        }
        Signal::Square { period_s, width_s, delay_s, .. } => {
            if !(period_s > 0.0) {
                return out(1);
            }
            if width_s < 0.0 || width_s > period_s {
                return out(2);
            }
            if delay_s < 0.0 {
                return out(3);
            }
        }
        Signal::Chirp { f0_hz, f1_hz, duration_s, .. } => {
            if f0_hz < 0.0 {
                return out(1);
            }
            if f1_hz < 0.0 {
                return out(2);
            }
            if !(duration_s > 0.0) {
                return out(3);
            }
        }
    }
    // Step 3: the peak against the loop's bound (blaming the parameter that makes it too
    // large), then the Nyquist frequency.
    if !(signal.peak() <= bound) {
        let blame = match *signal {
            Signal::Step { initial, final_value, .. } if final_value.abs() > initial.abs() => 1,
            Signal::Sine { offset, .. } if offset.abs() > bound => 2,
            _ => 0,
        };
        return out(blame);
    }
    let rate = f64::from(rate_hz);
    match *signal {
        Signal::Sine { w_rad_s, .. } if !(f64::from(w_rad_s) < PI * rate) => out(1),
        Signal::Chirp { f0_hz, .. } if !(f64::from(f0_hz) < 0.5 * rate) => out(1),
        Signal::Chirp { f1_hz, .. } if !(f64::from(f1_hz) < 0.5 * rate) => out(2),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::float_cmp)]
    use super::*;

    #[test]
    fn step_switches_at_its_time() {
        let mut g =
            Generator::new(Signal::Step { initial: 2.0, final_value: 9.0, t_step_s: 1.0 }, 0.005);
        let r: Vec<f64> = (0..400).map(|_| g.sample()).collect();
        assert_eq!(r[199], 2.0);
        assert_eq!(r[200], 9.0);
    }

    #[test]
    fn square_is_the_labs_pulse_generator() {
        // 15 rad/s, period 4 s, width 2 s, delay 1 s (the seed's P-control experiment).
        let s = Signal::Square { amplitude: 15.0, period_s: 4.0, width_s: 2.0, delay_s: 1.0 };
        let mut g = Generator::new(s, 0.005);
        let r: Vec<f64> = (0..1400).map(|_| g.sample()).collect();
        assert_eq!(r[199], 0.0);
        assert_eq!(r[200], 15.0);
        assert_eq!(r[599], 15.0);
        assert_eq!(r[600], 0.0);
        assert_eq!(r[999], 0.0);
        assert_eq!(r[1000], 15.0);
        assert_eq!(r.iter().filter(|v| **v == 15.0).count(), 400 + 400);
    }

    #[test]
    fn sine_and_chirp_follow_their_formulas() {
        let s = Signal::Sine { amplitude: 3.0, w_rad_s: 10.0, offset: 5.0 };
        assert!((value(&s, 0.1) - (5.0 + 3.0 * 1.0f64.sin())).abs() < 1e-12);
        let c = Signal::Chirp { amplitude: 2.0, f0_hz: 1.0, f1_hz: 5.0, duration_s: 2.0 };
        assert_eq!(value(&c, 2.0), 0.0);
        let t = 0.5;
        let want = 2.0 * (TWO_PI * (t + 4.0 * t * t / 4.0)).sin();
        assert!((value(&c, t) - want).abs() < 1e-12);
    }

    #[test]
    fn checks_name_the_offending_field() {
        let nan = Signal::Step { initial: 0.0, final_value: f32::NAN, t_step_s: 1.0 };
        assert_eq!(check(&nan, 12.0, 200), Err((NackReason::NotFinite, 3)));
        let high = Signal::Step { initial: 0.0, final_value: 13.0, t_step_s: 1.0 };
        assert_eq!(check(&high, 12.0, 200), Err((NackReason::OutOfRange, 3)));
        let early = Signal::Step { initial: 0.0, final_value: 7.0, t_step_s: -1.0 };
        assert_eq!(check(&early, 12.0, 200), Err((NackReason::OutOfRange, 4)));
        let fast = Signal::Sine { amplitude: 1.0, w_rad_s: 700.0, offset: 0.0 };
        assert_eq!(check(&fast, 12.0, 200), Err((NackReason::OutOfRange, 3)));
        let wide = Signal::Square { amplitude: 1.0, period_s: 1.0, width_s: 2.0, delay_s: 0.0 };
        assert_eq!(check(&wide, 12.0, 200), Err((NackReason::OutOfRange, 4)));
        let off = Signal::Sine { amplitude: 1.0, w_rad_s: 1.0, offset: 20.0 };
        assert_eq!(check(&off, 12.0, 200), Err((NackReason::OutOfRange, 4)));
        // Unused parameters are not checked.
        let c = Signal::from_params(
            loopbook_protocol::SignalKind::Constant,
            [3.0, f32::NAN, f32::INFINITY, 0.0],
        );
        assert_eq!(check(&c, 12.0, 200), Ok(()));
    }
}
