//! The `[setup]` table of the figure kinds beyond LTI responses (`nonlinear`,
//! `phase-portrait`, `friction`, `estimator`, `pi-map`, `identify`): each kind's own settings,
//! documented in `docs/lab-format.md`.
//!
//! A figure block carries its setup as JSON text ([`crate::FigureSpec::setup`]): the renderer
//! converts the block's `[setup]` table, and [`Setup::parse`] reads it for the kind. Keeping it
//! as text means that a page whose figures are all of the older kinds never carries the code
//! that reads block models and filter settings; the figure-model crate parses it only in the
//! modules built with these kinds.

use serde::{Deserialize, Serialize};
use sim_core::model::ModelSpec;

use crate::{FigureKind, Scalar, SpecError};

/// A signal of a block model drawn on a chart, and its name in the legend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trace {
    /// The model's signal (a block's name, or `block.state`).
    pub signal: String,
    /// Shown in the legend and on the axis (the signal's name when empty).
    #[serde(default)]
    pub label: String,
    /// Its unit.
    #[serde(default)]
    pub unit: String,
}

impl Trace {
    /// The legend name.
    pub fn name(&self) -> &str {
        if self.label.is_empty() { &self.signal } else { &self.label }
    }
}

/// `nonlinear`: a block model simulated by sim-core, its `traces` over time, and the figure's
/// `plant` (a transfer function: the linearisation) driven by the model's `linear_input`
/// signal, drawn with them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NonlinearSetup {
    /// The model (`docs/models.md`); its `params` of the same name as a lab parameter or a
    /// slider take their value.
    pub model: ModelSpec,
    /// The signals drawn on the first chart.
    pub traces: Vec<Trace>,
    /// The model signal that drives `plant` (the linear model), drawn with the traces.
    #[serde(default)]
    pub linear_input: Option<String>,
    /// The linear model's legend name.
    #[serde(default)]
    pub linear_label: String,
    /// Signals drawn on a second chart under the first (the input, a control effort).
    #[serde(default)]
    pub inputs: Vec<Trace>,
}

/// One trajectory per value of a model parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Family {
    /// The model parameter varied.
    pub param: String,
    /// Its values, one trajectory each.
    pub values: Vec<f64>,
    /// Its unit, for the legend.
    #[serde(default)]
    pub unit: String,
}

/// `phase-portrait`: two signals of a model against each other.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PortraitSetup {
    /// The model.
    pub model: ModelSpec,
    /// The horizontal axis.
    pub x: Trace,
    /// The vertical axis.
    pub y: Trace,
    /// Trajectories from several starting points (a parameter the model's `initial` uses).
    #[serde(default)]
    pub family: Option<Family>,
}

/// `friction`: the friction against speed, as the bench's friction model has it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSetup {
    /// Coulomb (kinetic) friction.
    pub coulomb: Scalar,
    /// Breakaway (static) friction, at least the Coulomb value.
    pub stiction: Scalar,
    /// Viscous friction per unit speed (0 when omitted).
    #[serde(default)]
    pub viscous: Option<Scalar>,
    /// Stribeck speed (none: the friction drops to Coulomb at once).
    #[serde(default)]
    pub stribeck_speed: Option<Scalar>,
    /// The speed axis runs from −`speed_max` to `speed_max`.
    pub speed_max: Scalar,
    /// The friction's unit (`V` for a motor's friction as a voltage, `N·m`).
    #[serde(default)]
    pub unit: String,
    /// The speed's unit.
    #[serde(default)]
    pub speed_unit: String,
}

/// `estimator`: the Kalman and the complementary filter of a tilt angle on simulated gyro and
/// accelerometer data (sim-core's `estimate::tilt_run`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSetup {
    /// Sample time, s.
    pub dt: Scalar,
    /// The angle's process noise, rad²/s.
    pub q_angle: Scalar,
    /// The gyro bias's process noise, (rad/s)²/s.
    pub q_bias: Scalar,
    /// The accelerometer angle's variance, rad².
    pub r: Scalar,
    /// The complementary filter's time constant, s.
    pub tau: Scalar,
    /// Simulated time, s.
    pub duration: Scalar,
    /// The gyro's bias at the start, rad/s.
    pub bias: Scalar,
    /// The tilt rate's amplitude, rad/s.
    pub rate_amplitude: Scalar,
    /// The tilt rate's frequency, rad/s.
    pub rate_omega: Scalar,
    /// The noise's seed.
    #[serde(default)]
    pub seed: u64,
}

/// `pi-map`: the (Kp, Ki) plane of the bench's sampled PI loop, with the gains that overshoot
/// by each target (sim-core's `control::iso_overshoot`) and the student's gains as a point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSetup {
    /// Plant gain, rad/s per V.
    pub k: Scalar,
    /// Plant time constant, s.
    pub tau: Scalar,
    /// Measurement filter time constant, s.
    pub filter: Scalar,
    /// Sample time, s.
    pub ts: Scalar,
    /// Actuator limit, V.
    pub u_max: Scalar,
    /// The reference step, rad/s.
    pub r: Scalar,
    /// Overshoot targets, %, one curve each.
    pub overshoots: Vec<f64>,
    /// The Kp axis, `[lo, hi]`.
    pub kp_range: [f64; 2],
    /// The largest Ki searched.
    pub ki_max: f64,
    /// The student's Kp (usually a slider).
    pub kp: Scalar,
    /// The student's Ki.
    pub ki: Scalar,
}

/// `identify`: data measured from the figure's `plant` (simulated, with seeded noise) and an
/// ARX model fitted to them, its simulated output drawn over the data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentSetup {
    /// Sample time, s.
    pub ts: Scalar,
    /// Recorded time, s.
    pub t_final: Scalar,
    /// Standard deviation of the measurement noise.
    pub noise: Scalar,
    /// The noise's seed.
    #[serde(default)]
    pub seed: u64,
    /// Orders of the ARX model: `[na, nb, nk]`.
    pub orders: [usize; 3],
    /// The input: pulses of this amplitude…
    pub amplitude: Scalar,
    /// …every this many seconds (half of it high).
    pub period: Scalar,
}

/// A parsed setup, by kind.
#[derive(Debug, Clone, PartialEq)]
pub enum Setup {
    Nonlinear(NonlinearSetup),
    Portrait(PortraitSetup),
    Friction(FrictionSetup),
    Estimator(EstimatorSetup),
    Design(DesignSetup),
    Identify(IdentSetup),
}

fn read<T: serde::de::DeserializeOwned>(kind: FigureKind, json: &str) -> Result<T, SpecError> {
    serde_json::from_str(json)
        .map_err(|e| SpecError::new(format!("the `[setup]` of a `{kind}` figure: {e}")))
}

impl Setup {
    /// Whether `kind` takes a `[setup]` table.
    pub fn needed(kind: FigureKind) -> bool {
        matches!(
            kind,
            FigureKind::Nonlinear
                | FigureKind::PhasePortrait
                | FigureKind::Friction
                | FigureKind::Estimator
                | FigureKind::PiMap
                | FigureKind::Identify
        )
    }

    /// Reads the setup of a `kind` figure from its JSON text, and checks it.
    ///
    /// # Errors
    /// A kind without a setup, JSON that is not this kind's setup, and values that cannot be.
    pub fn parse(kind: FigureKind, json: &str) -> Result<Setup, SpecError> {
        let setup = match kind {
            FigureKind::Nonlinear => Setup::Nonlinear(read(kind, json)?),
            FigureKind::PhasePortrait => Setup::Portrait(read(kind, json)?),
            FigureKind::Friction => Setup::Friction(read(kind, json)?),
            FigureKind::Estimator => Setup::Estimator(read(kind, json)?),
            FigureKind::PiMap => Setup::Design(read(kind, json)?),
            FigureKind::Identify => Setup::Identify(read(kind, json)?),
            _ => {
                return Err(SpecError::new(format!(
                    "a `{kind}` figure has no `[setup]`: only the nonlinear kinds take one"
                )));
            }
        };
        setup.check()?;
        Ok(setup)
    }

    /// The kind of figure this setup belongs to.
    pub fn kind(&self) -> FigureKind {
        match self {
            Setup::Nonlinear(_) => FigureKind::Nonlinear,
            Setup::Portrait(_) => FigureKind::PhasePortrait,
            Setup::Friction(_) => FigureKind::Friction,
            Setup::Estimator(_) => FigureKind::Estimator,
            Setup::Design(_) => FigureKind::PiMap,
            Setup::Identify(_) => FigureKind::Identify,
        }
    }

    /// Checks what the format alone cannot (lists that must not be empty, ranges).
    ///
    /// # Errors
    /// The first problem, in words for the lab's author.
    pub fn check(&self) -> Result<(), SpecError> {
        let kind = self.kind();
        let err = |m: &str| Err(SpecError::new(format!("the `[setup]` of a `{kind}` figure {m}")));
        match self {
            Setup::Nonlinear(s) if s.traces.is_empty() => {
                return err("needs at least one of `traces` (the model signals to draw)");
            }
            Setup::Portrait(s) => {
                if let Some(f) = &s.family
                    && (f.values.is_empty() || f.values.iter().any(|v| !v.is_finite()))
                {
                    return err("has a `family` whose `values` are not a list of numbers");
                }
            }
            Setup::Design(s) => {
                let [lo, hi] = s.kp_range;
                if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi) {
                    return err("needs `kp_range = [lo, hi]` with 0 < lo < hi");
                }
                if s.overshoots.is_empty()
                    || s.overshoots.iter().any(|o| !(o.is_finite() && *o > 0.0))
                {
                    return err("needs `overshoots`, positive percentages");
                }
                if !(s.ki_max.is_finite() && s.ki_max > 0.0) {
                    return err("needs a positive `ki_max`");
                }
            }
            Setup::Identify(s) => {
                let [na, nb, nk] = s.orders;
                if nb == 0 || na > 6 || nb > 6 || nk > 20 {
                    return err("needs `orders = [na, nb, nk]` with nb ≥ 1, na and nb at most 6");
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The numeric fields that may be expressions, by name, for the lab's checks.
    pub fn scalars(&self) -> Vec<(&'static str, &Scalar)> {
        match self {
            Setup::Nonlinear(_) | Setup::Portrait(_) => Vec::new(),
            Setup::Friction(f) => {
                let mut v = vec![
                    ("setup.coulomb", &f.coulomb),
                    ("setup.stiction", &f.stiction),
                    ("setup.speed_max", &f.speed_max),
                ];
                if let Some(s) = &f.viscous {
                    v.push(("setup.viscous", s));
                }
                if let Some(s) = &f.stribeck_speed {
                    v.push(("setup.stribeck_speed", s));
                }
                v
            }
            Setup::Estimator(e) => vec![
                ("setup.dt", &e.dt),
                ("setup.q_angle", &e.q_angle),
                ("setup.q_bias", &e.q_bias),
                ("setup.r", &e.r),
                ("setup.tau", &e.tau),
                ("setup.duration", &e.duration),
                ("setup.bias", &e.bias),
                ("setup.rate_amplitude", &e.rate_amplitude),
                ("setup.rate_omega", &e.rate_omega),
            ],
            Setup::Design(d) => vec![
                ("setup.k", &d.k),
                ("setup.tau", &d.tau),
                ("setup.filter", &d.filter),
                ("setup.ts", &d.ts),
                ("setup.u_max", &d.u_max),
                ("setup.r", &d.r),
                ("setup.kp", &d.kp),
                ("setup.ki", &d.ki),
            ],
            Setup::Identify(i) => vec![
                ("setup.ts", &i.ts),
                ("setup.t_final", &i.t_final),
                ("setup.noise", &i.noise),
                ("setup.amplitude", &i.amplitude),
                ("setup.period", &i.period),
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn each_kind_reads_its_own_setup_and_refuses_others() {
        let friction = r#"{"coulomb":0.28,"stiction":0.32,"speed_max":"30"}"#;
        let s = Setup::parse(FigureKind::Friction, friction).unwrap();
        assert_eq!(s.scalars().len(), 3);
        let e = Setup::parse(FigureKind::Estimator, friction).unwrap_err();
        assert!(e.0.contains("`[setup]` of a `estimator` figure"), "{e}");
        assert!(Setup::parse(FigureKind::Step, friction).is_err());
        let design = r#"{"k":2.42,"tau":0.0705,"filter":0.05,"ts":0.005,"u_max":12,"r":15,
            "overshoots":[5,10],"kp_range":[0.1,0],"ki_max":100,"kp":"Kp","ki":"Ki"}"#;
        let e = Setup::parse(FigureKind::PiMap, design).unwrap_err();
        assert!(e.0.contains("0 < lo < hi"), "{e}");
        let nonlinear =
            r#"{"model":{"block":[{"kind":"constant","name":"c","value":1}]},"traces":[]}"#;
        assert!(Setup::parse(FigureKind::Nonlinear, nonlinear).unwrap_err().0.contains("traces"));
    }
}
