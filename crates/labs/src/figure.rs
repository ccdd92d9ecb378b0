//! Figure blocks: a kind from a fixed vocabulary, the model as expressions, sliders, markers.

use crate::{Scalar, SpecError, is_block_id};
use serde::{Deserialize, Serialize};
use std::fmt;

/// The fixed vocabulary of interactive figures. The web crate draws each one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FigureKind {
    /// Step response of `plant`, with optional markers.
    Step,
    /// Response of `plant` to a sine of frequency `omega` (lsim), input and output overlaid.
    Sine,
    /// Frequency-response table: each row a simulated sine run, plotted on Bode axes.
    FreqTable,
    /// Bode magnitude (dB) and phase (deg) of `plant`.
    Bode,
    /// Unity-feedback loop of `controller` and `plant`, optional `sensor` and `prefilter`.
    ClosedLoop,
    /// Poles and zeros of `plant` in the s-plane.
    Pzmap,
    /// Root locus of `1 + k·plant` for the gain `gain` over `gain_range`.
    Rlocus,
    /// The ball rolling on the tilting beam, driven by the simulated response.
    BallBeam,
    /// A block model (nonlinear, sampled-data) simulated over time, with `plant` as its
    /// linearisation driven by one of its signals (`[setup]`: [`crate::setup::NonlinearSetup`]).
    Nonlinear,
    /// Two signals of a block model against each other, one trajectory per starting point.
    PhasePortrait,
    /// Friction against speed: Coulomb, breakaway, viscous and Stribeck.
    Friction,
    /// The Kalman and the complementary filter of a tilt angle on simulated IMU data.
    Estimator,
    /// The (Kp, Ki) plane of the sampled PI loop: iso-overshoot curves and the chosen gains.
    PiMap,
    /// Data measured from `plant` with noise, and an ARX model identified from them.
    Identify,
}

impl FigureKind {
    /// Every kind, in documentation order.
    pub const ALL: [FigureKind; 14] = [
        FigureKind::Step,
        FigureKind::Sine,
        FigureKind::FreqTable,
        FigureKind::Bode,
        FigureKind::ClosedLoop,
        FigureKind::Pzmap,
        FigureKind::Rlocus,
        FigureKind::BallBeam,
        FigureKind::Nonlinear,
        FigureKind::PhasePortrait,
        FigureKind::Friction,
        FigureKind::Estimator,
        FigureKind::PiMap,
        FigureKind::Identify,
    ];

    /// The name used in the block (`kind = "freq-table"`).
    pub fn name(self) -> &'static str {
        match self {
            FigureKind::Step => "step",
            FigureKind::Sine => "sine",
            FigureKind::FreqTable => "freq-table",
            FigureKind::Bode => "bode",
            FigureKind::ClosedLoop => "closed-loop",
            FigureKind::Pzmap => "pzmap",
            FigureKind::Rlocus => "rlocus",
            FigureKind::BallBeam => "ball-beam",
            FigureKind::Nonlinear => "nonlinear",
            FigureKind::PhasePortrait => "phase-portrait",
            FigureKind::Friction => "friction",
            FigureKind::Estimator => "estimator",
            FigureKind::PiMap => "pi-map",
            FigureKind::Identify => "identify",
        }
    }

    /// The optional fields this kind reads, besides the common ones
    /// (`id`, `kind`, `title`, `caption`, `sliders`) and `plant`.
    pub fn fields(self) -> &'static [&'static str] {
        match self {
            FigureKind::Step => {
                &["input", "markers", "t_final", "y_axis", "u_axis", "editable", "csv_overlay"]
            }
            FigureKind::Sine => &["omega", "amplitude", "t_final", "y_axis", "u_axis", "editable"],
            FigureKind::FreqTable => {
                &["amplitude", "frequencies", "w_range", "markers", "y_axis", "u_axis"]
            }
            FigureKind::Bode => &["w_range", "markers", "editable"],
            FigureKind::ClosedLoop => &[
                "controller",
                "sensor",
                "prefilter",
                "reference",
                "ess_theory",
                "markers",
                "t_final",
                "y_axis",
                "u_axis",
            ],
            FigureKind::Pzmap => &["editable"],
            FigureKind::Rlocus => &["gain", "gain_range", "editable"],
            FigureKind::BallBeam => &[
                "controller",
                "sensor",
                "prefilter",
                "reference",
                "input",
                "t_final",
                "beam_length",
                "ball_radius",
                "y_axis",
                "u_axis",
            ],
            FigureKind::Nonlinear | FigureKind::Identify => &["setup", "y_axis", "u_axis"],
            FigureKind::PhasePortrait
            | FigureKind::Friction
            | FigureKind::Estimator
            | FigureKind::PiMap => &["setup"],
        }
    }

    /// The markers this kind can draw.
    pub fn markers(self) -> &'static [Marker] {
        use Marker::*;
        match self {
            FigureKind::Step | FigureKind::ClosedLoop => {
                &[Final, Tau, Rise, Settling, Overshoot, Peak]
            }
            FigureKind::Bode => &[Cutoff, Margins],
            FigureKind::FreqTable => &[Cutoff],
            _ => &[],
        }
    }
}

impl fmt::Display for FigureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An annotation drawn on a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Marker {
    /// The final value (asymptote) and the steady-state gain.
    Final,
    /// The time constant: where the response has covered 63.2 % of its change.
    Tau,
    /// Rise time, 10 % → 90 % of the change.
    Rise,
    /// The ±2 % settling band and the settling time.
    Settling,
    /// Percent overshoot.
    Overshoot,
    /// The peak value and peak time.
    Peak,
    /// The −3 dB cutoff (bandwidth) frequency.
    Cutoff,
    /// Gain and phase margins, with their crossover frequencies.
    Margins,
}

impl Marker {
    /// Every marker, in documentation order.
    pub const ALL: [Marker; 8] = [
        Marker::Final,
        Marker::Tau,
        Marker::Rise,
        Marker::Settling,
        Marker::Overshoot,
        Marker::Peak,
        Marker::Cutoff,
        Marker::Margins,
    ];

    /// The name used in the block.
    pub fn name(self) -> &'static str {
        match self {
            Marker::Final => "final",
            Marker::Tau => "tau",
            Marker::Rise => "rise",
            Marker::Settling => "settling",
            Marker::Overshoot => "overshoot",
            Marker::Peak => "peak",
            Marker::Cutoff => "cutoff",
            Marker::Margins => "margins",
        }
    }
}

/// A step signal: `initial` until time `at`, then `final`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepSignal {
    /// Value before the step (default 0).
    #[serde(default = "zero")]
    pub initial: Scalar,
    /// Value after the step (default 1).
    #[serde(rename = "final", default = "one")]
    pub final_value: Scalar,
    /// Time of the step in seconds (default 0).
    #[serde(default = "zero")]
    pub at: Scalar,
}

fn zero() -> Scalar {
    Scalar::Number(0.0)
}
fn one() -> Scalar {
    Scalar::Number(1.0)
}

impl Default for StepSignal {
    fn default() -> Self {
        StepSignal { initial: zero(), final_value: one(), at: zero() }
    }
}

/// Name and unit of a plotted signal, for axis labels and the legend.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisLabel {
    /// What the signal is, e.g. `"angular velocity ω"`.
    pub name: String,
    /// Its unit, e.g. `"rad/s"`.
    #[serde(default)]
    pub unit: String,
}

/// A slider the student drags; its value is a variable in the figure's expressions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Slider {
    /// Variable name. A slider shadows a lab parameter of the same name inside its figure.
    pub name: String,
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
    /// Increment.
    pub step: f64,
    /// Unit shown next to the value.
    #[serde(default)]
    pub unit: String,
    /// Label shown instead of the name (Unicode allowed, e.g. `"τ"`).
    #[serde(default)]
    pub label: String,
    /// Starting value: a number or an expression over the parameters. When omitted the slider
    /// starts at the lab parameter of the same name (the student's variant).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default: Option<Scalar>,
    /// Logarithmic travel (for frequencies).
    #[serde(default, skip_serializing_if = "is_false")]
    pub log: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// A figure block.
///
/// One flat record for all kinds; [`FigureSpec::validate`] checks that each kind gets the fields
/// it needs and no field it would ignore.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    /// Unique within the lab; the element id is `fig-<id>`.
    pub id: String,
    /// What to draw.
    pub kind: FigureKind,
    /// Plot title.
    pub title: String,
    /// Markdown shown under the figure.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub caption: String,
    /// The system, as an expression over parameters and sliders (for `rlocus`: the open loop
    /// L(s) without the gain; for `nonlinear`: the linearisation, optional; not read by
    /// `phase-portrait`, `friction`, `estimator` and `pi-map`).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub plant: String,
    /// Controller C(s) in the forward path (`closed-loop`, `ball-beam`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<String>,
    /// Sensor H(s) in the feedback path; unity when omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<String>,
    /// Prefilter F(s) applied to the reference before the loop; unity when omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prefilter: Option<String>,
    /// Open-loop input step (`step`, open-loop `ball-beam`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<StepSignal>,
    /// Reference step of a loop (`closed-loop`, closed-loop `ball-beam`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<StepSignal>,
    /// Sine input amplitude (`sine`, `freq-table`); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<Scalar>,
    /// Sine frequency in rad/s (`sine`), usually a slider name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<Scalar>,
    /// Starting rows of a `freq-table`, rad/s.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frequencies: Vec<f64>,
    /// Frequency axis `[lo, hi]` in rad/s (`bode`, `freq-table`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w_range: Option<[f64; 2]>,
    /// Name of the loop gain swept by `rlocus`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<String>,
    /// Range `[lo, hi]` of that gain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain_range: Option<[f64; 2]>,
    /// Expression for the theoretical steady-state error, compared with the simulated one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ess_theory: Option<String>,
    /// Annotations to draw.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub markers: Vec<Marker>,
    /// Sliders.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sliders: Vec<Slider>,
    /// End of the simulated time in seconds; the page picks one when omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_final: Option<Scalar>,
    /// Output signal name and unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_axis: Option<AxisLabel>,
    /// Input / control-effort signal name and unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_axis: Option<AxisLabel>,
    /// Beam length in metres (`ball-beam`), the ball's travel is ±length/2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam_length: Option<Scalar>,
    /// Ball radius in metres (`ball-beam`), for drawing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ball_radius: Option<Scalar>,
    /// The workbench's expression box replaces `plant`.
    #[serde(default, skip_serializing_if = "is_false")]
    pub editable: bool,
    /// Offer "import CSV" to overlay measured (t, y) or (t, u, y) data (`step`).
    #[serde(default, skip_serializing_if = "is_false")]
    pub csv_overlay: bool,
    /// The `[setup]` table of the kinds that have one, as JSON text (the renderer converts the
    /// block's table; [`crate::setup::Setup::parse`] reads it).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub setup: String,
}

impl FigureSpec {
    /// Parses a figure spec from JSON (the `data-spec` attribute) and validates it.
    pub fn from_json(json: &str) -> Result<FigureSpec, SpecError> {
        let spec: FigureSpec = serde_json::from_str(json)
            .map_err(|e| SpecError::new(format!("figure spec JSON: {e}")))?;
        spec.validate()?;
        Ok(spec)
    }

    /// The spec as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// The spec as the page carries it in `data-spec`: the caption is on the page already as
    /// HTML, so the JSON leaves it out.
    pub fn page_json(&self) -> String {
        FigureSpec { caption: String::new(), ..self.clone() }.to_json()
    }

    /// The optional fields that are set, by their block names.
    pub fn present_fields(&self) -> Vec<&'static str> {
        let mut f = Vec::new();
        let mut add = |set: bool, name: &'static str| {
            if set {
                f.push(name);
            }
        };
        add(self.controller.is_some(), "controller");
        add(self.sensor.is_some(), "sensor");
        add(self.prefilter.is_some(), "prefilter");
        add(self.input.is_some(), "input");
        add(self.reference.is_some(), "reference");
        add(self.amplitude.is_some(), "amplitude");
        add(self.omega.is_some(), "omega");
        add(!self.frequencies.is_empty(), "frequencies");
        add(self.w_range.is_some(), "w_range");
        add(self.gain.is_some(), "gain");
        add(self.gain_range.is_some(), "gain_range");
        add(self.ess_theory.is_some(), "ess_theory");
        add(!self.markers.is_empty(), "markers");
        add(self.t_final.is_some(), "t_final");
        add(self.y_axis.is_some(), "y_axis");
        add(self.u_axis.is_some(), "u_axis");
        add(self.beam_length.is_some(), "beam_length");
        add(self.ball_radius.is_some(), "ball_radius");
        add(self.editable, "editable");
        add(self.csv_overlay, "csv_overlay");
        add(!self.setup.is_empty(), "setup");
        f
    }

    /// Every expression of the figure with the field it came from, for evaluation checks.
    pub fn expressions(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if !self.plant.is_empty() {
            out.push(("plant", self.plant.clone()));
        }
        let opt = |name: &'static str, e: &Option<String>, out: &mut Vec<_>| {
            if let Some(e) = e {
                out.push((name, e.clone()));
            }
        };
        opt("controller", &self.controller, &mut out);
        opt("sensor", &self.sensor, &mut out);
        opt("prefilter", &self.prefilter, &mut out);
        opt("ess_theory", &self.ess_theory, &mut out);
        for (name, s) in self.scalars() {
            if let Scalar::Expr(e) = s {
                out.push((name, e.clone()));
            }
        }
        out
    }

    /// The numeric fields that may be expressions.
    pub fn scalars(&self) -> Vec<(&'static str, &Scalar)> {
        let mut out = Vec::new();
        for (prefix, sig) in [("input", &self.input), ("reference", &self.reference)] {
            if let Some(sig) = sig {
                let names: [&'static str; 3] = if prefix == "input" {
                    ["input.initial", "input.final", "input.at"]
                } else {
                    ["reference.initial", "reference.final", "reference.at"]
                };
                out.push((names[0], &sig.initial));
                out.push((names[1], &sig.final_value));
                out.push((names[2], &sig.at));
            }
        }
        let single = [
            ("amplitude", &self.amplitude),
            ("omega", &self.omega),
            ("t_final", &self.t_final),
            ("beam_length", &self.beam_length),
            ("ball_radius", &self.ball_radius),
        ];
        for (name, s) in single {
            if let Some(s) = s {
                out.push((name, s));
            }
        }
        for s in &self.sliders {
            if let Some(d) = &s.default {
                out.push(("sliders.default", d));
            }
        }
        out
    }

    /// Checks the spec on its own (parameters are checked by the renderer, which knows them).
    pub fn validate(&self) -> Result<(), SpecError> {
        let err = |m: String| Err(SpecError::new(format!("figure `{}`: {m}", self.id)));
        if !is_block_id(&self.id) {
            return Err(SpecError::new(format!(
                "figure id `{}` must be lowercase letters, digits and `-`, starting with a letter",
                self.id
            )));
        }
        if self.title.trim().is_empty() {
            return err("needs a `title`".into());
        }
        let no_plant = matches!(
            self.kind,
            FigureKind::PhasePortrait
                | FigureKind::Friction
                | FigureKind::Estimator
                | FigureKind::PiMap
        );
        if no_plant && !self.plant.is_empty() {
            return err(format!("kind `{}` does not read `plant`", self.kind));
        }
        if !no_plant && self.kind != FigureKind::Nonlinear && self.plant.trim().is_empty() {
            return err("needs a `plant` expression".into());
        }
        if crate::setup::Setup::needed(self.kind) && self.setup.trim().is_empty() {
            return err(format!("kind `{}` needs a `[setup]` table", self.kind));
        }
        let allowed = self.kind.fields();
        for field in self.present_fields() {
            if !allowed.contains(&field) {
                return err(format!(
                    "field `{field}` is not used by kind `{}` (it reads: plant, {})",
                    self.kind,
                    allowed.join(", ")
                ));
            }
        }
        for m in &self.markers {
            if !self.kind.markers().contains(m) {
                let ok: Vec<&str> = self.kind.markers().iter().map(|m| m.name()).collect();
                return err(format!(
                    "marker `{}` is not drawn by kind `{}` (available: {})",
                    m.name(),
                    self.kind,
                    if ok.is_empty() { "none".to_string() } else { ok.join(", ") }
                ));
            }
        }
        for (name, s) in self.scalars() {
            s.check(name).or_else(|e| err(e.0))?;
        }
        for (name, e) in [
            ("controller", &self.controller),
            ("sensor", &self.sensor),
            ("prefilter", &self.prefilter),
            ("ess_theory", &self.ess_theory),
        ] {
            if e.as_ref().is_some_and(|e| e.trim().is_empty()) {
                return err(format!("`{name}` is empty"));
            }
        }
        match self.kind {
            FigureKind::Sine if self.omega.is_none() => {
                return err(
                    "kind `sine` needs `omega` (rad/s), usually the name of a slider".into()
                );
            }
            FigureKind::ClosedLoop if self.controller.is_none() => {
                return err(
                    "kind `closed-loop` needs a `controller` expression, e.g. \"Kp\"".into()
                );
            }
            FigureKind::Rlocus if self.gain.is_none() || self.gain_range.is_none() => {
                return err(
                    "kind `rlocus` needs `gain` (a name) and `gain_range = [lo, hi]`".into()
                );
            }
            FigureKind::BallBeam if self.controller.is_some() && self.input.is_some() => {
                return err(
                    "a closed-loop `ball-beam` (with `controller`) takes `reference`, not \
                            `input`"
                        .into(),
                );
            }
            FigureKind::BallBeam if self.controller.is_none() && self.reference.is_some() => {
                return err("an open-loop `ball-beam` (no `controller`) takes `input` (the beam \
                            angle), not `reference`"
                    .into());
            }
            _ => {}
        }
        if let Some(g) = &self.gain
            && let Some(problem) = crate::name_problem("gain", g)
        {
            return err(problem);
        }
        for (name, range) in [("w_range", self.w_range), ("gain_range", self.gain_range)] {
            if let Some([lo, hi]) = range {
                let positive = name == "w_range";
                if !(lo.is_finite() && hi.is_finite() && lo < hi) || (positive && lo <= 0.0) {
                    return err(format!(
                        "`{name} = [{lo}, {hi}]` needs finite numbers with lo < hi{}",
                        if positive { " and lo > 0" } else { "" }
                    ));
                }
            }
        }
        if let Some(w) = self.frequencies.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
            return err(format!("frequency {w} in `frequencies` must be positive (rad/s)"));
        }
        // A figure has a few sliders: the quadratic check for repeats is cheaper here than a
        // set, whose B-tree code the page's wasm module would have to carry.
        for (k, s) in self.sliders.iter().enumerate() {
            if let Some(problem) = crate::name_problem("slider", &s.name) {
                return err(problem);
            }
            if self.sliders.iter().take(k).any(|o| o.name == s.name) {
                return err(format!("slider `{}` is declared twice", s.name));
            }
            if !(s.min.is_finite() && s.max.is_finite() && s.min < s.max) {
                return err(format!("slider `{}` needs min < max", s.name));
            }
            if !(s.step.is_finite() && s.step > 0.0 && s.step <= s.max - s.min) {
                return err(format!(
                    "slider `{}` needs 0 < step ≤ max − min (step = {})",
                    s.name, s.step
                ));
            }
            if s.log && s.min <= 0.0 {
                return err(format!("slider `{}` is logarithmic, so min must be > 0", s.name));
            }
            if let Some(Scalar::Number(d)) = s.default
                && !(s.min <= d && d <= s.max)
            {
                return err(format!(
                    "slider `{}` default {d} is outside [{}, {}]",
                    s.name, s.min, s.max
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::panic)]
    use super::*;

    fn step() -> FigureSpec {
        serde_json::from_str(
            r#"{"id":"s","kind":"step","title":"t","plant":"K/(tau*s+1)",
                "markers":["final","tau"],"input":{"final":7},
                "sliders":[{"name":"K","min":0.5,"max":5,"step":0.01,"default":2.42}]}"#,
        )
        .unwrap()
    }

    #[test]
    fn a_valid_step_figure_round_trips() {
        let f = step();
        f.validate().unwrap();
        assert_eq!(f.input.as_ref().unwrap().final_value, Scalar::Number(7.0));
        assert_eq!(f.input.as_ref().unwrap().initial, Scalar::Number(0.0));
        let again = FigureSpec::from_json(&f.to_json()).unwrap();
        assert_eq!(again, f);
    }

    #[test]
    fn fields_foreign_to_the_kind_are_rejected() {
        let mut f = step();
        f.controller = Some("Kp".into());
        let e = f.validate().unwrap_err().0;
        assert!(e.contains("`controller` is not used by kind `step`"), "{e}");
    }

    #[test]
    fn markers_foreign_to_the_kind_are_rejected() {
        let mut f = step();
        f.markers.push(Marker::Cutoff);
        assert!(f.validate().unwrap_err().0.contains("marker `cutoff`"));
    }

    #[test]
    fn slider_defaults_out_of_range_are_rejected() {
        let mut f = step();
        if let Some(s) = f.sliders.first_mut() {
            s.default = Some(Scalar::Number(9.0));
        }
        assert!(f.validate().unwrap_err().0.contains("outside"));
    }

    #[test]
    fn sliders_named_as_the_language_names_are_rejected() {
        // A slider `s` or `pi` would be read as the Laplace variable or as π, its value ignored.
        for name in ["s", "pi"] {
            let mut f = step();
            if let Some(sl) = f.sliders.first_mut() {
                sl.name = name.into();
            }
            let e = f.validate().unwrap_err().0;
            assert!(e.contains(&format!("slider name `{name}`: `{name}` is")), "{e}");
        }
        let mut f = step();
        f.sliders.clear();
        assert!(f.validate().is_ok());
    }

    #[test]
    fn repeated_slider_names_are_rejected() {
        let mut f = step();
        assert!(f.validate().is_ok());
        let first = f.sliders.first().cloned().unwrap();
        f.sliders.push(first.clone());
        let e = f.validate().unwrap_err().0;
        assert!(e.contains(&format!("slider `{}` is declared twice", first.name)), "{e}");
    }

    #[test]
    fn unknown_fields_and_kinds_are_rejected() {
        assert!(
            serde_json::from_str::<FigureSpec>(
                r#"{"id":"s","kind":"step","title":"t","plant":"1/s","marker":["final"]}"#
            )
            .is_err()
        );
        assert!(
            serde_json::from_str::<FigureSpec>(
                r#"{"id":"s","kind":"nyquist","title":"t","plant":"1/s"}"#
            )
            .is_err()
        );
    }

    #[test]
    fn every_kind_name_parses() {
        for k in FigureKind::ALL {
            let json = format!("\"{}\"", k.name());
            assert_eq!(serde_json::from_str::<FigureKind>(&json).unwrap(), k);
        }
        for m in Marker::ALL {
            let json = format!("\"{}\"", m.name());
            assert_eq!(serde_json::from_str::<Marker>(&json).unwrap(), m);
        }
    }

    /// The names serde lists for an unknown variant, in declaration order.
    fn serde_names<T: serde::de::DeserializeOwned>() -> Vec<String> {
        let Err(e) = serde_json::from_str::<T>("\"?\"") else { panic!("`?` was read") };
        let e = e.to_string();
        let list = e.split("expected one of ").nth(1).unwrap();
        list.split(", ").map(|n| n.split('`').nth(1).unwrap().to_string()).collect()
    }

    #[test]
    fn the_lists_of_kinds_and_markers_are_complete() {
        let kinds: Vec<String> = FigureKind::ALL.iter().map(|k| k.name().to_string()).collect();
        assert_eq!(kinds, serde_names::<FigureKind>());
        let markers: Vec<String> = Marker::ALL.iter().map(|m| m.name().to_string()).collect();
        assert_eq!(markers, serde_names::<Marker>());
    }
}
