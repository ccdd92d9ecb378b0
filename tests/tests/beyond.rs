//! The figures of `labs/nonlinear/` and `labs/estimation/` (the nonlinear, phase-portrait, friction, estimator,
//! pi-map and identify kinds), computed through loopbook-figures as the page computes them,
//! against closed forms and sim-core's own functions:
//! - a motor with Coulomb friction settles at K·(V − V_c) and never moves below breakaway;
//! - the PI loop's voltage stays within the 12 V limit and the speed reaches the reference;
//! - the ball's full equation agrees with its linearisation for small tilts and not for large;
//! - every phase-portrait trajectory of the PD-controlled ball ends at the origin;
//! - the friction curve is the Coulomb value far from rest, the breakaway value at rest;
//! - the Kalman filter beats the complementary one and is near its own predicted variance;
//! - a point of the pi-map's 10 % curve overshoots by 10 % (sim-core's `iso_overshoot`);
//! - without noise, ARX(2, 2, 1) recovers the ZOH model of the second-order plant exactly.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use loopbook_figures::{Model, Opts, Output};
use loopbook_labs::render::render_labs;
use loopbook_labs::{FigureSpec, Scalar};
use sim_core::expr::{Env, Value, eval};
use std::path::PathBuf;

/// The figure `id` of the `nonlinear` or `estimation` lab, with that lab's defaults.
fn find(id: &str) -> (FigureSpec, Env) {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../labs"));
    for lab in render_labs(&root).unwrap() {
        if !matches!(lab.slug(), "nonlinear" | "estimation") {
            continue;
        }
        if let Some(f) = lab.figures.iter().find(|f| f.id == id) {
            return (f.clone(), lab.lab.param_values(None));
        }
    }
    panic!("no figure {id}")
}

/// The figure `id` computed with the lab's defaults, its sliders at their starting values,
/// then `set`.
fn compute(id: &str, set: &[(&str, f64)]) -> Output {
    let (f, params) = find(id);
    let mut env = params.clone();
    for s in &f.sliders {
        let v = match &s.default {
            Some(Scalar::Number(x)) => *x,
            Some(Scalar::Expr(e)) => match eval(e, &params).unwrap() {
                Value::Number(x) => x,
                _ => panic!("slider default"),
            },
            None => params[&s.name],
        };
        env.insert(s.name.clone(), v);
    }
    for (k, v) in set {
        env.insert((*k).to_string(), *v);
    }
    let mut model = Model::new(f).unwrap();
    model.read_setup().unwrap();
    model.compute(&env, &Opts::default()).unwrap()
}

fn series<'a>(out: &'a Output, chart: usize, name: &str) -> &'a [(f64, f64)] {
    let c = &out.charts[chart];
    &c.series.iter().find(|s| s.name == name).unwrap_or_else(|| panic!("no series {name}")).points
}

#[test]
fn friction_lowers_the_speed_by_k_vc_and_holds_the_shaft_below_breakaway() {
    let (k, vc) = (2.42, 0.28);
    let out = compute("friction-step", &[("V_step", 2.0)]);
    let w = out.key("final_motor").unwrap();
    assert!((w - k * (2.0 - vc)).abs() < 2e-3 * k * 2.0, "settles at {w}, expected {}", k * 1.72);
    let lin = series(&out, 0, "linear model K/(τs + 1)");
    assert!((lin.last().unwrap().1 - 2.0 * k).abs() < 1e-3 * k, "the linear model settles at K·V");
    let still = compute("friction-step", &[("V_step", 0.3)]);
    let motor = series(&still, 0, "motor with friction");
    assert!(motor.iter().all(|(_, w)| *w == 0.0), "0.3 V is below the 0.32 V breakaway");
}

#[test]
fn the_limited_pi_stays_within_12_v_and_reaches_the_reference() {
    let out = compute("pi-limit", &[]);
    let u = series(&out, 1, "voltage the PI applies");
    assert!(u.iter().all(|(_, v)| v.abs() <= 12.0 + 1e-12));
    assert!(u.iter().any(|(_, v)| *v == 12.0), "the limit is reached");
    let w = out.key("final_motor").unwrap();
    assert!((w - 20.0).abs() < 0.05, "ends at {w} rad/s");
}

#[test]
fn the_ball_agrees_with_its_linearisation_only_for_small_tilts() {
    let small = compute("ball-open", &[("A", 0.05), ("w", 2.0)]);
    let big = compute("ball-open", &[("A", 0.5), ("w", 4.0)]);
    let (d_small, d_big) =
        (small.key("max_difference").unwrap(), big.key("max_difference").unwrap());
    assert!(d_small < 2e-3, "small tilt: {d_small} m apart");
    assert!(d_big > 50.0 * d_small, "large tilt: {d_big} m apart");
    // The linearised model in closed form: r = 0.1 + 5gA/(7ω²)(sin ωt − ωt).
    let lin = series(&small, 0, "linearised");
    for &(t, r) in lin.iter().step_by(25) {
        let exact = 0.1 + 5.0 * 9.81 * 0.05 / (7.0 * 4.0) * ((2.0 * t).sin() - 2.0 * t);
        assert!((r - exact).abs() < 1e-6, "t = {t}: {r} vs {exact}");
    }
}

#[test]
fn every_trajectory_of_the_controlled_ball_ends_at_the_centre() {
    let out = compute("ball-portrait", &[]);
    for k in 0..4 {
        let (x, y) =
            (out.key(&format!("end_x_{k}")).unwrap(), out.key(&format!("end_y_{k}")).unwrap());
        assert!(x.abs() < 5e-3 && y.abs() < 5e-3, "trajectory {k} ends at ({x}, {y})");
    }
    // Far from the centre the beam sits on its limit: the speed changes at 5/7·g·sin(0.25).
    let a = 5.0 / 7.0 * 9.81 * 0.25_f64.sin();
    let first = series(&out, 0, "r0 = -0.18 m");
    let (x0, v0) = first[0];
    let (x1, v1) = first[3];
    assert!(x0 < x1 && v0 == 0.0);
    let accel = (v1 * v1 - v0 * v0) / (2.0 * (x1 - x0));
    assert!((accel - a).abs() < 0.02 * a, "{accel} vs {a}");
}

#[test]
fn the_friction_curve_is_coulomb_when_sliding_and_breakaway_at_rest() {
    let out = compute("friction-curve", &[("w_s", 1.0)]);
    assert_eq!(out.key("breakaway"), Some(0.32));
    let far = out.key("friction_at_speed_max").unwrap();
    assert!((far - 0.28).abs() < 1e-12, "{far}");
    let fwd = series(&out, 0, "sliding, forwards");
    // Stribeck: Fc + (Fs − Fc)·exp(−(v/vs)²).
    for &(v, f) in fwd {
        let expect = 0.28 + 0.04 * (-(v / 1.0_f64).powi(2)).exp();
        assert!((f - expect).abs() < 1e-12, "at {v}: {f}");
    }
}

#[test]
fn the_kalman_filter_beats_the_complementary_filter_on_the_gimbal_noise() {
    for tau in [0.1, 0.5, 2.0] {
        let out = compute("tilt-filters", &[("tau_c", tau)]);
        let (kf, pred, cf) = (
            out.key("kalman_var").unwrap(),
            out.key("kalman_predicted_var").unwrap(),
            out.key("complementary_var").unwrap(),
        );
        assert!(kf < cf, "τ = {tau}: Kalman {kf}, complementary {cf}");
        assert!((kf / pred - 1.0).abs() < 0.5, "τ = {tau}: {kf} vs predicted {pred}");
    }
}

#[test]
fn a_point_on_the_ten_percent_curve_overshoots_by_ten_percent() {
    let plant = sim_core::control::SampledPlant {
        k: 2.42,
        tau_s: 0.0705,
        filter_s: 0.05,
        ts: 0.005,
        u_max: 12.0,
    };
    let p = sim_core::control::iso_overshoot(&plant, 10.0, 15.0, &[0.5], 200.0).unwrap();
    let ki = p[0].ki.unwrap();
    let out = compute("pi-design-map", &[("Kp", 0.5), ("Ki", ki)]);
    let over = out.key("overshoot_pct").unwrap();
    assert!((over - 10.0).abs() < 1e-4, "{over} %");
    let curve = series(&out, 0, "10 % overshoot");
    assert!(curve.len() >= 10, "{} points", curve.len());
}

#[test]
fn without_noise_arx_recovers_the_sampled_plant() {
    let out = compute("arx-second", &[("sd", 0.0)]);
    // The ZOH model of K/((τs+1)(T_f s+1)) is exactly ARX(2, 2, 1): a perfect fit, gain K.
    let fit = out.key("fit_pct").unwrap();
    assert!(fit > 99.99, "{fit} %");
    let dc = out.key("dc_gain").unwrap();
    assert!((dc - 2.42).abs() < 1e-6, "{dc}");
    let first = compute("arx-first", &[("sd", 0.0)]);
    assert!(first.key("fit_pct").unwrap() < fit, "a first-order model fits worse");
    let noisy = compute("arx-second", &[("sd", 1.0)]);
    assert!(noisy.key("fit_pct").unwrap() < 99.0);
}
