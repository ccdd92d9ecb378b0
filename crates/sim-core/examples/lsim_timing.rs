//! Times `sim_core::response::lsim` on the benchmark system of `bench/lsim_vs_scipy.sh` and
//! prints one JSON line with nanoseconds per sample.
//!
//! System: the HexaMotor plant with the sensor lag, `2.42/((0.0705 s + 1)(0.05 s + 1))`
//! (2 states); input `u = sin(2π·5·t)` sampled every `dt = 1e-4 s`; first-order hold.
//!
//! ```text
//! cargo run --release -p sim-core --example lsim_timing -- [samples] [repetitions]
//! ```
//!
//! Two figures are reported, each the best of the repetitions:
//! - `lsim_ns_per_sample`: the public `lsim` call (input checks, realisation, matrix
//!   exponential, allocation of the output), what the CLI and the web pages pay;
//! - `loop_ns_per_sample`: `Simulator::run_into` on a prepared simulator and a reused output
//!   buffer, the recurrence alone.

use std::error::Error;
use std::hint::black_box;
use std::time::Instant;

use sim_core::lti::tf;
use sim_core::response::{Hold, Simulator, lsim, lsim_owned};

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1_000_000);
    let reps: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(7).max(1);
    let dt = 1e-4;

    let g = tf(&[2.42], &[0.0705 * 0.05, 0.0705 + 0.05, 1.0])?;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let u: Vec<f64> = t.iter().map(|t| (2.0 * std::f64::consts::PI * 5.0 * t).sin()).collect();

    let mut best_lsim = f64::INFINITY;
    let mut y_last = 0.0;
    let mut y_sum = 0.0;
    for _ in 0..reps {
        let start = Instant::now();
        let r = lsim(black_box(&g), black_box(&t), black_box(&u), Hold::Foh)?;
        let elapsed = start.elapsed().as_secs_f64();
        best_lsim = best_lsim.min(elapsed);
        y_last = r.y.last().copied().unwrap_or(f64::NAN);
        y_sum = r.y.iter().sum();
        black_box(&r);
    }

    // The same call with the time vector handed over (what the CLI does with the column it
    // read); the copy for each repetition is made outside the timed region.
    let mut best_owned = f64::INFINITY;
    for _ in 0..reps {
        let t_owned = t.clone();
        let start = Instant::now();
        let r = lsim_owned(black_box(&g), t_owned, black_box(&u), Hold::Foh)?;
        best_owned = best_owned.min(start.elapsed().as_secs_f64());
        black_box(&r);
    }

    let sys = g.to_ss()?.balanced();
    let sim = Simulator::new(&sys, dt, Hold::Foh)?;
    let mut y = Vec::with_capacity(n);
    let mut best_loop = f64::INFINITY;
    for _ in 0..reps {
        let start = Instant::now();
        sim.run_into(black_box(&u), None, &mut y)?;
        best_loop = best_loop.min(start.elapsed().as_secs_f64());
        black_box(&y);
    }

    let per = |s: f64| s * 1e9 / n as f64;
    println!(
        "{{\"samples\":{n},\"repetitions\":{reps},\"lsim_ns_per_sample\":{:.3},\"lsim_owned_ns_per_sample\":{:.3},\"loop_ns_per_sample\":{:.3},\"y_last\":{y_last:e},\"y_sum\":{y_sum:e}}}",
        per(best_lsim),
        per(best_owned),
        per(best_loop)
    );
    Ok(())
}
