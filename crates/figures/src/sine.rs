//! Sine responses (lsim): the `sine` figure and the measurement of amplitude ratio and delay
//! that the frequency table uses too.

use std::f64::consts::PI;

use sim_core::TransferFunction;
use sim_core::expr::Env;
use sim_core::ident::SineOptions;
use sim_core::response::{Hold, auto_time, lsim};

use super::{FreqRow, Model, Opts, Output, sim};
use crate::chart::{Annotation, Axis, Chart, Series};
use crate::format::num;
use crate::palette::Colour;

/// A simulated sine run.
#[derive(Debug, Clone, PartialEq)]
pub struct SineRun {
    pub t: Vec<f64>,
    pub u: Vec<f64>,
    pub y: Vec<f64>,
}

/// Measures a steady sine response at `w` rad/s with sim-core's least-squares phasor fit over
/// the last whole periods (`sim_core::ident::measure_sine`); `None` when the run is too short.
pub fn measure(run: &SineRun, w: f64) -> Option<FreqRow> {
    sim_core::ident::measure_sine(&run.t, &run.u, &run.y, w, &SineOptions { periods: Some(2) }).ok()
}

/// Simulates `amplitude · sin(w t)` into `g` long enough for the transient to die out (or up
/// to `t_final` when given), with at least 40 samples per period.
pub fn run(
    g: &TransferFunction,
    w: f64,
    amplitude: f64,
    t_final: Option<f64>,
    points: usize,
) -> Result<SineRun, String> {
    if !(w.is_finite() && w > 0.0) {
        return Err(format!("the frequency must be positive (it is {w} rad/s)"));
    }
    let period = 2.0 * PI / w;
    let t_end = match t_final {
        Some(t) => t,
        None => {
            let (settle, _, _) = sim(auto_time(g))?;
            (settle + 4.0 * period).min(settle.max(period) * 40.0)
        }
    };
    let n =
        ((t_end / period) * 40.0).max(points as f64).min(super::time::MAX_POINTS as f64) as usize;
    let t: Vec<f64> = match g.domain().ts() {
        Some(ts) => {
            let n = ((t_end / ts) as usize).min(super::time::MAX_POINTS);
            (0..=n).map(|k| k as f64 * ts).collect()
        }
        None => (0..=n).map(|k| k as f64 * t_end / n as f64).collect(),
    };
    let u: Vec<f64> = t.iter().map(|&tk| amplitude * (w * tk).sin()).collect();
    let r = sim(lsim(g, &t, &u, Hold::Foh))?;
    Ok(SineRun { t, u, y: r.y })
}

/// The `sine` figure: input and output overlaid, ratio and delay annotated.
pub fn sine_figure(m: &Model, env: &Env, opts: &Opts, points: usize) -> Result<Output, String> {
    let g = m.plant(env, opts)?;
    let w = m.omega.as_ref().ok_or("this figure needs `omega`")?.get(env)?;
    let a = m.amplitude.get(env)?;
    let r = run(&g, w, a, m.t_final(env)?, points)?;
    let mut out = Output::default();
    let title = format!("{} (ω = {} rad/s)", m.spec.title, num(w, 3));
    let y_axis = if m.u.unit == m.y.unit {
        Axis::linear(&format!("{} and {}", m.u.name, m.y.name), &m.y.unit)
    } else {
        Axis::linear(&format!("{} and {}", m.u.title(), m.y.title()), "")
    };
    let mut chart = Chart::new(&title, super::time::time_axis(), y_axis);
    let zip = |v: &[f64]| r.t.iter().copied().zip(v.iter().copied()).collect::<Vec<_>>();
    chart.series.push(Series::line(&m.u.title(), Colour::Orange, zip(&r.u)));
    chart.series.push(Series::line(&m.y.title(), Colour::Blue, zip(&r.y)));
    match measure(&r, w) {
        Some(row) => {
            let period = 2.0 * PI / w;
            let t_end = r.t.last().copied().unwrap_or(0.0);
            // An input peak (where ωt + φ = π/2) in the last-but-one period, and the output's
            // peak a delay later.
            let first = (PI / 2.0 - row.input.phase_rad) / w;
            let k = ((t_end - 2.0 * period - first) / period).ceil();
            let tu = first + k * period;
            let level = row.max_out;
            chart.annotations.push(Annotation::Span {
                from: (tu, level),
                to: (tu + row.delay_s, level),
                colour: Colour::BluishGreen,
                label: format!("delay {} s", num(row.delay_s, 3)),
            });
            chart.annotations.push(Annotation::Note {
                lines: vec![
                    format!("amplitude ratio {} ({} dB)", num(row.gain, 3), num(row.gain_db, 3)),
                    format!("delay {} s, phase {}°", num(row.delay_s, 3), num(row.phase_deg, 3)),
                ],
            });
            out.notes.push(format!(
                "input amplitude {}, output amplitude {} (largest {}), amplitude ratio {} = {} dB",
                m.u.value(row.amp_in),
                m.y.value(row.amp_out),
                m.y.value(row.max_out),
                num(row.gain, 3),
                num(row.gain_db, 3)
            ));
            out.notes.push(format!(
                "delay {} s, phase {}° (−360° × delay / period, period {} s; from a least-squares fit of both sines)",
                num(row.delay_s, 3),
                num(row.phase_deg, 3),
                num(period, 3)
            ));
            out.put("gain", row.gain);
            out.put("phase_deg", row.phase_deg);
            out.put("delay_s", row.delay_s);
            out.rows.push(row);
        }
        None => {
            out.notes.push("the run is too short to measure a steady amplitude and delay".into())
        }
    }
    out.charts.push(chart);
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::testutil::{env, model};
    use sim_core::lti::tf;

    #[test]
    fn first_order_gain_and_phase_match_the_analytic_values() {
        // G = K/(τs+1): |G(jω)| = K/sqrt(1+(ωτ)²), ∠G = −atan(ωτ) (analytic).
        let (k, tau) = (2.42, 0.0705);
        let g = tf(&[k], &[tau, 1.0]).unwrap();
        for w in [1.0, 5.0, 14.18, 40.0, 150.0] {
            let r = run(&g, w, 1.0, None, 2000).unwrap();
            let row = measure(&r, w).unwrap();
            let gain = k / (1.0 + (w * tau).powi(2)).sqrt();
            let phase = -(w * tau).atan().to_degrees();
            assert!((row.gain - gain).abs() < 0.005 * gain, "w={w}: {} vs {gain}", row.gain);
            assert!((row.phase_deg - phase).abs() < 1.0, "w={w}: {} vs {phase}", row.phase_deg);
            assert!((row.delay_s - (-phase.to_radians() / w)).abs() < 0.02 / w);
        }
    }

    #[test]
    fn the_sine_figure_annotates_ratio_and_delay() {
        let m = model(
            r#"{"id":"x","kind":"sine","title":"Sine","plant":"K/(tau*s+1)","omega":"w",
            "amplitude":2,"y_axis":{"name":"ω","unit":"rad/s"},"u_axis":{"name":"V","unit":"V"},
            "sliders":[{"name":"w","min":1,"max":100,"step":1,"default":14}]}"#,
        );
        let out = m
            .compute(&env(&[("K", 2.42), ("tau", 0.0705), ("w", 14.18)]), &Opts::default())
            .unwrap();
        assert_eq!(out.charts[0].series.len(), 2);
        let row = out.rows[0];
        assert!((row.amp_in - 2.0).abs() < 1e-3);
        assert!((row.gain - 2.42 / 2f64.sqrt()).abs() < 0.01, "{row:?}");
        assert!(out.notes[0].contains("amplitude ratio"));
        assert!(out.charts[0].annotations.iter().any(|a| matches!(a, Annotation::Note { .. })));
    }

    #[test]
    fn bad_frequencies_are_explained() {
        let g = tf(&[1.0], &[1.0, 1.0]).unwrap();
        assert!(run(&g, 0.0, 1.0, None, 100).unwrap_err().contains("positive"));
        assert!(run(&g, f64::NAN, 1.0, None, 100).is_err());
    }
}
