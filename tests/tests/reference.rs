//! sim-core against reference values from python-control 0.10.2 and scipy 1.17.1.
//!
//! The values live in `tests/reference/golden.json`, written by `tests/reference/generate.py`
//! (which records the exact package versions and names the function behind every number). The
//! tolerances are those of the conformance agreement:
//! - time responses: `max |Δy| ≤ 1e-6 · max |y_ref|` over the grid (a norm relative to the largest
//!   output, so responses that pass through zero are judged fairly);
//! - Bode magnitude: `|Δ|m|| ≤ 1e-6 · |m_ref|` at every frequency;
//! - Bode phase: `≤ 1e-4°` modulo 360°, and continuous along the grid (the same multiple of 360°
//!   separates sim-core's phase from the unwrapped reference at every frequency);
//! - poles and zeros: `≤ 1e-6 · max(1, |p|)`, matched as sets;
//! - stepinfo times: within 3 samples of the grid python-control reports on;
//! - margins: `≤ 1e-4` relative.
//!
//! Each test walks every case and reports all disagreements at once.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use std::path::PathBuf;

use serde::Deserialize;
use sim_core::Complex64;
use sim_core::analysis::{dcgain, poles, zeros};
use sim_core::lti::{
    Discretization, Domain, TransferFunction, c2d, feedback, parallel, series, tf,
};
use sim_core::response::{
    Hold, StepInfoOptions, TimeSpec, bandwidth, bode, impulse, lsim, margin, step, stepinfo,
};

const RESPONSE_TOL: f64 = 1e-6;
const MAG_TOL: f64 = 1e-6;
const PHASE_TOL_DEG: f64 = 1e-4;
const ROOT_TOL: f64 = 1e-6;
const STEPINFO_SAMPLES: f64 = 3.0;
const MARGIN_TOL: f64 = 1e-4;
/// Not fixed by the agreement: bandwidth is a root of the magnitude, so it is held to the Bode
/// magnitude tolerance.
const BANDWIDTH_TOL: f64 = 1e-6;
/// Not fixed by the agreement: DC gains and stepinfo values (peak, steady state) are response
/// values, so they are held to the response tolerance.
const VALUE_TOL: f64 = 1e-6;
/// Coefficients of c2d, tf→ss and connections: computed in closed form on both sides.
const COEFF_TOL: f64 = 1e-9;

// ---------------------------------------------------------------------------------------------
// The golden file
// ---------------------------------------------------------------------------------------------

/// A number, or one of the strings "inf", "-inf", "nan" for what JSON cannot hold.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(untagged)]
enum Num {
    F(f64),
    S(NonFinite),
}

#[derive(Debug, Clone, Copy, Deserialize)]
enum NonFinite {
    #[serde(rename = "inf")]
    Inf,
    #[serde(rename = "-inf")]
    NegInf,
    #[serde(rename = "nan")]
    Nan,
}

impl Num {
    fn get(self) -> f64 {
        match self {
            Num::F(v) => v,
            Num::S(NonFinite::Inf) => f64::INFINITY,
            Num::S(NonFinite::NegInf) => f64::NEG_INFINITY,
            Num::S(NonFinite::Nan) => f64::NAN,
        }
    }
}

#[derive(Debug, Deserialize)]
struct Golden {
    generator: Generator,
    cases: Vec<Case>,
    c2d: Vec<C2dRow>,
    connections: Vec<Connection>,
}

#[derive(Debug, Deserialize)]
struct Generator {
    versions: std::collections::BTreeMap<String, String>,
}

#[derive(Debug, Deserialize)]
struct Case {
    name: String,
    num: Vec<f64>,
    den: Vec<f64>,
    ts: Option<f64>,
    step: Steps,
    impulse: Grid,
    lsim: Option<Lsim>,
    bode: Option<BodeRef>,
    poles: Roots,
    zeros: Roots,
    dcgain: DcGain,
    margin: Option<MarginRef>,
    bandwidth: Option<BandwidthRef>,
    stepinfo: Option<StepInfoRef>,
    tf2ss: Option<Tf2Ss>,
}

#[derive(Debug, Deserialize)]
struct Steps {
    grids: Vec<Grid>,
}

#[derive(Debug, Deserialize)]
struct Grid {
    t_final: f64,
    dt: f64,
    n: usize,
    y: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct Lsim {
    dt: f64,
    n: usize,
    inputs: std::collections::BTreeMap<String, Vec<f64>>,
    runs: Vec<LsimRun>,
}

#[derive(Debug, Deserialize)]
struct LsimRun {
    input: String,
    hold: String,
    y: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct BodeRef {
    w: Vec<f64>,
    mag: Vec<f64>,
    phase_deg: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct Roots {
    values: Vec<[f64; 2]>,
    exact: Option<Vec<[f64; 2]>>,
}

#[derive(Debug, Deserialize)]
struct DcGain {
    value: Num,
}

#[derive(Debug, Deserialize)]
struct MarginRef {
    gain_margin_db: Option<f64>,
    phase_margin_deg: Option<f64>,
    w_gain_crossover: Option<f64>,
    w_phase_crossover: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct BandwidthRef {
    value: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct StepInfoRef {
    t_final: f64,
    dt: f64,
    results: Vec<StepInfoRow>,
}

#[derive(Debug, Deserialize)]
struct StepInfoRow {
    variant: String,
    settling_threshold: f64,
    rise_limits: [f64; 2],
    rise_time: Num,
    settling_time: Num,
    settling_min: Num,
    settling_max: Num,
    overshoot: Num,
    undershoot: Num,
    peak: Num,
    peak_time: Num,
    steady_state: Num,
}

#[derive(Debug, Deserialize)]
struct Tf2Ss {
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: f64,
}

#[derive(Debug, Deserialize)]
struct C2dRow {
    name: String,
    num: Vec<f64>,
    den: Vec<f64>,
    ts: f64,
    method: String,
    num_d: Vec<f64>,
    den_d: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct Poly {
    num: Vec<f64>,
    den: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct Connection {
    name: String,
    op: String,
    g: Poly,
    h: Poly,
    sign: Option<f64>,
    num: Vec<f64>,
    den: Vec<f64>,
}

fn golden() -> Golden {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference/golden.json");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let g: Golden = serde_json::from_str(&text).expect("golden.json parses");
    assert_eq!(g.generator.versions.get("python-control").map(String::as_str), Some("0.10.2"));
    assert_eq!(g.generator.versions.get("scipy").map(String::as_str), Some("1.17.1"));
    g
}

impl Case {
    fn model(&self) -> TransferFunction {
        let domain = match self.ts {
            Some(ts) => Domain::Discrete { ts },
            None => Domain::Continuous,
        };
        TransferFunction::new(self.num.clone(), self.den.clone(), domain).unwrap()
    }
}

// ---------------------------------------------------------------------------------------------
// Comparisons
// ---------------------------------------------------------------------------------------------

/// Collects disagreements and fails once, listing all of them.
#[derive(Default)]
struct Report {
    failures: Vec<String>,
    checked: usize,
}

impl Report {
    fn check(&mut self, ok: bool, msg: impl FnOnce() -> String) {
        self.checked += 1;
        if !ok {
            self.failures.push(msg());
        }
    }

    fn finish(self, what: &str) {
        assert!(self.checked > 0, "{what}: nothing was checked");
        assert!(
            self.failures.is_empty(),
            "{what}: {} of {} checks disagree with the reference:\n  {}",
            self.failures.len(),
            self.checked,
            self.failures.join("\n  ")
        );
    }
}

/// `max |a − b| / max |b|` (the relative-to-max-|y| norm), and where the worst sample is.
fn max_norm_error(ours: &[f64], reference: &[f64]) -> (f64, usize) {
    let scale = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    let mut worst = (0.0, 0);
    for (k, (a, b)) in ours.iter().zip(reference).enumerate() {
        let e = (a - b).abs() / scale;
        if e > worst.0 || e.is_nan() {
            worst = (e, k);
        }
    }
    worst
}

fn check_response(r: &mut Report, what: &str, ours: &[f64], reference: &[f64]) {
    if ours.len() != reference.len() {
        r.check(false, || {
            format!("{what}: {} samples, reference has {}", ours.len(), reference.len())
        });
        return;
    }
    let (e, k) = max_norm_error(ours, reference);
    r.check(e <= RESPONSE_TOL, || {
        format!(
            "{what}: max|Δy|/max|y| = {e:.3e} (at sample {k}: {} vs reference {})",
            ours[k], reference[k]
        )
    });
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    if a.is_infinite() || b.is_infinite() {
        return a == b;
    }
    (a - b).abs() <= tol * b.abs().max(f64::MIN_POSITIVE)
}

fn check_option(r: &mut Report, what: &str, ours: Option<f64>, reference: Option<f64>, tol: f64) {
    match (ours, reference) {
        (None, None) => r.check(true, String::new),
        (Some(a), Some(b)) => {
            r.check(rel_close(a, b, tol), || {
                format!("{what}: {a} vs reference {b} (relative error {:.3e})", ((a - b) / b).abs())
            });
        }
        _ => r.check(false, || format!("{what}: {ours:?} vs reference {reference:?}")),
    }
}

/// Matches `ours` to `reference` as multisets, each within `ROOT_TOL · max(1, |p|)`.
fn roots_match(ours: &[Complex64], reference: &[[f64; 2]]) -> Result<(), String> {
    if ours.len() != reference.len() {
        return Err(format!("{} roots vs {} in the reference", ours.len(), reference.len()));
    }
    let mut left: Vec<Complex64> = ours.to_vec();
    let mut worst: f64 = 0.0;
    for &[re, im] in reference {
        let want = Complex64::new(re, im);
        let (i, d) = left
            .iter()
            .enumerate()
            .map(|(i, z)| (i, (z - want).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("same length");
        let rel = d / want.norm().max(1.0);
        worst = worst.max(rel);
        if rel > ROOT_TOL {
            return Err(format!("reference root {want} is {rel:.3e} from the nearest of {ours:?}"));
        }
        left.swap_remove(i);
    }
    Ok(())
}

fn coeffs_close(ours: &[f64], reference: &[f64], tol: f64) -> Result<(), String> {
    // Align at the constant term; a leading coefficient within rounding of zero on one side
    // may be absent on the other.
    let n = ours.len().max(reference.len());
    let pad = |p: &[f64]| {
        let mut v = vec![0.0; n - p.len()];
        v.extend_from_slice(p);
        v
    };
    let (a, b) = (pad(ours), pad(reference));
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    for (x, y) in a.iter().zip(&b) {
        if (x - y).abs() > tol * scale {
            return Err(format!("{ours:?} vs reference {reference:?}"));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

#[test]
fn golden_file_covers_the_lab_systems() {
    let g = golden();
    for name in [
        "hexamotor",
        "seed_example",
        "seed_p_closed_loop",
        "seed_p_lag_closed_loop",
        "hexamotor_pi_closed_loop",
        "ball_beam_pd_closed_loop",
        "gimbal_motor_speed",
        "triple_integrator",
        "triple_pole",
        "lightly_damped",
        "nonminimum_phase",
        "cancellation_at_origin",
        "hexamotor_zoh_5ms",
        "hexamotor_tustin_5ms",
        "feedthrough_offset",
    ] {
        assert!(g.cases.iter().any(|c| c.name == name), "case {name} missing from golden.json");
    }
}

#[test]
fn step_responses_agree() {
    let mut r = Report::default();
    for c in golden().cases {
        let g = c.model();
        for grid in &c.step.grids {
            let what = format!("{} step (dt = {})", c.name, grid.dt);
            match step(&g, &TimeSpec::Uniform { t_final: grid.t_final, dt: grid.dt }) {
                Ok(resp) => {
                    r.check(resp.t.len() == grid.n, || {
                        format!("{what}: {} samples, want {}", resp.t.len(), grid.n)
                    });
                    check_response(&mut r, &what, &resp.y, &grid.y);
                }
                Err(e) => r.check(false, || format!("{what}: error {e}")),
            }
        }
    }
    r.finish("step");
}

#[test]
fn impulse_responses_agree() {
    let mut r = Report::default();
    for c in golden().cases {
        let g = c.model();
        let grid = &c.impulse;
        let what = format!("{} impulse", c.name);
        match impulse(&g, &TimeSpec::Uniform { t_final: grid.t_final, dt: grid.dt }) {
            Ok(resp) => check_response(&mut r, &what, &resp.y, &grid.y),
            Err(e) => r.check(false, || format!("{what}: error {e}")),
        }
    }
    r.finish("impulse");
}

#[test]
fn lsim_agrees_with_scipy_for_both_holds() {
    let mut r = Report::default();
    for c in golden().cases {
        let Some(ls) = &c.lsim else { continue };
        let g = c.model();
        let t: Vec<f64> = (0..ls.n).map(|k| k as f64 * ls.dt).collect();
        for run in &ls.runs {
            let u = &ls.inputs[&run.input];
            let hold = match run.hold.as_str() {
                "foh" => Hold::Foh,
                "zoh" => Hold::Zoh,
                other => panic!("unknown hold {other}"),
            };
            let what = format!("{} lsim {} {}", c.name, run.input, run.hold);
            match lsim(&g, &t, u, hold) {
                Ok(resp) => check_response(&mut r, &what, &resp.y, &run.y),
                Err(e) => r.check(false, || format!("{what}: error {e}")),
            }
        }
    }
    r.finish("lsim");
}

#[test]
fn bode_magnitude_and_phase_agree() {
    let mut r = Report::default();
    for c in golden().cases {
        let Some(b) = &c.bode else { continue };
        let g = c.model();
        let ours = match bode(&g, &b.w) {
            Ok(v) => v,
            Err(e) => {
                r.check(false, || format!("{} bode: error {e}", c.name));
                continue;
            }
        };
        for (k, (m, want)) in ours.mag.iter().zip(&b.mag).enumerate() {
            r.check(rel_close(*m, *want, MAG_TOL), || {
                format!("{} |G| at w = {}: {m} vs reference {want}", c.name, b.w[k])
            });
        }
        for (k, (db, m)) in ours.mag_db.iter().zip(&ours.mag).enumerate() {
            r.check((db - 20.0 * m.log10()).abs() <= 1e-9 * db.abs().max(1.0), || {
                format!("{} mag_db at sample {k}: {db} is not 20·log10({m})", c.name)
            });
        }
        // Modulo 360, and the same branch all along the grid (continuity).
        let wraps: Vec<f64> = ours
            .phase_deg
            .iter()
            .zip(&b.phase_deg)
            .map(|(p, q)| ((p - q) / 360.0).round())
            .collect();
        for (k, (p, q)) in ours.phase_deg.iter().zip(&b.phase_deg).enumerate() {
            let d = p - q - 360.0 * wraps[k];
            r.check(d.abs() <= PHASE_TOL_DEG, || {
                format!(
                    "{} phase at w = {}: {p}° vs reference {q}° (off by {d:.3e}° mod 360)",
                    c.name, b.w[k]
                )
            });
        }
        let first = wraps.first().copied().unwrap_or(0.0);
        let jump = wraps.iter().position(|w| *w != first);
        r.check(jump.is_none(), || {
            let k = jump.unwrap_or(0);
            format!(
                "{} phase is not continuous: it jumps by {}° between w = {} and w = {}",
                c.name,
                360.0 * (wraps[k] - first),
                b.w[k.saturating_sub(1)],
                b.w[k]
            )
        });
        r.check(ours.phase_deg.len() == b.w.len(), || format!("{}: phase length", c.name));
    }
    r.finish("bode");
}

#[test]
fn poles_and_zeros_agree() {
    let mut r = Report::default();
    for c in golden().cases {
        let g = c.model();
        // Where the model was built from a repeated pole, the exact poles are the reference:
        // roots of (s+1)^3 from its coefficients are only good to about eps^(1/3) ≈ 6e-6, in
        // numpy as anywhere else.
        let (reference, label) = match &c.poles.exact {
            Some(exact) => (exact, "analytic"),
            None => (&c.poles.values, "python-control"),
        };
        match poles(&g) {
            Ok(p) => {
                let res = roots_match(&p, reference);
                r.check(res.is_ok(), || {
                    format!("{} poles ({label}): {}", c.name, res.unwrap_err())
                });
            }
            Err(e) => r.check(false, || format!("{} poles: error {e}", c.name)),
        }
        let reference = c.zeros.exact.as_ref().unwrap_or(&c.zeros.values);
        match zeros(&g) {
            Ok(z) => {
                let res = roots_match(&z, reference);
                r.check(res.is_ok(), || format!("{} zeros: {}", c.name, res.unwrap_err()));
            }
            Err(e) => r.check(false, || format!("{} zeros: error {e}", c.name)),
        }
    }
    r.finish("poles/zeros");
}

#[test]
fn dc_gains_agree() {
    let mut r = Report::default();
    for c in golden().cases {
        let want = c.dcgain.value.get();
        match dcgain(&c.model()) {
            Ok(v) => r.check(rel_close(v, want, VALUE_TOL), || {
                format!("{} dcgain: {v} vs reference {want}", c.name)
            }),
            Err(e) => r.check(false, || format!("{} dcgain: error {e}", c.name)),
        }
    }
    r.finish("dcgain");
}

#[test]
fn margins_agree() {
    let mut r = Report::default();
    for c in golden().cases {
        let Some(m) = &c.margin else { continue };
        match margin(&c.model()) {
            Ok(ours) => {
                let n = &c.name;
                // Gain margins are in dB and may be near 0 dB: relative to max(1, |GM|).
                match (ours.gain_margin_db, m.gain_margin_db) {
                    (Some(a), Some(b)) => r
                        .check((a - b).abs() <= MARGIN_TOL * b.abs().max(1.0), || {
                            format!("{n} gain margin: {a} dB vs reference {b} dB")
                        }),
                    (a, b) => r.check(a.is_none() && b.is_none(), || {
                        format!("{n} gain margin: {a:?} vs reference {b:?}")
                    }),
                }
                match (ours.phase_margin_deg, m.phase_margin_deg) {
                    (Some(a), Some(b)) => r
                        .check((a - b).abs() <= MARGIN_TOL * b.abs().max(1.0), || {
                            format!("{n} phase margin: {a}° vs reference {b}°")
                        }),
                    (a, b) => r.check(a.is_none() && b.is_none(), || {
                        format!("{n} phase margin: {a:?} vs reference {b:?}")
                    }),
                }
                check_option(
                    &mut r,
                    &format!("{n} w_gain_crossover"),
                    ours.w_gain_crossover,
                    m.w_gain_crossover,
                    MARGIN_TOL,
                );
                check_option(
                    &mut r,
                    &format!("{n} w_phase_crossover"),
                    ours.w_phase_crossover,
                    m.w_phase_crossover,
                    MARGIN_TOL,
                );
            }
            Err(e) => r.check(false, || format!("{} margin: error {e}", c.name)),
        }
    }
    r.finish("margin");
}

#[test]
fn bandwidths_agree() {
    let mut r = Report::default();
    for c in golden().cases {
        let Some(b) = &c.bandwidth else { continue };
        match bandwidth(&c.model()) {
            Ok(v) => {
                check_option(&mut r, &format!("{} bandwidth", c.name), v, b.value, BANDWIDTH_TOL)
            }
            Err(e) => r.check(false, || format!("{} bandwidth: error {e}", c.name)),
        }
    }
    r.finish("bandwidth");
}

#[test]
fn stepinfo_agrees_on_a_fine_grid() {
    let mut r = Report::default();
    for c in golden().cases {
        let Some(si) = &c.stepinfo else { continue };
        let g = c.model();
        let samples = STEPINFO_SAMPLES * si.dt;
        for row in &si.results {
            let opts = StepInfoOptions {
                settling_threshold: row.settling_threshold,
                rise_limits: (row.rise_limits[0], row.rise_limits[1]),
                time: TimeSpec::Uniform { t_final: si.t_final, dt: si.dt },
                ..StepInfoOptions::default()
            };
            let what = format!("{} stepinfo [{}]", c.name, row.variant);
            let ours = match stepinfo(&g, &opts) {
                Ok(v) => v,
                Err(e) => {
                    r.check(false, || format!("{what}: error {e}"));
                    continue;
                }
            };
            let steady = row.steady_state.get();
            let peak = row.peak.get();
            let time = |r: &mut Report, name: &str, a: Option<f64>, b: Num| {
                let b = b.get();
                match a {
                    Some(a) if b.is_finite() => r.check((a - b).abs() <= samples, || {
                        format!(
                            "{what} {name}: {a} s vs reference {b} s ({:.2} samples apart)",
                            (a - b).abs() / si.dt
                        )
                    }),
                    _ => r.check(false, || format!("{what} {name}: {a:?} vs reference {b}")),
                }
            };
            time(&mut r, "rise_time", ours.rise_time, row.rise_time);
            time(&mut r, "settling_time", ours.settling_time, row.settling_time);
            time(&mut r, "peak_time", ours.peak_time, row.peak_time);
            let value = |r: &mut Report,
                         name: &str,
                         a: Option<f64>,
                         b: Num,
                         scale: f64,
                         tol: f64| match a {
                Some(a) => r.check((a - b.get()).abs() <= tol * scale, || {
                    format!("{what} {name}: {a} vs reference {}", b.get())
                }),
                None => r.check(false, || format!("{what} {name}: None vs reference {}", b.get())),
            };
            let y_scale = peak.abs().max(steady.abs());
            value(&mut r, "peak", ours.peak, row.peak, y_scale, VALUE_TOL);
            value(
                &mut r,
                "steady_state",
                ours.steady_state,
                row.steady_state,
                steady.abs(),
                VALUE_TOL,
            );
            value(&mut r, "settling_min", ours.settling_min, row.settling_min, y_scale, VALUE_TOL);
            value(&mut r, "settling_max", ours.settling_max, row.settling_max, y_scale, VALUE_TOL);
            // Percentages of the final value: the response tolerance carried through the ratio.
            let pct_scale = 100.0 * y_scale / steady.abs();
            value(&mut r, "overshoot", ours.overshoot_pct, row.overshoot, pct_scale, VALUE_TOL);
            value(&mut r, "undershoot", ours.undershoot_pct, row.undershoot, pct_scale, VALUE_TOL);
        }
    }
    r.finish("stepinfo");
}

#[test]
fn c2d_coefficients_agree() {
    let mut r = Report::default();
    for row in golden().c2d {
        let method = match row.method.as_str() {
            "zoh" => Discretization::Zoh,
            "tustin" => Discretization::Tustin,
            other => panic!("unknown method {other}"),
        };
        let what = format!("c2d({}, {}, {})", row.name, row.ts, row.method);
        match c2d(&tf(&row.num, &row.den).unwrap(), row.ts, method) {
            Ok(gd) => {
                r.check(gd.domain() == Domain::Discrete { ts: row.ts }, || {
                    format!("{what}: domain {:?}", gd.domain())
                });
                let n = coeffs_close(gd.num(), &row.num_d, COEFF_TOL);
                r.check(n.is_ok(), || format!("{what} numerator: {}", n.unwrap_err()));
                let d = coeffs_close(gd.den(), &row.den_d, COEFF_TOL);
                r.check(d.is_ok(), || format!("{what} denominator: {}", d.unwrap_err()));
            }
            Err(e) => r.check(false, || format!("{what}: error {e}")),
        }
    }
    r.finish("c2d");
}

#[test]
fn tf2ss_matches_scipy() {
    let mut r = Report::default();
    for c in golden().cases {
        let Some(want) = &c.tf2ss else { continue };
        let ss = match c.model().to_ss() {
            Ok(v) => v,
            Err(e) => {
                r.check(false, || format!("{} tf2ss: error {e}", c.name));
                continue;
            }
        };
        let n = want.b.len();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        r.check(ss.order() == n, || format!("{} tf2ss: order {} vs {n}", c.name, ss.order()));
        if ss.order() != n {
            continue;
        }
        for i in 0..n {
            for j in 0..n {
                r.check(close(ss.a[(i, j)], want.a[i][j]), || {
                    format!(
                        "{} tf2ss A[{i}][{j}]: {} vs scipy {}",
                        c.name,
                        ss.a[(i, j)],
                        want.a[i][j]
                    )
                });
            }
            r.check(close(ss.b[i], want.b[i]), || {
                format!("{} tf2ss B[{i}]: {} vs {}", c.name, ss.b[i], want.b[i])
            });
            r.check(close(ss.c[i], want.c[i]), || {
                format!("{} tf2ss C[{i}]: {} vs {}", c.name, ss.c[i], want.c[i])
            });
        }
        r.check(close(ss.d, want.d), || format!("{} tf2ss D: {} vs {}", c.name, ss.d, want.d));
    }
    r.finish("tf2ss");
}

#[test]
fn connections_agree_with_python_control() {
    let mut r = Report::default();
    for row in golden().connections {
        let g = tf(&row.g.num, &row.g.den).unwrap();
        let h = tf(&row.h.num, &row.h.den).unwrap();
        let got = match row.op.as_str() {
            "feedback" => feedback(&g, &h, row.sign.unwrap_or(-1.0)),
            "series" => series(&g, &h),
            "parallel" => parallel(&g, &h),
            other => panic!("unknown connection {other}"),
        };
        let what = format!("{} ({})", row.name, row.op);
        match got {
            Ok(t) => {
                let n = coeffs_close(t.num(), &row.num, COEFF_TOL);
                r.check(n.is_ok(), || format!("{what} numerator: {}", n.unwrap_err()));
                let d = coeffs_close(t.den(), &row.den, COEFF_TOL);
                r.check(d.is_ok(), || format!("{what} denominator: {}", d.unwrap_err()));
            }
            Err(e) => r.check(false, || format!("{what}: error {e}")),
        }
    }
    r.finish("connections");
}
