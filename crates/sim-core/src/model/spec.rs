//! The model description: what a TOML file (`docs/models.md`) or a lab block deserialises into.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A number, or an expression over the model's parameters (`"2*K"`, `"1/tau"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Num {
    /// A plain number.
    Value(f64),
    /// An expression over `[params]`.
    Expr(String),
}

impl From<f64> for Num {
    fn from(v: f64) -> Num {
        Num::Value(v)
    }
}

/// How the model is simulated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// End time, s.
    #[serde(default = "default_t_final")]
    pub t_final: f64,
    /// Output sample period, s.
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// `"dopri5"` (adaptive, default) or `"rk4"` (fixed step `h`).
    #[serde(default = "default_method")]
    pub method: String,
    /// Relative tolerance (dopri5).
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance (dopri5).
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// Step (rk4), s; the output period when omitted.
    #[serde(default)]
    pub h: Option<f64>,
}

fn default_t_final() -> f64 {
    1.0
}
fn default_dt() -> f64 {
    0.001
}
fn default_method() -> String {
    "dopri5".into()
}
fn default_rtol() -> f64 {
    1e-6
}
fn default_atol() -> f64 {
    1e-9
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            t_final: default_t_final(),
            dt: default_dt(),
            method: default_method(),
            rtol: default_rtol(),
            atol: default_atol(),
            h: None,
        }
    }
}

/// Friction of a motor (torques, N·m).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Coulomb friction while turning.
    #[serde(default)]
    pub coulomb: Option<Num>,
    /// Breakaway (static) friction; the Coulomb value when omitted.
    #[serde(default)]
    pub stiction: Option<Num>,
    /// Stribeck speed, rad/s (the friction falls from breakaway to Coulomb around it).
    #[serde(default)]
    pub stribeck_speed: Option<Num>,
}

/// One block. Each has a `name`, which names its output signal (and, for blocks with several
/// outputs, the prefix `name.` of the others).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Block {
    /// `initial` before `at`, `final` from then on.
    Step {
        name: String,
        #[serde(default)]
        initial: Option<Num>,
        #[serde(rename = "final")]
        final_value: Num,
        #[serde(default)]
        at: Option<Num>,
    },
    /// `offset + amplitude·sin(omega·t + phase)`.
    Sine {
        name: String,
        amplitude: Num,
        omega: Num,
        #[serde(default)]
        offset: Option<Num>,
        #[serde(default)]
        phase: Option<Num>,
    },
    /// A constant.
    Constant { name: String, value: Num },
    /// `slope·(t − at)` from `at` on, plus `start`.
    Ramp {
        name: String,
        slope: Num,
        #[serde(default)]
        start: Option<Num>,
        #[serde(default)]
        at: Option<Num>,
    },
    /// Pulses of `amplitude` (from `low`), `width` long every `period`, from `delay`.
    Square {
        name: String,
        amplitude: Num,
        period: Num,
        width: Num,
        #[serde(default)]
        delay: Option<Num>,
        #[serde(default)]
        low: Option<Num>,
    },
    /// The sum of `inputs`; a leading `-` subtracts (`["r", "-y"]`).
    Sum { name: String, inputs: Vec<String> },
    /// `k·input`.
    Gain { name: String, input: String, k: Num },
    /// A continuous LTI block: a transfer function in the expression language (`"K/(tau*s+1)"`).
    Tf { name: String, input: String, expr: String },
    /// Clamps to `[min, max]`.
    Saturation { name: String, input: String, min: Num, max: Num },
    /// 0 between `lower` and `upper`, the excess outside.
    DeadZone { name: String, input: String, lower: Num, upper: Num },
    /// Rounds to multiples of `step`.
    Quantizer { name: String, input: String, step: Num },
    /// An H-bridge driven by `bits`-bit PWM from `supply`: the input voltage rounded to the
    /// duty steps and clamped to ±supply.
    Pwm { name: String, input: String, bits: u32, supply: Num },
    /// The discrete PID of `docs/pid.md`, sampled every `dt` with its output held (ZOH); the
    /// input is the error.
    Pid {
        name: String,
        input: String,
        kp: Num,
        #[serde(default)]
        ki: Option<Num>,
        #[serde(default)]
        kd: Option<Num>,
        #[serde(default)]
        tf: Option<Num>,
        dt: Num,
        #[serde(default)]
        u_min: Option<Num>,
        #[serde(default)]
        u_max: Option<Num>,
    },
    /// A sampled sensor: the input read every `dt`, plus Gaussian noise of `sd` from a seeded
    /// generator, held between samples.
    Sensor {
        name: String,
        input: String,
        dt: Num,
        #[serde(default)]
        sd: Option<Num>,
        #[serde(default)]
        seed: Option<u64>,
    },
    /// A DC motor from its physical parameters, with the armature current as a state:
    /// `L di/dt = V − R i − Ke ω`, `J dω/dt = Kt i − b ω − friction`. Outputs: `name` (ω,
    /// rad/s), `name.theta` (rad), `name.i` (A).
    DcMotor {
        name: String,
        input: String,
        r: Num,
        l: Num,
        ke: Num,
        #[serde(default)]
        kt: Option<Num>,
        j: Num,
        #[serde(default)]
        b: Option<Num>,
        #[serde(default)]
        friction: Option<FrictionSpec>,
    },
    /// Nonlinear equations written by hand: `d(states[k])/dt = derivatives[k]`, expressions over
    /// the parameters, `t`, the states and the `inputs` (signal names). Outputs: `name` (the
    /// first state) and `name.<state>`.
    Ode {
        name: String,
        states: Vec<String>,
        initial: Vec<Num>,
        derivatives: Vec<String>,
        #[serde(default)]
        inputs: Vec<String>,
    },
}

impl Block {
    /// The block's name.
    pub fn name(&self) -> &str {
        match self {
            Block::Step { name, .. }
            | Block::Sine { name, .. }
            | Block::Constant { name, .. }
            | Block::Ramp { name, .. }
            | Block::Square { name, .. }
            | Block::Sum { name, .. }
            | Block::Gain { name, .. }
            | Block::Tf { name, .. }
            | Block::Saturation { name, .. }
            | Block::DeadZone { name, .. }
            | Block::Quantizer { name, .. }
            | Block::Pwm { name, .. }
            | Block::Pid { name, .. }
            | Block::Sensor { name, .. }
            | Block::DcMotor { name, .. }
            | Block::Ode { name, .. } => name,
        }
    }
}

/// A whole model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Named numbers the blocks' fields may use.
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// How to simulate.
    #[serde(default)]
    pub simulation: Settings,
    /// The blocks, in any order.
    #[serde(rename = "block")]
    pub blocks: Vec<Block>,
}
