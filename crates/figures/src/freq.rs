//! Frequency responses: the `bode` figure and the frequency-response table builder.

use loopbook_labs::Marker;
use sim_core::TransferFunction;
use sim_core::analysis::{dcgain, poles, zeros};
use sim_core::expr::Env;
use sim_core::response::{bandwidth, bode, logspace, margin};

use super::{Model, Opts, Output, sim};
use crate::chart::{Annotation, Axis, Chart, Series, Shape};
use crate::format::num;
use crate::palette::Colour;

/// The frequency axis: the spec's `w_range`, or two decades around the poles and zeros
/// (capped below the Nyquist frequency of a discrete system).
pub fn w_range(g: &TransferFunction, spec: Option<[f64; 2]>) -> (f64, f64) {
    if let Some([lo, hi]) = spec {
        return (lo, hi);
    }
    let mut mags: Vec<f64> = Vec::new();
    if let (Ok(p), Ok(z)) = (poles(g), zeros(g)) {
        let to_w = |c: &sim_core::Complex64| match g.domain().ts() {
            // A discrete pole at z maps to |ln z| / Ts.
            Some(ts) => c.ln().norm() / ts,
            None => c.norm(),
        };
        mags.extend(p.iter().chain(z.iter()).map(to_w).filter(|m| m.is_finite() && *m > 1e-9));
    }
    let (mut lo, mut hi) =
        match (mags.iter().copied().reduce(f64::min), mags.iter().copied().reduce(f64::max)) {
            (Some(a), Some(b)) => {
                (10f64.powf((a / 10.0).log10().floor()), 10f64.powf((b * 10.0).log10().ceil()))
            }
            _ => (0.1, 100.0),
        };
    if let Some(ts) = g.domain().ts() {
        hi = hi.min(0.999 * std::f64::consts::PI / ts);
        lo = lo.min(hi / 100.0);
    }
    if hi / lo < 100.0 {
        lo = hi / 100.0;
    }
    (lo, hi)
}

fn mag_axis() -> Axis {
    Axis::linear("magnitude |G|", "dB")
}

fn phase_axis() -> Axis {
    Axis::linear("phase ∠G", "°")
}

fn w_axis() -> Axis {
    Axis::log("frequency ω", "rad/s")
}

/// Magnitude and phase charts of `g` over `[lo, hi]` with `n` points.
fn bode_charts(
    g: &TransferFunction,
    title: &str,
    lo: f64,
    hi: f64,
    n: usize,
) -> Result<(Chart, Chart), String> {
    let w = sim(logspace(lo, hi, n.max(2)))?;
    let b = sim(bode(g, &w))?;
    let mut mag = Chart::new(title, w_axis(), mag_axis());
    let mut phase = Chart::new("", w_axis(), phase_axis());
    mag.x.range = Some((lo, hi));
    phase.x.range = Some((lo, hi));
    mag.series.push(Series::line(
        "model",
        Colour::Blue,
        b.w.iter().copied().zip(b.mag_db.iter().copied()).collect(),
    ));
    phase.series.push(Series::line(
        "model",
        Colour::Blue,
        b.w.iter().copied().zip(b.phase_deg.iter().copied()).collect(),
    ));
    Ok((mag, phase))
}

/// The −3 dB cutoff marker.
fn cutoff(
    g: &TransferFunction,
    mag: &mut Chart,
    phase: &mut Chart,
    out: &mut Output,
) -> Result<(), String> {
    match sim(bandwidth(g))? {
        Some(wc) => {
            let dc_db = 20.0 * sim(dcgain(g))?.abs().log10();
            let at = sim(bode(g, &[wc]))?;
            let (m_db, p) = (
                at.mag_db.first().copied().unwrap_or(f64::NAN),
                at.phase_deg.first().copied().unwrap_or(f64::NAN),
            );
            mag.annotations.push(Annotation::HLine {
                y: dc_db - 3.0,
                colour: Colour::Grey,
                label: "−3 dB".into(),
            });
            mag.annotations.push(Annotation::VLine {
                x: wc,
                colour: Colour::Vermillion,
                label: format!("ω_c = {} rad/s", num(wc, 3)),
            });
            mag.annotations.push(Annotation::Point {
                x: wc,
                y: m_db,
                colour: Colour::Vermillion,
                label: String::new(),
            });
            phase.annotations.push(Annotation::VLine {
                x: wc,
                colour: Colour::Vermillion,
                label: String::new(),
            });
            phase.annotations.push(Annotation::Point {
                x: wc,
                y: p,
                colour: Colour::Vermillion,
                label: format!("{}°", num(p, 3)),
            });
            out.put("cutoff_rad_s", wc);
            out.notes.push(format!(
                "cutoff (−3 dB) ω_c = {} rad/s: gain {} dB ({} × the DC gain), phase {}°",
                num(wc, 3),
                num(m_db, 3),
                num(10f64.powf((m_db - dc_db) / 20.0), 3),
                num(p, 3)
            ));
        }
        None => {
            out.notes.push("no −3 dB cutoff: the gain never drops 3 dB below its DC value".into())
        }
    }
    Ok(())
}

/// Gain and phase margin markers (the plant read as a loop transfer function).
fn margins(
    g: &TransferFunction,
    mag: &mut Chart,
    phase: &mut Chart,
    out: &mut Output,
) -> Result<(), String> {
    let m = sim(margin(g))?;
    match (m.gain_margin_db, m.w_phase_crossover) {
        (Some(gm), Some(w)) => {
            mag.annotations.push(Annotation::VLine {
                x: w,
                colour: Colour::ReddishPurple,
                label: format!("GM {} dB", num(gm, 3)),
            });
            phase.annotations.push(Annotation::VLine {
                x: w,
                colour: Colour::ReddishPurple,
                label: String::new(),
            });
            phase.annotations.push(Annotation::HLine {
                y: -180.0,
                colour: Colour::Grey,
                label: "−180°".into(),
            });
            out.put("gain_margin_db", gm);
            out.put("w_phase_crossover_rad_s", w);
            out.notes.push(format!(
                "gain margin {} dB at ω = {} rad/s (phase crossover)",
                num(gm, 3),
                num(w, 3)
            ));
        }
        _ => out.notes.push("gain margin: infinite (the phase never crosses −180°)".into()),
    }
    match (m.phase_margin_deg, m.w_gain_crossover) {
        (Some(pm), Some(w)) => {
            mag.annotations.push(Annotation::HLine {
                y: 0.0,
                colour: Colour::Grey,
                label: "0 dB".into(),
            });
            phase.annotations.push(Annotation::VLine {
                x: w,
                colour: Colour::BluishGreen,
                label: format!("PM {}°", num(pm, 3)),
            });
            mag.annotations.push(Annotation::VLine {
                x: w,
                colour: Colour::BluishGreen,
                label: String::new(),
            });
            out.put("phase_margin_deg", pm);
            out.put("w_gain_crossover_rad_s", w);
            out.notes.push(format!(
                "phase margin {}° at ω = {} rad/s (gain crossover)",
                num(pm, 3),
                num(w, 3)
            ));
        }
        _ => out.notes.push("phase margin: none (the gain never crosses 0 dB)".into()),
    }
    Ok(())
}

/// The `bode` figure.
pub fn bode_figure(m: &Model, env: &Env, opts: &Opts, points: usize) -> Result<Output, String> {
    let g = m.plant(env, opts)?;
    let (lo, hi) = w_range(&g, m.spec.w_range);
    let (mut mag, mut phase) = bode_charts(&g, &m.spec.title, lo, hi, points)?;
    let mut out = Output::default();
    if m.has(Marker::Cutoff) {
        cutoff(&g, &mut mag, &mut phase, &mut out)?;
    }
    if m.has(Marker::Margins) {
        margins(&g, &mut mag, &mut phase, &mut out)?;
    }
    mag.series.iter_mut().for_each(|s| s.legend = false);
    phase.series.iter_mut().for_each(|s| s.legend = false);
    out.charts = vec![mag, phase];
    Ok(out)
}

/// The frequency-response table builder: a sine run per row, the rows over the model's Bode
/// curves.
pub fn table_figure(m: &Model, env: &Env, opts: &Opts) -> Result<Output, String> {
    let g = m.plant(env, opts)?;
    let amplitude = m.amplitude.get(env)?;
    let rows_w: Vec<f64> =
        if opts.rows.is_empty() { m.spec.frequencies.clone() } else { opts.rows.clone() };
    let mut out = Output::default();
    for &w in &rows_w {
        let r = super::sine::run(&g, w, amplitude, None, 2000)?;
        match super::sine::measure(&r, w) {
            Some(row) => out.rows.push(row),
            None => out
                .warnings
                .push(format!("ω = {} rad/s: the run is too short to measure", num(w, 3))),
        }
    }
    let (mut lo, mut hi) = w_range(&g, m.spec.w_range);
    for r in &out.rows {
        lo = lo.min(r.w_rad_s / 2.0);
        hi = hi.max(r.w_rad_s * 2.0);
    }
    let (mut mag, mut phase) = bode_charts(&g, &m.spec.title, lo, hi, 1000)?;
    let pts = |f: fn(&super::FreqRow) -> f64| {
        out.rows.iter().map(|r| (r.w_rad_s, f(r))).collect::<Vec<_>>()
    };
    mag.series.push(Series::points(
        "simulated runs",
        Colour::Vermillion,
        Shape::Circle,
        pts(|r| r.gain_db),
    ));
    phase.series.push(Series::points(
        "simulated runs",
        Colour::Vermillion,
        Shape::Circle,
        pts(|r| r.phase_deg),
    ));
    phase.series.iter_mut().for_each(|s| s.legend = false);
    if m.has(Marker::Cutoff) {
        cutoff(&g, &mut mag, &mut phase, &mut out)?;
    }
    out.charts = vec![mag, phase];
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::testutil::{env, model};

    #[test]
    fn the_cutoff_of_a_first_order_lag_is_one_over_tau() {
        // ω_c = 1/τ for K/(τs+1) (analytic): 1/0.0705 = 14.18 rad/s, phase −45°.
        let m = model(
            r#"{"id":"b","kind":"bode","title":"Bode","plant":"K/(tau*s+1)","markers":["cutoff"]}"#,
        );
        let out = m.compute(&env(&[("K", 2.42), ("tau", 0.0705)]), &Opts::default()).unwrap();
        assert_eq!(out.charts.len(), 2);
        assert!(out.notes[0].contains("ω_c = 14.2 rad/s"), "{:?}", out.notes);
        // The −3.0 dB point sits a hair below 1/τ (−3.01 dB), hence −44.9° and not −45°.
        assert!(out.notes[0].contains("phase -44.9°"), "{:?}", out.notes);
        let (lo, hi) = out.charts[0].x.range.unwrap();
        assert!(lo <= 1.418 && hi >= 141.8, "{lo} {hi}");
        assert_eq!(out.charts[0].series[0].points.len(), 2000);
    }

    #[test]
    fn margins_of_a_type_one_loop() {
        // L = 10/(s(s+1)(0.1s+1)): phase crossover at sqrt(10) rad/s where |L| = 10/11
        // (analytic), so GM = 20 log10(1.1) = 0.83 dB.
        let m = model(
            r#"{"id":"b","kind":"bode","title":"L","plant":"10/(s*(s+1)*(0.1*s+1))","markers":["margins"]}"#,
        );
        let out = m.compute(&Env::new(), &Opts::default()).unwrap();
        assert!(
            out.notes.iter().any(|n| n.starts_with("gain margin 0.828 dB at ω = 3.16")),
            "{:?}",
            out.notes
        );
        assert!(out.notes.iter().any(|n| n.starts_with("phase margin")), "{:?}", out.notes);
    }

    #[test]
    fn table_rows_sit_on_the_model_curve() {
        let m = model(
            r#"{"id":"f","kind":"freq-table","title":"T","plant":"2.42/(0.0705*s+1)",
            "frequencies":[2,14.18,60],"amplitude":1,"markers":["cutoff"]}"#,
        );
        let out = m.compute(&Env::new(), &Opts::default()).unwrap();
        assert_eq!(out.rows.len(), 3);
        for r in &out.rows {
            let exact = 20.0 * (2.42 / (1.0 + (r.w_rad_s * 0.0705).powi(2)).sqrt()).log10();
            assert!((r.gain_db - exact).abs() < 0.05, "{r:?} vs {exact}");
        }
        let added = Opts { rows: vec![5.0], ..Opts::default() };
        assert_eq!(m.compute(&Env::new(), &added).unwrap().rows.len(), 1);
    }

    #[test]
    fn automatic_range_spans_the_poles() {
        let g = sim_core::lti::tf(&[1.0], &[1.0, 11.0, 10.0]).unwrap();
        let (lo, hi) = w_range(&g, None);
        assert!(lo <= 0.1 && hi >= 100.0, "{lo} {hi}");
    }
}
