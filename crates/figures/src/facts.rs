//! The numbers of a system, as the workbench shows them beside its expression box: stability,
//! DC gain, poles and zeros, step characteristics, margins and bandwidth, each as text.

use sim_core::TransferFunction;
use sim_core::analysis::{dcgain, poles, zeros};
use sim_core::response::{StepInfoOptions, bandwidth, margin, stepinfo};

use crate::format::num;

fn c(z: &sim_core::Complex64) -> String {
    if z.im.abs() < 1e-9 * z.norm().max(1.0) {
        num(z.re, 4)
    } else {
        format!("{} {} {}j", num(z.re, 4), if z.im < 0.0 { "−" } else { "+" }, num(z.im.abs(), 4))
    }
}

/// The numbers shown beside the box, as (what, value) pairs.
pub fn facts(g: &TransferFunction) -> Vec<(String, String)> {
    let mut f = Vec::new();
    let opt = |v: Option<f64>, unit: &str| {
        v.map_or("none".to_string(), |v| format!("{} {unit}", num(v, 4)).trim().to_string())
    };
    let stability = sim_core::analysis::stability(g).ok();
    let stable = stability == Some(sim_core::analysis::Stability::Stable);
    f.push((
        "stable".into(),
        match stability {
            Some(sim_core::analysis::Stability::Stable) => "yes".into(),
            Some(sim_core::analysis::Stability::Marginal) => {
                "no: marginally stable (a simple pole on the stability boundary)".into()
            }
            _ => "no".into(),
        },
    ));
    f.push(("DC gain".into(), dcgain(g).map(|k| num(k, 4)).unwrap_or_else(|e| e.to_string())));
    f.push((
        "poles".into(),
        poles(g)
            .map(|p| {
                if p.is_empty() {
                    "none".into()
                } else {
                    p.iter().map(c).collect::<Vec<_>>().join(", ")
                }
            })
            .unwrap_or_else(|e| e.to_string()),
    ));
    f.push((
        "zeros".into(),
        zeros(g)
            .map(|p| {
                if p.is_empty() {
                    "none".into()
                } else {
                    p.iter().map(c).collect::<Vec<_>>().join(", ")
                }
            })
            .unwrap_or_else(|e| e.to_string()),
    ));
    match stepinfo(g, &StepInfoOptions::default()) {
        Ok(i) if stable => {
            f.push(("rise time (10→90 %)".into(), opt(i.rise_time, "s")));
            f.push(("settling time (±2 %)".into(), opt(i.settling_time, "s")));
            f.push(("overshoot".into(), opt(i.overshoot_pct, "%")));
            f.push(("peak".into(), format!("{} at {}", opt(i.peak, ""), opt(i.peak_time, "s"))));
        }
        Ok(i) => f.push((
            "step characteristics".into(),
            match i.warnings.first() {
                Some(w) => format!("none: {w}"),
                None => "none: the system is not stable".into(),
            },
        )),
        Err(e) => f.push(("step characteristics".into(), e.to_string())),
    }
    match margin(g) {
        Ok(m) => {
            f.push((
                "gain margin".into(),
                match (m.gain_margin_db, m.w_phase_crossover) {
                    (Some(gm), Some(w)) => format!("{} dB at {} rad/s", num(gm, 4), num(w, 4)),
                    _ => "infinite".into(),
                },
            ));
            f.push((
                "phase margin".into(),
                match (m.phase_margin_deg, m.w_gain_crossover) {
                    (Some(pm), Some(w)) => format!("{}° at {} rad/s", num(pm, 4), num(w, 4)),
                    _ => "none (no 0 dB crossing)".into(),
                },
            ));
        }
        Err(e) => f.push(("margins".into(), e.to_string())),
    }
    f.push((
        "bandwidth (−3 dB)".into(),
        match bandwidth(g) {
            Ok(Some(w)) => format!("{} rad/s", num(w, 4)),
            Ok(None) => "none".into(),
            Err(e) => e.to_string(),
        },
    ));
    f
}
