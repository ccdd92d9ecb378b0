//! Figures: from a lab's figure spec and the current variable values to charts.
//!
//! [`Model`] is a figure spec with its expressions parsed once. [`Model::compute`] evaluates
//! them with the parameters and sliders, simulates with sim-core and returns [`Output`]: the
//! charts to draw, the numbers to print under them and, for the ball and beam, the animation.
//! Nothing here touches the page, so every kind is tested natively; `widget` puts them on the
//! page.

pub mod beam;
pub mod freq;
pub mod loops;
pub mod markers;
pub mod plane;
pub mod sine;
pub mod time;
pub mod widget;

use loopbook_labs::{FigureKind, FigureSpec, Marker};
use sim_core::TransferFunction;
use sim_core::expr::Env;

use crate::model::{Expr, Num, Step};
use crate::plot::Chart;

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
        let n = crate::plot::format::num(v, 3);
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

/// One row of a frequency-response table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreqRow {
    pub w: f64,
    pub amp_in: f64,
    pub max_out: f64,
    pub amp_out: f64,
    pub delay: f64,
    pub gain: f64,
    pub gain_db: f64,
    pub phase_deg: f64,
}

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
}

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
            plant: Expr::parse(&spec.plant)?,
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
        })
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
            FigureKind::Step => time::step_figure(self, env, opts, points),
            FigureKind::Sine => sine::sine_figure(self, env, opts, points),
            FigureKind::FreqTable => freq::table_figure(self, env, opts),
            FigureKind::Bode => freq::bode_figure(self, env, opts, points),
            FigureKind::ClosedLoop => loops::closed_loop_figure(self, env, opts, points),
            FigureKind::Pzmap => plane::pzmap_figure(self, env, opts),
            FigureKind::Rlocus => plane::rlocus_figure(self, env, opts),
            FigureKind::BallBeam => beam::ball_beam_figure(self, env, opts, points),
        }
    }
}

/// A sim-core error as text.
pub(crate) fn sim<T>(r: sim_core::Result<T>) -> Result<T, String> {
    r.map_err(|e| e.to_string())
}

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
