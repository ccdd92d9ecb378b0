//! The virtual motor's friction against the HexaMotor handout, measured through the byte link as
//! a page measures a real bench: the speed ripples at the rotation frequency under a constant
//! voltage, and a slow ramp finds the breakaway voltage within the stiction ± the ripple, lower
//! at the rotor's least-resistance angle.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

mod common;

use core::f64::consts::{FRAC_PI_2, TAU as TWO_PI};

use common::{Host, K, TAU, host_velocity, open_loop};
use loopbook_protocol::{CountTracker, Sample, Signal};
use loopbook_virtual_bench::hexamotor::{
    COULOMB_V, COUNTS_PER_REV, FRICTION_RIPPLE_V, PWM_LEVELS, STICTION_V, SUPPLY_V,
};
use loopbook_virtual_bench::{DeviceConfig, MotorParams, VirtualBench};
use sim_core::ident::fit_sine;

/// One step of the 8-bit PWM, V.
const PWM_STEP_V: f64 = SUPPLY_V / PWM_LEVELS as f64;

/// The voltage the bridge applies for a command (as the motor model quantises it).
fn pwm(v: f64) -> f64 {
    (v.abs() / PWM_STEP_V).round() * PWM_STEP_V * v.signum()
}

/// Runs a constant open-loop voltage for `t_s` seconds from rest and returns the samples after
/// the first second.
fn constant_voltage(v: f32, t_s: f64) -> Vec<Sample> {
    let mut h = Host::hexamotor();
    h.stream();
    h.arm();
    h.ack(open_loop(Signal::Constant { level: v }));
    let t0 = h.bench.now_us();
    h.run_until(t0 + (t_s * 1e6) as u64);
    let s = h.samples();
    let first = s[0].t_us;
    s.into_iter().filter(|x| x.t_us - first >= 1_000_000).collect()
}

/// The mean rotation rate over the samples from raw counts and µs, rad/s.
fn rotation_rate(samples: &[Sample]) -> f64 {
    let mut tracker = CountTracker::new(COUNTS_PER_REV as f32);
    let d: Vec<_> = samples.iter().filter_map(|s| tracker.push(s)).collect();
    let (a, b) = (d.first().unwrap(), d.last().unwrap());
    (b.position_rad - a.position_rad) / (b.t_s - a.t_s)
}

/// The amplitude of the best sine at `w` through `y(t)`, over the whole periods of `w` that end
/// at the last sample.
fn amplitude_at(t: &[f64], y: &[f64], w: f64) -> f64 {
    let span = t[t.len() - 1] - t[0];
    let periods = (span * w / TWO_PI).floor();
    let window = (t[t.len() - 1] - periods * TWO_PI / w, t[t.len() - 1]);
    fit_sine(t, y, w, Some(window)).unwrap().amplitude
}

#[test]
fn the_speed_ripples_at_the_rotation_frequency() {
    // Two constant voltages, so two rotation rates: at each, the oscillation of the speed is
    // strongest at that rate (a scan of sine fits from a quarter to four times it, FFT-free),
    // with the amplitude the linearised model predicts: the friction's ripple a·sin(θ + φ) at
    // θ ≈ ω̄t drives K/(τs + 1) at ω̄, so K·a/√(1 + (ω̄τ)²). Both the velocity the host derives
    // from the counts and the device's filtered estimate (T = 0.05 s) show it.
    for v in [3.0_f32, 8.0] {
        let samples = constant_voltage(v, 9.0);
        let w_rot = rotation_rate(&samples);
        let w_expected = K * (pwm(f64::from(v)) - COULOMB_V);
        assert!((w_rot / w_expected - 1.0).abs() < 0.01, "{v} V: {w_rot} rad/s, {w_expected}");
        let (t, w, _) = host_velocity(&samples, COUNTS_PER_REV as f32);
        // Coarse (8 % steps), then fine (0.2 % steps) around the strongest.
        let strongest = |freqs: &mut dyn Iterator<Item = f64>| {
            freqs
                .map(|f| (f, amplitude_at(&t, &w, f)))
                .fold((0.0, 0.0), |m, p| if p.1 > m.1 { p } else { m })
        };
        let (coarse, _) = strongest(&mut (0..=36).map(|i| w_rot * 0.25 * 1.08_f64.powi(i)));
        let (w_peak, a_peak) =
            strongest(&mut (-20..=20).map(|i| coarse * (1.0 + 0.002 * f64::from(i))));
        let a_rot = amplitude_at(&t, &w, w_rot);
        let a_model = K * FRICTION_RIPPLE_V / (1.0 + (w_rot * TAU).powi(2)).sqrt();
        // Away from the rotation rate (half and twice it) there is next to nothing.
        let a_half = amplitude_at(&t, &w, 0.5 * w_rot);
        let a_double = amplitude_at(&t, &w, 2.0 * w_rot);
        let t_dev: Vec<f64> =
            samples.iter().map(|s| f64::from(s.t_us - samples[0].t_us) * 1e-6).collect();
        let w_dev: Vec<f64> = samples.iter().map(|s| f64::from(s.velocity)).collect();
        let a_dev = amplitude_at(&t_dev, &w_dev, w_rot);
        let a_dev_model = a_model / (1.0 + (w_rot * 0.05).powi(2)).sqrt();
        eprintln!(
            "{v} V: rotation {w_rot:.3} rad/s, strongest oscillation at {w_peak:.3} rad/s \
             ({a_peak:.4} rad/s); at the rotation rate {a_rot:.4} rad/s from counts, \
             {a_dev:.4} in the device's estimate (model {a_model:.4}, {a_dev_model:.4}); \
             at half and twice the rate {a_half:.4}, {a_double:.4}"
        );
        assert!((w_peak / w_rot - 1.0).abs() < 0.02, "{v} V: peak at {w_peak}, rotation {w_rot}");
        assert!((a_rot / a_model - 1.0).abs() < 0.15, "{v} V: {a_rot} vs {a_model}");
        assert!((a_dev / a_dev_model - 1.0).abs() < 0.15, "{v} V: {a_dev} vs {a_dev_model}");
        assert!(a_half < 0.2 * a_rot && a_double < 0.2 * a_rot, "{a_half} {a_double} {a_rot}");
    }
}

/// Ramps the open-loop voltage from rest, 0 → `sign`·0.6 V at `sign`·0.02 V/s from 0.2 V
/// after 0.5 s, on a motor whose ripple has `phase` at the rest angle; returns the commanded
/// voltage of the tick before the count first moved (the tick whose voltage started it, or a
/// tick or two of creeping later), and the breakaway voltage of that angle.
fn breakaway(phase: f64, sign: f32) -> (f64, f64) {
    let motor = MotorParams { ripple_phase_rad: phase, ..MotorParams::hexamotor() };
    let mut h = Host::new(VirtualBench::new(DeviceConfig::hexamotor(), motor));
    let at_rest = h.bench.motor().breakaway_v();
    h.stream();
    h.arm();
    h.ack(open_loop(Signal::Ramp {
        start: sign * 0.2,
        rate_per_s: sign * 0.02,
        t_start_s: 0.5,
        end: sign * 0.6,
    }));
    let t0 = h.bench.now_us();
    h.run_until(t0 + 12_000_000);
    let s = h.samples();
    let k = s.iter().position(|x| x.count != s[0].count).expect("the rotor never moved");
    assert!(k > 0 && s[k - 1].setpoint.abs() > 0.2, "moved before the ramp");
    (f64::from(s[k - 1].v_applied), at_rest)
}

#[test]
fn a_slow_ramp_breaks_away_within_the_stiction_plus_or_minus_the_ripple() {
    // The handout's dead-zone experiment, in each direction, at the rotor's least- and
    // most-resistance angles and at the one the HexaMotor model boots at. The rotor starts
    // at the first PWM level above the breakaway voltage of its angle, v_s + a·sin(θ + φ),
    // and the ramp reaches a level half a step (q/2) before the level's voltage; the count
    // then moves within a few ticks (a creeping rotor turns its first count in about 0.1 s:
    // 0.002 V of ramp). So the detected voltage lies in (v_s − a − q/2, v_s + a + q/2 + 0.005).
    let q = PWM_STEP_V;
    let (lo, hi) = (
        STICTION_V - FRICTION_RIPPLE_V - q / 2.0,
        STICTION_V + FRICTION_RIPPLE_V + q / 2.0 + 0.005,
    );
    let boot = MotorParams::hexamotor().ripple_phase_rad;
    let mut found = Vec::new();
    for (name, phase) in
        [("least resistance", -FRAC_PI_2), ("boot", boot), ("most resistance", FRAC_PI_2)]
    {
        for sign in [1.0_f32, -1.0] {
            let (v, at_rest) = breakaway(phase, sign);
            eprintln!(
                "{name} angle, {}: breakaway detected at {v:+.4} V, the model's {at_rest:.4} V \
                 at that angle (band {lo:.4}..{hi:.4})",
                if sign > 0.0 { "up" } else { "down" }
            );
            assert!(v * f64::from(sign) > 0.0);
            assert!(v.abs() > lo && v.abs() < hi, "{name} {sign}: {v}");
            // And within what the PWM and the creeping allow of that angle's own breakaway.
            assert!(
                v.abs() > at_rest - q / 2.0 && v.abs() < at_rest + q / 2.0 + 0.005,
                "{v} {at_rest}"
            );
            found.push((phase, v.abs()));
        }
    }
    // The least-resistance angle starts about 2a = 0.08 V lower than the most-resistance one, in
    // both directions (less than one PWM step either way).
    for sign in 0..2 {
        let (least, most) = (found[sign].1, found[4 + sign].1);
        assert!((most - least - 2.0 * FRICTION_RIPPLE_V).abs() < q, "{least} {most}");
    }
}
