//! One run of the device (a loop, its reference, the gains and the feed-forward), and the
//! commands that start it.
//!
//! The device checks every command again (section 6 of `docs/protocol.md`); the checks here
//! exist to explain a mistake in the student's words before anything is sent.

use loopbook_protocol::{Command, DeviceHello, LoopKind, Mode, Params, Signal};

/// The reference shape, in the unit of the loop (V open loop, rad/s in the velocity loop).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A constant level.
    Constant { level: f32 },
    /// `initial` until `t_step_s`, then `final_value`.
    Step { initial: f32, final_value: f32, t_step_s: f32 },
    /// `offset + amplitude·sin(ω t)`.
    Sine { amplitude: f32, w_rad_s: f32, offset: f32 },
    /// The pulse generator: `amplitude` for `width_s` every `period_s`, from `delay_s`.
    Square { amplitude: f32, period_s: f32, width_s: f32, delay_s: f32 },
    /// From `start` at `rate_per_s` from `t_start_s` on, until `end`, then held.
    Ramp { start: f32, rate_per_s: f32, t_start_s: f32, end: f32 },
    /// `amplitude·sin` with the frequency rising linearly from `w0_rad_s` to `w1_rad_s` over
    /// `chirp_s`, then 0.
    Chirp { amplitude: f32, w0_rad_s: f32, w1_rad_s: f32, chirp_s: f32 },
}

/// One experiment: a loop, its reference, the gains and the friction feed-forward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    /// Open loop (the reference is the voltage) or the velocity P/PI loop.
    pub loop_kind: LoopKind,
    pub shape: Shape,
    /// Proportional gain, V per rad/s (velocity loop only).
    pub kp: f32,
    /// Integral gain, V per rad (velocity loop) or V per rad·s (position loop).
    pub ki: f32,
    /// Derivative gain, V·s/rad (position loop only).
    pub kd: f32,
    /// Coulomb friction feed-forward for a positive command, V.
    pub ff_pos_v: f32,
    /// Coulomb friction feed-forward for a negative command, V (a magnitude).
    pub ff_neg_v: f32,
}

impl Experiment {
    /// The seed's first bump test: 0 → 7 V at t = 1 s.
    #[cfg(test)]
    pub const STEP_0_7: Experiment = Experiment {
        loop_kind: LoopKind::OpenLoop,
        shape: Shape::Step { initial: 0.0, final_value: 7.0, t_step_s: 1.0 },
        kp: 1.0,
        ki: 0.0,
        kd: 0.0,
        ff_pos_v: 0.0,
        ff_neg_v: 0.0,
    };

    /// A one-line description, for the recording and the export.
    pub fn describe(&self) -> String {
        let unit = self.unit();
        let shape = match self.shape {
            Shape::Constant { level } => format!("constant {level} {unit}"),
            Shape::Step { initial, final_value, t_step_s } => {
                format!("step {initial} → {final_value} {unit} at {t_step_s} s")
            }
            Shape::Sine { amplitude, w_rad_s, offset } => {
                format!("sine {offset} + {amplitude}·sin({w_rad_s} t) {unit}")
            }
            Shape::Square { amplitude, period_s, width_s, delay_s } => format!(
                "pulses of {amplitude} {unit}, period {period_s} s, width {width_s} s, delay {delay_s} s"
            ),
            Shape::Ramp { start, rate_per_s, t_start_s, end } => {
                format!("ramp {start} → {end} {unit} at {rate_per_s} {unit}/s from {t_start_s} s")
            }
            Shape::Chirp { amplitude, w0_rad_s, w1_rad_s, chirp_s } => format!(
                "chirp of {amplitude} {unit}, {w0_rad_s} → {w1_rad_s} rad/s over {chirp_s} s"
            ),
        };
        let lp = match self.loop_kind {
            LoopKind::Velocity => format!("velocity loop, Kp = {}, Ki = {}", self.kp, self.ki),
            LoopKind::Position => {
                format!("position loop, Kp = {}, Ki = {}, Kd = {}", self.kp, self.ki, self.kd)
            }
            LoopKind::OpenLoop => "open loop".to_string(),
        };
        if self.ff_pos_v == self.ff_neg_v && self.ff_pos_v > 0.0 {
            format!("{lp}, {shape}, friction feed-forward {} V", self.ff_pos_v)
        } else if self.ff_pos_v > 0.0 || self.ff_neg_v > 0.0 {
            format!(
                "{lp}, {shape}, friction feed-forward +{} V / −{} V",
                self.ff_pos_v, self.ff_neg_v
            )
        } else {
            format!("{lp}, {shape}")
        }
    }

    /// The unit of the reference.
    pub fn unit(&self) -> &'static str {
        match self.loop_kind {
            LoopKind::Velocity => "rad/s",
            LoopKind::Position => "rad",
            LoopKind::OpenLoop => "V",
        }
    }

    fn signal(&self) -> Signal {
        match self.shape {
            Shape::Constant { level } => Signal::Constant { level },
            Shape::Step { initial, final_value, t_step_s } => {
                Signal::Step { initial, final_value, t_step_s }
            }
            Shape::Sine { amplitude, w_rad_s, offset } => {
                Signal::Sine { amplitude, w_rad_s, offset }
            }
            Shape::Square { amplitude, period_s, width_s, delay_s } => {
                Signal::Square { amplitude, period_s, width_s, delay_s }
            }
            Shape::Ramp { start, rate_per_s, t_start_s, end } => {
                Signal::Ramp { start, rate_per_s, t_start_s, end }
            }
            Shape::Chirp { amplitude, w0_rad_s, w1_rad_s, chirp_s } => Signal::Chirp {
                amplitude,
                f0_hz: w0_rad_s / std::f32::consts::TAU,
                f1_hz: w1_rad_s / std::f32::consts::TAU,
                duration_s: chirp_s,
            },
        }
    }

    /// Checks the experiment against the device's limits and returns the commands that start
    /// it: the parameters, then the mode (whose `Ack` marks t = 0).
    pub fn commands(&self, hello: &DeviceHello) -> Result<[Command; 2], String> {
        let signal = self.signal();
        let p = signal.params();
        if p.iter().take(signal.param_count()).any(|v| !v.is_finite())
            || ![self.kp, self.ki, self.kd, self.ff_pos_v, self.ff_neg_v]
                .iter()
                .all(|v| v.is_finite())
        {
            return Err("every field needs a number".into());
        }
        let v_max = hello.v_max;
        let (bound, unit) = match self.loop_kind {
            LoopKind::Velocity => (hello.vel_ref_max_rad_s, "rad/s"),
            LoopKind::Position => (hello.pos_ref_max_rad, "rad"),
            LoopKind::OpenLoop => (v_max, "V"),
        };
        if signal.peak() > bound {
            return Err(format!(
                "the reference reaches {} {unit}, above this rig's limit of {bound} {unit}",
                signal.peak()
            ));
        }
        match self.shape {
            Shape::Step { t_step_s, .. } if t_step_s < 0.0 => {
                return Err("the step time cannot be negative".into());
            }
            Shape::Sine { w_rad_s, .. } => {
                let nyquist = std::f32::consts::PI * f32::from(hello.rate_hz);
                if !(0.0..nyquist).contains(&w_rad_s) {
                    return Err(format!(
                        "ω must be between 0 and {nyquist:.0} rad/s (half the loop's sample rate)"
                    ));
                }
            }
            Shape::Square { period_s, width_s, delay_s, .. } => {
                if period_s <= 0.0 {
                    return Err("the period must be longer than 0 s".into());
                }
                if !(0.0..=period_s).contains(&width_s) {
                    return Err("the pulse width must be between 0 s and the period".into());
                }
                if delay_s < 0.0 {
                    return Err("the delay cannot be negative".into());
                }
            }
            Shape::Ramp { start, rate_per_s, t_start_s, end } => {
                if rate_per_s == 0.0 {
                    return Err("the ramp's rate cannot be 0".into());
                }
                if (end - start) * rate_per_s < 0.0 {
                    return Err(format!(
                        "a ramp at {rate_per_s} {unit}/s from {start} never reaches {end}: give the rate the sign of the way to go"
                    ));
                }
                if t_start_s < 0.0 {
                    return Err("the ramp's start time cannot be negative".into());
                }
                if let Err((reason, _)) = signal.check(bound, hello.rate_hz) {
                    return Err(format!("the device would refuse this ramp ({reason:?})"));
                }
            }
            Shape::Chirp { w0_rad_s, w1_rad_s, chirp_s, .. } => {
                let nyquist = std::f32::consts::PI * f32::from(hello.rate_hz);
                if !(0.0 <= w0_rad_s && w0_rad_s < w1_rad_s && w1_rad_s < nyquist) {
                    return Err(format!(
                        "the chirp must rise from 0 rad/s or more to below {nyquist:.0} rad/s (half the loop's sample rate)"
                    ));
                }
                if chirp_s <= 0.0 {
                    return Err("the chirp must last longer than 0 s".into());
                }
                if let Err((reason, _)) = signal.check(bound, hello.rate_hz) {
                    return Err(format!("the device would refuse this chirp ({reason:?})"));
                }
            }
            _ => {}
        }
        if self.loop_kind == LoopKind::Position && !(0.0..=hello.kd_max).contains(&self.kd) {
            return Err(format!("Kd must be between 0 and {}", hello.kd_max));
        }
        if self.loop_kind != LoopKind::OpenLoop {
            if !(0.0..=hello.kp_max).contains(&self.kp) {
                return Err(format!("Kp must be between 0 and {}", hello.kp_max));
            }
            if !(0.0..=hello.ki_max).contains(&self.ki) {
                return Err(format!("Ki must be between 0 and {}", hello.ki_max));
            }
        }
        if !(0.0..=v_max).contains(&self.ff_pos_v) || !(0.0..=v_max).contains(&self.ff_neg_v) {
            return Err(format!("the friction feed-forward must be between 0 and {v_max} V"));
        }
        let closed = self.loop_kind != LoopKind::OpenLoop;
        let params = Params {
            kp: if closed { self.kp } else { 0.0 },
            ki: if closed { self.ki } else { 0.0 },
            kd: if self.loop_kind == LoopKind::Position { self.kd } else { 0.0 },
            ff_pos_v: self.ff_pos_v,
            ff_neg_v: self.ff_neg_v,
            ..Params::boot_defaults(v_max)
        };
        Ok([
            Command::SetParams(params),
            Command::SetMode(Mode { loop_kind: self.loop_kind, signal }),
        ])
    }
}

#[cfg(test)]
pub(crate) mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;
    use loopbook_protocol::{Board, FirmwareVersion, RateSet};

    pub(crate) fn hello() -> DeviceHello {
        use loopbook_virtual_bench::hexamotor as h;
        DeviceHello {
            protocol: 1,
            board: Board::Simulated,
            firmware: FirmwareVersion::default(),
            max_batch: 12,
            rates: RateSet(0x3F),
            counts_per_rev: h::COUNTS_PER_REV as f32,
            supply_v: h::SUPPLY_V as f32,
            v_max: h::V_MAX as f32,
            kp_max: h::KP_MAX as f32,
            ki_max: h::KI_MAX as f32,
            kd_max: h::KD_MAX as f32,
            vel_ref_max_rad_s: h::VEL_REF_MAX_RAD_S as f32,
            pos_ref_max_rad: h::POS_REF_MAX_RAD as f32,
            baud: 0,
            rate_hz: 200,
            heartbeat_timeout_ms: 500,
        }
    }

    /// An open-loop run of `shape`, no feed-forward.
    fn open(shape: Shape) -> Experiment {
        Experiment {
            loop_kind: LoopKind::OpenLoop,
            shape,
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            ff_pos_v: 0.0,
            ff_neg_v: 0.0,
        }
    }

    #[test]
    fn the_seed_step_becomes_params_then_mode() {
        let e = Experiment::STEP_0_7.with_gains(0.0, 0.0);
        let [p, m] = e.commands(&hello()).unwrap();
        let Command::SetParams(p) = p else { panic!() };
        assert_eq!((p.kp, p.ff_pos_v, p.v_limit, p.heartbeat_timeout_ms), (0.0, 0.0, 12.0, 500));
        assert_eq!(
            m,
            Command::SetMode(Mode {
                loop_kind: LoopKind::OpenLoop,
                signal: Signal::Step { initial: 0.0, final_value: 7.0, t_step_s: 1.0 }
            })
        );
        assert_eq!(e.describe(), "open loop, step 0 → 7 V at 1 s");
    }

    #[test]
    fn the_pulse_experiment_runs_the_velocity_loop() {
        let e = Experiment {
            loop_kind: LoopKind::Velocity,
            shape: Shape::Square { amplitude: 15.0, period_s: 4.0, width_s: 2.0, delay_s: 1.0 },
            kp: 1.0,
            ki: 0.0,
            kd: 0.0,
            ff_pos_v: 0.28,
            ff_neg_v: 0.28,
        };
        let [p, _] = e.commands(&hello()).unwrap();
        let Command::SetParams(p) = p else { panic!() };
        assert_eq!((p.kp, p.ki, p.ff_pos_v, p.ff_neg_v), (1.0, 0.0, 0.28, 0.28));
        assert!(e.describe().starts_with("velocity loop, Kp = 1, Ki = 0, pulses of 15 rad/s"));
    }

    #[test]
    fn mistakes_are_explained_before_sending() {
        let bad = |e: Experiment| e.commands(&hello()).map(|_| ()).unwrap_err();
        let step = |final_value| open(Shape::Step { initial: 0.0, final_value, t_step_s: 1.0 });
        assert!(bad(step(13.0)).contains("above this rig's limit of 12 V"));
        assert_eq!(bad(step(f32::NAN)), "every field needs a number");
        let sine = open(Shape::Sine { amplitude: 2.0, w_rad_s: 1000.0, offset: 5.0 });
        assert!(bad(sine).contains("ω must be between"));
        let sq = open(Shape::Square { amplitude: 5.0, period_s: 1.0, width_s: 2.0, delay_s: 0.0 });
        assert!(bad(sq).contains("pulse width"));
        let vel = Experiment {
            loop_kind: LoopKind::Velocity,
            kp: -1.0,
            ..open(Shape::Constant { level: 15.0 })
        };
        assert!(bad(vel).contains("Kp must be between 0 and 50"));
    }

    #[test]
    fn a_ramp_becomes_the_ramp_signal_and_a_wrong_sign_is_explained() {
        let ramp =
            |rate_per_s| open(Shape::Ramp { start: 0.0, rate_per_s, t_start_s: 0.0, end: 1.5 });
        let [_, m] = ramp(0.1).commands(&hello()).unwrap();
        assert_eq!(
            m,
            Command::SetMode(Mode {
                loop_kind: LoopKind::OpenLoop,
                signal: Signal::Ramp { start: 0.0, rate_per_s: 0.1, t_start_s: 0.0, end: 1.5 }
            })
        );
        assert!(ramp(0.1).describe().contains("ramp 0 → 1.5 V at 0.1 V/s"));
        let e = ramp(-0.1).commands(&hello()).unwrap_err();
        assert!(e.contains("never reaches 1.5"), "{e}");
        assert!(ramp(0.0).commands(&hello()).unwrap_err().contains("cannot be 0"));
    }

    impl Experiment {
        fn with_gains(self, kp: f32, ki: f32) -> Self {
            Self { kp, ki, ..self }
        }
    }
}
