//! State estimation in sim-core: the Riccati solution against scipy's `solve_discrete_are`
//! (`tests/reference/dare.py`), and the Kalman and complementary filters of an IMU's tilt on
//! simulated gyro and accelerometer data with the noise figures of the gimbal thesis (Q_angle
//! 0.001, Q_bias 0.003, R 0.03): the Kalman filter's error variance is the one it predicts, and
//! no complementary filter beats it.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use nalgebra::DMatrix;
use serde::Deserialize;
use sim_core::estimate::{Complementary, Kalman, dare, steady_state};
use sim_core::noise::Noise;

#[derive(Deserialize)]
struct File {
    source: String,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    q: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
    x: Vec<Vec<f64>>,
}

fn mat(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn dare_agrees_with_scipy() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/reference/dare.json");
    let file: File = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert!(file.source.contains("solve_discrete_are"));
    assert_eq!(file.cases.len(), 3);
    for c in &file.cases {
        let x = dare(&mat(&c.a), &mat(&c.b), &mat(&c.q), &mat(&c.r)).unwrap();
        let want = mat(&c.x);
        let rel = (&x - &want).norm() / want.norm();
        println!("{}: relative difference {rel:.2e}", c.name);
        assert!(rel < 1e-9, "{}: {x} against {want}", c.name);
    }
    // No stabilising solution: an unstable mode the input cannot reach.
    let a = DMatrix::from_row_slice(2, 2, &[1.5, 0.0, 0.0, 0.5]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let e = dare(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
    assert!(e.to_string().contains("no stabilising solution"), "{e}");
}

#[test]
fn the_kalman_filter_predicts_its_own_error_and_beats_the_complementary_filter() {
    let dt = 0.005;
    let (q_angle, q_bias, r_meas) = (0.001, 0.003, 0.03);
    // Angle and gyro bias; the gyro reading drives the angle (input), the accelerometer sees
    // the angle.
    let a = DMatrix::from_row_slice(2, 2, &[1.0, -dt, 0.0, 1.0]);
    let b = DMatrix::from_row_slice(2, 1, &[dt, 0.0]);
    let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![q_angle * dt, q_bias * dt]));
    let r = DMatrix::from_element(1, 1, r_meas);
    let (_, k_ss, p_upd) = steady_state(&a, &c, &q, &r).unwrap();
    let mut kf =
        Kalman::new((a.clone(), b, c), (q.clone(), r), &[0.0, 0.0], DMatrix::identity(2, 2))
            .unwrap();
    let mut comps: Vec<Complementary> =
        [0.05, 0.2, 0.5, 1.0, 2.0].iter().map(|&tau| Complementary { tau, angle: 0.0 }).collect();
    let mut noise = Noise::new(2026);
    // The true motion: a slow swing driven by the model's own process noise, and a drifting
    // bias, so the filter's model is exactly right.
    let (mut angle, mut bias) = (0.0_f64, 0.02_f64);
    let n = 200_000;
    let skip = 10_000;
    let (mut kf_sq, mut comp_sq) = (0.0, vec![0.0; comps.len()]);
    for k in 0..n {
        let rate = 0.8 * (0.5 * k as f64 * dt).sin();
        let gyro = rate + bias;
        // The filter's model: angle ← angle + dt (gyro − bias), plus noise.
        angle += dt * (gyro - bias) + noise.gaussian((q_angle * dt).sqrt());
        bias += noise.gaussian((q_bias * dt).sqrt());
        let accel = angle + noise.gaussian(r_meas.sqrt());
        kf.predict(&[gyro]).unwrap();
        kf.update(&[accel]).unwrap();
        for (cf, sq) in comps.iter_mut().zip(comp_sq.iter_mut()) {
            let e = cf.update(gyro, accel, dt) - angle;
            if k >= skip {
                *sq += e * e;
            }
        }
        if k >= skip {
            kf_sq += (kf.x()[0] - angle).powi(2);
        }
    }
    let m = (n - skip) as f64;
    let kf_var = kf_sq / m;
    let predicted = p_upd[(0, 0)];
    println!("Kalman: error variance {kf_var:.3e}, predicted {predicted:.3e}, gain {k_ss}");
    // The time-varying filter has converged to the steady state.
    assert!((kf.p()[(0, 0)] / predicted - 1.0).abs() < 1e-6);
    // The empirical variance agrees with the prediction within its sampling error: the
    // error's correlation time is about 1/K ≈ 50 samples, so 190 000 samples are worth about
    // 3 800 independent ones, a standard error of √(2/3800) ≈ 2.3 %.
    assert!((kf_var / predicted - 1.0).abs() < 0.07, "{kf_var} vs {predicted}");
    for (cf, sq) in comps.iter().zip(&comp_sq) {
        let v = sq / m;
        println!("complementary τ = {} s: error variance {v:.3e}", cf.tau);
        assert!(v > kf_var, "the Kalman filter is the best linear estimator here");
    }
}
