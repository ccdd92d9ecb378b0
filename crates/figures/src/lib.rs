//! # loopbook-figures: the figure models
//!
//! From a lab's figure spec and the current values of its parameters and sliders to what a
//! chart draws: [`Model`] is a figure spec with its expressions parsed once, and
//! [`Model::compute`] evaluates them, simulates with sim-core and returns an [`Output`]: the
//! [`Chart`](chart::Chart)s (series, markers, notes), the numbers printed under them, the rows
//! of a frequency table and, for the ball and beam, the animation.
//!
//! Nothing here touches a page or draws a pixel, and nothing here computes a number that
//! sim-core could: the figure modules call sim-core and arrange its results. The browser crate
//! puts the output on the page; the native lab test computes every figure of every lab through
//! this same code.

// A module built with only some figure kinds (a page's own module) leaves the others' code
// unused; the native build, with every kind, is where dead code is caught.
#![cfg_attr(
    not(all(
        feature = "step",
        feature = "sine",
        feature = "freq-table",
        feature = "bode",
        feature = "closed-loop",
        feature = "pzmap",
        feature = "rlocus",
        feature = "ball-beam",
        feature = "nonlinear",
        feature = "phase-portrait",
        feature = "friction",
        feature = "estimator",
        feature = "pi-map",
        feature = "identify"
    )),
    allow(dead_code, unused_imports, unused_variables)
)]
#![cfg_attr(
    test,
    allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)
)]

pub mod beam;
pub mod beyond;
pub mod chart;
pub mod facts;
pub mod format;
pub mod freq;
pub mod layout;
pub mod loops;
pub mod markers;
pub mod model;
pub mod palette;
pub mod plane;
pub mod recording;
pub mod sine;
pub mod time;

use loopbook_labs::{FigureKind, FigureSpec, Marker};
use sim_core::TransferFunction;
use sim_core::expr::Env;

use crate::chart::Chart;
use crate::model::{Expr, Num, Step};

/// Name and unit of a signal.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    pub name: String,
    pub unit: String,
}

impl Signal {
    fn from(a: &Option<loopbook_labs::AxisLabel>, name: &str, unit: &str) -> Signal {
        match a {
            Some(a) => Signal { name: a.name.clone(), unit: a.unit.clone() },
            None => Signal { name: name.into(), unit: unit.into() },
        }
    }

    /// `name (unit)` or just the name.
    pub fn title(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }

    /// A value with this signal's unit.
    pub fn value(&self, v: f64) -> String {
        let n = crate::format::num(v, 3);
        if self.unit.is_empty() { n } else { format!("{n} {}", self.unit) }
    }
}

/// Measured samples imported from a CSV file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measured {
    pub t: Vec<f64>,
    pub u: Option<Vec<f64>>,
    pub y: Vec<f64>,
    pub name: String,
    /// What the reader detected, for the note beside the data: `run.csv: separator ';', …`.
    pub source: String,
}

/// What the page adds to a spec at run time.
#[derive(Debug, Clone, Default)]
pub struct Opts {
    /// The workbench's expression, replacing `plant` on `editable` figures.
    pub plant: Option<Expr>,
    /// Whether the loop includes the `sensor` block (the page offers a switch).
    pub sensor_on: bool,
    /// Frequencies of a `freq-table`, rad/s.
    pub rows: Vec<f64>,
    /// Imported measurements to overlay on a `step` figure.
    pub measured: Option<Measured>,
    /// Samples per simulated response.
    pub points: usize,
}

/// Ball-and-beam animation data.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    pub t: Vec<f64>,
    /// Ball position along the beam, m (0 at the centre).
    pub position: Vec<f64>,
    /// Beam angle, rad.
    pub angle: Vec<f64>,
    pub beam_length: f64,
    pub ball_radius: f64,
}

/// One row of a frequency-response table: sim-core's measurement of a sine run.
pub type FreqRow = sim_core::ident::FreqPoint;

/// What a figure shows for one set of variable values.
#[derive(Debug, Clone, Default)]
pub struct Output {
    pub charts: Vec<Chart>,
    /// Lines printed under the charts (the numbers behind the markers).
    pub notes: Vec<String>,
    /// Warnings from the simulation (an unstable loop, a window cut short).
    pub warnings: Vec<String>,
    pub animation: Option<Animation>,
    pub rows: Vec<FreqRow>,
    /// The numbers the figure shows, by a stable name with its unit (`ess_simulated`,
    /// `ess_theory`, `tau_s`, `cutoff_rad_s`, …): what tests and text alternatives read,
    /// rather than parsing the notes.
    pub key_numbers: Vec<(String, f64)>,
}

impl Output {
    /// A key number by name.
    pub fn key(&self, name: &str) -> Option<f64> {
        self.key_numbers.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }

    pub(crate) fn put(&mut self, name: &str, value: f64) {
        self.key_numbers.push((name.to_owned(), value));
    }
}

/// A figure spec with its expressions parsed.
#[derive(Debug, Clone)]
pub struct Model {
    pub spec: FigureSpec,
    plant: Expr,
    controller: Option<Expr>,
    sensor: Option<Expr>,
    prefilter: Option<Expr>,
    input: Step,
    reference: Step,
    amplitude: Num,
    omega: Option<Num>,
    t_final: Option<Num>,
    ess_theory: Option<Expr>,
    beam_length: Num,
    ball_radius: Num,
    pub y: Signal,
    pub u: Signal,
    /// The `[setup]` of the nonlinear kinds, read by the caller ([`Model::read_setup`] with
    /// serde, or the page's own reader) so that a page without them carries no reader.
    setup: Option<loopbook_labs::setup::Setup>,
    /// A `pi-map`'s iso-overshoot curves with the loop they were computed for (K, τ, filter,
    /// sample time, limit, reference): a drag of the gains does not search them again.
    curves: std::cell::RefCell<Option<CurveCache>>,
}

/// The loop's numbers and, per overshoot target, the curve's points.
type CurveCache = ([f64; 6], Vec<Vec<(f64, f64)>>);

fn opt_expr(e: &Option<String>) -> Result<Option<Expr>, String> {
    e.as_deref().map(Expr::parse).transpose()
}

impl Model {
    /// Parses every expression of the spec.
    pub fn new(spec: FigureSpec) -> Result<Model, String> {
        let (y_default, u_default) = match spec.kind {
            FigureKind::BallBeam => (("ball position", "m"), ("beam angle", "rad")),
            FigureKind::Sine | FigureKind::FreqTable => (("output y", ""), ("input u", "")),
            _ => (("output y", ""), ("control effort u", "")),
        };
        Ok(Model {
            // The kinds that read no plant (or, `nonlinear`, may leave it out) have a unit one.
            plant: Expr::parse(if spec.plant.trim().is_empty() { "1" } else { &spec.plant })?,
            controller: opt_expr(&spec.controller)?,
            sensor: opt_expr(&spec.sensor)?,
            prefilter: opt_expr(&spec.prefilter)?,
            input: Step::new(&spec.input)?,
            reference: Step::new(&spec.reference)?,
            amplitude: Num::opt(&spec.amplitude)?.unwrap_or(Num::Lit(1.0)),
            omega: Num::opt(&spec.omega)?,
            t_final: Num::opt(&spec.t_final)?,
            ess_theory: opt_expr(&spec.ess_theory)?,
            beam_length: Num::opt(&spec.beam_length)?.unwrap_or(Num::Lit(1.0)),
            ball_radius: Num::opt(&spec.ball_radius)?.unwrap_or(Num::Lit(0.02)),
            y: Signal::from(&spec.y_axis, y_default.0, y_default.1),
            u: Signal::from(&spec.u_axis, u_default.0, u_default.1),
            spec,
            setup: None,
            curves: std::cell::RefCell::new(None),
        })
    }

    /// Gives the figure its `[setup]`, read from the spec's JSON by the caller.
    ///
    /// # Errors
    /// A setup of another kind.
    pub fn set_setup(&mut self, setup: loopbook_labs::setup::Setup) -> Result<(), String> {
        if setup.kind() != self.spec.kind {
            return Err(format!(
                "a `{}` setup given to a `{}` figure",
                setup.kind(),
                self.spec.kind
            ));
        }
        self.setup = Some(setup);
        Ok(())
    }

    /// Reads the spec's `[setup]` with serde (the native callers: the tests, the CLI); a kind
    /// without one is left as it is.
    ///
    /// # Errors
    /// A setup that does not read or check.
    pub fn read_setup(&mut self) -> Result<(), String> {
        if loopbook_labs::setup::Setup::needed(self.spec.kind) {
            let s = loopbook_labs::setup::Setup::parse(self.spec.kind, &self.spec.setup)
                .map_err(|e| e.0)?;
            self.setup = Some(s);
        }
        Ok(())
    }

    pub fn has(&self, m: Marker) -> bool {
        self.spec.markers.contains(&m)
    }

    /// The plant, or the workbench's system on an editable figure.
    fn plant(&self, env: &Env, opts: &Opts) -> Result<TransferFunction, String> {
        match (&opts.plant, self.spec.editable) {
            (Some(p), true) => p.system(env),
            _ => self.plant.system(env),
        }
    }

    fn t_final(&self, env: &Env) -> Result<Option<f64>, String> {
        match &self.t_final {
            Some(n) => {
                let t = n.get(env)?;
                if t.is_finite() && t > 0.0 {
                    Ok(Some(t))
                } else {
                    Err(format!("the simulated time must be positive (it is {t} s)"))
                }
            }
            None => Ok(None),
        }
    }

    /// Simulates and builds the charts.
    pub fn compute(&self, env: &Env, opts: &Opts) -> Result<Output, String> {
        let points = if opts.points == 0 { 2000 } else { opts.points };
        match self.spec.kind {
            #[cfg(feature = "step")]
            FigureKind::Step => time::step_figure(self, env, opts, points),
            #[cfg(feature = "sine")]
            FigureKind::Sine => sine::sine_figure(self, env, opts, points),
            #[cfg(feature = "freq-table")]
            FigureKind::FreqTable => freq::table_figure(self, env, opts),
            #[cfg(feature = "bode")]
            FigureKind::Bode => freq::bode_figure(self, env, opts, points),
            #[cfg(feature = "closed-loop")]
            FigureKind::ClosedLoop => loops::closed_loop_figure(self, env, opts, points),
            #[cfg(feature = "pzmap")]
            FigureKind::Pzmap => plane::pzmap_figure(self, env, opts),
            #[cfg(feature = "rlocus")]
            FigureKind::Rlocus => plane::rlocus_figure(self, env, opts),
            #[cfg(feature = "ball-beam")]
            FigureKind::BallBeam => beam::ball_beam_figure(self, env, opts, points),
            #[cfg(feature = "nonlinear")]
            FigureKind::Nonlinear => beyond::nonlinear_figure(self, env),
            #[cfg(feature = "phase-portrait")]
            FigureKind::PhasePortrait => beyond::portrait_figure(self, env),
            #[cfg(feature = "friction")]
            FigureKind::Friction => beyond::friction_figure(self, env),
            #[cfg(feature = "estimator")]
            FigureKind::Estimator => beyond::estimator_figure(self, env),
            #[cfg(feature = "pi-map")]
            FigureKind::PiMap => beyond::design_figure(self, env),
            #[cfg(feature = "identify")]
            FigureKind::Identify => beyond::identify_figure(self, env),
            #[cfg(not(all(
                feature = "step",
                feature = "sine",
                feature = "freq-table",
                feature = "bode",
                feature = "closed-loop",
                feature = "pzmap",
                feature = "rlocus",
                feature = "ball-beam",
                feature = "nonlinear",
                feature = "phase-portrait",
                feature = "friction",
                feature = "estimator",
                feature = "pi-map",
                feature = "identify"
            )))]
            #[allow(unreachable_patterns)]
            kind => Err(format!(
                "this page's module was built without `{}` figures: rebuild the site with `cargo xtask build`",
                kind.name()
            )),
        }
    }
}

/// A sim-core error as text.
pub(crate) fn sim<T>(r: sim_core::Result<T>) -> Result<T, String> {
    r.map_err(|e| e.to_string())
}

/// Helpers for the figure modules' tests.
#[cfg(test)]
pub(crate) mod testutil {
    #![allow(clippy::unwrap_used)]
    use super::*;

    pub fn model(json: &str) -> Model {
        Model::new(FigureSpec::from_json(json).unwrap()).unwrap()
    }

    pub fn env(pairs: &[(&str, f64)]) -> Env {
        pairs.iter().map(|(k, v)| (k.to_string(), *v)).collect()
    }
}
