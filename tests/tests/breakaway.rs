//! The dead zone found by sim-core's `find_breakaway` on the virtual HexaMotor: slow ramps in
//! each direction into the bench's motor model (stiction 0.32 V rippling ±0.04 V with the shaft
//! angle, Coulomb friction 0.28 V, 8-bit PWM on 12 V, 979.62 counts per revolution), with the
//! speed computed from encoder counts and filtered as the firmware does (backward Euler of
//! 1/(0.05 s + 1) at 200 Hz). The breakaway found is within 0.05 V of the motor's own (its
//! stiction plus the ripple at the resting angle), the accuracy the lab asks for.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use loopbook_virtual_bench::{DcMotor, MotorParams};
use sim_core::ident::{BreakawayOptions, find_breakaway};

const TS: f64 = 0.005;
const FILTER_S: f64 = 0.05;

/// Ramps the motor at `rate` V/s for `seconds`; returns (t, u, ω) and the motor's breakaway
/// voltage at its resting angle.
fn ramp(params: MotorParams, rate: f64, seconds: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, f64) {
    let mut motor = DcMotor::new(params);
    let truth = motor.breakaway_v();
    let rad_per_count = std::f64::consts::TAU / params.counts_per_rev;
    let (mut t, mut u, mut w) = (Vec::new(), Vec::new(), Vec::new());
    let (mut prev, mut vel) = (motor.encoder_count(), 0.0);
    for k in 0..(seconds / TS) as usize {
        let tk = k as f64 * TS;
        let uk = rate * tk;
        motor.drive(uk, true);
        motor.advance(TS);
        let count = motor.encoder_count();
        let dtheta = f64::from(count.wrapping_sub(prev)) * rad_per_count;
        prev = count;
        vel = (FILTER_S * vel + dtheta) / (FILTER_S + TS);
        t.push(tk);
        u.push(uk);
        w.push(vel);
    }
    (t, u, w, truth)
}

#[test]
fn the_virtual_motors_dead_zone_is_found_within_50_mv() {
    for phase in [0.0, 1.2, 2.5, 4.0, 5.5] {
        let params = MotorParams { ripple_phase_rad: phase, ..MotorParams::hexamotor() };
        for rate in [0.1, -0.1] {
            let (t, u, w, truth) = ramp(params, rate, 8.0);
            let b = find_breakaway(&t, &u, &w, &BreakawayOptions::default()).unwrap();
            assert_eq!(b.direction, rate.signum());
            assert!(
                (b.u.abs() - truth).abs() <= 0.05,
                "phase {phase}, {rate} V/s: found {} V, the motor breaks away at {truth} V",
                b.u
            );
        }
    }
}
