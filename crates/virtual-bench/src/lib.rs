#![cfg_attr(
    test,
    allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)
)]
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(x > 0.0)` is the NaN-safe range check: NaN must fail it"
)]
//! The lab bench without hardware: the **device** side of `docs/protocol.md` running over a
//! model of the HexaMotor rig, so that the bench page (and any test) can be used with no
//! Arduino on the desk.
//!
//! [`VirtualBench`] is a byte link: [`write`](VirtualBench::write) takes host → device bytes
//! (COBS frames of `loopbook_protocol::Command`), [`read`](VirtualBench::read) returns the device
//! → host bytes (frames of `Event`), exactly as a serial port would carry them. Behind it:
//!
//! - [`VirtualDevice`] follows the firmware's portable core: boots disarmed and sends its
//!   `DeviceHello`; arms with a session nonce; answers every command with `Ack` or `Nack` after
//!   the range checks of section 6; runs the open-loop, velocity P/PI and position P/PD loops
//!   with `sim_core::control::Pid` (the controller of `docs/pid.md`) and the generators of
//!   section 5.2; estimates velocity as section 7; streams `Samples` batches and a `Status`
//!   every 250 ms; disarms on the heartbeat watchdog and on a stall.
//! - [`DcMotor`] is the rig: K ≈ 2.42 rad/s/V, τ ≈ 0.0705 s, Coulomb friction ≈ 0.28 V,
//!   stiction ≈ 0.32 V, both rippling by ±0.04 V once per output revolution (so the speed
//!   oscillates at the rotation frequency and the breakaway voltage depends on the angle), 12 V
//!   supply through 8-bit PWM, 979.62 encoder counts per revolution; the numbers are in
//!   [`hexamotor`].
//!
//! There is no clock inside: time moves only when the caller says so, with
//! [`advance_to`](VirtualBench::advance_to) or [`step`](VirtualBench::step). The loop ticks at
//! `k·Ts` after boot (200 Hz by default); the motor is integrated exactly between events, and
//! the watchdog fires at the exact microsecond its timeout ends. The same calls give the same
//! bytes, every time.
//!
//! ```
//! use loopbook_protocol::{Command, Decoder, Event, encode_vec};
//! use loopbook_virtual_bench::VirtualBench;
//!
//! let mut bench = VirtualBench::hexamotor();
//! let mut host = Decoder::<Event>::new();
//! bench.advance_to(10_000);
//! let hello = host.push(&bench.read()).find_map(|f| match f.ok()?.message {
//!     Event::Hello(h) => Some(h),
//!     _ => None,
//! });
//! assert_eq!(hello.unwrap().counts_per_rev, 979.62);
//! bench.write(&encode_vec(&Command::Arm { nonce: 7 }, 0).unwrap());
//! assert!(bench.device().armed());
//! ```
//!
//! A `SetParams` while a loop runs retunes the controller in place, keeping its integral, as
//! the firmware does (live tuning of the PI experiment).

mod device;
pub mod hexamotor;
mod motor;
pub mod signal;

pub use device::{DeviceConfig, FIRMWARE, STALL_WINDOW_US, VirtualDevice};
pub use motor::{DcMotor, MotorParams, RIPPLE_SUBSTEP_S};

/// Longest interval over which the motor is integrated in one call, µs. Between loop ticks the
/// voltage is constant; the motor divides each interval further for the friction's ripple
/// ([`RIPPLE_SUBSTEP_S`]).
const MOTOR_STEP_US: u64 = 500;

/// The simulated rig: a device and its motor behind one byte link.
#[derive(Debug, Clone)]
pub struct VirtualBench {
    device: VirtualDevice,
    motor: DcMotor,
    now_us: u64,
    next_tick_us: u64,
}

impl VirtualBench {
    /// Boots a rig with the given device limits and motor; the `DeviceHello` is waiting to be
    /// read.
    pub fn new(device: DeviceConfig, motor: MotorParams) -> Self {
        Self {
            device: VirtualDevice::boot(device),
            motor: DcMotor::new(motor),
            now_us: 0,
            next_tick_us: 0,
        }
    }

    /// The HexaMotor rig ([`DeviceConfig::hexamotor`], [`MotorParams::hexamotor`]).
    pub fn hexamotor() -> Self {
        Self::new(DeviceConfig::hexamotor(), MotorParams::hexamotor())
    }

    /// Time since boot, µs.
    pub const fn now_us(&self) -> u64 {
        self.now_us
    }

    /// The device.
    pub const fn device(&self) -> &VirtualDevice {
        &self.device
    }

    /// The motor.
    pub const fn motor(&self) -> &DcMotor {
        &self.motor
    }

    /// Holds the rotor still (to exercise the stall protection), or releases it.
    pub fn set_rotor_locked(&mut self, locked: bool) {
        self.motor.set_locked(locked);
    }

    /// Host → device bytes, received now. Commands take effect at once (a `Disarm` cuts the
    /// bridge before this returns).
    pub fn write(&mut self, bytes: &[u8]) {
        self.device.receive(bytes, self.now_us, self.motor.encoder_count());
        self.motor.drive(f64::from(self.device.v_applied()), self.device.armed());
    }

    /// Device → host bytes sent since the last call.
    pub fn read(&mut self) -> Vec<u8> {
        self.device.take_output()
    }

    /// Bytes waiting in [`read`](Self::read).
    pub fn pending(&self) -> usize {
        self.device.output_len()
    }

    /// Runs the rig for `dt_s` seconds (rounded to the µs; negative or NaN does nothing).
    pub fn step(&mut self, dt_s: f64) {
        if dt_s > 0.0 && dt_s.is_finite() {
            let dt_us = (dt_s * 1e6).round().min(1e15) as u64;
            self.advance_to(self.now_us.saturating_add(dt_us));
        }
    }

    /// Runs the rig until `t_us` µs after boot (nothing if that is not later than now). Every
    /// loop tick and watchdog expiry up to and including `t_us` happens, in time order. The
    /// work is proportional to the simulated time: a caller following a wall clock should cap
    /// the step it takes after a long pause.
    pub fn advance_to(&mut self, t_us: u64) {
        while self.now_us < t_us {
            let deadline = self.device.watchdog_deadline_us().unwrap_or(u64::MAX);
            let next = self.next_tick_us.min(deadline);
            if next > t_us {
                self.integrate_to(t_us);
                break;
            }
            self.integrate_to(next);
            self.run_due_events();
        }
        // Events due exactly now (when `t_us` was not later than the time already reached).
        self.run_due_events();
    }

    /// The watchdog expiry and the loop tick due at the current time, in that order.
    fn run_due_events(&mut self) {
        let count = self.motor.encoder_count();
        if self.device.check_watchdog(self.now_us, count) {
            self.motor.drive(0.0, false);
        }
        if self.now_us >= self.next_tick_us {
            let (v, enabled) = self.device.tick(self.now_us, count);
            self.motor.drive(f64::from(v), enabled);
            self.next_tick_us = self.now_us.saturating_add(self.device.ts_us().max(1));
        }
    }

    fn integrate_to(&mut self, t_us: u64) {
        while self.now_us < t_us {
            let dt = (t_us - self.now_us).min(MOTOR_STEP_US);
            self.motor.advance(dt as f64 * 1e-6);
            self.now_us += dt;
        }
    }
}
