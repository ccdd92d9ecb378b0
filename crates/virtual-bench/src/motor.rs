//! The DC motor of the HexaMotor rig: first order with Coulomb friction and stiction that ripple
//! with the shaft angle, driven through an 8-bit PWM H-bridge, read by a quadrature encoder.
//!
//! Conventions: voltage in V, speed ω in rad/s at the output shaft, angle θ in rad at the output
//! shaft (kept in encoder counts). The friction is expressed as the voltage that balances it,
//! and varies once per output revolution (the handout's "non-linearity of the friction"):
//!
//! ```text
//! f(θ) = a·sin(θ + φ)                      (a: ripple amplitude in V, φ: its phase)
//! ω̇ = (K·(v − (v_c + f(θ))·sign(ω)) − ω) / τ      while turning (v_c: Coulomb friction)
//! ω  = 0                                   while at rest and |v| ≤ v_s + f(θ) (v_s: stiction)
//! ```
//!
//! So under a constant voltage the speed oscillates at the rotation frequency, and the breakaway
//! voltage depends on the angle the rotor rests at, within v_s ± a. Friction stops a
//! decelerating motor at ω = 0 (it never reverses it). Between two calls of
//! [`DcMotor::advance`] the bridge voltage is constant. Without ripple (a = 0) the model is
//! integrated exactly, the stop at the exact instant the exponential reaches zero (and from
//! there on from rest, so a voltage that has already reversed turns the shaft back at once); with ripple
//! it is integrated in sub-steps of at most [`RIPPLE_SUBSTEP_S`], each exact for the friction
//! at its midpoint angle (a shaft at full speed turns 3 mrad in one, and the friction changes
//! by 10⁻⁴ V). Without ripple these are the equations of the firmware's host-test rig
//! (`firmware/test/rig.h`) and of the simavr harness (`firmware/sim/fil.c`).

use core::f64::consts::TAU as TWO_PI;

/// Longest sub-step over which [`DcMotor::advance`] holds the friction's ripple constant, s.
pub const RIPPLE_SUBSTEP_S: f64 = 100e-6;

/// The physical parameters of the motor and its drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorParams {
    /// Steady-state gain, rad/s per V (above the friction).
    pub k_rad_s_per_v: f64,
    /// Mechanical time constant, s.
    pub tau_s: f64,
    /// Coulomb friction expressed as the voltage it takes to overcome it, V.
    pub coulomb_v: f64,
    /// Breakaway voltage from rest (stiction), V.
    pub stiction_v: f64,
    /// Amplitude of the friction's ripple with the shaft angle, once per output revolution, V
    /// (added to both the Coulomb friction and the stiction); 0 for none. Must stay below the
    /// Coulomb friction.
    pub ripple_v: f64,
    /// Phase of the ripple at the angle the motor starts at, rad.
    pub ripple_phase_rad: f64,
    /// Motor supply, V: full PWM duty applies this voltage.
    pub supply_v: f64,
    /// PWM resolution: the duty is one of `0..=pwm_levels` steps (255 for 8-bit PWM); 0 means an
    /// ideal (unquantised) drive.
    pub pwm_levels: u32,
    /// Quadrature encoder counts per output revolution.
    pub counts_per_rev: f64,
}

impl MotorParams {
    /// The HexaMotor bench: Pololu 25D 12 V gearmotor (20.4:1, 48 CPR, 979.62 counts per output
    /// revolution) on the MKR Motor Carrier, K ≈ 2.42 rad/s/V, τ ≈ 0.0705 s, Coulomb friction
    /// ≈ 0.28 V, stiction ≈ 0.32 V, both rippling by ±0.04 V once per revolution, 8-bit PWM
    /// on 12 V (the numbers of [`crate::hexamotor`]).
    pub const fn hexamotor() -> Self {
        use crate::hexamotor as h;
        Self {
            k_rad_s_per_v: h::K_RAD_S_PER_V,
            tau_s: h::TAU_S,
            coulomb_v: h::COULOMB_V,
            stiction_v: h::STICTION_V,
            ripple_v: h::FRICTION_RIPPLE_V,
            ripple_phase_rad: h::FRICTION_RIPPLE_PHASE_RAD,
            supply_v: h::SUPPLY_V,
            pwm_levels: h::PWM_LEVELS,
            counts_per_rev: h::COUNTS_PER_REV,
        }
    }
}

/// The motor's state.
#[derive(Debug, Clone, PartialEq)]
pub struct DcMotor {
    params: MotorParams,
    w_rad_s: f64,
    angle_counts: f64,
    bridge_v: f64,
    locked: bool,
}

impl DcMotor {
    /// A motor at rest, at angle 0, with the bridge off.
    pub fn new(params: MotorParams) -> Self {
        Self { params, w_rad_s: 0.0, angle_counts: 0.0, bridge_v: 0.0, locked: false }
    }

    /// The parameters.
    pub const fn params(&self) -> &MotorParams {
        &self.params
    }

    /// Speed of the output shaft, rad/s.
    pub const fn speed_rad_s(&self) -> f64 {
        self.w_rad_s
    }

    /// The voltage the bridge applies now (after PWM quantisation), V.
    pub const fn bridge_v(&self) -> f64 {
        self.bridge_v
    }

    /// The encoder's count: whole counts of the shaft angle, wrapping as an `i32` like the
    /// hardware counter.
    pub fn encoder_count(&self) -> i32 {
        let whole = self.angle_counts.floor();
        // The angle stays far inside i64 for any lab (2⁶³ counts is 10¹⁰ years at full speed);
        // the wrap to i32 is the encoder counter's.
        (whole as i64) as i32
    }

    /// Holds the rotor still (a hand on the wheel), or releases it.
    pub fn set_locked(&mut self, locked: bool) {
        self.locked = locked;
        if locked {
            self.w_rad_s = 0.0;
        }
    }

    /// Sets the bridge: `v_command` volts (its sign is the direction) when `enabled`, else off.
    /// The voltage is quantised to the PWM resolution and limited to the supply.
    pub fn drive(&mut self, v_command: f64, enabled: bool) {
        let p = &self.params;
        self.bridge_v = if !enabled || !v_command.is_finite() || p.supply_v <= 0.0 {
            0.0
        } else {
            let duty = (v_command.abs() / p.supply_v).min(1.0);
            let duty = if p.pwm_levels == 0 {
                duty
            } else {
                let levels = f64::from(p.pwm_levels);
                (duty * levels).round() / levels
            };
            duty * p.supply_v * v_command.signum()
        };
    }

    /// The shaft angle, rad from where the motor started (not wrapped).
    pub fn angle_rad(&self) -> f64 {
        self.angle_counts * TWO_PI / self.params.counts_per_rev
    }

    /// The friction's ripple at angle `angle_rad`, V (`a·sin(θ + φ)`).
    pub fn ripple_at(&self, angle_rad: f64) -> f64 {
        let p = &self.params;
        if p.ripple_v == 0.0 { 0.0 } else { p.ripple_v * (angle_rad + p.ripple_phase_rad).sin() }
    }

    /// The voltage that starts the rotor from rest at its current angle, in either direction:
    /// the stiction plus the ripple there, V.
    pub fn breakaway_v(&self) -> f64 {
        self.params.stiction_v + self.ripple_at(self.angle_rad())
    }

    /// Integrates the motor over `dt_s` seconds at the current bridge voltage.
    pub fn advance(&mut self, dt_s: f64) {
        if !(dt_s > 0.0) || self.locked {
            return;
        }
        let p = self.params;
        if p.ripple_v == 0.0 {
            self.segment(dt_s, p.coulomb_v, p.stiction_v);
            return;
        }
        // (The small offset keeps 500 µs from becoming six sub-steps by rounding.)
        let n = (dt_s / RIPPLE_SUBSTEP_S - 1e-9).ceil().clamp(1.0, 1e9);
        let h = dt_s / n;
        let rad_per_count = TWO_PI / p.counts_per_rev;
        for _ in 0..n as u64 {
            // The friction at the angle the shaft will pass at mid-step.
            let mid = (self.angle_counts * rad_per_count) + 0.5 * self.w_rad_s * h;
            let f = self.ripple_at(mid);
            self.segment(h, p.coulomb_v + f, p.stiction_v + f);
        }
    }

    /// Integrates exactly over `dt_s` with constant voltage and friction. When friction stops
    /// the shaft within the interval, the rest of it starts from rest: the shaft stays there if
    /// the voltage is below the stiction, else it turns the other way at once (a drive that
    /// reverses faster than the shaft).
    fn segment(&mut self, dt_s: f64, coulomb_v: f64, stiction_v: f64) {
        let left = self.piece(dt_s, coulomb_v, stiction_v);
        if left > 0.0 {
            // From rest, the shaft turns in the direction of the voltage and never stops again
            // within a constant voltage, so one more piece ends the interval.
            self.piece(left, coulomb_v, stiction_v);
        }
    }

    /// One exact piece of [`segment`](Self::segment): returns the time left after friction
    /// stopped the shaft within `dt_s` (0 if it did not).
    fn piece(&mut self, dt_s: f64, coulomb_v: f64, stiction_v: f64) -> f64 {
        let p = self.params;
        let v = self.bridge_v;
        let w = self.w_rad_s;
        if w == 0.0 && v.abs() <= stiction_v {
            return 0.0;
        }
        let dir = if w != 0.0 { w.signum() } else { v.signum() };
        let w_ss = p.k_rad_s_per_v * (v - coulomb_v * dir);
        let tau = p.tau_s;
        let decay = (-dt_s / tau).exp();
        let w_next = w_ss + (w - w_ss) * decay;
        let counts_per_rad = p.counts_per_rev / TWO_PI;
        if w_next * dir < 0.0 {
            // Friction brings the shaft to rest at t0 within this interval, where
            // w_ss + (w − w_ss)·e^(−t0/τ) = 0.
            let ratio = -w_ss / (w - w_ss);
            let t0 = if ratio > 0.0 && ratio < 1.0 { -tau * ratio.ln() } else { 0.0 };
            let t0 = t0.clamp(0.0, dt_s);
            let turned = w_ss * t0 + (w - w_ss) * tau * (1.0 - (-t0 / tau).exp());
            self.angle_counts += turned * counts_per_rad;
            self.w_rad_s = 0.0;
            // Only a turning shaft can be stopped part-way (a shaft starting from rest turns
            // with its voltage, unless the stiction were below the Coulomb friction).
            if w != 0.0 { dt_s - t0 } else { 0.0 }
        } else {
            let turned = w_ss * dt_s + (w - w_ss) * tau * (1.0 - decay);
            self.angle_counts += turned * counts_per_rad;
            self.w_rad_s = w_next;
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::float_cmp)]
    use super::*;

    /// The first-order model with friction, without the ripple and the PWM quantisation: the
    /// analytic solutions hold exactly.
    fn ideal() -> MotorParams {
        MotorParams { pwm_levels: 0, ripple_v: 0.0, ..MotorParams::hexamotor() }
    }

    fn run(m: &mut DcMotor, t_s: f64) {
        for _ in 0..(t_s / 1e-4).round() as usize {
            m.advance(1e-4);
        }
    }

    #[test]
    fn steady_speed_is_k_times_the_voltage_above_friction() {
        let mut m = DcMotor::new(ideal());
        m.drive(7.0, true);
        run(&mut m, 1.0);
        // Analytic: ω_ss = K·(7 − 0.28) = 16.2624 rad/s, reached to e^(−14) after 1 s.
        assert!((m.speed_rad_s() - 2.42 * 6.72).abs() < 1e-4, "{}", m.speed_rad_s());
    }

    #[test]
    fn one_time_constant_reaches_63_percent() {
        let mut m = DcMotor::new(ideal());
        m.drive(7.0, true);
        m.advance(0.0705);
        let w_ss = 2.42 * 6.72;
        assert!((m.speed_rad_s() / w_ss - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn stiction_holds_a_motor_at_rest() {
        let mut m = DcMotor::new(MotorParams::hexamotor());
        m.drive(0.3, true);
        run(&mut m, 0.5);
        assert_eq!(m.speed_rad_s(), 0.0);
        assert_eq!(m.encoder_count(), 0);
        m.drive(-0.4, true);
        run(&mut m, 0.5);
        assert!(m.speed_rad_s() < 0.0 && m.encoder_count() < 0);
    }

    #[test]
    fn friction_stops_without_reversing() {
        let mut m = DcMotor::new(MotorParams::hexamotor());
        m.drive(7.0, true);
        run(&mut m, 0.5);
        let before = m.encoder_count();
        m.drive(0.0, false);
        run(&mut m, 1.0);
        assert_eq!(m.speed_rad_s(), 0.0);
        let after = m.encoder_count();
        // Coasting from 16.26 rad/s against 0.28 V of friction turns the shaft a little further.
        assert!(after > before);
        run(&mut m, 1.0);
        assert_eq!(m.encoder_count(), after);
    }

    #[test]
    fn the_angle_is_the_integral_of_the_speed() {
        let mut m = DcMotor::new(ideal());
        m.drive(12.0, true);
        m.advance(2.0);
        // ∫ω dt = w_ss·(t − τ(1 − e^(−t/τ))) from rest.
        let w_ss = 2.42 * (12.0 - 0.28);
        let rad = w_ss * (2.0 - 0.0705 * (1.0 - (-2.0 / 0.0705f64).exp()));
        let counts = rad * 979.62 / TWO_PI;
        assert_eq!(m.encoder_count(), counts.floor() as i32);
    }

    #[test]
    fn pwm_quantises_to_eight_bits() {
        let mut m = DcMotor::new(MotorParams::hexamotor());
        m.drive(7.0, true);
        // 7/12·255 = 148.75 → 149 steps → 7.0118 V.
        assert!((m.bridge_v() - 149.0 / 255.0 * 12.0).abs() < 1e-12);
        m.drive(-20.0, true);
        assert_eq!(m.bridge_v(), -12.0);
        m.drive(f64::NAN, true);
        assert_eq!(m.bridge_v(), 0.0);
        m.drive(5.0, false);
        assert_eq!(m.bridge_v(), 0.0);
    }

    #[test]
    fn the_breakaway_voltage_depends_on_the_angle() {
        // At rest at angle 0 the rotor starts above v_s + a·sin(φ), and not below, in either
        // direction; across phases (rest angles) that spans v_s ± a.
        let a = crate::hexamotor::FRICTION_RIPPLE_V;
        for i in 0..8 {
            let phase = f64::from(i) * TWO_PI / 8.0;
            let p =
                MotorParams { pwm_levels: 0, ripple_phase_rad: phase, ..MotorParams::hexamotor() };
            let want = 0.32 + a * phase.sin();
            assert!((DcMotor::new(p).breakaway_v() - want).abs() < 1e-12);
            for dir in [1.0, -1.0] {
                let mut m = DcMotor::new(p);
                m.drive(dir * (want - 1e-6), true);
                run(&mut m, 1.0);
                assert_eq!((m.speed_rad_s(), m.encoder_count()), (0.0, 0), "{phase} {dir}");
                m.drive(dir * (want + 1e-3), true);
                run(&mut m, 1.0);
                assert!(m.speed_rad_s() * dir > 0.0, "{phase} {dir}");
            }
        }
    }

    #[test]
    fn the_ripple_is_integrated_finely_enough() {
        // The sub-stepped integration against a ten times finer one (the naive reference), over
        // several revolutions at 3 V: the angle agrees to a hundredth of a count.
        let mut coarse = DcMotor::new(MotorParams { pwm_levels: 0, ..MotorParams::hexamotor() });
        let mut fine = coarse.clone();
        coarse.drive(3.0, true);
        fine.drive(3.0, true);
        for _ in 0..10_000 {
            coarse.advance(500e-6);
            for _ in 0..50 {
                fine.advance(10e-6);
            }
        }
        let counts = |m: &DcMotor| m.angle_rad() * 979.62 / TWO_PI;
        assert!(counts(&coarse) > 5000.0);
        assert!(
            (counts(&coarse) - counts(&fine)).abs() < 0.01,
            "{} {}",
            counts(&coarse),
            counts(&fine)
        );
        assert!((coarse.speed_rad_s() - fine.speed_rad_s()).abs() < 1e-4);
    }

    #[test]
    fn a_reversed_voltage_turns_the_shaft_back_within_the_same_interval() {
        // Turning forward at about 0.9 rad/s, then −6 V: drive and friction stop it after 4 ms,
        // and for the rest of one 10 ms interval it turns backwards from rest. The same
        // interval in 1 µs pieces (the naive reference) gives the same speed.
        let mut m = DcMotor::new(ideal());
        m.drive(1.0, true);
        run(&mut m, 0.05);
        assert!(m.speed_rad_s() > 0.5);
        let mut fine = m.clone();
        m.drive(-6.0, true);
        fine.drive(-6.0, true);
        m.advance(0.01);
        for _ in 0..10_000 {
            fine.advance(1e-6);
        }
        assert!(m.speed_rad_s() < -0.5, "{}", m.speed_rad_s());
        assert!(
            (m.speed_rad_s() - fine.speed_rad_s()).abs() < 1e-3,
            "{} {}",
            m.speed_rad_s(),
            fine.speed_rad_s()
        );
        assert!((m.angle_rad() - fine.angle_rad()).abs() < 1e-6);
    }

    #[test]
    fn a_locked_rotor_does_not_turn() {
        let mut m = DcMotor::new(MotorParams::hexamotor());
        m.set_locked(true);
        m.drive(12.0, true);
        run(&mut m, 0.5);
        assert_eq!(m.encoder_count(), 0);
    }
}
