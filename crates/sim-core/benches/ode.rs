//! Criterion benchmarks of the nonlinear simulation: the DC motor with its current as a state,
//! stick-slip friction, 8-bit PWM, the measurement filter and the firmware's PI sampled at
//! 1 kHz, over 10 s (`docs/models/hexamotor-friction.toml`: 4 continuous states, 10 000
//! samples, the rotor sticking between pulses); and the same with fixed-step RK4 at the sample
//! period. `bench/simulate_vs_scipy.sh` compares the whole process with scipy's `solve_ivp`.
//!
//! `cargo bench -p sim-core --bench ode`.

#![allow(clippy::expect_used, reason = "benchmark setup on a fixed, valid model")]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sim_core::model::{ModelSpec, simulate};

fn model() -> ModelSpec {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/models/hexamotor-friction.toml");
    toml::from_str(&std::fs::read_to_string(path).expect("the model file")).expect("a valid model")
}

fn bench_motor(c: &mut Criterion) {
    let spec = model();
    let mut rk4 = spec.clone();
    rk4.simulation.method = "rk4".into();
    let mut group = c.benchmark_group("motor_friction_pi_1khz_10s");
    group.throughput(Throughput::Elements(10_000));
    group.sample_size(10).measurement_time(Duration::from_secs(8));
    group.bench_function("dopri5", |b| b.iter(|| simulate(black_box(&spec)).expect("simulates")));
    group.bench_function("rk4_h_1ms", |b| b.iter(|| simulate(black_box(&rk4)).expect("simulates")));
    group.finish();
}

criterion_group!(benches, bench_motor);
criterion_main!(benches);
