//! sim-core's first-order fit to frequency-response points (`ident::fit_first_order_frf`)
//! against scipy: for noisy tables of gain and phase, as a student measures them on the bench,
//! the fitted K, τ (and delay) agree with the minimum that `scipy.optimize.least_squares` finds
//! for the same relative complex cost (`tests/reference/frf_fit.py`, from several starts), and
//! our cost is never above scipy's.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use serde::Deserialize;
use sim_core::ident::{FrfFitOptions, fit_first_order_frf, frd_points};
use sim_core::lti::tf;

#[derive(Deserialize)]
struct File {
    source: String,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    w_rad_s: Vec<f64>,
    gain: Vec<f64>,
    phase_deg: Vec<f64>,
    filter: bool,
    fit_delay: bool,
    k: f64,
    tau_s: f64,
    delay_s: f64,
    cost: f64,
}

#[test]
fn noisy_tables_fit_as_scipy_does() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/reference/frf_fit.json");
    let file: File = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert!(file.source.contains("scipy"));
    assert_eq!(file.cases.len(), 5);
    for c in &file.cases {
        let h = frd_points(&c.gain, &c.phase_deg).unwrap();
        let opts = FrfFitOptions {
            known_factor: c.filter.then(|| tf(&[1.0], &[0.05, 1.0]).unwrap()),
            fit_delay: c.fit_delay,
        };
        let fit = fit_first_order_frf(&c.w_rad_s, &h, &opts).unwrap();
        let cost: f64 = fit.residuals.iter().map(|r| r.norm_sqr()).sum();
        // Both find the same minimum: parameters to 1e-6 relative (the cost is flat to about
        // that near its minimum in double precision), and our cost no higher than scipy's.
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
        assert!(rel(fit.k, c.k) < 1e-6, "{}: K {} against {}", c.name, fit.k, c.k);
        assert!(rel(fit.tau_s, c.tau_s) < 1e-6, "{}: τ {} against {}", c.name, fit.tau_s, c.tau_s);
        if c.fit_delay {
            assert!(
                (fit.delay_s - c.delay_s).abs() < 1e-6 * c.tau_s,
                "{}: delay {} against {}",
                c.name,
                fit.delay_s,
                c.delay_s
            );
        }
        assert!(cost <= c.cost * (1.0 + 1e-9), "{}: cost {cost} against {}", c.name, c.cost);
        assert!(fit.k_std.is_some() && fit.tau_std_s.is_some(), "{}", c.name);
    }
}
