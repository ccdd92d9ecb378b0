//! Property tests at the edges where a confident wrong number is easy: slow and repeated poles
//! (not integrators), automatic time windows (long enough to settle), poles on the stability
//! boundary (marginal, never "stable"), gain margins at ω = 0 and ω = π/Ts, and frequency
//! responses far beyond f64's range. Each class has many members, so each is tested on random
//! members against a closed form or an independent computation, with a fixed seed.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::float_cmp
)]

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use sim_core::analysis::{Region, Stability, dcgain, regions, stability};
use sim_core::lti::{Discretization, TransferFunction, c2d, feedback, tf};
use sim_core::poly;
use sim_core::response::{
    StepInfoOptions, TimeSpec, Warning, auto_time, bandwidth, bode, margin, step, stepinfo,
};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x0ed9_e5ed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// `Π (τᵢ s + 1)^mᵢ`.
fn lags(factors: &[(f64, u32)]) -> Vec<f64> {
    let mut p = vec![1.0];
    for &(tau, m) in factors {
        for _ in 0..m {
            p = poly::mul(&p, &[tau, 1.0]);
        }
    }
    p
}

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.log10()..hi.log10()).prop_map(|e| 10f64.powf(e))
}

/// A stable mode: a real pole (possibly repeated) or a complex pair, as a denominator factor.
#[derive(Debug, Clone)]
enum Mode {
    Real { rate: f64, times: u32 },
    Pair { wn: f64, zeta: f64 },
}

impl Mode {
    fn factor(&self) -> Vec<f64> {
        match *self {
            Mode::Real { rate, times } => {
                let mut p = vec![1.0];
                for _ in 0..times {
                    p = poly::mul(&p, &[1.0, rate]);
                }
                p
            }
            Mode::Pair { wn, zeta } => vec![1.0, 2.0 * zeta * wn, wn * wn],
        }
    }

    fn dc(&self) -> f64 {
        let f = self.factor();
        *f.last().unwrap()
    }
}

fn mode() -> impl Strategy<Value = Mode> {
    prop_oneof![
        (log_uniform(1e-2, 1e3), 1u32..4).prop_map(|(rate, times)| Mode::Real { rate, times }),
        (log_uniform(1e-2, 1e3), 0.05f64..0.95).prop_map(|(wn, zeta)| Mode::Pair { wn, zeta }),
    ]
}

/// A stable model with unit DC gain made of 1 to 4 modes, at most order 8.
fn stable_model() -> impl Strategy<Value = TransferFunction> {
    prop::collection::vec(mode(), 1..4).prop_map(|modes| {
        let mut den = vec![1.0];
        let mut k = 1.0;
        for m in &modes {
            den = poly::mul(&den, &m.factor());
            k *= m.dc();
        }
        tf(&[k], &den).unwrap()
    })
}

proptest! {
    #![proptest_config(config(64))]

    /// Slow, repeated lags are not integrators: the DC gain of K/Π(τᵢs+1)^mᵢ is K for time
    /// constants up to 10⁴ s, and the analyses that need a finite DC gain work.
    #[test]
    fn slow_repeated_lags_keep_their_dc_gain(
        k in log_uniform(1e-3, 1e3),
        factors in prop::collection::vec((log_uniform(1e-3, 1e4), 1u32..5), 1..3),
    ) {
        let g = tf(&[k], &lags(&factors)).unwrap();
        let dc = dcgain(&g).unwrap();
        prop_assert!((dc - k).abs() <= 1e-9 * k, "dcgain {dc}, want {k} for {factors:?}");
        prop_assert_eq!(stability(&g).unwrap(), Stability::Stable);
        prop_assert!(bandwidth(&g).unwrap().is_some());
    }

    /// The same in discrete time: ZOH keeps the DC gain, and poles near z = 1 are not taken for
    /// integrators.
    #[test]
    fn slow_sampled_lags_keep_their_dc_gain(
        k in log_uniform(1e-2, 1e2),
        factors in prop::collection::vec((log_uniform(1e-2, 1e3), 1u32..3), 1..3),
        ts_fraction in log_uniform(1e-3, 1.0),
    ) {
        let g = tf(&[k], &lags(&factors)).unwrap();
        let tau_min = factors.iter().map(|f| f.0).fold(f64::INFINITY, f64::min);
        let gd = c2d(&g, ts_fraction * tau_min, Discretization::Zoh).unwrap();
        let dc = dcgain(&gd).unwrap();
        prop_assert!((dc - k).abs() <= 1e-6 * k, "dcgain {dc}, want {k} for {factors:?}");
        prop_assert_eq!(stability(&gd).unwrap(), Stability::Stable);
    }

    /// The automatic window covers the settling: the settling time found on it is the one
    /// found on an explicit grid three times as long and as fine.
    #[test]
    fn the_automatic_window_covers_the_settling(g in stable_model()) {
        let auto = stepinfo(&g, &StepInfoOptions::default()).unwrap();
        let settle = auto.settling_time;
        prop_assert!(settle.is_some(), "no settling time: {auto:?}");
        let (t_auto, _, _) = auto_time(&g).unwrap();
        let long = StepInfoOptions {
            time: TimeSpec::Uniform { t_final: 3.0 * t_auto, dt: 3.0 * t_auto / 60_000.0 },
            ..StepInfoOptions::default()
        };
        let reference = stepinfo(&g, &long).unwrap();
        let (a, b) = (settle.unwrap(), reference.settling_time.unwrap());
        // Both interpolate between samples 5e-5 of the window apart.
        prop_assert!((a - b).abs() <= 2e-4 * t_auto, "auto {a} vs long grid {b} (window {t_auto})");
        prop_assert!(a <= 0.7 * t_auto + 1e-9, "settles at {a}, late in the window {t_auto}");
    }

    /// Poles on the imaginary axis make a model marginal (simple ones) or unstable (repeated
    /// ones), never stable, and its step response has no metrics.
    #[test]
    fn boundary_poles_are_marginal_or_unstable(
        g in stable_model(),
        w in log_uniform(1e-2, 1e2),
        kind in 0u32..4,
    ) {
        let (factor, want) = match kind {
            0 => (vec![1.0, 0.0], Stability::Marginal),
            1 => (vec![1.0, 0.0, w * w], Stability::Marginal),
            2 => (vec![1.0, 0.0, 0.0], Stability::Unstable),
            _ => (poly::mul(&[1.0, 0.0, w * w], &[1.0, 0.0, w * w]), Stability::Unstable),
        };
        let den = poly::mul(g.den(), &factor);
        let h = tf(g.num(), &den).unwrap();
        prop_assert_eq!(stability(&h).unwrap(), want, "den {:?}", den);
        let info = stepinfo(&h, &StepInfoOptions::default()).unwrap();
        prop_assert!(info.overshoot_pct.is_none() && info.settling_time.is_none() && info.peak.is_none());
        prop_assert!(!info.warnings.is_empty());
    }

    /// Sampled integrators sit on the unit circle: marginal too.
    #[test]
    fn sampled_integrators_are_marginal(g in stable_model(), ts_fraction in log_uniform(1e-2, 1.0)) {
        let rates: Vec<f64> = sim_core::analysis::poles(&g).unwrap().iter().map(|p| p.norm()).collect();
        let fastest = rates.iter().copied().fold(0.0, f64::max);
        let h = tf(g.num(), &poly::mul(g.den(), &[1.0, 0.0])).unwrap();
        let hd = c2d(&h, ts_fraction / fastest, Discretization::Zoh).unwrap();
        prop_assert_eq!(stability(&hd).unwrap(), Stability::Marginal);
        prop_assert_eq!(dcgain(&hd).unwrap(), f64::INFINITY);
    }

    /// The gain margin is where the closed loop loses stability: with the loop gain scaled by
    /// the margin ±3 %, the number of closed-loop poles of `k·L` outside the stability region
    /// changes. Loops with a
    /// negative DC gain have their margin at ω = 0; discrete loops may have it at ω = π/Ts.
    #[test]
    fn the_gain_margin_is_where_the_loop_goes_unstable(
        g in stable_model(),
        k in log_uniform(0.05, 20.0),
        negative in any::<bool>(),
        discrete in any::<bool>(),
        ts_fraction in log_uniform(0.02, 2.0),
    ) {
        let gain = if negative { -k } else { k };
        let mut l = g.scale(gain).unwrap();
        if discrete {
            // Sampled up to 50 times faster than the slowest mode: much faster than that, the
            // closed-loop poles crowd so close to z = 1 that the discrete coefficients cannot
            // tell which side of it they are on (the sign of 1 + k·L(1) still can).
            let slowest = sim_core::analysis::poles(&g).unwrap().iter().map(|p| p.norm()).fold(f64::INFINITY, f64::min);
            l = c2d(&l, ts_fraction / slowest, Discretization::Zoh).unwrap();
        }
        let m = margin(&l).unwrap();
        if negative {
            // A negative DC gain is a phase crossover at ω = 0 (though another may be closer).
            prop_assert!(m.gain_margin_db.is_some(), "no gain margin for a negative DC gain");
        }
        // A loop within a few percent of the boundary already (|GM| < 0.5 dB) has its crossing
        // too close to tell apart from rounding.
        if let (Some(gm_db), Some(w)) = (m.gain_margin_db, m.w_phase_crossover)
            && gm_db.abs() > 0.5
        {
            let gm = 10f64.powf(gm_db / 20.0);
            let one = tf(&[1.0], &[1.0]).unwrap().with_domain(l.domain());
            // The number of closed-loop poles outside the stability region changes there.
            let outside = |f: f64| {
                let t = feedback(&l.scale(f).unwrap(), &one, -1.0).unwrap();
                regions(&t.pole_roots().unwrap(), t.domain()).iter().filter(|r| **r != Region::Inside).count()
            };
            let (below, above) = (outside(gm * 0.97), outside(gm * 1.03));
            prop_assert!(
                below != above,
                "GM {gm_db} dB at w = {w}: {below} closed-loop poles outside at 0.97 GM, {above} at 1.03 GM"
            );
        }
    }

    /// Far-off frequencies of high orders neither overflow nor underflow: |K/(s+a)^n| and its
    /// phase at ω ≫ a match the closed form −10·n·log10(ω² + a²) dB and −n·atan(ω/a). (Up to
    /// order 20: beyond it the poles of (s+a)^n cannot be recovered from its rounded
    /// coefficients at all, which no evaluation can repair.)
    #[test]
    fn far_off_bode_points_are_exact(
        n in 1i32..=20,
        a in log_uniform(1e-2, 1e2),
        k in log_uniform(1e-3, 1e3),
        ratio in log_uniform(30.0, 1e10),
    ) {
        let g = tf(&[k], &[1.0, a]).unwrap().powi(n).unwrap();
        let g = g.scale(k.powi(1 - n)).unwrap(); // K/(s+a)^n: the power made K^n
        let w = ratio * a * f64::from(n);
        let b = bode(&g, &[w]).unwrap();
        let want_db = 20.0 * k.log10() - 10.0 * f64::from(n) * (w * w + a * a).log10();
        prop_assert!((b.mag_db[0] - want_db).abs() <= 1e-9 * want_db.abs().max(1.0), "{} vs {want_db}", b.mag_db[0]);
        let want_phase = -f64::from(n) * (w / a).atan().to_degrees();
        prop_assert!((b.phase_deg[0] - want_phase).abs() <= 1e-6 * f64::from(n), "{} vs {want_phase}", b.phase_deg[0]);
        if want_db > -6000.0 {
            let want_mag = 10f64.powf(want_db / 20.0);
            prop_assert!((b.mag[0] - want_mag).abs() <= 1e-8 * want_mag, "{} vs {want_mag}", b.mag[0]);
        }
    }
}

#[test]
fn a_stiff_motor_step_is_seen_to_its_slow_pole() {
    // Electrical pole 3·10⁴ s⁻¹ next to a mechanical one at 10⁻² s⁻¹:
    // 300/((s+3e4)(s+1e-2)) settles like 1/(100 s + 1): rise 100·ln 9 s, settling
    // 100·ln 50 s, final value 1 (analytic, the fast pole adds 33 µs).
    let g = tf(&[300.0], &poly::mul(&[1.0, 3e4], &[1.0, 1e-2])).unwrap();
    let i = stepinfo(&g, &StepInfoOptions::default()).unwrap();
    assert!((i.rise_time.unwrap() - 100.0 * 9f64.ln()).abs() < 1e-3 * 220.0, "{i:?}");
    assert!((i.settling_time.unwrap() - 100.0 * 50f64.ln()).abs() < 1e-3 * 391.0, "{i:?}");
    let (t, _, _) = auto_time(&g).unwrap();
    let r = step(&g, &TimeSpec::Auto).unwrap();
    assert!(
        (r.y.last().unwrap() - 1.0).abs() < 0.02,
        "ends at {} after {t} s",
        r.y.last().unwrap()
    );
}

#[test]
fn a_window_cut_off_at_its_limit_says_so() {
    // 1/(10⁶ s + 1) would need 3.9·10⁶ s; the automatic window stops at a day, with a warning.
    let g = tf(&[1.0], &[1e6, 1.0]).unwrap();
    let (t, _, w) = auto_time(&g).unwrap();
    assert!(t <= sim_core::response::AUTO_T_MAX * 1.0001);
    assert!(w.iter().any(|m| matches!(m, Warning::WindowCapped { .. })), "{w:?}");
    assert!(w.iter().any(|m| m.to_string().contains("automatic limit")), "{w:?}");
    let i = stepinfo(&g, &StepInfoOptions::default()).unwrap();
    assert_eq!(i.settling_time, None);
    assert!(
        i.warnings.iter().any(|m| matches!(m, Warning::WindowCapped { .. })),
        "{:?}",
        i.warnings
    );
}
