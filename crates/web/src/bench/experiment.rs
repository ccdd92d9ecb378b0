//! What the student sets up in the experiment form, and the commands that run it.
//!
//! The device checks every command again (section 6 of `docs/protocol.md`); the checks here
//! exist to explain a mistake in the student's words before anything is sent.

use std::collections::BTreeMap;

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
}

/// One experiment: a loop, its reference, the gains and the friction feed-forward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    /// Open loop (the reference is the voltage) or the velocity P/PI loop.
    pub loop_kind: LoopKind,
    pub shape: Shape,
    /// Proportional gain, V per rad/s (velocity loop only).
    pub kp: f32,
    /// Integral gain, V per rad (velocity loop only).
    pub ki: f32,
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
        };
        let lp = match self.loop_kind {
            LoopKind::Velocity => format!("velocity loop, Kp = {}, Ki = {}", self.kp, self.ki),
            LoopKind::OpenLoop | LoopKind::Position => "open loop".to_string(),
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
            LoopKind::OpenLoop | LoopKind::Position => "V",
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
        }
    }

    /// Checks the experiment against the device's limits and returns the commands that start
    /// it: the parameters, then the mode (whose `Ack` marks t = 0).
    pub fn commands(&self, hello: &DeviceHello) -> Result<[Command; 2], String> {
        let signal = self.signal();
        let p = signal.params();
        if p.iter().take(signal.param_count()).any(|v| !v.is_finite())
            || ![self.kp, self.ki, self.ff_pos_v, self.ff_neg_v].iter().all(|v| v.is_finite())
        {
            return Err("every field needs a number".into());
        }
        let v_max = hello.v_max;
        let (bound, unit) = match self.loop_kind {
            LoopKind::Velocity => (hello.vel_ref_max_rad_s, "rad/s"),
            LoopKind::OpenLoop | LoopKind::Position => (v_max, "V"),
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
            _ => {}
        }
        if self.loop_kind == LoopKind::Velocity {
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
        let closed = self.loop_kind == LoopKind::Velocity;
        let params = Params {
            kp: if closed { self.kp } else { 0.0 },
            ki: if closed { self.ki } else { 0.0 },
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

fn number(fields: &BTreeMap<String, String>, name: &str, label: &str) -> Result<f32, String> {
    let raw = fields.get(name).map(|s| s.trim()).unwrap_or("");
    if raw.is_empty() {
        return Err(format!("type a number for {label}"));
    }
    match raw.replace('−', "-").parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("“{raw}” is not a number ({label})")),
    }
}

/// Reads the experiment form: `loop` (`open` or `velocity`), `signal` (`constant`, `step`,
/// `sine`, `square`) and the fields of that signal (`level`; `initial`, `final`, `t_step`;
/// `amplitude`, `w`, `offset`; `amplitude`, `period`, `width`, `delay`; `start`, `rate`, `end`,
/// `t_start`), `kp`, `ki`, `ff`.
pub fn parse(fields: &BTreeMap<String, String>) -> Result<Experiment, String> {
    let get = |k: &str| fields.get(k).map(String::as_str).unwrap_or("");
    let loop_kind = match get("loop") {
        "velocity" => LoopKind::Velocity,
        "open" | "" => LoopKind::OpenLoop,
        other => return Err(format!("unknown loop “{other}”")),
    };
    let n = |name: &str, label: &str| number(fields, name, label);
    let shape = match get("signal") {
        "constant" => Shape::Constant { level: n("level", "the level")? },
        "step" | "" => Shape::Step {
            initial: n("initial", "the initial level")?,
            final_value: n("final", "the final level")?,
            t_step_s: n("t_step", "the step time")?,
        },
        "sine" => Shape::Sine {
            amplitude: n("amplitude", "the amplitude")?,
            w_rad_s: n("w", "ω")?,
            offset: n("offset", "the offset")?,
        },
        "square" => Shape::Square {
            amplitude: n("amplitude", "the amplitude")?,
            period_s: n("period", "the period")?,
            width_s: n("width", "the pulse width")?,
            delay_s: n("delay", "the delay")?,
        },
        "ramp" => Shape::Ramp {
            start: n("start", "the start level")?,
            rate_per_s: n("rate", "the rate")?,
            t_start_s: n("t_start", "the start time")?,
            end: n("end", "the end level")?,
        },
        other => return Err(format!("unknown signal “{other}”")),
    };
    let (kp, ki) =
        if loop_kind == LoopKind::Velocity { (n("kp", "Kp")?, n("ki", "Ki")?) } else { (0.0, 0.0) };
    let ff_v = if get("ff").trim().is_empty() { 0.0 } else { n("ff", "the feed-forward")? };
    Ok(Experiment { loop_kind, shape, kp, ki, ff_pos_v: ff_v, ff_neg_v: ff_v })
}

#[cfg(test)]
mod tests {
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

    fn form(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }

    #[test]
    fn the_seed_step_becomes_params_then_mode() {
        let e = parse(&form(&[
            ("loop", "open"),
            ("signal", "step"),
            ("initial", "0"),
            ("final", "7"),
            ("t_step", "1"),
        ]))
        .unwrap();
        assert_eq!(e, Experiment::STEP_0_7.with_gains(0.0, 0.0));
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
        let e = parse(&form(&[
            ("loop", "velocity"),
            ("signal", "square"),
            ("amplitude", "15"),
            ("period", "4"),
            ("width", "2"),
            ("delay", "1"),
            ("kp", "1"),
            ("ki", "0"),
            ("ff", "0.28"),
        ]))
        .unwrap();
        let [p, _] = e.commands(&hello()).unwrap();
        let Command::SetParams(p) = p else { panic!() };
        assert_eq!((p.kp, p.ki, p.ff_pos_v, p.ff_neg_v), (1.0, 0.0, 0.28, 0.28));
        assert!(e.describe().starts_with("velocity loop, Kp = 1, Ki = 0, pulses of 15 rad/s"));
    }

    #[test]
    fn mistakes_are_explained_before_sending() {
        let bad = |pairs: &[(&str, &str)]| {
            parse(&form(pairs)).and_then(|e| e.commands(&hello()).map(|_| ())).unwrap_err()
        };
        let step = [("signal", "step"), ("initial", "0"), ("t_step", "1")];
        let mut f = step.to_vec();
        f.push(("final", "13"));
        assert!(bad(&f).contains("above this rig's limit of 12 V"));
        let mut f = step.to_vec();
        f.push(("final", "seven"));
        assert!(bad(&f).contains("not a number"));
        let mut f = step.to_vec();
        f.push(("final", ""));
        assert!(bad(&f).contains("type a number"));
        let sine = [("signal", "sine"), ("amplitude", "2"), ("w", "1000"), ("offset", "5")];
        assert!(bad(&sine).contains("ω must be between"));
        let sq = [
            ("signal", "square"),
            ("amplitude", "5"),
            ("period", "1"),
            ("width", "2"),
            ("delay", "0"),
        ];
        assert!(bad(&sq).contains("pulse width"));
        let vel = [
            ("loop", "velocity"),
            ("signal", "constant"),
            ("level", "15"),
            ("kp", "-1"),
            ("ki", "0"),
        ];
        assert!(bad(&vel).contains("Kp must be between 0 and 50"));
        assert!(bad(&[("loop", "sideways")]).contains("unknown loop"));
    }

    #[test]
    fn a_ramp_becomes_the_ramp_signal_and_a_wrong_sign_is_explained() {
        let ramp = |rate: &str| {
            parse(&form(&[
                ("signal", "ramp"),
                ("start", "0"),
                ("rate", rate),
                ("end", "1.5"),
                ("t_start", "0"),
            ]))
            .unwrap()
        };
        let [_, m] = ramp("0.1").commands(&hello()).unwrap();
        assert_eq!(
            m,
            Command::SetMode(Mode {
                loop_kind: LoopKind::OpenLoop,
                signal: Signal::Ramp { start: 0.0, rate_per_s: 0.1, t_start_s: 0.0, end: 1.5 }
            })
        );
        assert!(ramp("0.1").describe().contains("ramp 0 → 1.5 V at 0.1 V/s"));
        let e = ramp("-0.1").commands(&hello()).unwrap_err();
        assert!(e.contains("never reaches 1.5"), "{e}");
        assert!(ramp("0").commands(&hello()).unwrap_err().contains("cannot be 0"));
    }

    #[test]
    fn a_unicode_minus_is_a_minus() {
        let e = parse(&form(&[("signal", "constant"), ("level", "−3.5")])).unwrap();
        assert_eq!(e.shape, Shape::Constant { level: -3.5 });
    }

    impl Experiment {
        fn with_gains(self, kp: f32, ki: f32) -> Self {
            Self { kp, ki, ..self }
        }
    }
}
