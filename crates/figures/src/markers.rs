//! Step-response markers: the final value, τ at 63.2 %, the 10–90 % rise, the ±2 % settling
//! band, overshoot and peak. Every number comes from sim-core's `stepinfo_data` (MATLAB's
//! definitions), which carries the crossing times a marker is drawn at; nothing is measured
//! here. Each marker is an annotation on the chart and a line of text under it.

use loopbook_labs::Marker;
use sim_core::response::{StepInfoOptions, stepinfo_data};

use super::Signal;
use crate::chart::Annotation;
use crate::format::num;
use crate::palette::Colour;

impl Found {
    /// The numbers as the output's key numbers.
    pub fn put_into(&self, out: &mut crate::Output) {
        for (name, v) in [
            ("tau_s", self.tau),
            ("rise_time_s", self.rise),
            ("settling_time_s", self.settling),
            ("overshoot_pct", self.overshoot),
            ("peak", self.peak.map(|p| p.1)),
            ("peak_time_s", self.peak.map(|p| p.0)),
        ] {
            if let Some(v) = v {
                out.put(name, v);
            }
        }
    }
}

/// What the markers found, for the notes and the tests.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Found {
    pub tau: Option<f64>,
    pub rise: Option<f64>,
    pub settling: Option<f64>,
    pub overshoot: Option<f64>,
    pub peak: Option<(f64, f64)>,
}

/// Annotations and notes for a step from `y0` to `yf` starting at time `at`.
/// `t`, `y` cover the whole plotted window.
pub fn step_markers(
    t: &[f64],
    y: &[f64],
    at: f64,
    y0: f64,
    yf: f64,
    wanted: &[Marker],
    sig: &Signal,
) -> (Vec<Annotation>, Vec<String>, Found) {
    let mut ann = Vec::new();
    let mut notes = Vec::new();
    let mut found = Found::default();
    let change = yf - y0;
    if !(yf.is_finite() && y0.is_finite()) || change == 0.0 {
        if !wanted.is_empty() {
            notes.push("no step characteristics: the response has no finite final value".into());
        }
        return (ann, notes, found);
    }
    let start = t.partition_point(|&v| v < at);
    let t_rel: Vec<f64> = t.get(start..).unwrap_or(&[]).iter().map(|v| v - at).collect();
    let y_rel = y.get(start..).unwrap_or(&[]);
    let opts =
        StepInfoOptions { y_final: Some(yf), y_init: Some(y0), ..StepInfoOptions::default() };
    let info = stepinfo_data(&t_rel, y_rel, &opts).unwrap_or_default();
    let level = |f: f64| y0 + f * change;
    let tau_level = 1.0 - (-1.0f64).exp();
    for m in wanted {
        match m {
            Marker::Final => {
                ann.push(Annotation::HLine {
                    y: yf,
                    colour: Colour::Grey,
                    label: format!("final value {}", sig.value(yf)),
                });
                notes.push(format!("final value {}", sig.value(yf)));
            }
            Marker::Tau => match info.time_63_percent {
                Some(tau) => {
                    let tc = at + tau;
                    found.tau = Some(tau);
                    ann.push(Annotation::Point {
                        x: tc,
                        y: level(tau_level),
                        colour: Colour::Vermillion,
                        label: format!("63.2 % at τ = {} s", num(tau, 3)),
                    });
                    ann.push(Annotation::Span {
                        from: (at, level(tau_level)),
                        to: (tc, level(tau_level)),
                        colour: Colour::Vermillion,
                        label: String::new(),
                    });
                    notes.push(format!(
                        "time constant τ = {} s (63.2 % of the change)",
                        num(tau, 3)
                    ));
                }
                None => notes.push("τ: the response does not reach 63.2 % of the change".into()),
            },
            Marker::Rise => match (info.rise_start_time, info.rise_end_time, info.rise_time) {
                (Some(a), Some(b), Some(r)) => {
                    let (a, b) = (at + a, at + b);
                    found.rise = Some(r);
                    ann.push(Annotation::Point {
                        x: a,
                        y: level(0.1),
                        colour: Colour::BluishGreen,
                        label: "10 %".into(),
                    });
                    ann.push(Annotation::Point {
                        x: b,
                        y: level(0.9),
                        colour: Colour::BluishGreen,
                        label: "90 %".into(),
                    });
                    ann.push(Annotation::Span {
                        from: (a, level(0.5)),
                        to: (b, level(0.5)),
                        colour: Colour::BluishGreen,
                        label: format!("rise {} s", num(r, 3)),
                    });
                    notes.push(format!("rise time (10 → 90 %) {} s", num(r, 3)));
                }
                _ => notes.push("rise time: the response does not reach 90 % of the change".into()),
            },
            Marker::Settling => {
                let band = 0.02 * change.abs();
                ann.push(Annotation::Band {
                    y0: yf - band,
                    y1: yf + band,
                    colour: Colour::SkyBlue,
                    label: "±2 %".into(),
                });
                match info.settling_time {
                    Some(ts) => {
                        found.settling = Some(ts);
                        ann.push(Annotation::VLine {
                            x: at + ts,
                            colour: Colour::SkyBlue,
                            label: format!("settled {} s", num(ts, 3)),
                        });
                        notes.push(format!("settling time (±2 %) {} s", num(ts, 3)));
                    }
                    None => notes.push("settling time: the response does not stay within ±2 % before the end of the plot".into()),
                }
            }
            Marker::Overshoot | Marker::Peak => {
                // Where the response is furthest in the direction of the step.
                let Some(tp) = info.overshoot_time.map(|v| at + v) else { continue };
                let os = info.overshoot_pct.unwrap_or(0.0);
                let yp = level(1.0 + os / 100.0);
                // With both markers the peak point carries both labels, once.
                let both = wanted.contains(&Marker::Peak) && wanted.contains(&Marker::Overshoot);
                if *m == Marker::Peak {
                    found.peak = Some((tp, yp));
                    let mut label = format!("peak {} at {} s", num(yp, 4), num(tp - at, 3));
                    if both && os > 0.05 {
                        label.push_str(&format!(", overshoot {} %", num(os, 3)));
                    }
                    ann.push(Annotation::Point {
                        x: tp,
                        y: yp,
                        colour: Colour::ReddishPurple,
                        label,
                    });
                    notes.push(format!(
                        "peak {} at t = {} s after the step",
                        sig.value(yp),
                        num(tp - at, 3)
                    ));
                } else {
                    found.overshoot = Some(os);
                    if os > 0.05 && !both {
                        ann.push(Annotation::Point {
                            x: tp,
                            y: yp,
                            colour: Colour::Orange,
                            label: format!("overshoot {} %", num(os, 3)),
                        });
                    }
                    notes.push(format!("overshoot {} %", num(os, 3)));
                }
            }
            Marker::Cutoff | Marker::Margins => {}
        }
    }
    (ann, notes, found)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn first_order_markers_match_the_analytic_values() {
        // y = K (1 − e^(−t/τ)), K = 2.42, τ = 0.0705: τ at 63.2 %, rise = τ ln 9 (analytic),
        // settling = τ ln 50 (2 % band).
        let (k, tau) = (2.42, 0.0705);
        let t: Vec<f64> = (0..=4000).map(|i| i as f64 * 0.0002).collect();
        let y: Vec<f64> = t.iter().map(|&t| k * (1.0 - (-t / tau).exp())).collect();
        let sig = Signal { name: "ω".into(), unit: "rad/s".into() };
        let all = [Marker::Final, Marker::Tau, Marker::Rise, Marker::Settling, Marker::Overshoot];
        let (ann, notes, found) = step_markers(&t, &y, 0.0, 0.0, k, &all, &sig);
        assert!((found.tau.unwrap() - tau * (1.0f64 / 0.368).ln()).abs() < 1e-4);
        assert!((found.rise.unwrap() - tau * 9f64.ln()).abs() < 1e-4);
        assert!((found.settling.unwrap() - tau * 50f64.ln()).abs() < 1e-3);
        assert!(found.overshoot.unwrap() < 1e-6);
        assert!(ann.len() >= 6);
        assert!(notes.iter().any(|n| n.starts_with("time constant τ = 0.0705 s")), "{notes:?}");
    }

    #[test]
    fn a_step_that_starts_late_and_high_is_measured_from_its_start() {
        // 2 → 9 V at t = 0.1 s on K = 2.42, τ = 0.0705: starts at 4.84, ends at 21.78 rad/s.
        let (k, tau, at) = (2.42, 0.0705, 0.1);
        let t: Vec<f64> = (0..=3000).map(|i| i as f64 * 0.0002).collect();
        let y: Vec<f64> =
            t.iter()
                .map(|&t| {
                    if t < at {
                        2.0 * k
                    } else {
                        2.0 * k + 7.0 * k * (1.0 - (-(t - at) / tau).exp())
                    }
                })
                .collect();
        let sig = Signal { name: "ω".into(), unit: "rad/s".into() };
        let (_, _, found) =
            step_markers(&t, &y, at, 2.0 * k, 9.0 * k, &[Marker::Tau, Marker::Rise], &sig);
        assert!((found.tau.unwrap() - 0.0705).abs() < 2e-4, "{found:?}");
        assert!((found.rise.unwrap() - tau * 9f64.ln()).abs() < 2e-4);
    }
}
