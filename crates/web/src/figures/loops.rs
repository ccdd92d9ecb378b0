//! The unity-feedback loop: `closed-loop` figures (P / PI control of the motor) and the loop
//! inside closed-loop `ball-beam` figures.
//!
//! With controller C, plant G, sensor H (unity when absent or switched off) and prefilter F:
//! y/r = F·C·G/(1 + C·G·H), u/r = F·C/(1 + C·G·H), e/r = F/(1 + C·G·H), where e = F·r − H·y is
//! what the controller sees.

use loopbook_labs::Marker;
use sim_core::TransferFunction;
use sim_core::analysis::is_stable;
use sim_core::expr::Env;
use sim_core::lti::{feedback, series};

use super::time::{final_value, grid, step_signal, time_axis, window};
use super::{Model, Opts, Output, sim};
use crate::model::StepValues;
use crate::plot::format::num;
use crate::plot::{Axis, Chart, Colour, Series, Style};

/// The loop's transfer functions from the reference.
#[derive(Debug, Clone)]
pub struct Loop {
    pub y: TransferFunction,
    /// `None` when C is improper, so the control effort cannot be simulated.
    pub u: Option<TransferFunction>,
    pub e: TransferFunction,
    pub stable: bool,
}

fn reduce(g: TransferFunction) -> TransferFunction {
    g.minreal(1e-9).unwrap_or(g)
}

/// Builds the loop of a figure.
pub fn build(m: &Model, env: &Env, opts: &Opts) -> Result<Loop, String> {
    let g = m.plant(env, opts)?;
    let c = m.controller.as_ref().ok_or("this figure needs a `controller`")?.system(env)?;
    let one = sim(TransferFunction::gain(1.0, g.domain()))?;
    let h = match (&m.sensor, opts.sensor_on) {
        (Some(h), true) => h.system(env)?,
        _ => one.clone(),
    };
    let f = match &m.prefilter {
        Some(f) => f.system(env)?,
        None => one.clone(),
    };
    let cg = sim(series(&c, &g))?;
    let s = sim(feedback(&one, &sim(series(&cg, &h))?, -1.0))?;
    let y = reduce(sim(series(&f, &sim(series(&cg, &s))?))?);
    let u = reduce(sim(series(&f, &sim(series(&c, &s))?))?);
    let e = reduce(sim(series(&f, &s))?);
    let stable = sim(is_stable(&y))?;
    Ok(Loop { y, u: u.is_proper().then_some(u), e, stable })
}

/// The simulated loop: times, reference, output, error, effort.
#[derive(Debug, Clone)]
pub struct LoopRun {
    pub t: Vec<f64>,
    pub r: Vec<f64>,
    pub y: Vec<f64>,
    pub e: Vec<f64>,
    pub u: Option<Vec<f64>>,
    pub reference: StepValues,
    pub warnings: Vec<String>,
}

/// Simulates the loop's response to the figure's reference step.
pub fn simulate(m: &Model, l: &Loop, env: &Env, points: usize) -> Result<LoopRun, String> {
    let s = m.reference.get(env)?;
    // Half as long again as the automatic window, so the error has settled to a small
    // fraction of its steady value when it is read off at the end.
    let (t_end, warnings) = match m.t_final(env)? {
        Some(t) => (t, Vec::new()),
        None => {
            let (t, w) = window(&l.y, None, 0.0)?;
            (s.at + 1.5 * t, w)
        }
    };
    let t = grid(&l.y, t_end, s.at, points)?;
    let (r, y) = step_signal(&l.y, &t, &s)?;
    let (_, e) = step_signal(&l.e, &t, &s)?;
    let u = match &l.u {
        Some(u) => Some(step_signal(u, &t, &s)?.1),
        None => None,
    };
    Ok(LoopRun { t, r, y, e, u, reference: s, warnings })
}

fn zip(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    t.iter().copied().zip(y.iter().copied()).collect()
}

/// The `closed-loop` figure: r, y and e on one chart, u below, e_ss against theory.
pub fn closed_loop_figure(
    m: &Model,
    env: &Env,
    opts: &Opts,
    points: usize,
) -> Result<Output, String> {
    let l = build(m, env, opts)?;
    let run = simulate(m, &l, env, points)?;
    let mut out = Output { warnings: run.warnings.clone(), ..Output::default() };
    let mut chart = Chart::new(&m.spec.title, time_axis(), Axis::linear(&m.y.name, &m.y.unit));
    let mut r = Series::line("reference r", Colour::Black, zip(&run.t, &run.r));
    r.style = Style::Dashed;
    chart.series.push(r);
    chart.series.push(Series::line("output y", Colour::Blue, zip(&run.t, &run.y)));
    chart.series.push(Series::line("error e", Colour::Vermillion, zip(&run.t, &run.e)));
    if !l.stable {
        out.notes.push("the closed loop is unstable: the output grows without bound".into());
    }
    if let Some(yf) = final_value(&l.y, &run.reference) {
        let y0 = run.y.first().copied().unwrap_or(0.0);
        let (ann, notes, _) = super::markers::step_markers(
            &run.t,
            &run.y,
            run.reference.at,
            y0,
            yf,
            &m.spec.markers,
            &m.y,
        );
        chart.annotations.extend(ann);
        out.notes.extend(notes);
    }
    let e_end = run.e.last().copied().unwrap_or(f64::NAN);
    if l.stable {
        let mut line = format!(
            "steady-state error e_ss = {} (simulated, at t = {} s)",
            m.y.value(e_end),
            num(run.t.last().copied().unwrap_or(0.0), 3)
        );
        if let Some(th) = &m.ess_theory {
            let theory = th.number(env)?;
            let diff = if theory != 0.0 {
                format!("{} % apart", num(100.0 * (e_end - theory).abs() / theory.abs(), 2))
            } else {
                format!("difference {}", num((e_end - theory).abs(), 3))
            };
            line.push_str(&format!("; theory {} gives {} ({diff})", th.src, m.y.value(theory)));
            chart.annotations.push(crate::plot::Annotation::Note {
                lines: vec![
                    format!("e_ss simulated {}", m.y.value(e_end)),
                    format!("e_ss theory {}", m.y.value(theory)),
                ],
            });
        }
        out.notes.push(line);
    }
    out.charts.push(chart);
    match &run.u {
        Some(u) => {
            let mut uc = Chart::new("", time_axis(), Axis::linear(&m.u.name, &m.u.unit));
            uc.y.include_zero = true;
            uc.series.push(Series::line("control effort u", Colour::Orange, zip(&run.t, u)));
            let peak = u.iter().copied().map(f64::abs).fold(0.0, f64::max);
            out.notes.push(format!("largest control effort |u| = {}", m.u.value(peak)));
            out.charts.push(uc);
        }
        None => out.warnings.push("the controller is improper (a pure derivative), so its effort u cannot be simulated; filter the derivative, e.g. Kd*s/(0.01*s + 1)".into()),
    }
    if m.has(Marker::Final) && l.stable {
        out.notes.push(format!(
            "closed-loop DC gain y/r = {}",
            num(sim(sim_core::analysis::dcgain(&l.y))?, 4)
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::super::testutil::{env, model};
    use super::*;

    const P: &str = r#"{"id":"p","kind":"closed-loop","title":"P control","plant":"K/(tau*s+1)",
        "controller":"Kp","reference":{"final":"r_ref"},"ess_theory":"r_ref/(1 + Kp*K)",
        "sensor":"1/(0.05*s+1)","markers":["final"],
        "y_axis":{"name":"ω","unit":"rad/s"},"u_axis":{"name":"voltage","unit":"V"}}"#;

    #[test]
    fn p_control_error_matches_r_over_one_plus_kp_k() {
        // e_ss = r/(1 + Kp·K) for a type-0 plant under P control (final value theorem):
        // 10/(1 + 10·2.42) = 0.3968 rad/s.
        let m = model(P);
        let e = env(&[("K", 2.42), ("tau", 0.0705), ("Kp", 10.0), ("r_ref", 10.0)]);
        let out = m.compute(&e, &Opts::default()).unwrap();
        let err = out.charts[0].series[2].points.last().unwrap().1;
        assert!((err - 10.0 / 25.2).abs() < 1e-3, "{err}");
        let note = out.notes.iter().find(|n| n.starts_with("steady-state error")).unwrap();
        assert!(note.contains("theory r_ref/(1 + Kp*K) gives 0.397 rad/s"), "{note}");
        // u = Kp·e at the end.
        let u = out.charts[1].series[0].points.last().unwrap().1;
        assert!((u - 10.0 * err).abs() < 1e-2);
    }

    #[test]
    fn the_sensor_filter_changes_the_transient_not_the_final_error() {
        let m = model(P);
        let e = env(&[("K", 2.42), ("tau", 0.0705), ("Kp", 10.0), ("r_ref", 10.0)]);
        let with = m.compute(&e, &Opts { sensor_on: true, ..Opts::default() }).unwrap();
        let without = m.compute(&e, &Opts::default()).unwrap();
        let end = |o: &Output| o.charts[0].series[1].points.last().unwrap().1;
        assert!((end(&with) - end(&without)).abs() < 1e-2);
        let peak =
            |o: &Output| o.charts[0].series[1].points.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!(peak(&with) > peak(&without) + 0.1, "the filter's lag adds overshoot");
    }

    #[test]
    fn pi_control_removes_the_error() {
        let m = model(
            r#"{"id":"pi","kind":"closed-loop","title":"PI","plant":"2.42/(0.0705*s+1)",
            "controller":"pid(Kp, Ki)","reference":{"final":10},"t_final":2}"#,
        );
        let out = m.compute(&env(&[("Kp", 0.52), ("Ki", 11.65)]), &Opts::default()).unwrap();
        let err = out.charts[0].series[2].points.last().unwrap().1;
        assert!(err.abs() < 1e-3, "{err}");
    }

    #[test]
    fn an_improper_controller_keeps_the_output_and_warns() {
        let m = model(
            r#"{"id":"pd","kind":"closed-loop","title":"PD","plant":"7/s^2",
            "controller":"Kp + Kd*s","t_final":3}"#,
        );
        let out = m.compute(&env(&[("Kp", 2.82), ("Kd", 0.897)]), &Opts::default()).unwrap();
        assert_eq!(out.charts.len(), 1);
        assert!(out.warnings.iter().any(|w| w.contains("improper")));
    }
}
