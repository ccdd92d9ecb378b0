//! sim-core's Dormand–Prince integrator against scipy on smooth nonlinear systems: a pendulum
//! far from its linear range, Van der Pol, the nonlinear ball and beam with a moving beam, and
//! a DC motor with its current as a state and smooth Coulomb friction
//! (`tests/reference/ode.py`: `solve_ivp` DOP853 at rtol 1e-13). At rtol 1e-10 every sample
//! agrees to 1e-6 relative to the state's range; fixed-step RK4 with a small step agrees too.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use serde::Deserialize;
use sim_core::ode::{Dopri5Options, Method, Rhs, solve};

#[derive(Deserialize)]
struct File {
    source: String,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    x0: Vec<f64>,
    t: Vec<f64>,
    x: Vec<Vec<f64>>,
}

/// The same models as the reference script, in the same words.
fn model(name: &str) -> Box<dyn Rhs> {
    match name {
        "pendulum" => Box::new(|_t: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = -9.81 * x[0].sin() - 0.1 * x[1];
        }),
        "van_der_pol" => Box::new(|_t: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = (1.0 - x[0] * x[0]) * x[1] - x[0];
        }),
        "ball_beam" => Box::new(|t: f64, x: &[f64], dx: &mut [f64]| {
            let (m, rb, g) = (0.111, 0.015, 9.81);
            let j = 0.4 * m * rb * rb;
            let alpha = 0.05 * (2.0 * t).sin();
            let alpha_dot = 0.1 * (2.0 * t).cos();
            dx[0] = x[1];
            dx[1] = (m * x[0] * alpha_dot * alpha_dot - m * g * alpha.sin()) / (j / (rb * rb) + m);
        }),
        "motor" => Box::new(|_t: f64, x: &[f64], dx: &mut [f64]| {
            let (r, l, ke, j, b, tc, v) = (2.6, 8.6e-5, 3.1e-4, 1e-7, 5.3e-7, 3.3e-5, 1.5);
            dx[0] = (v - r * x[0] - ke * x[1]) / l;
            dx[1] = (ke * x[0] - b * x[1] - tc * (x[1] / 0.5).tanh()) / j;
        }),
        other => panic!("no model {other}"),
    }
}

fn load() -> File {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/reference/ode.json");
    let file: File = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert!(file.source.contains("scipy") && file.source.contains("DOP853"));
    assert_eq!(file.cases.len(), 4);
    file
}

/// The worst error over the samples, relative to each state's range over the run.
fn worst(c: &Case, got: &[Vec<f64>]) -> f64 {
    let n = c.x0.len();
    let mut worst = 0.0_f64;
    for i in 0..n {
        let range = c.x.iter().map(|r| r[i].abs()).fold(0.0, f64::max).max(1e-300);
        for (want, have) in c.x.iter().zip(got) {
            worst = worst.max((want[i] - have[i]).abs() / range);
        }
    }
    worst
}

#[test]
fn dopri5_agrees_with_scipy_on_smooth_nonlinear_systems() {
    for c in load().cases {
        let mut f = model(&c.name);
        let opts = Dopri5Options { rtol: 1e-10, atol: 1e-12, ..Dopri5Options::default() };
        let s = solve(f.as_mut(), &c.x0, &c.t, Method::Dopri5(opts)).unwrap();
        assert_eq!(s.t, c.t, "{}: the output times are the ones asked for", c.name);
        let e = worst(&c, &s.x);
        println!("{}: worst relative error {e:.2e} in {} steps", c.name, s.stats.steps);
        assert!(e < 1e-6, "{}: {e}", c.name);
    }
}

#[test]
fn rk4_with_a_small_step_agrees_too() {
    for c in load().cases {
        let mut f = model(&c.name);
        // The motor's electrical time constant is L/R = 33 µs: RK4 needs a step below it.
        let h = if c.name == "motor" { 5e-6 } else { 1e-3 };
        let s = solve(f.as_mut(), &c.x0, &c.t, Method::Rk4 { h }).unwrap();
        let e = worst(&c, &s.x);
        println!("{} (RK4, h = {h} s): worst relative error {e:.2e}", c.name);
        assert!(e < 1e-6, "{}: {e}", c.name);
    }
}

#[test]
fn an_ode_block_written_as_text_agrees_with_scipy() {
    // The same nonlinear ball and beam as the reference, as a student writes it in a model
    // file: (J/R² + m) r̈ = m r α̇² − m g sin α with α = 0.05 sin 2t.
    let c = load().cases.into_iter().find(|c| c.name == "ball_beam").unwrap();
    let spec: sim_core::model::ModelSpec = serde_json::from_str(
        r#"{"params": {"m": 0.111, "Rb": 0.015, "g": 9.81, "J": 9.99e-6},
            "simulation": {"t_final": 3.0, "dt": 0.05, "rtol": 1e-10, "atol": 1e-12},
            "block": [{"kind": "ode", "name": "ball", "states": ["r", "v"], "initial": [0.1, 0],
                       "derivatives": ["v", "(m*r*(0.1*cos(2*t))^2 - m*g*sin(0.05*sin(2*t)))/(J/Rb^2 + m)"]}]}"#,
    )
    .unwrap();
    let sim = sim_core::model::simulate(&spec).unwrap();
    assert_eq!(sim.t.len(), c.t.len());
    let got: Vec<Vec<f64>> = (0..sim.t.len())
        .map(|k| vec![sim.signals["ball.r"][k], sim.signals["ball.v"][k]])
        .collect();
    let e = worst(&c, &got);
    println!("ball and beam as an ode block: worst relative error {e:.2e}");
    assert!(e < 1e-6, "{e}");
}
