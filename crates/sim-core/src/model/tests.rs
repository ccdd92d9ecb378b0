#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
use super::*;

fn spec(json: &str) -> ModelSpec {
    serde_json::from_str(json).unwrap()
}

#[test]
fn a_p_loop_with_zoh_follows_the_exact_discrete_recurrence() {
    // Analytic: with the plant K/(τs + 1) under a held input, y[k+1] = a y[k] + K (1 − a) u[k],
    // a = e^(−T/τ); the P controller gives u[k] = kp (r − y[k]).
    let m = spec(
        r#"{"params": {"K": 2.42, "tau": 0.0705},
            "simulation": {"t_final": 1.0, "dt": 0.005, "rtol": 1e-11, "atol": 1e-13},
            "block": [
              {"kind": "step", "name": "r", "final": 15},
              {"kind": "sum", "name": "e", "inputs": ["r", "-w"]},
              {"kind": "pid", "name": "u", "input": "e", "kp": 1, "dt": 0.005, "u_min": -12, "u_max": 12},
              {"kind": "tf", "name": "w", "input": "u", "expr": "K/(tau*s + 1)"}
            ]}"#,
    );
    let sim = simulate(&m).unwrap();
    let a = (-0.005f64 / 0.0705).exp();
    let mut y = 0.0;
    for k in 0..sim.t.len() {
        assert!((sim.signals["w"][k] - y).abs() < 1e-8, "k = {k}: {} vs {y}", sim.signals["w"][k]);
        let u = (15.0 - y).clamp(-12.0, 12.0);
        assert!((sim.signals["u"][k] - u).abs() < 1e-8, "k = {k}");
        y = a * y + 2.42 * (1.0 - a) * u;
    }
    // The steady state of the P loop: K kp r/(1 + K kp).
    let last = *sim.signals["w"].last().unwrap();
    assert!((last - 2.42 * 15.0 / 3.42).abs() < 1e-6);
}

#[test]
fn the_dc_motor_block_is_its_transfer_function_without_friction() {
    // ω/V = Kt/((L s + R)(J s + b) + Kt Ke), the gimbal motor of the thesis.
    let m = spec(
        r#"{"params": {"R": 2.6, "L": 8.6e-5, "K": 3.1e-4, "J": 1e-7, "b": 5.3e-7},
            "simulation": {"t_final": 0.5, "dt": 0.005, "rtol": 1e-10, "atol": 1e-12},
            "block": [
              {"kind": "step", "name": "v", "final": 1.5},
              {"kind": "dc-motor", "name": "m", "input": "v", "r": "R", "l": "L", "ke": "K", "j": "J", "b": "b"},
              {"kind": "tf", "name": "ref", "input": "v", "expr": "K/((L*s + R)*(J*s + b) + K*K)"}
            ]}"#,
    );
    let sim = simulate(&m).unwrap();
    let (w, r) = (&sim.signals["m"], &sim.signals["ref"]);
    let top = r.iter().copied().fold(0.0, f64::max);
    for k in 0..w.len() {
        assert!((w[k] - r[k]).abs() < 1e-6 * top, "k = {k}: {} vs {}", w[k], r[k]);
    }
    // θ is the integral of ω, i the current: at the end, i = (V − Ke ω)/R.
    let n = w.len() - 1;
    assert!((sim.signals["m.i"][n] - (1.5 - 3.1e-4 * w[n]) / 2.6).abs() < 1e-6);
    assert!(sim.signals["m.theta"][n] > 0.0);
}

#[test]
fn a_motor_with_friction_stays_stuck_below_breakaway_and_turns_above() {
    let model = |v: f64| {
        spec(&format!(
            r#"{{"simulation": {{"t_final": 3.0, "dt": 0.01}},
                "block": [
                  {{"kind": "constant", "name": "v", "value": {v}}},
                  {{"kind": "dc-motor", "name": "m", "input": "v", "r": 2.6, "l": 8.6e-5, "ke": 3.1e-4,
                    "j": 1e-7, "b": 5.3e-7, "friction": {{"coulomb": 3.3e-5, "stiction": 4e-5}}}}
                ]}}"#
        ))
    };
    // Breakaway needs Kt V/R > 4e-5 N·m: V > 0.335 V.
    let stuck = simulate(&model(0.3)).unwrap();
    assert!(
        stuck.signals["m"].iter().all(|&w| w == 0.0),
        "a stuck rotor does not creep or chatter"
    );
    let turning = simulate(&model(1.5)).unwrap();
    // Steady state (the mechanical time constant is 0.18 s): Kt (V − Ke ω)/R = b ω + Tc.
    let (kt, r, b, tc) = (3.1e-4, 2.6, 5.3e-7, 3.3e-5);
    let w_ss = (kt * 1.5 / r - tc) / (b + kt * kt / r);
    let last = *turning.signals["m"].last().unwrap();
    assert!((last - w_ss).abs() < 1e-4 * w_ss, "{last} vs {w_ss}");
}

#[test]
fn without_anti_windup_a_saturated_pi_overshoots_more() {
    // The same PI on a loaded motor (τ = 0.5 s), its output limited to ±6 V, once by the PID's own
    // limits (conditional integration) and once by a saturation after an unlimited PID.
    let run = |windup: bool| {
        let (limits, sat) = if windup {
            ("", r#"{"kind": "saturation", "name": "v", "input": "u", "min": -6, "max": 6},"#)
        } else {
            (
                r#", "u_min": -6, "u_max": 6"#,
                r#"{"kind": "gain", "name": "v", "input": "u", "k": 1},"#,
            )
        };
        let m = spec(&format!(
            r#"{{"simulation": {{"t_final": 6.0, "dt": 0.005}},
                "block": [
                  {{"kind": "step", "name": "r", "final": 10}},
                  {{"kind": "sum", "name": "e", "inputs": ["r", "-w"]}},
                  {{"kind": "pid", "name": "u", "input": "e", "kp": 1, "ki": 8, "dt": 0.005{limits}}},
                  {sat}
                  {{"kind": "tf", "name": "w", "input": "v", "expr": "2.42/(0.5*s + 1)"}}
                ]}}"#
        ));
        let sim = simulate(&m).unwrap();
        assert!(sim.signals["v"].iter().all(|v| v.abs() <= 6.0 + 1e-12));
        sim.signals["w"].iter().copied().fold(0.0, f64::max)
    };
    let (with, without) = (run(false), run(true));
    // 10 rad/s needs 4.1 V and the loop starts at 10 V, saturated: the integral winds up without
    // the PID's own limits.
    assert!(with < 11.5 && without > with + 1.0, "peaks {with} and {without} rad/s");
}

#[test]
fn models_that_cannot_run_are_explained() {
    let bad = |json: &str| simulate(&spec(json)).unwrap_err().to_string();
    let e = bad(r#"{"block": [{"kind": "gain", "name": "y", "input": "x", "k": 1}]}"#);
    assert!(e.contains("reads `x`, but no block gives"), "{e}");
    let e = bad(r#"{"block": [{"kind": "constant", "name": "r", "value": 1},
                      {"kind": "sum", "name": "e", "inputs": ["r", "-y"]},
                      {"kind": "gain", "name": "y", "input": "e", "k": 2}]}"#);
    assert!(e.contains("algebraic loop"), "{e}");
    let e = bad(
        r#"{"block": [{"kind": "constant", "name": "r", "value": 1}, {"kind": "constant", "name": "r", "value": 2}]}"#,
    );
    assert!(e.contains("unique"), "{e}");
    let e = bad(r#"{"block": [{"kind": "constant", "name": "r", "value": 1},
                      {"kind": "tf", "name": "y", "input": "r", "expr": "c2d(1/(s+1), 0.1)"}]}"#);
    assert!(e.contains("continuous"), "{e}");
    let e = bad(
        r#"{"block": [{"kind": "ode", "name": "x", "states": ["p"], "initial": [1], "derivatives": ["p*p"]}],
            "simulation": {"t_final": 2}}"#,
    );
    assert!(e.contains("step size") || e.contains("not a finite number"), "{e}");
}
