//! Time responses for the figures: the window, the sample grid, a step signal's response from
//! rest, and the `step` figure.

use sim_core::TransferFunction;
use sim_core::analysis::{dcgain, is_stable};
use sim_core::expr::Env;
use sim_core::response::{Hold, StepInfoOptions, auto_time, lsim, stepinfo_data};

use super::{Measured, Model, Opts, Output, sim};
use crate::chart::{Axis, Chart, Series, Shape};
use crate::format::num;
use crate::model::StepValues;
use crate::palette::Colour;

/// Longest sample count of one simulated response.
pub const MAX_POINTS: usize = 20_000;

/// The end of the window: the spec's `t_final`, or the step time plus sim-core's automatic
/// window for `g`. Returns it with sim-core's warnings.
pub fn window(
    g: &TransferFunction,
    t_final: Option<f64>,
    at: f64,
) -> Result<(f64, Vec<String>), String> {
    match t_final {
        Some(t) => Ok((t, Vec::new())),
        None => {
            let (t, _, warnings) = sim(auto_time(g))?;
            Ok((at + t, warnings.iter().map(ToString::to_string).collect()))
        }
    }
}

/// About `points + 1` evenly spaced times from 0 to `t_end`, with the step time `at` on the
/// grid (for a discrete system, its sample times).
pub fn grid(g: &TransferFunction, t_end: f64, at: f64, points: usize) -> Result<Vec<f64>, String> {
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(format!("the simulated time must be positive (it is {t_end} s)"));
    }
    let (dt, n) = match g.domain().ts() {
        Some(ts) => {
            let n = (t_end / ts).floor() as usize;
            if n > MAX_POINTS {
                return Err(format!(
                    "{} s at a sample time of {ts} s is more than {MAX_POINTS} samples; shorten the window",
                    num(t_end, 3)
                ));
            }
            (ts, n.max(1))
        }
        None => {
            let points = points.clamp(1, MAX_POINTS);
            let mut dt = t_end / points as f64;
            if at > 0.0 && at < t_end {
                let k = (at / dt).round().max(1.0);
                dt = at / k;
            }
            (dt, ((t_end / dt).round() as usize).clamp(1, MAX_POINTS))
        }
    };
    Ok((0..=n).map(|k| k as f64 * dt).collect())
}

/// The response of `g` to a step signal, starting at rest at the signal's initial value:
/// `y = initial·dcgain(g) + lsim(g, final − initial from the step time on)`.
pub fn step_signal(
    g: &TransferFunction,
    t: &[f64],
    s: &StepValues,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let u: Vec<f64> =
        t.iter().map(|&tk| if tk + 1e-12 >= s.at { s.final_value } else { s.initial }).collect();
    let du: Vec<f64> = u.iter().map(|v| v - s.initial).collect();
    let y0 = if s.initial == 0.0 {
        0.0
    } else {
        let k = sim(dcgain(g))?;
        if !k.is_finite() {
            return Err(format!(
                "this system has no steady state at the starting value {} (it integrates or is unstable); start the step from 0",
                num(s.initial, 3)
            ));
        }
        s.initial * k
    };
    let r = sim(lsim(g, t, &du, Hold::Zoh))?;
    Ok((u, r.y.iter().map(|v| v + y0).collect()))
}

/// The final value of a step response from rest, when the system settles.
pub fn final_value(g: &TransferFunction, s: &StepValues) -> Option<f64> {
    let stable = is_stable(g).ok()?;
    let k = dcgain(g).ok()?;
    (stable && k.is_finite()).then_some(s.final_value * k)
}

fn zip(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    t.iter().copied().zip(y.iter().copied()).collect()
}

pub(crate) fn time_axis() -> Axis {
    Axis::linear("time t", "s")
}

/// The `step` figure: output (with markers, and any imported measurement) and, when the spec
/// names the input, the input below it.
pub fn step_figure(m: &Model, env: &Env, opts: &Opts, points: usize) -> Result<Output, String> {
    let g = m.plant(env, opts)?;
    let s = m.input.get(env)?;
    let (t_end, warnings) = window(&g, m.t_final(env)?, s.at)?;
    let t = grid(&g, t_end, s.at, points)?;
    let (u, y) = step_signal(&g, &t, &s)?;
    let y0 = y.first().copied().unwrap_or(0.0);
    let mut out = Output { warnings, ..Output::default() };
    let mut chart = Chart::new(&m.spec.title, time_axis(), Axis::linear(&m.y.name, &m.y.unit));
    chart.series.push(Series::line(&format!("{} (model)", m.y.name), Colour::Blue, zip(&t, &y)));
    match final_value(&g, &s) {
        Some(yf) => {
            let (ann, notes, found) =
                super::markers::step_markers(&t, &y, s.at, y0, yf, &m.spec.markers, &m.y);
            chart.annotations.extend(ann);
            out.notes.extend(notes);
            found.put_into(&mut out);
            out.put("final_value", yf);
            let du = s.final_value - s.initial;
            if du != 0.0 && m.spec.markers.contains(&loopbook_labs::Marker::Final) {
                out.notes.push(format!("steady-state gain K = Δy/Δu = {}", num((yf - y0) / du, 4)));
            }
        }
        None if !m.spec.markers.is_empty() => {
            out.notes.push(
                "the system does not settle, so it has no final value or step characteristics"
                    .into(),
            );
        }
        None => {}
    }
    if let Some(meas) = &opts.measured {
        overlay_measured(&mut chart, &mut out, meas, &m.y);
    }
    out.charts.push(chart);
    if m.spec.u_axis.is_some() {
        let mut uc = Chart::new("", time_axis(), Axis::linear(&m.u.name, &m.u.unit));
        uc.y.include_zero = true;
        uc.series.push(Series::line(&m.u.name, Colour::Orange, zip(&t, &u)));
        out.charts.push(uc);
    }
    Ok(out)
}

/// Draws measured samples over the model and adds their own step characteristics.
fn overlay_measured(chart: &mut Chart, out: &mut Output, meas: &Measured, y: &super::Signal) {
    out.notes.push(format!("imported {}", meas.source));
    let pts = zip(&meas.t, &meas.y);
    let shape = if pts.len() > 400 { Shape::Dot } else { Shape::Circle };
    chart.series.push(Series::points(
        &format!("{} (measured)", meas.name),
        Colour::Vermillion,
        shape,
        pts,
    ));
    match stepinfo_data(&meas.t, &meas.y, &StepInfoOptions::default()) {
        Ok(info) => {
            let f = |v: Option<f64>, unit: &str| {
                v.map_or("none".to_string(), |v| format!("{} {unit}", num(v, 3)))
            };
            out.notes.push(format!(
                "measured: final value {}, rise time {}, settling time {}, overshoot {}",
                info.steady_state.map_or("none".to_string(), |v| y.value(v)),
                f(info.rise_time, "s"),
                f(info.settling_time, "s"),
                f(info.overshoot_pct, "%"),
            ));
        }
        Err(e) => out.notes.push(format!("measured data: {e}")),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::testutil::{env, model};

    const STEP: &str = r#"{"id":"s","kind":"step","title":"Motor","plant":"K/(tau*s+1)",
        "markers":["final","tau","rise","settling"],"input":{"initial":2,"final":9,"at":0.1},
        "t_final":0.6,"y_axis":{"name":"angular velocity ω","unit":"rad/s"},
        "u_axis":{"name":"voltage","unit":"V"}}"#;

    #[test]
    fn a_two_to_nine_volt_step_starts_from_the_steady_speed() {
        let m = model(STEP);
        let out = m.compute(&env(&[("K", 2.42), ("tau", 0.0705)]), &Opts::default()).unwrap();
        assert_eq!(out.charts.len(), 2);
        let y = &out.charts[0].series[0].points;
        // Analytic: 2 V × 2.42 = 4.84 rad/s at rest, 9 V × 2.42 = 21.78 at the end.
        assert!((y[0].1 - 4.84).abs() < 1e-9);
        let end = y.last().unwrap();
        assert!((end.1 - 21.78).abs() < 21.78 * 0.002, "{end:?}");
        // One time constant after the step: 63.2 % of the change (exact ZOH simulation).
        let at_tau = y.iter().find(|p| (p.0 - 0.1705).abs() < 1.6e-4).unwrap();
        assert!((at_tau.1 - (4.84 + 16.94 * (1.0 - (-1.0f64).exp()))).abs() < 0.05, "{at_tau:?}");
        assert!(out.notes.iter().any(|n| n.contains("τ = 0.0705 s")), "{:?}", out.notes);
        assert!(out.notes.iter().any(|n| n.contains("K = Δy/Δu = 2.42")), "{:?}", out.notes);
        let u = &out.charts[1].series[0].points;
        assert_eq!(u[0].1, 2.0);
        assert_eq!(u.last().unwrap().1, 9.0);
    }

    #[test]
    fn an_integrator_from_a_nonzero_start_is_an_explained_error() {
        let m =
            model(r#"{"id":"s","kind":"step","title":"t","plant":"1/s","input":{"initial":1}}"#);
        let e = m.compute(&Env::new(), &Opts::default()).unwrap_err();
        assert!(e.contains("start the step from 0"), "{e}");
    }

    #[test]
    fn an_unstable_plant_draws_without_markers() {
        let m =
            model(r#"{"id":"s","kind":"step","title":"t","plant":"1/(s-1)","markers":["final"]}"#);
        let out = m.compute(&Env::new(), &Opts::default()).unwrap();
        assert!(out.notes.iter().any(|n| n.contains("does not settle")));
        assert!(!out.warnings.is_empty());
    }

    #[test]
    fn measured_data_is_overlaid_with_its_characteristics() {
        let m = model(
            r#"{"id":"s","kind":"step","title":"t","plant":"2.42/(0.0705*s+1)","csv_overlay":true}"#,
        );
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.005).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.3 * (1.0 - (-t / 0.08f64).exp())).collect();
        let opts = Opts {
            measured: Some(Measured {
                t,
                u: None,
                y,
                name: "run 1".into(),
                source: "run 1: separator ',', decimal point, no header (2 columns), 200 rows"
                    .into(),
            }),
            ..Opts::default()
        };
        let out = m.compute(&Env::new(), &opts).unwrap();
        assert_eq!(out.charts[0].series.len(), 2);
        assert!(
            out.notes.iter().any(|n| n.starts_with("measured: final value")),
            "{:?}",
            out.notes
        );
        assert!(out.notes.iter().any(|n| n.starts_with("imported run 1: separator")));
    }
}
