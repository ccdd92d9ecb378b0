//! Reference signals `r(t)` of `docs/protocol.md` section 5.2. The device's checks of section 6
//! on them are `loopbook_protocol::Signal::check`, shared with the page.

use core::f64::consts::TAU as TWO_PI;

use loopbook_protocol::Signal;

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
        Signal::Ramp { start, rate_per_s, t_start_s, end } => {
            let (start, rate, end) = (f64::from(start), f64::from(rate_per_s), f64::from(end));
            let r = start + rate * (t - f64::from(t_start_s)).max(0.0);
            if rate > 0.0 { r.min(end) } else { r.max(end) }
        }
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
    fn ramp_holds_moves_and_holds() {
        // The dead-zone ramp: 0 V until 1 s, then 0.05 V/s, holding 1 V from 21 s on.
        let s = Signal::Ramp { start: 0.0, rate_per_s: 0.05, t_start_s: 1.0, end: 1.0 };
        let mut g = Generator::new(s, 0.005);
        let r: Vec<f64> = (0..6000).map(|_| g.sample()).collect();
        assert_eq!(r[200], 0.0);
        assert!((r[400] - 0.05).abs() < 1e-9);
        assert_eq!(r[4200], 1.0);
        assert_eq!(r[5999], 1.0);
        assert!(r.windows(2).all(|w| w[1] >= w[0]));
        // Downwards from a level, at once.
        let d = Signal::Ramp { start: 0.5, rate_per_s: -0.25, t_start_s: 0.0, end: -1.0 };
        assert!((value(&d, 2.0) - 0.0).abs() < 1e-9);
        assert_eq!(value(&d, 7.0), -1.0);
    }
}
