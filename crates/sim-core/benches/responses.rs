//! Criterion benchmarks of the responses every page figure computes: `lsim` (2 states, 1e6
//! samples), `step`, `bode` (1000 points) and `stepinfo`.
//!
//! `cargo bench -p sim-core --bench responses` runs in about a minute: every group uses the
//! smallest sample size criterion accepts and short measurement windows. Pass criterion's own
//! flags after `--` for longer runs, e.g. `-- --sample-size 50 --measurement-time 10`.

#![allow(clippy::expect_used, reason = "benchmark setup on fixed, valid models")]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sim_core::lti::{TransferFunction, tf};
use sim_core::response::{
    Hold, Simulator, StepInfoOptions, TimeSpec, bode, logspace, lsim, step, stepinfo, stepinfo_data,
};

/// HexaMotor plant with the sensor lag, 2.42/((0.0705 s + 1)(0.05 s + 1)): two states.
fn plant() -> TransferFunction {
    tf(&[2.42], &[0.0705 * 0.05, 0.0705 + 0.05, 1.0]).expect("valid model")
}

/// The MATLAB stepinfo help example, a fourth-order model.
fn fourth_order() -> TransferFunction {
    tf(&[1.0, 5.0, 5.0], &[1.0, 1.65, 5.0, 6.5, 2.0]).expect("valid model")
}

fn bench_lsim(c: &mut Criterion) {
    let n = 1_000_000;
    let dt = 1e-4;
    let g = plant();
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let u: Vec<f64> = t.iter().map(|t| (2.0 * std::f64::consts::PI * 5.0 * t).sin()).collect();
    let mut group = c.benchmark_group("lsim_2state_1e6");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("lsim_foh", |b| {
        b.iter(|| lsim(black_box(&g), black_box(&t), black_box(&u), Hold::Foh).expect("lsim"))
    });
    group.bench_function("lsim_zoh", |b| {
        b.iter(|| lsim(black_box(&g), black_box(&t), black_box(&u), Hold::Zoh).expect("lsim"))
    });
    let sim = Simulator::new(&g.to_ss().expect("ss").balanced(), dt, Hold::Foh).expect("sim");
    let mut y = Vec::with_capacity(n);
    group.bench_function("simulator_run_into_foh", |b| {
        b.iter(|| sim.run_into(black_box(&u), None, &mut y).expect("run"))
    });
    group.finish();
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    let g = plant();
    group.throughput(Throughput::Elements(10_001));
    group.bench_function("plant_10001_samples", |b| {
        b.iter(|| step(black_box(&g), &TimeSpec::Uniform { t_final: 1.0, dt: 1e-4 }).expect("step"))
    });
    group.throughput(Throughput::Elements(1));
    let g4 = fourth_order();
    group.bench_function("fourth_order_auto_time", |b| {
        b.iter(|| step(black_box(&g4), &TimeSpec::Auto).expect("step"))
    });
    group.finish();
}

fn bench_bode(c: &mut Criterion) {
    let mut group = c.benchmark_group("bode_1000_points");
    let w = logspace(1e-2, 1e4, 1000).expect("grid");
    group.throughput(Throughput::Elements(1000));
    let g = plant();
    group.bench_function("plant", |b| b.iter(|| bode(black_box(&g), black_box(&w)).expect("bode")));
    let g4 = fourth_order();
    group.bench_function("fourth_order", |b| {
        b.iter(|| bode(black_box(&g4), black_box(&w)).expect("bode"))
    });
    group.finish();
}

fn bench_stepinfo(c: &mut Criterion) {
    let mut group = c.benchmark_group("stepinfo");
    let g4 = fourth_order();
    group.bench_function("fourth_order_model_auto", |b| {
        b.iter(|| stepinfo(black_box(&g4), &StepInfoOptions::default()).expect("stepinfo"))
    });
    let t: Vec<f64> = (0..100_000).map(|k| k as f64 * 1e-4).collect();
    let y: Vec<f64> = t.iter().map(|t| 2.0 + 7.0 * (1.0 - (-t / 0.0705).exp())).collect();
    group.throughput(Throughput::Elements(100_000));
    group.bench_function("data_1e5_samples", |b| {
        b.iter(|| {
            stepinfo_data(black_box(&t), black_box(&y), &StepInfoOptions::default())
                .expect("stepinfo")
        })
    });
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_lsim, bench_step, bench_bode, bench_stepinfo
}
criterion_main!(benches);
