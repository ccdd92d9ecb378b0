//! Regression tests, through the public API, for bugs known in the tools Loopbook replaces
//! (python-control issue numbers as listed in the project's engineering notes). Every expected
//! number is analytic unless a comment names another source.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use sim_core::analysis::{dcgain, poles};
use sim_core::lti::{Discretization, Domain, TransferFunction, c2d, feedback, tf};
use sim_core::response::{
    StepInfo, StepInfoOptions, TimeSpec, auto_time, bandwidth, bode, logspace, margin, step,
    stepinfo, stepinfo_data,
};

fn one() -> TransferFunction {
    tf(&[1.0], &[1.0]).unwrap()
}

// ---------------------------------------------------------------------------------------------
// python-control #467: Bode phase of 1/s³ shown as +90° instead of −270°
// ---------------------------------------------------------------------------------------------

#[test]
fn bode_phase_is_anchored_by_integrators_and_gain_sign() {
    let w = logspace(1e-3, 1e3, 61).unwrap();
    // (model, phase at every frequency): pure k/sⁿ have a constant phase.
    let cases: [(&str, TransferFunction, f64); 6] = [
        ("1/s^3", tf(&[1.0], &[1.0, 0.0, 0.0, 0.0]).unwrap(), -270.0),
        ("1/s^2", tf(&[1.0], &[1.0, 0.0, 0.0]).unwrap(), -180.0),
        ("1/s", tf(&[1.0], &[1.0, 0.0]).unwrap(), -90.0),
        ("-1/s", tf(&[-1.0], &[1.0, 0.0]).unwrap(), -270.0),
        ("s", tf(&[1.0, 0.0], &[1.0]).unwrap(), 90.0),
        ("ball and beam 7/s^2", tf(&[7.0], &[1.0, 0.0, 0.0]).unwrap(), -180.0),
    ];
    for (name, g, want) in cases {
        let b = bode(&g, &w).unwrap();
        for (wk, p) in w.iter().zip(&b.phase_deg) {
            assert!((p - want).abs() < 1e-9, "{name} at w = {wk}: {p}°, want {want}°");
        }
    }
}

#[test]
fn triple_integrator_with_lag_starts_at_minus_270_and_stays_continuous() {
    // 1/(s³(s+1)): −270° − atan(ω), continuous from −270° towards −360°.
    let g = tf(&[1.0], &[1.0, 1.0, 0.0, 0.0, 0.0]).unwrap();
    let w = logspace(1e-4, 1e4, 161).unwrap();
    let b = bode(&g, &w).unwrap();
    for (wk, p) in w.iter().zip(&b.phase_deg) {
        let want = -270.0 - wk.atan().to_degrees();
        assert!((p - want).abs() < 1e-9, "w = {wk}: {p}° vs {want}°");
    }
}

// ---------------------------------------------------------------------------------------------
// python-control #554: step_info wrong when y(0) ≠ 0
// ---------------------------------------------------------------------------------------------

#[test]
fn stepinfo_of_a_model_with_feedthrough() {
    // (s+2)/(s+1): y(t) = 2 − e^{−t}, y(0+) = 1, final value 2. Measured from rest (0):
    // 10 % (0.2) is already passed at t = 0, 90 % (1.8) is reached at t = ln 5, and
    // |y − 2| ≤ 2 % of 2 from t = ln 25 on.
    let g = tf(&[1.0, 2.0], &[1.0, 1.0]).unwrap();
    let opts = StepInfoOptions {
        time: TimeSpec::Uniform { t_final: 10.0, dt: 1e-4 },
        ..Default::default()
    };
    let i = stepinfo(&g, &opts).unwrap();
    assert!((i.rise_time.unwrap() - 5f64.ln()).abs() < 1e-4, "{i:?}");
    assert!((i.settling_time.unwrap() - 25f64.ln()).abs() < 1e-4, "{i:?}");
    assert_eq!(i.overshoot_pct, Some(0.0));
    assert_eq!(i.undershoot_pct, Some(0.0));
    assert_eq!(i.steady_state, Some(2.0));
}

#[test]
fn stepinfo_of_data_starting_away_from_zero() {
    // A 2 → 9 V step of a first-order lag, y = 2 + 7(1 − e^{−t/τ}), recorded long enough that
    // the last sample is the final value: rise τ ln 9, settling τ ln 50, no overshoot. The peak
    // is the largest |y|, 9.
    let tau = 0.0705;
    let t: Vec<f64> = (0..=40_000).map(|k| k as f64 * 1e-4).collect();
    let y: Vec<f64> = t.iter().map(|t| 2.0 + 7.0 * (1.0 - (-t / tau).exp())).collect();
    let i = stepinfo_data(&t, &y, &StepInfoOptions::default()).unwrap();
    assert!((i.rise_time.unwrap() - tau * 9f64.ln()).abs() < 2e-4, "{i:?}");
    assert!((i.settling_time.unwrap() - tau * 50f64.ln()).abs() < 2e-4, "{i:?}");
    assert_eq!(i.overshoot_pct, Some(0.0));
    assert!((i.peak.unwrap() - 9.0).abs() < 1e-9);
    // The same data shifted down by 2 gives the same times: the offset is what #554 got wrong.
    let y0: Vec<f64> = y.iter().map(|v| v - 2.0).collect();
    let j = stepinfo_data(&t, &y0, &StepInfoOptions::default()).unwrap();
    assert!((i.rise_time.unwrap() - j.rise_time.unwrap()).abs() < 1e-9);
    assert!((i.settling_time.unwrap() - j.settling_time.unwrap()).abs() < 1e-9);
}

#[test]
fn stepinfo_of_a_downward_step_from_an_offset() {
    // 9 → 2 V: y = 9 − 7(1 − e^{−t/τ}). The change is negative; times are as for the rise.
    let tau = 0.05;
    let t: Vec<f64> = (0..=20_000).map(|k| k as f64 * 1e-4).collect();
    let y: Vec<f64> = t.iter().map(|t| 9.0 - 7.0 * (1.0 - (-t / tau).exp())).collect();
    let i = stepinfo_data(&t, &y, &StepInfoOptions::default()).unwrap();
    assert!((i.rise_time.unwrap() - tau * 9f64.ln()).abs() < 2e-4, "{i:?}");
    assert!((i.settling_time.unwrap() - tau * 50f64.ln()).abs() < 2e-4, "{i:?}");
    assert_eq!(i.overshoot_pct, Some(0.0));
}

// ---------------------------------------------------------------------------------------------
// python-control #564: numbers returned for responses that never settle
// ---------------------------------------------------------------------------------------------

#[test]
fn never_settling_responses_report_none() {
    let opts = StepInfoOptions::default();
    // Undamped oscillator: y = 1 − cos t never stays in any band.
    let i = stepinfo(&tf(&[1.0], &[1.0, 0.0, 1.0]).unwrap(), &opts).unwrap();
    assert_eq!(i.settling_time, None, "{i:?}");
    // Integrating and unstable models: nothing exists.
    let i = stepinfo(&tf(&[1.0], &[1.0, 1.0, 0.0]).unwrap(), &opts).unwrap();
    assert_eq!(i, StepInfo { warnings: i.warnings.clone(), ..StepInfo::default() });
    assert!(!i.warnings.is_empty());
    let i = stepinfo(&tf(&[1.0], &[1.0, -1.0]).unwrap(), &opts).unwrap();
    assert_eq!((i.settling_time, i.rise_time), (None, None), "{i:?}");
    // A marginally stable closed loop (poles at ±j√2, see below).
    let i = stepinfo(&marginal_loop(), &opts).unwrap();
    assert_eq!(i.settling_time, None, "{i:?}");
    // Measured data that is still ringing at the end of the record.
    let t: Vec<f64> = (0..2000).map(|k| k as f64 * 0.01).collect();
    let y: Vec<f64> = t.iter().map(|t| 1.0 - (3.0 * t).cos()).collect();
    let i = stepinfo_data(&t, &y, &StepInfoOptions { y_final: Some(1.0), ..Default::default() })
        .unwrap();
    assert_eq!(i.settling_time, None, "{i:?}");
}

#[test]
fn a_response_that_never_reaches_90_percent_has_no_rise_time() {
    // Data that creeps to 50 % of its stated final value.
    let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.01).collect();
    let y: Vec<f64> = t.iter().map(|t| 0.5 * (1.0 - (-t).exp())).collect();
    let i = stepinfo_data(&t, &y, &StepInfoOptions { y_final: Some(1.0), ..Default::default() })
        .unwrap();
    assert_eq!(i.rise_time, None, "{i:?}");
    assert_eq!(i.settling_time, None, "{i:?}");
}

// ---------------------------------------------------------------------------------------------
// python-control #640: DC gain NaN for a pole-zero cancellation at s = 0
// ---------------------------------------------------------------------------------------------

#[test]
fn dcgain_of_cancellations_is_the_limit() {
    // s/(s(s+1)) → 1/(s+1): 1.
    let g = tf(&[1.0, 0.0], &[1.0, 1.0, 0.0]).unwrap();
    assert_eq!(dcgain(&g).unwrap(), 1.0);
    // s²/(s²(s+2)) → 1/(s+2): 0.5.
    assert_eq!(dcgain(&tf(&[1.0, 0.0, 0.0], &[1.0, 2.0, 0.0, 0.0]).unwrap()).unwrap(), 0.5);
    // s/(s²(s+1)): one integrator left, infinite.
    assert_eq!(dcgain(&tf(&[1.0, 0.0], &[1.0, 1.0, 0.0, 0.0]).unwrap()).unwrap(), f64::INFINITY);
    // Discrete: (z−1)/((z−1)(z−0.5)) → 1/(z−0.5) at z = 1: 2.
    let d =
        TransferFunction::new(vec![1.0, -1.0], vec![1.0, -1.5, 0.5], Domain::Discrete { ts: 0.1 })
            .unwrap();
    assert!((dcgain(&d).unwrap() - 2.0).abs() < 1e-12);
    // What depends on the DC gain works too: the step settles to 1, stepinfo is that of 1/(s+1).
    let i = stepinfo(
        &g,
        &StepInfoOptions {
            time: TimeSpec::Uniform { t_final: 10.0, dt: 1e-4 },
            ..Default::default()
        },
    )
    .unwrap();
    assert!((i.rise_time.unwrap() - 9f64.ln()).abs() < 2e-4, "{i:?}");
    assert_eq!(i.steady_state, Some(1.0));
    // python-control 0.10.2 bandwidth docstring value for 1/(s+1).
    assert!((bandwidth(&g).unwrap().unwrap() - 0.9976283451102316).abs() < 1e-9);
}

// ---------------------------------------------------------------------------------------------
// python-control #384: automatic time vector of 3e15 s on a marginally stable loop
// ---------------------------------------------------------------------------------------------

/// 6/(s(s+1)(s+2)) in unity feedback: 6/(s³ + 3s² + 2s + 6) = 6/((s+3)(s²+2)), poles −3 and
/// ±j√2 (the textbook loop at its ultimate gain, GM = 6).
fn marginal_loop() -> TransferFunction {
    feedback(&tf(&[6.0], &[1.0, 3.0, 2.0, 0.0]).unwrap(), &one(), -1.0).unwrap()
}

#[test]
fn automatic_time_vector_is_bounded_for_marginal_and_unstable_loops() {
    let g = marginal_loop();
    let p = poles(&g).unwrap();
    assert!(
        p.iter().any(|z| z.re.abs() < 1e-9 && (z.im.abs() - 2f64.sqrt()).abs() < 1e-9),
        "{p:?}"
    );
    let (t_final, dt, warnings) = auto_time(&g).unwrap();
    // Ten periods of the 2π/√2 oscillation is ≈ 44 s; anything near 3e15 s is the bug.
    assert!(t_final > 20.0 && t_final < 1000.0, "t_final = {t_final}");
    assert!(dt > 0.0 && t_final / dt <= 5001.0, "dt = {dt}");
    assert!(!warnings.is_empty(), "a marginal loop must come with a warning");
    let r = step(&g, &TimeSpec::Auto).unwrap();
    assert!(r.t.len() <= 5001 && r.t.last().unwrap() < &1000.0);
    assert!(r.y.iter().all(|v| v.is_finite()));
    // Integrators, double integrators, unstable and undamped plants are all bounded.
    for den in [
        vec![1.0, 0.0],
        vec![1.0, 0.0, 0.0],
        vec![1.0, -5.0],
        vec![1.0, 0.0, 1e-6],
        vec![1.0, 1e-9],
    ] {
        let g = tf(&[1.0], &den).unwrap();
        let (t_final, _, _) = auto_time(&g).unwrap();
        assert!(t_final.is_finite() && t_final > 0.0 && t_final <= 86_400.0, "{den:?}: {t_final}");
    }
    // A discrete marginal loop (ZOH of the same loop at 10 ms) too.
    let gd = c2d(&g, 0.01, Discretization::Zoh).unwrap();
    let (t_final, dt, _) = auto_time(&gd).unwrap();
    assert!(t_final < 2000.0 && (dt - 0.01).abs() < 1e-15, "{t_final} {dt}");
}

// ---------------------------------------------------------------------------------------------
// python-control #947: gain margin in plain units where dB was meant
// ---------------------------------------------------------------------------------------------

#[test]
fn gain_margin_is_in_db() {
    // L = K/(s(s+1)(s+2)): the phase crosses −180° at ω = √2, where |L| = K/6.
    for (k, gm_db) in [(1.0, 20.0 * 6f64.log10()), (6.0, 0.0), (12.0, -20.0 * 2f64.log10())] {
        let l = tf(&[k], &[1.0, 3.0, 2.0, 0.0]).unwrap();
        let m = margin(&l).unwrap();
        let got = m.gain_margin_db.unwrap();
        assert!((got - gm_db).abs() < 1e-9, "K = {k}: {got} dB, want {gm_db} dB");
        assert!((m.w_phase_crossover.unwrap() - 2f64.sqrt()).abs() < 1e-9);
    }
    // No phase crossover: infinite gain margin is None, never 0, NaN or ∞.
    let m = margin(&tf(&[100.0], &[0.05, 1.0]).unwrap()).unwrap();
    assert_eq!((m.gain_margin_db, m.w_phase_crossover), (None, None));
    assert!(m.phase_margin_deg.unwrap().is_finite());
}
