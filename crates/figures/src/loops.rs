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
use crate::chart::{Axis, Chart, Series, Style};
use crate::format::num;
use crate::model::StepValues;
use crate::palette::Colour;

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
        let (ann, notes, found) = super::markers::step_markers(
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
        found.put_into(&mut out);
        out.put("final_value", yf);
    }
    let e_end = run.e.last().copied().unwrap_or(f64::NAN);
    // The error at the end of the plot is the steady-state error only once the output has
    // settled (into ±2 % of its final value) before the end.
    let settled = final_value(&l.y, &run.reference).is_some_and(|yf| {
        let start = run.t.partition_point(|&v| v < run.reference.at);
        let t_rel: Vec<f64> =
            run.t.get(start..).unwrap_or(&[]).iter().map(|v| v - run.reference.at).collect();
        let y0 = run.y.first().copied().unwrap_or(0.0);
        let opts = sim_core::response::StepInfoOptions {
            y_final: Some(yf),
            y_init: Some(y0),
            ..sim_core::response::StepInfoOptions::default()
        };
        sim_core::response::stepinfo_data(&t_rel, run.y.get(start..).unwrap_or(&[]), &opts)
            .is_ok_and(|i| i.settling_time.is_some())
    });
    if l.stable && !settled {
        let t_end = run.t.last().copied().unwrap_or(0.0);
        let mut line = format!(
            "the output has not settled by the end of the plot (t = {} s), so the steady-state error cannot be read off it yet",
            num(t_end, 3)
        );
        if let Some(th) = &m.ess_theory {
            let theory = th.number(env)?;
            out.put("ess_theory", theory);
            line.push_str(&format!("; theory {} gives {}", th.src, m.y.value(theory)));
        }
        out.notes.push(line);
    }
    if l.stable && settled {
        let mut line = format!(
            "steady-state error e_ss = {} (simulated, at t = {} s)",
            m.y.value(e_end),
            num(run.t.last().copied().unwrap_or(0.0), 3)
        );
        out.put("ess_simulated", e_end);
        if let Some(th) = &m.ess_theory {
            let theory = th.number(env)?;
            out.put("ess_theory", theory);
            let diff = if theory != 0.0 {
                format!("{} % apart", num(100.0 * (e_end - theory).abs() / theory.abs(), 2))
            } else {
                format!("difference {}", num((e_end - theory).abs(), 3))
            };
            line.push_str(&format!("; theory {} gives {} ({diff})", th.src, m.y.value(theory)));
            chart.annotations.push(crate::chart::Annotation::Note {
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
            out.put("u_peak", peak);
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
    use super::*;
    use crate::testutil::{env, model};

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

    #[test]
    fn an_unsettled_loop_reports_no_steady_state_error() {
        // PI with Kp = 0, Ki = 0.5 on 2.42/(0.0705 s + 1): ζ ≈ 1.7, a slow pole near −1.3 1/s,
        // far from settled at 0.8 s (analytic), so the error at the end is no e_ss.
        let m = model(
            r#"{"id":"p","kind":"closed-loop","title":"PI","plant":"K/(tau*s+1)",
            "controller":"pid(Kp, Ki)","reference":{"final":15},"ess_theory":"0","t_final":0.8}"#,
        );
        let e = env(&[("K", 2.42), ("tau", 0.0705), ("Kp", 0.0), ("Ki", 0.5)]);
        let out = m.compute(&e, &Opts::default()).unwrap();
        assert!(out.notes.iter().any(|n| n.contains("has not settled")), "{:?}", out.notes);
        assert_eq!(out.key("ess_simulated"), None);
        assert_eq!(out.key("ess_theory"), Some(0.0));
        // With the designed gains it settles, and the simulated e_ss is the theory's 0.
        let e = env(&[("K", 2.42), ("tau", 0.0705), ("Kp", 0.52), ("Ki", 11.65)]);
        let out = m.compute(&e, &Opts::default()).unwrap();
        assert!(out.key("ess_simulated").unwrap().abs() < 0.02 * 15.0, "{:?}", out.notes);
    }
}
