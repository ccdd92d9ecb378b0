//! Figures of bench recordings: a recorded run with its signal, the models simulated with the
//! recorded input and the marks of its analysis; and a frequency sweep's measured rows on Bode
//! axes over the first-order model fitted to them.
//!
//! The numbers come from sim-core (the analyses, `bode`, `unwrap_phase_deg`); this module only
//! arranges them into charts, so the lab page, its report and the native tests draw the same.

use sim_core::ident::{FreqPoint, unwrap_phase_deg};
use sim_core::lti::tf;
use sim_core::response::{bode, logspace};

use crate::chart::{Annotation, Axis, Chart, Series, Shape, Style};
use crate::palette::Colour;

/// A mark an analysis puts on its recording (a peak, a settling instant).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub label: String,
    /// Time from the start of the recording, s.
    pub t_s: f64,
    /// The value at that time, when the mark is a point rather than an instant.
    pub y: Option<f64>,
}

/// The traces of a recorded run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunTraces {
    /// The measured speed, rad/s.
    pub speed: Vec<(f64, f64)>,
    /// The signal (the reference), in the loop's unit.
    pub signal: Vec<(f64, f64)>,
    /// The voltage the board applied, V, for a closed loop (in open loop it is the signal).
    pub voltage: Option<Vec<(f64, f64)>>,
    /// `speed` holds the encoder angle, rad (a position loop), rather than the speed.
    pub angle: bool,
}

/// A recorded run: the measured speed, the signal (dashed), the applied voltage of a closed
/// loop (dotted grey), each model overlay (its source and its simulated points) and the marks.
pub fn run_chart(
    title: &str,
    unit: &str,
    traces: RunTraces,
    overlays: Vec<(String, Vec<(f64, f64)>)>,
    marks: &[Mark],
) -> Chart {
    let RunTraces { speed, signal, voltage, angle } = traces;
    let (axis, name) = if angle {
        ("θ measured, and the signal", "θ (rad)")
    } else {
        ("ω measured, and the signal", "ω (rad/s)")
    };
    let mut c = Chart::new(
        title,
        Axis::linear("time t", "s"),
        Axis { include_zero: true, ..Axis::linear(axis, "") },
    );
    c.series.push(Series::line(name, Colour::Blue, speed));
    let palette = [Colour::BluishGreen, Colour::Orange, Colour::ReddishPurple];
    for (k, (src, pts)) in overlays.into_iter().enumerate() {
        let colour = palette.get(k % palette.len()).copied().unwrap_or(Colour::BluishGreen);
        c.series.push(Series::line(&format!("model {src}"), colour, pts));
    }
    c.series.push(Series {
        name: format!("signal ({unit})"),
        colour: Colour::Vermillion,
        style: Style::Dashed,
        points: signal,
        legend: true,
    });
    if let Some(v) = voltage {
        c.series.push(Series {
            name: "voltage applied (V)".into(),
            colour: Colour::Grey,
            style: Style::Dashed,
            points: v,
            legend: true,
        });
    }
    for m in marks {
        c.annotations.push(match m.y {
            Some(y) => {
                Annotation::Point { x: m.t_s, y, colour: Colour::Black, label: m.label.clone() }
            }
            None => Annotation::VLine { x: m.t_s, colour: Colour::Grey, label: m.label.clone() },
        });
    }
    c
}

/// The first-order model fitted to a sweep, as the sweep analysis found it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepFit {
    /// Gain, rad/s per V.
    pub k: f64,
    /// Time constant, s.
    pub tau_s: f64,
    /// The measurement filter's time constant, s (the recorded speed is filtered on the board).
    pub filter_s: f64,
}

/// One measured point of a frequency response as a Bode chart draws it: a sweep's row (a sine
/// fitted at one frequency) or a point a chirp's estimate gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfRow {
    /// Frequency, rad/s.
    pub w_rad_s: f64,
    /// Gain, dB.
    pub gain_db: f64,
    /// Phase, degrees (unwrapped across the rows by the chart).
    pub phase_deg: f64,
}

impl From<&FreqPoint> for FrfRow {
    fn from(p: &FreqPoint) -> FrfRow {
        FrfRow { w_rad_s: p.w_rad_s, gain_db: p.gain_db, phase_deg: p.phase_deg }
    }
}

impl From<&sim_core::ident::FrfPoint> for FrfRow {
    fn from(p: &sim_core::ident::FrfPoint) -> FrfRow {
        FrfRow { w_rad_s: p.w_rad_s, gain_db: p.gain_db, phase_deg: p.phase_deg }
    }
}

/// A sweep (or a chirp's points) on Bode axes: the gain (dB) and the phase (°) of each measured row as points, over
/// the fitted `K/(τs + 1)` seen through the measurement filter `1/(T_f s + 1)` (what the rows
/// measure) and the fitted plant alone (dashed), with the cutoff `1/τ` marked.
///
/// # Errors
/// No rows, or a fit that sim-core cannot evaluate (a non-positive τ), in words for a student.
pub fn sweep_charts(rows: &[FrfRow], fit: Option<SweepFit>) -> Result<[Chart; 2], String> {
    if rows.is_empty() {
        return Err("the sweep has no measured frequencies".into());
    }
    let ws: Vec<f64> = rows.iter().map(|p| p.w_rad_s).collect();
    let mut phase: Vec<f64> = rows.iter().map(|p| p.phase_deg).collect();
    unwrap_phase_deg(&mut phase);
    let x = || Axis::log("frequency ω", "rad/s");
    let mut mag =
        Chart::new("Measured gain, and the fitted model", x(), Axis::linear("gain", "dB"));
    let mut ph =
        Chart::new("Measured phase, and the fitted model", x(), Axis::linear("phase", "°"));
    mag.series.push(Series::points(
        "measured",
        Colour::Blue,
        Shape::Circle,
        ws.iter().copied().zip(rows.iter().map(|p| p.gain_db)).collect(),
    ));
    ph.series.push(Series::points(
        "measured",
        Colour::Blue,
        Shape::Circle,
        ws.iter().copied().zip(phase).collect(),
    ));
    if let Some(f) = fit {
        let lo = ws.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ws.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let grid = logspace(lo / 3.0, hi * 3.0, 200).map_err(|e| e.to_string())?;
        let plant = tf(&[f.k], &[f.tau_s, 1.0]).map_err(|e| e.to_string())?;
        let seen = tf(&[f.k], &[f.tau_s * f.filter_s, f.tau_s + f.filter_s, 1.0])
            .map_err(|e| e.to_string())?;
        for (g, name, style, colour) in [
            (&seen, "fitted model × filter", Style::Line, Colour::Orange),
            (&plant, "fitted model K/(τs + 1)", Style::Dashed, Colour::BluishGreen),
        ] {
            let b = bode(g, &grid).map_err(|e| e.to_string())?;
            let pts = |v: &[f64]| grid.iter().copied().zip(v.iter().copied()).collect();
            let series = |points| Series { name: name.into(), colour, style, points, legend: true };
            mag.series.push(series(pts(&b.mag_db)));
            ph.series.push(series(pts(&b.phase_deg)));
        }
        if f.tau_s > 0.0 {
            let label = format!("ω_c = {} rad/s", crate::format::num(1.0 / f.tau_s, 3));
            mag.annotations.push(Annotation::VLine {
                x: 1.0 / f.tau_s,
                colour: Colour::Grey,
                label,
            });
        }
    }
    Ok([mag, ph])
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use sim_core::Complex64;

    /// Rows as a perfect sweep of K/(τs + 1)·1/(T_f s + 1) would measure them.
    fn rows(k: f64, tau: f64, tf_s: f64, ws: &[f64]) -> Vec<FrfRow> {
        ws.iter()
            .map(|&w| {
                let s = Complex64::new(0.0, w);
                let h = k / ((s * tau + 1.0) * (s * tf_s + 1.0));
                FrfRow::from(&sim_core::ident::FrfPoint::new(w, h))
            })
            .collect()
    }

    #[test]
    fn the_fitted_curve_passes_through_rows_of_its_own_model() {
        let ws = [2.0, 4.0, 7.0, 10.0, 15.0, 20.0, 30.0];
        let fit = SweepFit { k: 2.42, tau_s: 0.0705, filter_s: 0.05 };
        let [mag, ph] = sweep_charts(&rows(2.42, 0.0705, 0.05, &ws), Some(fit)).unwrap();
        assert_eq!(mag.series.len(), 3);
        assert_eq!(mag.series[0].points.len(), ws.len());
        // Each measured point lies on the "× filter" curve (interpolated on the log grid).
        for (series_pts, curve) in [
            (&mag.series[0].points, &mag.series[1].points),
            (&ph.series[0].points, &ph.series[1].points),
        ] {
            for &(w, y) in series_pts {
                let k = curve.iter().position(|&(x, _)| x >= w).unwrap();
                let ((x0, y0), (x1, y1)) = (curve[k - 1], curve[k]);
                let f = (w.ln() - x0.ln()) / (x1.ln() - x0.ln());
                let on = y0 + f * (y1 - y0);
                assert!((on - y).abs() < 0.05, "at {w} rad/s: point {y}, curve {on}");
            }
        }
        // The phase is continuous and lags; the cutoff mark is at 1/τ.
        assert!(ph.series[0].points.iter().all(|&(_, p)| (-180.0..0.0).contains(&p)));
        assert!(
            matches!(mag.annotations[0], Annotation::VLine { x, .. } if (x - 1.0 / 0.0705).abs() < 1e-9)
        );
    }

    #[test]
    fn an_empty_sweep_is_explained() {
        assert!(sweep_charts(&[], None).unwrap_err().contains("no measured frequencies"));
        let [mag, _] = sweep_charts(&rows(1.0, 0.1, 0.05, &[3.0]), None).unwrap();
        assert_eq!(mag.series.len(), 1, "without a fit only the points are drawn");
    }

    #[test]
    fn marks_become_points_and_instants() {
        let marks = [
            Mark { label: "peak".into(), t_s: 1.2, y: Some(16.0) },
            Mark { label: "settled".into(), t_s: 1.6, y: None },
        ];
        let traces = RunTraces {
            speed: vec![(0.0, 0.0)],
            signal: vec![(0.0, 0.0)],
            voltage: None,
            angle: false,
        };
        let c = run_chart("t", "rad/s", traces.clone(), vec![], &marks);
        assert!(
            matches!(c.annotations[0], Annotation::Point { x, y, .. } if x == 1.2 && y == 16.0)
        );
        assert!(matches!(c.annotations[1], Annotation::VLine { x, .. } if x == 1.6));
        assert_eq!(c.series.last().unwrap().style, Style::Dashed);
        assert_eq!(c.series.len(), 2, "open loop: no separate voltage");
        let closed = RunTraces { voltage: Some(vec![(0.0, 3.0)]), ..traces };
        let c = run_chart("t", "rad/s", closed, vec![], &[]);
        assert_eq!(c.series.last().unwrap().name, "voltage applied (V)");
    }
}
