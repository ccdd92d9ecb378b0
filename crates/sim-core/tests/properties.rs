//! Property tests of sim-core against naive references, with a fixed seed.
//!
//! - ZOH simulation equals the analytic response (superposition of analytic step responses) for
//!   piecewise-constant input, on random stable first- and second-order systems.
//! - The step response of a random stable system tends to its DC gain, and the DC gain equals
//!   `k·Π(−zᵢ)/Π(−pⱼ)` computed from the zeros and poles the model was built from.
//! - `bode` equals `|G(jω)|` and `arg G(jω)` (mod 360°) evaluated by Horner's rule here.
//! - tf → ss → tf returns the coefficients it started from.
//! - A random similarity transform of the realisation changes no response.
//! - No public function panics on random, possibly degenerate, input (errors are fine).
//! - The shared PID vectors `tests/vectors/pid_*.csv` replay through `Pid` to 1e-9.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::float_cmp
)]

use std::path::PathBuf;

use nalgebra::DMatrix;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use sim_core::Complex64;
use sim_core::analysis::{damp, dcgain, is_stable, poles, zeros};
use sim_core::control::design;
use sim_core::control::{Pid, PidConfig, pid};
use sim_core::lti::{
    Discretization, Domain, StateSpace, TransferFunction, Zpk, c2d, feedback, parallel, series, ss,
    tf, zpk,
};
use sim_core::poly;
use sim_core::response::{
    Hold, Simulator, StepInfoOptions, TimeSpec, auto_time, bandwidth, bode, freqresp, impulse,
    initial, logspace, lsim, margin, phase_deg, step, stepinfo, stepinfo_data,
};

/// A fixed seed and no failure files: every run checks the same cases.
fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5eed_10b0),
        failure_persistence: None,
        ..Config::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Naive references, written out here independently of sim-core
// ---------------------------------------------------------------------------------------------

fn conv(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn horner(p: &[f64], x: Complex64) -> Complex64 {
    let mut acc = Complex64::new(0.0, 0.0);
    for &c in p {
        acc = acc * x + c;
    }
    acc
}

/// `a − b` reduced to (−180°, 180°].
fn wrap_deg(d: f64) -> f64 {
    let r = d.rem_euclid(360.0);
    if r > 180.0 { r - 360.0 } else { r }
}

/// A stable mode: a real pole −a, or a complex pair −σ ± jω.
#[derive(Debug, Clone, Copy)]
enum Mode {
    Real(f64),
    Pair(f64, f64),
}

impl Mode {
    fn factor(self) -> Vec<f64> {
        match self {
            Mode::Real(a) => vec![1.0, a],
            Mode::Pair(s, w) => vec![1.0, 2.0 * s, s * s + w * w],
        }
    }
    fn roots(self) -> Vec<Complex64> {
        match self {
            Mode::Real(a) => vec![Complex64::new(-a, 0.0)],
            Mode::Pair(s, w) => vec![Complex64::new(-s, w), Complex64::new(-s, -w)],
        }
    }
    fn decay(self) -> f64 {
        match self {
            Mode::Real(a) => a,
            Mode::Pair(s, _) => s,
        }
    }
}

fn mode() -> impl Strategy<Value = Mode> {
    prop_oneof![
        (0.1f64..10.0).prop_map(Mode::Real),
        (0.1f64..5.0, 0.1f64..10.0).prop_map(|(s, w)| Mode::Pair(s, w)),
    ]
}

/// Random stable zpk data: modes (1 to 3 of them, order ≤ 6), real zeros (at most the order),
/// and a gain.
fn stable_system() -> impl Strategy<Value = (Vec<Mode>, Vec<f64>, f64)> {
    prop::collection::vec(mode(), 1..=3).prop_flat_map(|modes| {
        let order: usize = modes.iter().map(|m| m.roots().len()).sum();
        (
            Just(modes),
            prop::collection::vec(-10.0f64..10.0, 0..=order),
            prop_oneof![-5.0f64..-0.2, 0.2f64..5.0],
        )
    })
}

fn build(modes: &[Mode], zeros_re: &[f64], k: f64) -> TransferFunction {
    let den = modes.iter().fold(vec![1.0], |acc, m| conv(&acc, &m.factor()));
    let num = zeros_re.iter().fold(vec![k], |acc, z| conv(&acc, &[1.0, -z]));
    tf(&num, &den).unwrap()
}

/// Proper random coefficients: (num, den) with deg num ≤ deg den ≤ 5, den leading coefficient
/// bounded away from zero.
fn proper_coeffs() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (1usize..=5).prop_flat_map(|n| {
        (
            (0usize..=n).prop_flat_map(|m| prop::collection::vec(-10.0f64..10.0, m + 1)),
            (prop_oneof![-5.0f64..-0.5, 0.5f64..5.0], prop::collection::vec(-10.0f64..10.0, n))
                .prop_map(|(lead, rest)| {
                    let mut d = vec![lead];
                    d.extend(rest);
                    d
                }),
        )
    })
}

/// Random roots (real, or conjugate pairs) in the box [−5, 5] × [−5, 5], at least 0.2 apart so
/// the polynomial they make is well conditioned.
fn spread_roots(max: usize) -> impl Strategy<Value = Vec<Complex64>> {
    prop::collection::vec(
        prop_oneof![
            (-5.0f64..5.0).prop_map(|r| vec![Complex64::new(r, 0.0)]),
            (-5.0f64..5.0, 0.2f64..5.0)
                .prop_map(|(r, i)| vec![Complex64::new(r, i), Complex64::new(r, -i)]),
        ],
        1..=max,
    )
    .prop_map(|groups| {
        let mut out: Vec<Complex64> = Vec::new();
        for g in groups {
            if g.iter().all(|z| out.iter().all(|o| (o - z).norm() >= 0.2)) {
                out.extend(g);
            }
        }
        out
    })
}

fn from_roots(r: &[Complex64], k: f64) -> Vec<f64> {
    let mut acc = vec![Complex64::new(k, 0.0)];
    for &z in r {
        let mut next = vec![Complex64::new(0.0, 0.0); acc.len() + 1];
        for (i, &c) in acc.iter().enumerate() {
            next[i] += c;
            next[i + 1] -= c * z;
        }
        acc = next;
    }
    acc.iter().map(|c| c.re).collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

fn assert_close_norm(ours: &[f64], reference: &[f64], tol: f64, what: &str) {
    assert_eq!(ours.len(), reference.len(), "{what}: lengths");
    let scale = max_abs(reference).max(1e-300);
    for (k, (a, b)) in ours.iter().zip(reference).enumerate() {
        assert!(
            (a - b).abs() <= tol * scale,
            "{what}: sample {k}: {a} vs {b} (|Δ|/max = {:.3e})",
            (a - b).abs() / scale
        );
    }
}

fn assert_coeffs_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    let n = a.len().max(b.len());
    let pad = |p: &[f64]| {
        let mut v = vec![0.0; n - p.len()];
        v.extend_from_slice(p);
        v
    };
    let (a, b) = (pad(a), pad(b));
    let scale = max_abs(&b).max(1e-300);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= tol * scale, "{what}: {a:?} vs {b:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// ZOH equals the analytic response for piecewise-constant input
// ---------------------------------------------------------------------------------------------

/// Output at `t_n = n·dt` for the staircase input `u` (u[k] held on [t_k, t_{k+1})), as the
/// superposition `Σ_k (u_k − u_{k−1})·s(t_n − t_k)` of the analytic unit step response `s`.
fn staircase_response(s: impl Fn(f64) -> f64, u: &[f64], dt: f64) -> Vec<f64> {
    (0..u.len())
        .map(|n| {
            let mut y = 0.0;
            let mut prev = 0.0;
            for (k, &uk) in u.iter().enumerate().take(n) {
                y += (uk - prev) * s((n - k) as f64 * dt);
                prev = uk;
            }
            y
        })
        .collect()
}

/// A staircase input: random levels, each held for 1 to 5 samples.
fn staircase(max_samples: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((-3.0f64..3.0, 1usize..=5), 2..=16).prop_map(move |levels| {
        let mut u: Vec<f64> = levels.iter().flat_map(|&(v, n)| std::iter::repeat_n(v, n)).collect();
        u.truncate(max_samples);
        u
    })
}

proptest! {
    #![proptest_config(config(96))]

    #[test]
    fn zoh_first_order_is_analytic(
        k in prop_oneof![-5.0f64..-0.1, 0.1f64..5.0],
        tau in 0.01f64..10.0,
        dt_over_tau in 0.01f64..3.0,
        u in staircase(60),
    ) {
        // K/(τs+1): s(t) = K(1 − e^{−t/τ}).
        let g = tf(&[k], &[tau, 1.0]).unwrap();
        let dt = dt_over_tau * tau;
        let t: Vec<f64> = (0..u.len()).map(|i| i as f64 * dt).collect();
        let ours = lsim(&g, &t, &u, Hold::Zoh).unwrap().y;
        let exact = staircase_response(|t| k * (1.0 - (-t / tau).exp()), &u, dt);
        assert_close_norm(&ours, &exact, 1e-9, "first order");
    }

    #[test]
    fn zoh_second_order_is_analytic(
        k in prop_oneof![-5.0f64..-0.1, 0.1f64..5.0],
        wn in 0.1f64..50.0,
        zeta in prop_oneof![0.05f64..0.95, 1.05f64..4.0],
        wn_dt in 0.01f64..3.0,
        u in staircase(60),
    ) {
        // K·ωn²/(s² + 2ζωn s + ωn²), with the textbook step responses (Ogata §5-3).
        let g = tf(&[k * wn * wn], &[1.0, 2.0 * zeta * wn, wn * wn]).unwrap();
        let dt = wn_dt / wn;
        let s = move |t: f64| {
            if zeta < 1.0 {
                let wd = wn * (1.0 - zeta * zeta).sqrt();
                k * (1.0 - (-zeta * wn * t).exp()
                    * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin()))
            } else {
                let r = (zeta * zeta - 1.0).sqrt();
                let (p1, p2) = (-wn * (zeta - r), -wn * (zeta + r));
                k * (1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2))
            }
        };
        let t: Vec<f64> = (0..u.len()).map(|i| i as f64 * dt).collect();
        let ours = lsim(&g, &t, &u, Hold::Zoh).unwrap().y;
        let exact = staircase_response(s, &u, dt);
        assert_close_norm(&ours, &exact, 1e-9, "second order");
    }

    // -----------------------------------------------------------------------------------------
    // The step response tends to the DC gain
    // -----------------------------------------------------------------------------------------

    #[test]
    fn step_tends_to_dcgain((modes, zs, k) in stable_system()) {
        let g = build(&modes, &zs, k);
        // Analytic DC gain from the factors: k·Π(−z)/Π(−p).
        let mut want = Complex64::new(k, 0.0);
        for z in &zs {
            want *= -z;
        }
        for p in modes.iter().flat_map(|m| m.roots()) {
            want /= -p;
        }
        let dc = dcgain(&g).unwrap();
        prop_assert!((dc - want.re).abs() <= 1e-9 * want.re.abs().max(1e-12), "dcgain {dc} vs {want}");
        // e^{−40} of the slowest mode is left at the end of the window.
        let slow = modes.iter().map(|m| m.decay()).fold(f64::INFINITY, f64::min);
        let t_final = 40.0 / slow;
        let r = step(&g, &TimeSpec::Uniform { t_final, dt: t_final / 4000.0 }).unwrap();
        let last = *r.y.last().unwrap();
        let scale = max_abs(&r.y).max(dc.abs());
        prop_assert!((last - dc).abs() <= 1e-7 * scale, "y(end) = {last}, dcgain = {dc}");
        prop_assert!(is_stable(&g).unwrap());
    }

    // -----------------------------------------------------------------------------------------
    // Bode equals G(jω) evaluated by Horner
    // -----------------------------------------------------------------------------------------

    #[test]
    fn bode_equals_horner(
        (num, den) in proper_coeffs(),
        ts in prop::option::of(1e-3f64..1.0),
        lo in -3.0f64..0.0,
        decades in 0.5f64..5.0,
    ) {
        let domain = match ts {
            Some(ts) => Domain::Discrete { ts },
            None => Domain::Continuous,
        };
        let g = TransferFunction::new(num.clone(), den.clone(), domain).unwrap();
        let w = logspace(10f64.powf(lo), 10f64.powf(lo + decades), 60).unwrap();
        let b = match bode(&g, &w) {
            Ok(b) => b,
            // Root finding may refuse a hard polynomial; that is an error, not a wrong answer.
            Err(sim_core::SimError::NoConvergence { .. }) => return Ok(()),
            Err(e) => panic!("bode failed: {e}"),
        };
        let h_all = freqresp(&g, &w).unwrap();
        for (i, &wk) in w.iter().enumerate() {
            let x = match ts {
                Some(ts) => Complex64::from_polar(1.0, wk * ts),
                None => Complex64::new(0.0, wk),
            };
            let h = horner(&num, x) / horner(&den, x);
            prop_assert!((b.mag[i] - h.norm()).abs() <= 1e-9 * h.norm(), "|G| at {wk}: {} vs {}", b.mag[i], h.norm());
            prop_assert!((h_all[i] - h).norm() <= 1e-9 * h.norm());
            let d = wrap_deg(b.phase_deg[i] - h.arg().to_degrees());
            prop_assert!(d.abs() <= 1e-7, "phase at {wk}: {}° vs arg {}° (mod 360 off by {d})", b.phase_deg[i], h.arg().to_degrees());
        }
    }

    // -----------------------------------------------------------------------------------------
    // tf → ss → tf
    // -----------------------------------------------------------------------------------------

    #[test]
    fn tf_ss_tf_round_trips(
        p in spread_roots(3),
        z in spread_roots(3),
        k in prop_oneof![-5.0f64..-0.2, 0.2f64..5.0],
        d_feedthrough in prop::bool::ANY,
    ) {
        let den = from_roots(&p, 1.0);
        // Proper: drop zeros beyond the pole count; a biproper model when asked.
        let mut zs: Vec<Complex64> = Vec::new();
        for pair in z.chunk_by(|a, b| a.re == b.re && a.im == -b.im) {
            if zs.len() + pair.len() <= p.len() - usize::from(!d_feedthrough) {
                zs.extend_from_slice(pair);
            }
        }
        let num = from_roots(&zs, k);
        let g = tf(&num, &den).unwrap();
        let back = match g.to_ss().and_then(|s| s.to_tf()) {
            Ok(b) => b,
            Err(sim_core::SimError::NoConvergence { .. }) => return Ok(()),
            Err(e) => panic!("round trip failed: {e}"),
        };
        assert_coeffs_close(back.den(), g.den(), 1e-9, "den");
        assert_coeffs_close(back.num(), g.num(), 1e-9, "num");
    }

    // -----------------------------------------------------------------------------------------
    // A similarity transform changes no response
    // -----------------------------------------------------------------------------------------

    #[test]
    fn similarity_transform_changes_nothing(
        (modes, zs, k) in stable_system(),
        entries in prop::collection::vec(-1.0f64..1.0, 36),
        dt in 0.005f64..0.5,
        u in prop::collection::vec(-2.0f64..2.0, 2..80),
    ) {
        let g = build(&modes, &zs, k);
        // The balanced realisation every response uses. (The raw companion form of an order-6
        // model is itself ill conditioned: simulated directly it differs by ~1e-9.)
        let sys = g.to_ss().unwrap().balanced();
        let n = sys.order();
        // Diagonally dominant, so well conditioned: T = 3I + random entries in [−1, 1].
        let t = DMatrix::from_fn(n, n, |i, j| entries[i * 6 + j] + if i == j { 3.0 } else { 0.0 });
        let other = sys.transform(&t).unwrap();
        for hold in [Hold::Foh, Hold::Zoh] {
            let a = Simulator::new(&sys, dt, hold).unwrap().run(&u, None).unwrap();
            let b = Simulator::new(&other, dt, hold).unwrap().run(&u, None).unwrap();
            assert_close_norm(&b, &a, 1e-12, "transformed realisation");
        }
        let (ga, gb) = (sys.to_tf().unwrap(), other.to_tf().unwrap());
        assert_coeffs_close(gb.den(), ga.den(), 1e-8, "den after transform");
        assert_coeffs_close(gb.num(), ga.num(), 1e-8, "num after transform");
    }
}

// ---------------------------------------------------------------------------------------------
// Root symmetry that stalls an unshifted QR iteration
// ---------------------------------------------------------------------------------------------

/// Roots that come in ± pairs (the polynomial is even in s): ±r, ±jω, or the quadruple
/// ±a ± jb. Their companion matrices have eigenvalues of equal modulus in opposite half planes,
/// which stalls a Francis QR iteration without exceptional shifts; the margin and bandwidth
/// polynomials in ω have this structure by construction.
fn symmetric_roots() -> impl Strategy<Value = Vec<Complex64>> {
    prop::collection::vec(
        prop_oneof![
            (0.2f64..5.0).prop_map(|r| vec![Complex64::new(r, 0.0), Complex64::new(-r, 0.0)]),
            (0.2f64..5.0).prop_map(|w| vec![Complex64::new(0.0, w), Complex64::new(0.0, -w)]),
            (0.2f64..5.0, 0.2f64..5.0).prop_map(|(a, b)| {
                vec![
                    Complex64::new(a, b),
                    Complex64::new(a, -b),
                    Complex64::new(-a, b),
                    Complex64::new(-a, -b),
                ]
            }),
        ],
        1..=2,
    )
    .prop_map(|groups| {
        let mut out: Vec<Complex64> = Vec::new();
        for g in groups {
            if g.iter().all(|z| out.iter().all(|o| (o - z).norm() >= 0.3)) {
                out.extend(g);
            }
        }
        out
    })
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn poles_of_even_polynomials_are_found(roots in symmetric_roots(), k in 0.5f64..5.0) {
        // 1/(s^4 + 1), 1/(s^4 + 3 s^2 + 3) and most even quartics failed with NoConvergence
        // before the root finder got a fallback.
        let g = tf(&[k], &from_roots(&roots, 1.0)).unwrap();
        let p = poles(&g).unwrap();
        prop_assert_eq!(p.len(), roots.len());
        let mut left = p.clone();
        for want in &roots {
            let (i, d) = left
                .iter()
                .enumerate()
                .map(|(i, z)| (i, (z - want).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            prop_assert!(d <= 1e-8 * want.norm().max(1.0), "pole {} missing from {:?}", want, p);
            left.swap_remove(i);
        }
        // And the frequency-domain crossings of the same model as a loop.
        let _ = margin(&g).unwrap();
        let _ = bandwidth(&g).unwrap();
    }
}

#[test]
fn poles_of_classic_even_denominators() {
    // Analytic: s^4 + 1 has the four roots e^{jπ(2k+1)/4}.
    let g = tf(&[1.0], &[1.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
    let p = poles(&g).unwrap();
    assert_eq!(p.len(), 4);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    for (re, im) in [(h, h), (h, -h), (-h, h), (-h, -h)] {
        assert!(p.iter().any(|z| (z - Complex64::new(re, im)).norm() < 1e-12), "{p:?}");
    }
    // s^6 + 1: roots e^{jπ(2k+1)/6}; all six on the unit circle.
    let p = poles(&tf(&[1.0], &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap()).unwrap();
    assert_eq!(p.len(), 6);
    assert!(p.iter().all(|z| (z.norm() - 1.0).abs() < 1e-12), "{p:?}");
}

// ---------------------------------------------------------------------------------------------
// No panic on random, possibly degenerate input
// ---------------------------------------------------------------------------------------------

/// Numbers that break naive code: zeros of both signs, NaN, infinities, subnormals, large and
/// small values, and ordinary ones. Coefficient ratios beyond ~1e154 (whose squares overflow)
/// are left to `huge_coefficients_do_not_hang` below, which bounds its wait: they currently
/// hang sim-core's eigenvalue balancing, and a hang here would stall the whole suite.
fn nasty() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0f64..10.0,
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e12),
        1 => Just(-1e12),
        1 => Just(1e-12),
        1 => Just(5e-324),
        1 => Just(1.0),
    ]
}

fn coeff_vec() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(nasty(), 0..7)
}

fn nasty_domain() -> impl Strategy<Value = Domain> {
    prop_oneof![
        3 => Just(Domain::Continuous),
        2 => (1e-3f64..1.0).prop_map(|ts| Domain::Discrete { ts }),
        1 => nasty().prop_map(|ts| Domain::Discrete { ts }),
    ]
}

/// Time specs whose sample count stays small (the 20-million-sample cap is exercised, but only
/// by refusing).
fn nasty_spec() -> impl Strategy<Value = TimeSpec> {
    prop_oneof![
        Just(TimeSpec::Auto),
        nasty().prop_map(TimeSpec::Final),
        (nasty(), nasty()).prop_map(|(t_final, dt)| {
            // Keep an accepted grid small: at most ~2000 samples.
            let dt = if dt.is_finite() && dt > 0.0 && t_final.is_finite() && t_final / dt > 2000.0 {
                t_final / 2000.0
            } else {
                dt
            };
            TimeSpec::Uniform { t_final, dt }
        }),
    ]
}

fn nasty_complex() -> impl Strategy<Value = Complex64> {
    (nasty(), nasty()).prop_map(|(re, im)| Complex64::new(re, im))
}

/// Calls every response and analysis function on `g`; only panics count as failures.
fn exercise(g: &TransferFunction, spec: &TimeSpec, w: &[f64], t: &[f64], u: &[f64], x0: &[f64]) {
    let _ = (g.num_order(), g.den_order(), g.is_proper(), g.is_static(), g.domain());
    let _ = g.eval(Complex64::new(0.3, 0.7));
    for &x in w {
        let _ = g.freq_point(x);
    }
    let _ = poles(g);
    let _ = zeros(g);
    let _ = dcgain(g);
    let _ = damp(g);
    let _ = is_stable(g);
    let _ = g.to_zpk().and_then(|z| z.to_tf());
    let _ = g.to_ss().map(|s| {
        let _ = s.to_tf();
        let _ = s.balanced();
        let _ = Simulator::new(&s, 0.01, Hold::Foh).and_then(|sim| sim.run(u, Some(x0)));
        let _ = Simulator::new(&s, 0.01, Hold::Zoh).and_then(|sim| sim.run(u, None));
    });
    let _ = g.minreal(1e-9);
    let _ = g.powi(2);
    let _ = g.powi(-1);
    let _ = g.inv();
    let _ = g.scale(-2.0);
    let _ = auto_time(g);
    let _ = step(g, spec);
    let _ = impulse(g, spec);
    let _ = initial(g, x0, spec);
    let _ = lsim(g, t, u, Hold::Foh);
    let _ = lsim(g, t, u, Hold::Zoh);
    let _ = stepinfo(g, &StepInfoOptions { time: *spec, ..StepInfoOptions::default() });
    let _ = stepinfo(g, &StepInfoOptions::default());
    let _ = freqresp(g, w);
    let _ = phase_deg(g, w);
    let _ = bode(g, w);
    let _ = margin(g);
    let _ = bandwidth(g);
    for m in [Discretization::Zoh, Discretization::Tustin] {
        let _ = c2d(g, 0.01, m);
        let _ = c2d(g, w.first().copied().unwrap_or(0.0), m);
    }
    let _ = sim_core::analysis::stability(g);
    let _ = g.pole_roots();
    let _ = g.zero_roots();
    let _ = sim_core::control::rlocus(g, None);
    let _ = sim_core::control::rlocus(g, Some(w));
    let _ = sim_core::control::rlocus_poles(g, w.first().copied().unwrap_or(1.0));
    let _ = sim_core::response::auto_window(g, w.first().copied().unwrap_or(0.02));
    for &x in w {
        let _ = g.freq_point_scaled(x).log10_abs();
        let _ = sim_core::ident::fit_sine(t, u, x, None);
        let _ = sim_core::ident::fit_sine(t, u, x, Some((x, 2.0 * x)));
        let _ = sim_core::ident::measure_sine(t, u, u, x, &sim_core::ident::SineOptions::default());
        let _ = sim_core::ident::measure_sine(
            t,
            u,
            u,
            x,
            &sim_core::ident::SineOptions { periods: Some(3) },
        );
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn no_public_function_panics(
        num in coeff_vec(),
        den in coeff_vec(),
        num2 in coeff_vec(),
        den2 in coeff_vec(),
        domain in nasty_domain(),
        spec in nasty_spec(),
        w in prop::collection::vec(nasty(), 0..6),
        t in prop::collection::vec(nasty(), 0..8),
        u in prop::collection::vec(nasty(), 0..8),
        x0 in prop::collection::vec(nasty(), 0..4),
        scalars in prop::collection::vec(nasty(), 8),
        roots_z in prop::collection::vec(nasty_complex(), 0..4),
        roots_p in prop::collection::vec(nasty_complex(), 0..4),
        n_points in 0usize..3000,
    ) {
        let _ = tf(&num, &den);
        let _ = TransferFunction::new(num.clone(), den.clone(), domain);
        let _ = TransferFunction::gain(scalars[0], domain);
        let _ = TransferFunction::z(scalars[1]);
        let _ = Domain::discrete(scalars[1]);
        let _ = zpk(&roots_z, &roots_p, scalars[2]);
        let _ = Zpk::new(roots_z.clone(), roots_p.clone(), scalars[2], domain).and_then(|z| z.to_tf());
        let _ = ss(&num, &den, &num2, scalars[3]);
        let _ = StateSpace::from_slices(&[scalars[0], scalars[1], scalars[2], scalars[3]], &x0, &u, scalars[4], domain)
            .map(|s| {
                let _ = s.transform(&DMatrix::from_element(s.order(), s.order(), scalars[5]));
                let _ = s.to_tf();
            });
        let _ = logspace(scalars[0], scalars[1], n_points);
        let _ = (poly::trim(&num), poly::degree(&num), poly::add(&num, &den), poly::sub(&num, &den));
        let _ = (poly::mul(&num, &den), poly::derivative(&num), poly::roots(&num));
        let _ = poly::from_roots(&roots_z, scalars[0]);
        let _ = (poly::eval(&num, Complex64::new(scalars[0], scalars[1])), poly::eval_real(&num, scalars[2]));
        let _ = stepinfo_data(&t, &u, &StepInfoOptions {
            settling_threshold: scalars[0],
            rise_limits: (scalars[1], scalars[2]),
            y_final: Some(scalars[3]),
            y_init: None,
            time: TimeSpec::Auto,
        });
        let _ = stepinfo_data(&t, &u, &StepInfoOptions::default());

        let g = TransferFunction::new(num.clone(), den.clone(), domain);
        let h = TransferFunction::new(num2.clone(), den2.clone(), domain);
        if let Ok(g) = &g {
            exercise(g, &spec, &w, &t, &u, &x0);
            let _ = g.with_domain(Domain::Continuous);
            let _ = g.minreal(scalars[6]);
            let _ = g.scale(scalars[7]);
            let _ = g.powi(scalars[6].clamp(-70.0, 70.0) as i32 / 20);
        }
        if let (Ok(g), Ok(h)) = (&g, &h) {
            let _ = (g.add(h), g.sub(h), g.mul(h), g.div(h));
            let _ = (series(g, h), parallel(g, h));
            for sign in [-1.0, 1.0, scalars[3]] {
                if let Ok(cl) = feedback(g, h, sign) {
                    exercise(&cl, &spec, &w, &t, &u, &x0);
                }
            }
        }

        let cfg = PidConfig {
            kp: scalars[0], ki: scalars[1], kd: scalars[2], tf: scalars[3],
            ts: scalars[4], u_min: scalars[5], u_max: scalars[6],
        };
        if let Ok(mut c) = Pid::new(cfg) {
            for (&r, &y) in t.iter().zip(&u) {
                let _ = c.update(r, y);
            }
            c.reset();
            let _ = (c.integral(), c.config());
        }
        let _ = pid(scalars[0], scalars[1], scalars[2], scalars[3]);
        let _ = design::zeta_from_os(scalars[0]);
        let _ = design::os_from_zeta(scalars[1]);
        let _ = design::wn_from_tp(scalars[2], scalars[3]);
        let _ = design::wn_from_ts(scalars[4], scalars[5]);
        let _ = design::pi_first_order(scalars[0], scalars[1], scalars[2], scalars[3]);
        let _ = design::pd_double_integrator(scalars[4], scalars[5], scalars[6]);
    }
}

// ---------------------------------------------------------------------------------------------
// The shared PID vectors
// ---------------------------------------------------------------------------------------------

fn parse_params(line: &str) -> PidConfig {
    let mut cfg = PidConfig::default();
    for kv in line.trim_start_matches('#').split_whitespace() {
        let (k, v) = kv.split_once('=').unwrap_or_else(|| panic!("bad parameter {kv}"));
        let v: f64 = v.parse().unwrap_or_else(|_| panic!("bad number in {kv}"));
        match k {
            "kp" => cfg.kp = v,
            "ki" => cfg.ki = v,
            "kd" => cfg.kd = v,
            "tf" => cfg.tf = v,
            "ts" => cfg.ts = v,
            "u_min" => cfg.u_min = v,
            "u_max" => cfg.u_max = v,
            other => panic!("unknown parameter {other}"),
        }
    }
    cfg
}

#[test]
fn pid_replays_the_shared_vectors() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/vectors");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("pid_") && name.ends_with(".csv")
        })
        .collect();
    files.sort();
    assert!(files.len() >= 6, "expected the six shared PID vectors, found {files:?}");
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        let cfg = parse_params(lines.next().unwrap());
        assert_eq!(lines.next().map(str::trim), Some("r,y,u"), "{}", path.display());
        let mut c = Pid::new(cfg).unwrap();
        let mut rows = 0;
        for (k, line) in lines.filter(|l| !l.trim().is_empty()).enumerate() {
            let v: Vec<f64> = line.split(',').map(|x| x.trim().parse().unwrap()).collect();
            let (r, y, want) = (v[0], v[1], v[2]);
            let got = c.update(r, y);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                "{} row {k}: u = {got}, vector says {want}",
                path.display()
            );
            rows += 1;
        }
        assert!(rows > 10, "{}: only {rows} rows", path.display());
    }
}

/// The PID vectors were made in closed loop around the exact ZOH discretisation of
/// K/(τs + 1) with a deterministic measurement ripple (`tests/vectors/gen_pid.py`). The
/// sampled-data simulation of the *continuous* plant under the discrete `Pid`, held for each
/// sample, must reproduce their measurements and outputs.
#[test]
fn a_discrete_pid_around_the_continuous_plant_reproduces_the_vectors() {
    use sim_core::nonlinear::sampled_loop;
    use sim_core::ode::Dopri5Options;
    let ripple = |k: usize| {
        let k = k as f64;
        0.05 * (0.7 * k).sin() + 0.02 * (2.3 * k + 0.4).sin()
    };
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/vectors");
    // The plant of each case, as gen_pid.py lists them.
    for (name, gain, tau) in [
        ("p_only", 2.42, 0.0705),
        ("pi_windup", 2.42, 0.0705),
        ("pid_filtered", 1.5, 0.3),
        ("pid_tf0", 2.42, 0.0705),
        ("pi_unlimited", 2.42, 0.0705),
        ("pid_negative", 2.42, 0.0705),
    ] {
        let text = std::fs::read_to_string(dir.join(format!("pid_{name}.csv"))).unwrap();
        let mut lines = text.lines();
        let cfg = parse_params(lines.next().unwrap());
        lines.next();
        let rows: Vec<Vec<f64>> = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|x| x.trim().parse().unwrap()).collect())
            .collect();
        let mut pid = Pid::new(cfg).unwrap();
        let mut measured = Vec::new();
        let opts = Dopri5Options { rtol: 1e-12, atol: 1e-14, ..Dopri5Options::default() };
        let run = sampled_loop(
            |_t, x, u, dx| dx[0] = (gain * u - x[0]) / tau,
            &[0.0],
            cfg.ts,
            rows.len(),
            |k, _t, x| {
                let y = x[0] + ripple(k);
                measured.push(y);
                pid.update(rows[k][0], y)
            },
            opts,
        )
        .unwrap();
        for (k, (s, row)) in run.iter().zip(&rows).enumerate() {
            let scale = row[2].abs().max(1.0);
            assert!(
                (measured[k] - row[1]).abs() < 1e-9 * scale,
                "{name} row {k}: y {} vs {}",
                measured[k],
                row[1]
            );
            assert!((s.u - row[2]).abs() < 1e-9 * scale, "{name} row {k}: u {} vs {}", s.u, row[2]);
        }
    }
}

/// `tests/vectors/retune_*.csv`: the gains change during the run (columns kp, ki, kd, tf give
/// the gains in effect at each row) and `Pid::retune` must keep the state as the reference does.
#[test]
fn pid_retune_keeps_the_state_as_the_shared_vectors_do() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/vectors");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("retune_") && name.ends_with(".csv")
        })
        .collect();
    files.sort();
    assert!(!files.is_empty(), "expected a retune vector in {}", dir.display());
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        let base = parse_params(lines.next().unwrap());
        assert_eq!(lines.next().map(str::trim), Some("r,y,u,kp,ki,kd,tf"), "{}", path.display());
        let mut c: Option<Pid> = None;
        let mut changes = 0;
        let mut rows = 0;
        for (k, line) in lines.filter(|l| !l.trim().is_empty()).enumerate() {
            let v: Vec<f64> = line.split(',').map(|x| x.trim().parse().unwrap()).collect();
            let cfg = PidConfig { kp: v[3], ki: v[4], kd: v[5], tf: v[6], ..base };
            match c.as_mut() {
                None => c = Some(Pid::new(cfg).unwrap()),
                Some(pid) if *pid.config() != cfg => {
                    pid.retune(cfg).unwrap();
                    changes += 1;
                }
                Some(_) => {}
            }
            let got = c.as_mut().unwrap().update(v[0], v[1]);
            assert!(
                (got - v[2]).abs() <= 1e-9 * v[2].abs().max(1.0),
                "{} row {k}: u = {got}, vector says {}",
                path.display(),
                v[2]
            );
            rows += 1;
        }
        assert!(
            changes >= 3 && rows > 100,
            "{}: {changes} gain changes in {rows} rows",
            path.display()
        );
    }
}

#[test]
fn pid_retune_of_ki_does_not_move_the_output() {
    // Mid-run, with a settled loop: raising ki changes the next output only by the new
    // integration step, ki_new·ts·e, since the integral is kept as its contribution.
    let cfg = PidConfig {
        kp: 0.5,
        ki: 5.0,
        ts: 0.005,
        u_min: -12.0,
        u_max: 12.0,
        ..PidConfig::default()
    };
    let mut a = Pid::new(cfg).unwrap();
    for _ in 0..400 {
        a.update(15.0, 14.0);
    }
    let mut b = a.clone();
    let before = a.update(15.0, 14.0);
    b.retune(PidConfig { ki: 50.0, ..cfg }).unwrap();
    let after = b.update(15.0, 14.0);
    assert!((after - before).abs() < 1e-12, "{before} then {after}");
    // A refused configuration changes nothing.
    let kept = b.clone();
    assert!(b.retune(PidConfig { ts: 0.0, ..cfg }).is_err());
    assert_eq!(b, kept);
}

// ---------------------------------------------------------------------------------------------
// Huge coefficients must not hang
// ---------------------------------------------------------------------------------------------

const PROBE_ENV: &str = "SIM_CORE_HANG_PROBE";

/// The calls `huge_coefficients_do_not_hang` watches. It runs only in the child process that
/// test starts (with `SIM_CORE_HANG_PROBE` set), so that a hang can be killed; in a normal run it
/// returns at once.
#[test]
fn hang_probe_child() {
    if std::env::var_os(PROBE_ENV).is_none() {
        return;
    }
    use std::io::Write;
    let say = |what: &str| {
        println!("calling {what}");
        let _ = std::io::stdout().flush();
    };
    // A student can type 1/(1e-200*s^2 + s + 1): normalised, the denominator holds 1e200.
    let models: [(&str, Vec<f64>, Vec<f64>); 4] = [
        ("1/(1e-200 s^2 + s + 1)", vec![1.0], vec![1e-200, 1.0, 1.0]),
        ("1/(s^2 + 1e200 s + 1)", vec![1.0], vec![1.0, 1e200, 1.0]),
        ("1/(s^2 + 1e160)", vec![1.0], vec![1.0, 0.0, 1e160]),
        ("1e300 s/(s^2 + s + 1)", vec![1e300, 0.0], vec![1.0, 1.0, 1.0]),
    ];
    for (name, num, den) in &models {
        let g = tf(num, den).unwrap();
        say(&format!("poles({name})"));
        drop(poles(&g));
        say(&format!("step({name})"));
        drop(step(&g, &TimeSpec::Uniform { t_final: 1.0, dt: 0.1 }));
        say(&format!("bode({name})"));
        drop(bode(&g, &[0.1, 1.0, 10.0]));
        say(&format!("margin({name})"));
        drop(margin(&g));
        say(&format!("stepinfo({name})"));
        drop(stepinfo(&g, &StepInfoOptions::default()));
    }
    say("ss(A = [[0, 1], [-1e200, -1]]).to_tf()");
    if let Ok(s) = ss(&[0.0, 1.0, -1e200, -1.0], &[0.0, 1.0], &[1.0, 0.0], 0.0) {
        drop(s.to_tf());
        say("ss(A = [[0, 1], [-1e200, -1]]).balanced()");
        drop(Simulator::new(&s.balanced(), 0.01, Hold::Foh));
    }
    say("done");
}

/// Coefficients whose squares overflow must give an answer or an error, never a hang. Today
/// nalgebra's Parlett–Reinsch balancing (used for every eigenvalue and every simulation) loops
/// forever once a squared row or column norm overflows to infinity. The calls run in a child
/// process that is killed after a deadline; this is a hang detector, not a timing test (each
/// call takes microseconds when it works).
#[test]
fn huge_coefficients_do_not_hang() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let exe = std::env::current_exe().unwrap();
    let out = std::env::temp_dir().join(format!("sim-core-hang-probe-{}.txt", std::process::id()));
    let mut child = Command::new(exe)
        .args(["--exact", "hang_probe_child", "--nocapture", "--test-threads=1"])
        .env(PROBE_ENV, "1")
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let log = std::fs::read_to_string(&out).unwrap_or_default();
    let _ = std::fs::remove_file(&out);
    // The harness prints "test hang_probe_child ... " before the first line of output.
    let last = log
        .lines()
        .filter_map(|l| l.split_once("calling ").map(|(_, what)| what))
        .next_back()
        .unwrap_or("(nothing)");
    match status {
        Some(s) => assert!(s.success() && last == "done", "the probe failed after {last}: {log}"),
        None => panic!("hang: {last} did not return within 20 s (later calls not reached)"),
    }
}
