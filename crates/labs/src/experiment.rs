//! Experiment blocks: one run on the bench (the Arduino or the virtual bench) that a lab page
//! offers, described as data. A block names the loop, the signal, how long to record, which
//! analysis runs on the recording, and which named **measurements** the analysis produces.
//!
//! Measurements are numbers like the lab's parameters: a later experiment, a figure or an
//! exercise may use them by name (the friction feed-forward of the step experiments is the dead
//! zone the student measured). This module holds the format and its checks; running an
//! experiment is the bench's business, and every number of an analysis comes from sim-core.

use crate::{Scalar, SpecError, is_block_id};
use serde::{Deserialize, Serialize};

/// Which loop the firmware closes during the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoopKind {
    /// The signal is the motor voltage, V.
    Open,
    /// The signal is the velocity reference, rad/s, through the firmware's PI controller.
    Velocity,
    /// The signal is the angle reference, rad, through the firmware's PID on the encoder angle.
    Position,
}

impl LoopKind {
    /// The unit of the signal in this loop.
    pub fn unit(self) -> &'static str {
        match self {
            LoopKind::Open => "V",
            LoopKind::Velocity => "rad/s",
            LoopKind::Position => "rad",
        }
    }
}

/// The signal's shape. `sweep` is a sequence of sines, one frequency after the other, each
/// held until the response is steady.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SignalShape {
    /// A level that the student may change while the run goes on (`level`).
    Constant,
    /// `initial` until `at`, then `final`.
    Step,
    /// `offset + amplitude·sin(omega·t)`.
    Sine,
    /// Pulses of `amplitude`, `width` long every `period`, the first at `delay`.
    Square,
    /// From `start` at `rate` per second from `at` on, until `end`, then held.
    Ramp,
    /// Sines of `amplitude` at each of `frequencies` (rad/s), `per_frequency` seconds each.
    Sweep,
    /// A sine of `amplitude` whose frequency rises linearly from `omega` to `omega-end` (rad/s)
    /// over `chirp-time` seconds, then 0 (the rest of the run lets the response die out).
    Chirp,
}

impl SignalShape {
    /// Every shape, in the order of the format's documentation.
    pub const ALL: [SignalShape; 7] = [
        SignalShape::Constant,
        SignalShape::Step,
        SignalShape::Sine,
        SignalShape::Square,
        SignalShape::Ramp,
        SignalShape::Sweep,
        SignalShape::Chirp,
    ];

    /// The shape's name in a block.
    pub fn name(self) -> &'static str {
        match self {
            SignalShape::Constant => "constant",
            SignalShape::Step => "step",
            SignalShape::Sine => "sine",
            SignalShape::Square => "square",
            SignalShape::Ramp => "ramp",
            SignalShape::Sweep => "sweep",
            SignalShape::Chirp => "chirp",
        }
    }

    /// The shape called `name` in a block.
    pub fn from_name(name: &str) -> Option<SignalShape> {
        SignalShape::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The signal fields this shape needs.
    pub fn fields(self) -> &'static [&'static str] {
        match self {
            SignalShape::Constant => &["level"],
            SignalShape::Step => &["initial", "final", "at"],
            SignalShape::Sine => &["amplitude", "omega"],
            SignalShape::Square => &["amplitude", "period", "width", "delay"],
            SignalShape::Ramp => &["start", "rate", "end"],
            SignalShape::Sweep => &["amplitude", "frequencies", "per-frequency"],
            SignalShape::Chirp => &["amplitude", "omega", "omega-end", "chirp-time"],
        }
    }
}

/// What is computed from the recording when the run ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Analysis {
    /// Nothing: the recording is kept and can be exported.
    None,
    /// The largest speed in each direction: outputs `w_max`, `w_min` (rad/s).
    Extremes,
    /// The input at which a ramp sets the shaft turning: output `u_breakaway` (V, signed).
    Breakaway,
    /// A first-order fit `K/(τs + 1)` of the step: outputs `K`, `tau`, `y0`.
    StepFit,
    /// The phasor of one sine: outputs `gain`, `phase_deg` at `omega`.
    Sine,
    /// A phasor per frequency and the first-order fit through the velocity filter: outputs
    /// `K`, `tau`, `w_cutoff`.
    Sweep,
    /// The frequency response estimated from a chirp (the ratio of the output's and the
    /// input's Fourier transforms at frequencies inside its band) and the first-order fit
    /// through the velocity filter: outputs `K`, `tau`, `w_cutoff`.
    Chirp,
    /// The mean error at the end of each plateau of a pulse train: output `e_ss`.
    SteadyError,
    /// Peak and settling time of the response to the first rise of the reference (a pulse
    /// train's first pulse, or a step): outputs `t_peak`, `t_settle`, `overshoot_pct`.
    StepInfo,
}

impl Analysis {
    /// Every analysis, in the order of the format's documentation.
    pub const ALL: [Analysis; 9] = [
        Analysis::None,
        Analysis::Extremes,
        Analysis::Breakaway,
        Analysis::StepFit,
        Analysis::Sine,
        Analysis::Sweep,
        Analysis::Chirp,
        Analysis::SteadyError,
        Analysis::StepInfo,
    ];

    /// The analysis called `name` in a block.
    pub fn from_name(name: &str) -> Option<Analysis> {
        Analysis::ALL.into_iter().find(|a| a.name() == name)
    }

    /// What it computes, in a few words for a form.
    pub fn describe(self) -> &'static str {
        match self {
            Analysis::None => "none: keep the recording",
            Analysis::Extremes => "largest speed each way",
            Analysis::Breakaway => "breakaway voltage (ramp)",
            Analysis::StepFit => "first-order fit K, τ (step)",
            Analysis::Sine => "gain and phase (sine)",
            Analysis::Sweep => "first-order fit of a sweep",
            Analysis::Chirp => "first-order fit of a chirp",
            Analysis::SteadyError => "steady-state error (pulses, step)",
            Analysis::StepInfo => "peak time, settling, overshoot (step, pulses)",
        }
    }

    /// The analysis's name in a block.
    pub fn name(self) -> &'static str {
        match self {
            Analysis::None => "none",
            Analysis::Extremes => "extremes",
            Analysis::Breakaway => "breakaway",
            Analysis::StepFit => "step-fit",
            Analysis::Sine => "sine",
            Analysis::Sweep => "sweep",
            Analysis::Chirp => "chirp",
            Analysis::SteadyError => "steady-error",
            Analysis::StepInfo => "step-info",
        }
    }

    /// The outputs it produces, which a block maps to measurement names.
    pub fn outputs(self) -> &'static [&'static str] {
        match self {
            Analysis::None => &[],
            Analysis::Extremes => &["w_max", "w_min"],
            Analysis::Breakaway => &["u_breakaway"],
            Analysis::StepFit => &["K", "tau", "y0"],
            Analysis::Sine => &["gain", "phase_deg"],
            Analysis::Sweep | Analysis::Chirp => &["K", "tau", "w_cutoff"],
            Analysis::SteadyError => &["e_ss"],
            Analysis::StepInfo => &["t_peak", "t_settle", "overshoot_pct"],
        }
    }

    /// The signal shapes it can analyse.
    pub fn shapes(self) -> &'static [SignalShape] {
        use SignalShape as S;
        match self {
            Analysis::None | Analysis::Extremes => &S::ALL,
            Analysis::Breakaway => &[S::Ramp],
            Analysis::StepFit => &[S::Step],
            Analysis::Sine => &[S::Sine],
            Analysis::Sweep => &[S::Sweep],
            Analysis::Chirp => &[S::Chirp],
            Analysis::SteadyError => &[S::Square, S::Step],
            Analysis::StepInfo => &[S::Step, S::Square],
        }
    }
}

/// One output of the analysis stored under a measurement name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementSpec {
    /// The analysis output (one of [`Analysis::outputs`]).
    pub output: String,
    /// The lab-wide name later blocks use.
    pub name: String,
    /// What it is, for the table of measurements.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub label: String,
    /// Its unit as shown.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub unit: String,
}

/// An experiment block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// Block id: the section becomes `exp-<id>` and its recordings are filed under it.
    pub id: String,
    /// Shown above the controls.
    pub title: String,
    /// Markdown under the controls (rendered into the page; not in the page JSON).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub caption: String,
    /// The loop the firmware closes.
    #[serde(rename = "loop")]
    pub loop_kind: LoopKind,
    /// The signal's shape.
    pub signal: SignalShape,
    /// How long to record, s (for a sweep, the sum of its frequencies' times when omitted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<Scalar>,
    /// Constant: the level (changeable while running).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<Scalar>,
    /// Step: the level before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Scalar>,
    /// Step: the level after.
    #[serde(default, rename = "final", skip_serializing_if = "Option::is_none")]
    pub final_value: Option<Scalar>,
    /// Step: when it steps; ramp: when it starts (0 when omitted), s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<Scalar>,
    /// Sine, square, sweep: the amplitude.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<Scalar>,
    /// Sine: the offset (0 when omitted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<Scalar>,
    /// Sine: the frequency, rad/s (changeable while running); chirp: the frequency it starts at.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<Scalar>,
    /// Chirp: the frequency it ends at, rad/s.
    #[serde(default, rename = "omega-end", skip_serializing_if = "Option::is_none")]
    pub omega_end: Option<Scalar>,
    /// Chirp: how long the frequency takes to rise, s (at most the run's `duration`).
    #[serde(default, rename = "chirp-time", skip_serializing_if = "Option::is_none")]
    pub chirp_time: Option<Scalar>,
    /// Square: the period, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<Scalar>,
    /// Square: the pulse width, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<Scalar>,
    /// Square: the first pulse, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay: Option<Scalar>,
    /// Ramp: the level it starts from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Scalar>,
    /// Ramp: the rate, unit per s (negative ramps down).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<Scalar>,
    /// Ramp: the level it stops at.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<Scalar>,
    /// Sweep: the frequencies, rad/s, in the order they run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frequencies: Vec<f64>,
    /// Sweep: seconds at each frequency (the first part of each is the transient).
    #[serde(default, rename = "per-frequency", skip_serializing_if = "Option::is_none")]
    pub per_frequency: Option<Scalar>,
    /// Velocity loop: the proportional gain, V per rad/s (changeable while running).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp: Option<Scalar>,
    /// Velocity loop: the integral gain, V per rad (changeable while running; 0 when omitted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ki: Option<Scalar>,
    /// Velocity loop: the page offers Kp and Ki sliders that retune the running loop (the
    /// controller keeps its integral, so the change is bumpless).
    #[serde(default, rename = "live-gains", skip_serializing_if = "std::ops::Not::not")]
    pub live_gains: bool,
    /// Position loop: the derivative gain, V·s/rad (0 when omitted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kd: Option<Scalar>,
    /// The friction feed-forward added for positive and negative speeds, V (0 when omitted;
    /// usually the dead zone measured earlier).
    #[serde(default, rename = "ff-pos", skip_serializing_if = "Option::is_none")]
    pub ff_pos: Option<Scalar>,
    /// See `ff_pos`.
    #[serde(default, rename = "ff-neg", skip_serializing_if = "Option::is_none")]
    pub ff_neg: Option<Scalar>,
    /// What is computed from the recording.
    #[serde(default = "no_analysis")]
    pub analysis: Analysis,
    /// The analysis outputs kept as measurements.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub measurements: Vec<MeasurementSpec>,
    /// Models drawn over the recording, simulated with the recorded input (expressions for a
    /// transfer function from the signal to the speed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overlays: Vec<String>,
    /// The device's loop rate for the run, Hz (one of [`SAMPLE_RATES`]; the device's own when
    /// omitted). It changes only while the motor is disarmed.
    #[serde(default, rename = "sample-rate", skip_serializing_if = "Option::is_none")]
    pub sample_rate: Option<u16>,
    /// A free-form block: the page shows a form to choose the loop, the signal and its
    /// numbers, the gains, the feed-forward, the duration, the sample rate and the analysis;
    /// the block's fields are the form's starting values.
    #[serde(default, rename = "free-form", skip_serializing_if = "std::ops::Not::not")]
    pub free_form: bool,
}

/// The loop rates a block may ask for, Hz (`docs/protocol.md`, the rate bits of `DeviceHello`).
pub const SAMPLE_RATES: [u16; 6] = [50, 100, 200, 250, 500, 1000];

fn no_analysis() -> Analysis {
    Analysis::None
}

impl ExperimentSpec {
    /// Parses the page JSON and validates.
    pub fn from_json(json: &str) -> Result<ExperimentSpec, SpecError> {
        let spec: ExperimentSpec = serde_json::from_str(json)
            .map_err(|e| SpecError::new(format!("experiment spec JSON: {e}")))?;
        spec.validate()?;
        Ok(spec)
    }

    /// The JSON of the spec.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// The spec as the page carries it in `data-spec` (the caption is on the page as HTML).
    pub fn page_json(&self) -> String {
        ExperimentSpec { caption: String::new(), ..self.clone() }.to_json()
    }

    /// The signal fields that are set, by their block names.
    pub fn signal_fields(&self) -> Vec<&'static str> {
        let all: [(&str, bool); 16] = [
            ("level", self.level.is_some()),
            ("initial", self.initial.is_some()),
            ("final", self.final_value.is_some()),
            ("at", self.at.is_some()),
            ("amplitude", self.amplitude.is_some()),
            ("offset", self.offset.is_some()),
            ("omega", self.omega.is_some()),
            ("omega-end", self.omega_end.is_some()),
            ("chirp-time", self.chirp_time.is_some()),
            ("period", self.period.is_some()),
            ("width", self.width.is_some()),
            ("delay", self.delay.is_some()),
            ("start", self.start.is_some()),
            ("rate", self.rate.is_some()),
            ("end", self.end.is_some()),
            ("per-frequency", self.per_frequency.is_some()),
        ];
        let mut set: Vec<&'static str> =
            all.iter().filter(|(_, on)| *on).map(|(name, _)| *name).collect();
        if !self.frequencies.is_empty() {
            set.push("frequencies");
        }
        set
    }

    /// Checks the block on its own (the names its expressions use are checked by the lab).
    pub fn validate(&self) -> Result<(), SpecError> {
        let err = |m: String| Err(SpecError::new(format!("experiment `{}`: {m}", self.id)));
        if !is_block_id(&self.id) {
            return err(
                "the id must be lowercase letters, digits and `-`, starting with a letter".into()
            );
        }
        if self.title.trim().is_empty() {
            return err("needs a `title`".into());
        }
        let needed = self.signal.fields();
        for f in needed {
            if !self.signal_fields().contains(f) {
                return err(format!("a `{}` signal needs `{f}`", self.signal.name()));
            }
        }
        let optional: &[&str] = match self.signal {
            SignalShape::Step | SignalShape::Ramp => &["at"],
            SignalShape::Sine => &["offset"],
            _ => &[],
        };
        // A free-form block's other fields are the form's starting values for other shapes.
        for f in self.signal_fields() {
            if !self.free_form && !needed.contains(&f) && !optional.contains(&f) {
                return err(format!("`{f}` is not used by a `{}` signal", self.signal.name()));
            }
        }
        if self.signal == SignalShape::Sweep
            && self.frequencies.iter().any(|w| !(w.is_finite() && *w > 0.0))
        {
            return err("every sweep frequency must be a positive number of rad/s".into());
        }
        if self.signal != SignalShape::Sweep && self.duration.is_none() {
            return err("needs a `duration` (seconds to record)".into());
        }
        if self.signal == SignalShape::Chirp {
            if let (Some(Scalar::Number(a)), Some(Scalar::Number(b))) =
                (&self.omega, &self.omega_end)
                && !(*a >= 0.0 && b > a)
            {
                return err(
                    "a chirp's `omega-end` must be above its `omega` (rad/s, from 0 up)".into()
                );
            }
            if let (Some(Scalar::Number(c)), Some(Scalar::Number(d))) =
                (&self.chirp_time, &self.duration)
                && c > d
            {
                return err(
                    "a chirp's `chirp-time` cannot be longer than the run's `duration`".into()
                );
            }
        }
        for (name, v) in [
            ("duration", &self.duration),
            ("per-frequency", &self.per_frequency),
            ("chirp-time", &self.chirp_time),
        ] {
            if let Some(Scalar::Number(x)) = v
                && !(x.is_finite() && *x > 0.0)
            {
                return err(format!("`{name}` must be a positive number of seconds"));
            }
        }
        match self.loop_kind {
            LoopKind::Open => {
                if (!self.free_form && (self.kp.is_some() || self.ki.is_some())) || self.live_gains
                {
                    return err(
                        "`kp`, `ki` and `live-gains` belong to `loop = \"velocity\"`".into()
                    );
                }
            }
            LoopKind::Velocity => {
                if self.kp.is_none() {
                    return err("a velocity loop needs `kp`".into());
                }
            }
            LoopKind::Position => {
                if self.kp.is_none() {
                    return err("a position loop needs `kp`".into());
                }
                if self.live_gains {
                    return err("`live-gains` belongs to `loop = \"velocity\"`".into());
                }
            }
        }
        if self.kd.is_some() && self.loop_kind != LoopKind::Position {
            return err("`kd` belongs to `loop = \"position\"`".into());
        }
        if !self.analysis.shapes().contains(&self.signal) {
            return err(format!(
                "the `{}` analysis does not apply to a `{}` signal",
                self.analysis.name(),
                self.signal.name()
            ));
        }
        for (k, m) in self.measurements.iter().enumerate() {
            if !self.analysis.outputs().contains(&m.output.as_str()) {
                let outputs = self.analysis.outputs().join("`, `");
                return err(if outputs.is_empty() {
                    format!("the `{}` analysis has no outputs to measure", self.analysis.name())
                } else {
                    format!(
                        "measurement `{}`: the `{}` analysis gives `{outputs}`, not `{}`",
                        m.name,
                        self.analysis.name(),
                        m.output
                    )
                });
            }
            if let Some(problem) = crate::name_problem("measurement", &m.name) {
                return err(problem);
            }
            if self.measurements.iter().take(k).any(|o| o.name == m.name) {
                return err(format!("measurement `{}` is named twice", m.name));
            }
        }
        for o in &self.overlays {
            if o.trim().is_empty() {
                return err("an overlay is an expression for a transfer function, not empty".into());
            }
        }
        if let Some(r) = self.sample_rate
            && !SAMPLE_RATES.contains(&r)
        {
            let rates: Vec<String> = SAMPLE_RATES.iter().map(u16::to_string).collect();
            return err(format!("`sample-rate = {r}`: the bench runs at {} Hz", rates.join(", ")));
        }
        Ok(())
    }

    /// Every expression of the block that must evaluate to a number, with its field name.
    pub fn scalars(&self) -> Vec<(&'static str, &Scalar)> {
        let fields: [(&'static str, &Option<Scalar>); 20] = [
            ("duration", &self.duration),
            ("level", &self.level),
            ("initial", &self.initial),
            ("final", &self.final_value),
            ("at", &self.at),
            ("amplitude", &self.amplitude),
            ("offset", &self.offset),
            ("omega", &self.omega),
            ("period", &self.period),
            ("width", &self.width),
            ("delay", &self.delay),
            ("start", &self.start),
            ("rate", &self.rate),
            ("end", &self.end),
            ("per-frequency", &self.per_frequency),
            ("kp", &self.kp),
            ("ki", &self.ki),
            ("kd", &self.kd),
            ("ff-pos", &self.ff_pos),
            ("ff-neg", &self.ff_neg),
        ];
        fields.into_iter().filter_map(|(n, v)| v.as_ref().map(|s| (n, s))).collect()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::panic)]
    use super::*;

    fn step() -> ExperimentSpec {
        serde_json::from_str(
            r#"{"id":"step-07","title":"Step 0 to 7 V","loop":"open","signal":"step",
                "initial":0,"final":7,"at":1,"duration":5,"ff-pos":"V_dead_pos",
                "analysis":"step-fit",
                "measurements":[{"output":"K","name":"K_step07","unit":"rad/s/V"},
                                {"output":"tau","name":"tau_step07","unit":"s"}],
                "overlays":["7*K/(tau*s+1)"]}"#,
        )
        .unwrap()
    }

    #[test]
    fn a_step_experiment_validates_and_round_trips() {
        let e = step();
        e.validate().unwrap();
        assert_eq!(ExperimentSpec::from_json(&e.to_json()).unwrap(), e);
        assert_eq!(e.ff_pos, Some(Scalar::Expr("V_dead_pos".into())));
        let names: Vec<&str> = e.scalars().iter().map(|(n, _)| *n).collect();
        assert_eq!(names, ["duration", "initial", "final", "at", "ff-pos"]);
    }

    #[test]
    fn each_shape_needs_its_fields_and_no_others() {
        let mut e = step();
        e.final_value = None;
        assert!(e.validate().unwrap_err().0.contains("a `step` signal needs `final`"));
        let mut e = step();
        e.omega = Some(Scalar::Number(3.0));
        assert!(e.validate().unwrap_err().0.contains("`omega` is not used by a `step` signal"));
        let mut e = step();
        e.duration = None;
        assert!(e.validate().unwrap_err().0.contains("needs a `duration`"));
    }

    #[test]
    fn analyses_fit_their_signals_and_outputs() {
        let mut e = step();
        e.analysis = Analysis::Breakaway;
        e.measurements.clear();
        assert!(e.validate().unwrap_err().0.contains("`breakaway` analysis does not apply"));
        let mut e = step();
        if let Some(m) = e.measurements.first_mut() {
            m.output = "gain".into();
        }
        let msg = e.validate().unwrap_err().0;
        assert!(msg.contains("gives `K`, `tau`, `y0`, not `gain`"), "{msg}");
        let mut e = step();
        if let Some(m) = e.measurements.first_mut() {
            m.name = "s".into();
        }
        assert!(e.validate().unwrap_err().0.contains("Laplace"));
        let mut e = step();
        let first = e.measurements.first().cloned().unwrap();
        e.measurements.push(MeasurementSpec { output: "tau".into(), ..first });
        assert!(e.validate().unwrap_err().0.contains("named twice"));
    }

    #[test]
    fn loops_take_their_own_gains() {
        let mut e = step();
        e.kp = Some(Scalar::Number(1.0));
        assert!(e.validate().unwrap_err().0.contains("belong to `loop = \"velocity\"`"));
        let mut e = step();
        e.live_gains = true;
        assert!(e.validate().unwrap_err().0.contains("`live-gains` belong to"));
        let mut e = step();
        e.kd = Some(Scalar::Number(0.1));
        assert!(e.validate().unwrap_err().0.contains("`kd` belongs to `loop = \"position\"`"));
        e.loop_kind = LoopKind::Position;
        assert!(e.validate().unwrap_err().0.contains("a position loop needs `kp`"));
        e.kp = Some(Scalar::Number(2.0));
        e.validate().unwrap();
        assert_eq!(LoopKind::Position.unit(), "rad");
        let mut e = step();
        e.loop_kind = LoopKind::Velocity;
        assert!(e.validate().unwrap_err().0.contains("needs `kp`"));
        e.kp = Some(Scalar::Number(1.0));
        e.validate().unwrap();
        assert_eq!(e.loop_kind.unit(), "rad/s");
    }

    #[test]
    fn a_sweep_needs_positive_frequencies() {
        let e: ExperimentSpec = serde_json::from_str(
            r#"{"id":"sweep","title":"t","loop":"open","signal":"sweep","amplitude":7,
                "frequencies":[2,4,7,10,15,20,30],"per-frequency":6,"analysis":"sweep"}"#,
        )
        .unwrap();
        e.validate().unwrap();
        let mut bad = e.clone();
        bad.frequencies.push(-1.0);
        assert!(bad.validate().unwrap_err().0.contains("positive number of rad/s"));
        let unknown = serde_json::from_str::<ExperimentSpec>(
            r#"{"id":"x","title":"t","loop":"open","signal":"sine","amplitude":1,"omega":2,"duraton":3}"#,
        );
        assert!(unknown.is_err());
    }
}
