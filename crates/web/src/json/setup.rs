//! The `[setup]` of the nonlinear figure kinds (`loopbook_labs::setup`) and the block models in
//! it (`sim_core::model::ModelSpec`), read from the JSON the renderer writes with serde.
//!
//! By hand, as `json/labs.rs` reads the lab types and for the same reason: serde's visitors for
//! the model's seventeen block kinds and the six setups cost a page's module some 45 KB of gzip,
//! which would take the chapter's page over its weight budget. Names, defaults and strictness
//! follow the serde attributes beside each type; `json/tests.rs` checks every setup of every
//! lab against serde.

use super::{Fields, FromJson, Value};
use loopbook_labs::FigureKind;
use loopbook_labs::setup::{
    DesignSetup, EstimatorSetup, Family, FrictionSetup, IdentSetup, NonlinearSetup, PortraitSetup,
    Setup, Trace,
};
use sim_core::model::{Block, FrictionSpec, ModelSpec, Num, Settings};

impl FromJson for Num {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            Value::Number(x) => Ok(Num::Value(x)),
            Value::String(e) => Ok(Num::Expr(e)),
            v => v.expected("a number or an expression"),
        }
    }
}

impl FromJson for u64 {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            // 2^53: every whole number up to it is exact in an f64.
            Value::Number(x)
                if x.fract() == 0.0 && (0.0..=9_007_199_254_740_992.0).contains(&x) =>
            {
                Ok(x as u64)
            }
            v => v.expected("a whole number from 0 to 2^53"),
        }
    }
}

impl FromJson for [usize; 3] {
    fn from_json(v: Value) -> Result<Self, String> {
        let whole = |v: &Value| match v {
            Value::Number(x) if x.fract() == 0.0 && (0.0..=1e6).contains(x) => Some(*x as usize),
            _ => None,
        };
        match v {
            Value::Array(items) => match items.as_slice() {
                [a, b, c] => match (whole(a), whole(b), whole(c)) {
                    (Some(a), Some(b), Some(c)) => Ok([a, b, c]),
                    _ => Err("expected three whole numbers, `[na, nb, nk]`".into()),
                },
                _ => Err("expected three whole numbers, `[na, nb, nk]`".into()),
            },
            v => v.expected("three whole numbers, `[na, nb, nk]`"),
        }
    }
}

fn zero() -> Num {
    Num::Value(0.0)
}

impl FromJson for Settings {
    fn from_json(v: Value) -> Result<Self, String> {
        let d = Settings::default();
        let mut f = Fields::of(v)?;
        let s = Settings {
            t_final: f.or("t_final", d.t_final),
            dt: f.or("dt", d.dt),
            method: f.or("method", d.method),
            rtol: f.or("rtol", d.rtol),
            atol: f.or("atol", d.atol),
            h: f.or_default("h"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

impl FromJson for FrictionSpec {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let s = FrictionSpec {
            coulomb: f.or_default("coulomb"),
            stiction: f.or_default("stiction"),
            stribeck_speed: f.or_default("stribeck_speed"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

/// A block, by its `kind` (serde: internally tagged, kebab-case, no unknown fields).
impl FromJson for Block {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let kind: String = f.required("kind");
        let name: String = f.required("name");
        let input = |f: &mut Fields| -> String { f.required("input") };
        let block = match kind.as_str() {
            "step" => Block::Step {
                name,
                initial: f.or_default("initial"),
                final_value: f.required_or("final", zero()),
                at: f.or_default("at"),
            },
            "sine" => Block::Sine {
                name,
                amplitude: f.required_or("amplitude", zero()),
                omega: f.required_or("omega", zero()),
                offset: f.or_default("offset"),
                phase: f.or_default("phase"),
            },
            "constant" => Block::Constant { name, value: f.required_or("value", zero()) },
            "ramp" => Block::Ramp {
                name,
                slope: f.required_or("slope", zero()),
                start: f.or_default("start"),
                at: f.or_default("at"),
            },
            "square" => Block::Square {
                name,
                amplitude: f.required_or("amplitude", zero()),
                period: f.required_or("period", zero()),
                width: f.required_or("width", zero()),
                delay: f.or_default("delay"),
                low: f.or_default("low"),
            },
            "sum" => Block::Sum { name, inputs: f.required("inputs") },
            "gain" => Block::Gain { name, input: input(&mut f), k: f.required_or("k", zero()) },
            "tf" => Block::Tf { name, input: input(&mut f), expr: f.required("expr") },
            "saturation" => Block::Saturation {
                name,
                input: input(&mut f),
                min: f.required_or("min", zero()),
                max: f.required_or("max", zero()),
            },
            "dead-zone" => Block::DeadZone {
                name,
                input: input(&mut f),
                lower: f.required_or("lower", zero()),
                upper: f.required_or("upper", zero()),
            },
            "quantizer" => {
                Block::Quantizer { name, input: input(&mut f), step: f.required_or("step", zero()) }
            }
            "pwm" => Block::Pwm {
                name,
                input: input(&mut f),
                bits: f.required("bits"),
                supply: f.required_or("supply", zero()),
            },
            "pid" => Block::Pid {
                name,
                input: input(&mut f),
                kp: f.required_or("kp", zero()),
                ki: f.or_default("ki"),
                kd: f.or_default("kd"),
                tf: f.or_default("tf"),
                dt: f.required_or("dt", zero()),
                u_min: f.or_default("u_min"),
                u_max: f.or_default("u_max"),
            },
            "sensor" => Block::Sensor {
                name,
                input: input(&mut f),
                dt: f.required_or("dt", zero()),
                sd: f.or_default("sd"),
                seed: f.or_default("seed"),
            },
            "dc-motor" => Block::DcMotor {
                name,
                input: input(&mut f),
                r: f.required_or("r", zero()),
                l: f.required_or("l", zero()),
                ke: f.required_or("ke", zero()),
                kt: f.or_default("kt"),
                j: f.required_or("j", zero()),
                b: f.or_default("b"),
                friction: f.or_default("friction"),
            },
            "ode" => Block::Ode {
                name,
                states: f.required("states"),
                initial: f.required("initial"),
                derivatives: f.required("derivatives"),
                inputs: f.or_default("inputs"),
            },
            other => return Err(format!("unknown block kind `{other}`")),
        };
        f.finish(true)?;
        Ok(block)
    }
}

impl FromJson for ModelSpec {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let s = ModelSpec {
            params: f.or_default("params"),
            simulation: f.or("simulation", Settings::default()),
            blocks: f.required("block"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

impl FromJson for Trace {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let t = Trace {
            signal: f.required("signal"),
            label: f.or_default("label"),
            unit: f.or_default("unit"),
        };
        f.finish(true)?;
        Ok(t)
    }
}

fn empty_trace() -> Trace {
    Trace { signal: String::new(), label: String::new(), unit: String::new() }
}

fn empty_model() -> ModelSpec {
    ModelSpec { params: Default::default(), simulation: Settings::default(), blocks: Vec::new() }
}

impl FromJson for Family {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let s = Family {
            param: f.required("param"),
            values: f.required("values"),
            unit: f.or_default("unit"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

fn scalar() -> loopbook_labs::Scalar {
    loopbook_labs::Scalar::Number(0.0)
}

/// The setup of a `kind` figure from its JSON text, checked as `Setup::parse` checks it.
///
/// # Errors
/// JSON that is not this kind's setup, in words.
pub fn read(kind: FigureKind, text: &str) -> Result<Setup, String> {
    let mut f = Fields::of(super::parse(text)?)?;
    let setup = match kind {
        FigureKind::Nonlinear => Setup::Nonlinear(NonlinearSetup {
            model: f.required_or("model", empty_model()),
            traces: f.required("traces"),
            linear_input: f.or_default("linear_input"),
            linear_label: f.or_default("linear_label"),
            inputs: f.or_default("inputs"),
        }),
        FigureKind::PhasePortrait => Setup::Portrait(PortraitSetup {
            model: f.required_or("model", empty_model()),
            x: f.required_or("x", empty_trace()),
            y: f.required_or("y", empty_trace()),
            family: f.or_default("family"),
        }),
        FigureKind::Friction => Setup::Friction(FrictionSetup {
            coulomb: f.required_or("coulomb", scalar()),
            stiction: f.required_or("stiction", scalar()),
            viscous: f.or_default("viscous"),
            stribeck_speed: f.or_default("stribeck_speed"),
            speed_max: f.required_or("speed_max", scalar()),
            unit: f.or_default("unit"),
            speed_unit: f.or_default("speed_unit"),
        }),
        FigureKind::Estimator => Setup::Estimator(EstimatorSetup {
            dt: f.required_or("dt", scalar()),
            q_angle: f.required_or("q_angle", scalar()),
            q_bias: f.required_or("q_bias", scalar()),
            r: f.required_or("r", scalar()),
            tau: f.required_or("tau", scalar()),
            duration: f.required_or("duration", scalar()),
            bias: f.required_or("bias", scalar()),
            rate_amplitude: f.required_or("rate_amplitude", scalar()),
            rate_omega: f.required_or("rate_omega", scalar()),
            seed: f.or_default("seed"),
        }),
        FigureKind::PiMap => Setup::Design(DesignSetup {
            k: f.required_or("k", scalar()),
            tau: f.required_or("tau", scalar()),
            filter: f.required_or("filter", scalar()),
            ts: f.required_or("ts", scalar()),
            u_max: f.required_or("u_max", scalar()),
            r: f.required_or("r", scalar()),
            overshoots: f.required("overshoots"),
            kp_range: f.required("kp_range"),
            ki_max: f.required("ki_max"),
            kp: f.required_or("kp", scalar()),
            ki: f.required_or("ki", scalar()),
        }),
        FigureKind::Identify => Setup::Identify(IdentSetup {
            ts: f.required_or("ts", scalar()),
            t_final: f.required_or("t_final", scalar()),
            noise: f.required_or("noise", scalar()),
            seed: f.or_default("seed"),
            orders: f.required_or("orders", [0, 1, 0]),
            amplitude: f.required_or("amplitude", scalar()),
            period: f.required_or("period", scalar()),
        }),
        _ => return Err(format!("a `{kind}` figure has no setup")),
    };
    f.finish(true).map_err(|e| format!("the `[setup]` of a `{kind}` figure: {e}"))?;
    setup.check().map_err(|e| e.0)?;
    Ok(setup)
}
