//! The ball and beam: the ball position and beam angle over time, for the plot and the
//! animation. With a controller it is the closed loop of [`super::loops`]; without one the beam
//! angle is the `input` step.

use sim_core::analysis::is_stable;
use sim_core::expr::Env;

use super::time::{grid, step_signal, time_axis, window};
use super::{Animation, Model, Opts, Output, sim};
use crate::chart::{Annotation, Axis, Chart, Series, Style};
use crate::format::num;
use crate::palette::Colour;

/// The `ball-beam` figure.
pub fn ball_beam_figure(
    m: &Model,
    env: &Env,
    opts: &Opts,
    points: usize,
) -> Result<Output, String> {
    let length = m.beam_length.get(env)?;
    let radius = m.ball_radius.get(env)?;
    if !(length > 0.0 && radius > 0.0) {
        return Err("the beam length and the ball radius must be positive".into());
    }
    let mut out = Output::default();
    let (t, y, u, reference) = if m.controller.is_some() {
        let l = super::loops::build(m, env, opts)?;
        let run = super::loops::simulate(m, &l, env, points)?;
        out.warnings.extend(run.warnings.clone());
        if !l.stable {
            out.notes.push("the closed loop is unstable: the ball does not come to rest".into());
        }
        let u = match run.u {
            Some(u) => u,
            None => return Err("the controller is improper, so the beam angle cannot be simulated; filter the derivative, e.g. Kd*s/(0.01*s + 1)".into()),
        };
        (run.t, run.y, u, Some(run.r))
    } else {
        let g = m.plant(env, opts)?;
        let s = m.input.get(env)?;
        let (t_end, w) = window(&g, m.t_final(env)?, s.at)?;
        out.warnings.extend(w);
        let t = grid(&g, t_end, s.at, points)?;
        let (u, y) = step_signal(&g, &t, &s)?;
        if !sim(is_stable(&g))? {
            out.notes.push(
                "the open loop is not stable: a tilted beam sends the ball to its end".into(),
            );
        }
        (t, y, u, None)
    };
    // Where the ball leaves the beam, the simulation stops meaning anything.
    let half = length / 2.0;
    let off = y.iter().position(|v| !v.is_finite() || v.abs() > half);
    let keep = off.unwrap_or(t.len());
    let zip = |v: &[f64]| t.iter().copied().zip(v.iter().copied()).take(keep).collect::<Vec<_>>();
    let mut pos = Chart::new(&m.spec.title, time_axis(), Axis::linear(&m.y.name, &m.y.unit));
    if let Some(r) = &reference {
        let mut rs = Series::line("reference", Colour::Black, zip(r));
        rs.style = Style::Dashed;
        pos.series.push(rs);
    }
    pos.series.push(Series::line(&m.y.name, Colour::Blue, zip(&y)));
    pos.annotations.push(Annotation::HLine {
        y: half,
        colour: Colour::Grey,
        label: "end of the beam".into(),
    });
    pos.annotations.push(Annotation::HLine {
        y: -half,
        colour: Colour::Grey,
        label: String::new(),
    });
    if let Some(k) = off
        && let Some(&tk) = t.get(k)
    {
        pos.annotations.push(Annotation::VLine {
            x: tk,
            colour: Colour::Vermillion,
            label: "ball leaves the beam".into(),
        });
        out.notes.push(format!("the ball rolls off the end of the beam at t = {} s", num(tk, 3)));
    } else if let Some(last) = y.last() {
        out.notes.push(format!(
            "ball position at t = {} s: {}",
            num(t.last().copied().unwrap_or(0.0), 3),
            m.y.value(*last)
        ));
    }
    let mut ang = Chart::new("", time_axis(), Axis::linear(&m.u.name, &m.u.unit));
    ang.y.include_zero = true;
    ang.series.push(Series::line(&m.u.name, Colour::Orange, zip(&u)));
    out.charts = vec![pos, ang];
    out.animation = Some(Animation {
        t: t.iter().copied().take(keep.saturating_add(1).min(t.len())).collect(),
        position: y.iter().copied().take(keep.saturating_add(1).min(y.len())).collect(),
        angle: u.iter().copied().take(keep.saturating_add(1).min(u.len())).collect(),
        beam_length: length,
        ball_radius: radius,
    });
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::testutil::{env, model};

    #[test]
    fn open_loop_the_ball_rolls_off() {
        // y'' = 7·θ with a 0.05 rad tilt: y = 0.175 t², reaching 0.5 m at t = 1.69 s.
        let m = model(
            r#"{"id":"o","kind":"ball-beam","title":"Open loop","plant":"7/s^2",
            "input":{"final":0.05},"t_final":3,"beam_length":1}"#,
        );
        let out = m.compute(&Env::new(), &Opts::default()).unwrap();
        let note = out.notes.iter().find(|n| n.contains("rolls off")).unwrap();
        assert!(note.contains("t = 1.69 s"), "{note}");
        let a = out.animation.unwrap();
        assert!(a.position.last().unwrap().abs() > 0.49);
    }

    #[test]
    fn pd_control_holds_the_ball() {
        // PD for ζ = 0.707 on 7/s², filtered derivative: the ball settles at the reference.
        let m = model(
            r#"{"id":"c","kind":"ball-beam","title":"PD","plant":"7/s^2",
            "controller":"Kp + Kd*s/(0.01*s + 1)","reference":{"final":0.2},"t_final":5,"beam_length":1}"#,
        );
        let out = m.compute(&env(&[("Kp", 2.82), ("Kd", 0.897)]), &Opts::default()).unwrap();
        let y = out.charts[0].series[1].points.last().unwrap().1;
        assert!((y - 0.2).abs() < 0.01, "{y}");
        assert!(out.notes.iter().all(|n| !n.contains("rolls off")));
    }
}
