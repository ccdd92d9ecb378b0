//! `c2d` against exact references: every coefficient of the zero-order-hold and Tustin
//! discretisations agrees with the value computed in 50-digit arithmetic by
//! `tests/reference/c2d_exact.py` (mpmath; two independent methods for ZOH, see the script),
//! to 1e-12 relative, or to its conditioning where that is worse: a coefficient that is a small
//! difference of large terms (condition number κ with respect to the rounding of the model's
//! own coefficients) cannot be known better than ε·κ from a double-precision model, by any
//! method. On the case that scipy's `cont2discrete` gets wrong by 8e-10,
//! 40/((s+1)(s+2)(s+5)) at 5 ms, every κ is about 1 and the error is at rounding level.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use serde::Deserialize;
use sim_core::lti::{Discretization, TransferFunction, c2d, tf};

#[derive(Deserialize)]
struct File {
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    num: Vec<f64>,
    den: Vec<f64>,
    ts: f64,
    zoh: Coeffs,
    tustin: Coeffs,
}

#[derive(Deserialize)]
struct Coeffs {
    num: Vec<f64>,
    den: Vec<f64>,
    num_cond: Vec<f64>,
    den_cond: Vec<f64>,
}

fn load() -> File {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/reference/c2d_exact.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The allowed relative error of a coefficient with condition number `kappa`.
fn allowed(kappa: f64) -> f64 {
    1e-12f64.max(64.0 * f64::EPSILON * kappa)
}

/// The worst ratio of error to allowed error over the coefficients (≤ 1 passes), and the worst
/// plain relative error; the shorter list is padded with leading zeros.
fn worst(ours: &[f64], exact: &[f64], cond: &[f64]) -> (f64, f64) {
    let n = ours.len().max(exact.len());
    let padded = |v: &[f64]| {
        let mut p = vec![0.0; n - v.len()];
        p.extend_from_slice(v);
        p
    };
    let (a, b, k) = (padded(ours), padded(exact), padded(cond));
    let big = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let (mut ratio, mut rel): (f64, f64) = (0.0, 0.0);
    for ((x, y), kappa) in a.iter().zip(&b).zip(&k) {
        let diff = (x - y).abs();
        let e = if *y == 0.0 { diff / big.max(f64::MIN_POSITIVE) } else { diff / y.abs() };
        // A coefficient far below the largest one is also allowed the rounding of the largest
        // (1e-15 of it): what it is summed from is that large.
        let ok = (allowed(*kappa) * y.abs()).max(1e-15 * big);
        ratio = ratio.max(diff / ok.max(f64::MIN_POSITIVE));
        rel = rel.max(e);
    }
    (ratio, rel)
}

fn check(method: Discretization, pick: fn(&Case) -> &Coeffs, what: &str) {
    let file = load();
    assert!(file.cases.len() >= 40);
    let mut failures = Vec::new();
    let mut largest: f64 = 0.0;
    for c in &file.cases {
        let g = tf(&c.num, &c.den).unwrap();
        let d: TransferFunction = c2d(&g, c.ts, method).unwrap();
        let e = pick(c);
        let (rn, en) = worst(d.num(), &e.num, &e.num_cond);
        let (rd, ed) = worst(d.den(), &e.den, &e.den_cond);
        largest = largest.max(rn).max(rd);
        if rn > 1.0 || rd > 1.0 {
            failures.push(format!(
                "{}: numerator {en:.2e} ({rn:.1}× allowed), denominator {ed:.2e} ({rd:.1}× allowed)",
                c.name
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{what}: coefficients off the exact values:\n  {}",
        failures.join("\n  ")
    );
    eprintln!(
        "{what}: worst error {largest:.2} of the allowed one over {} cases",
        file.cases.len()
    );
}

#[test]
fn zoh_coefficients_are_exact_to_rounding() {
    check(Discretization::Zoh, |c| &c.zoh, "zoh");
}

#[test]
fn tustin_coefficients_are_exact_to_rounding() {
    check(Discretization::Tustin, |c| &c.tustin, "tustin");
}

#[test]
fn the_case_scipy_gets_wrong_is_exact() {
    // 40/((s+1)(s+2)(s+5)), ZOH at 5 ms: every coefficient to 1e-15.
    let file = load();
    let c = &file.cases[0];
    assert!(c.name.starts_with("40/((s+1)(s+2)(s+5))"));
    let d = c2d(&tf(&c.num, &c.den).unwrap(), c.ts, Discretization::Zoh).unwrap();
    let exact = &c.zoh.num[1..];
    for (x, y) in d.num().iter().zip(exact) {
        assert!((x - y).abs() <= 1e-15 * y.abs(), "{:?} vs {exact:?}", d.num());
    }
}
