//! A recording as the bench page makes one: the HexaMotor's velocity step 0 → 7 V at 200 Hz
//! (K = 2.42 rad/s/V, τ = 0.0705 s, 979.62 counts/rev; docs/platform-notes.md), with every
//! metadata field set and texts that need care in every format.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::cast_possible_truncation,
    clippy::cast_precision_loss
)]

use loopbook_recording::{Column, Controller, LoopKind, Meta, Recording, Signal, Source};

pub fn meta() -> Meta {
    Meta {
        label: Some("Step 0 → 7 V, \"warm\" motor".into()),
        lab: Some("hexamotor-velocity".into()),
        experiment: Some("open-loop-step".into()),
        date: Some("2025-03-12T14:05:07+01:00".into()),
        source: Some(Source::Virtual),
        board: Some("virtual bench (simulated HexaMotor)".into()),
        firmware: Some("1.2.0".into()),
        protocol: Some(1),
        rate_hz: Some(200.0),
        loop_kind: Some(LoopKind::OpenLoop),
        signal: Some(Signal::Step { initial: 0.0, r#final: 7.0, t_step_s: 0.1 }),
        controller: Some(Controller {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            tf_s: 0.0,
            ff_pos_v: 0.28,
            ff_neg_v: 0.28,
            v_limit: 12.0,
        }),
        vel_filter_s: Some(0.05),
        counts_per_rev: Some(979.62),
        notes: Some("second try, µs timing\nstiction ≈ 0.32 V; 100% duty".into()),
        extra: vec![("rig".into(), "bench 3".into()), ("operator".into(), " Ana ".into())],
    }
}

/// `n` samples of the step.
pub fn sample(n: usize) -> Recording {
    let (k, tau, ts, cpr) = (2.42, 0.0705, 0.005, 979.62);
    let t: Vec<f64> = (0..n).map(|i| i as f64 * ts).collect();
    let u: Vec<f64> = t.iter().map(|&t| if t >= 0.1 { 7.0 } else { 0.0 }).collect();
    let theta = |t: f64| {
        if t < 0.1 {
            0.0
        } else {
            let s = t - 0.1;
            k * 7.0 * (s - tau * (1.0 - (-s / tau).exp()))
        }
    };
    let count: Vec<i64> =
        t.iter().map(|&t| (theta(t) * cpr / (2.0 * std::f64::consts::PI)).floor() as i64).collect();
    let w: Vec<f64> = (0..n)
        .map(|i| {
            if i == 0 {
                f64::NAN
            } else {
                2.0 * std::f64::consts::PI * (count[i] - count[i - 1]) as f64 / cpr / ts
            }
        })
        .collect();
    let device: Vec<f64> = t
        .iter()
        .map(|&t| (k * 7.0 * (1.0 - (-(t - 0.1).max(0.0) / tau).exp())) as f32 as f64)
        .collect();
    Recording::new(
        meta(),
        vec![
            Column::real("t_s", t),
            Column::real("u_V", u.clone()),
            Column::count(count),
            Column::real("velocity_rad_s", w),
            Column::real("setpoint", u),
            Column::real("device_velocity_rad_s", device),
        ],
    )
    .unwrap()
}
