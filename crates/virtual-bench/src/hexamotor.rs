//! The HexaMotor rig's numbers, defined once for the Rust side: the virtual motor, the virtual
//! device's limits, and every test that needs them read them from here. The firmware's own
//! copy is `firmware/loopbook/config.h`; `tests/bench.rs` checks that the two agree.
//!
//! Sources: the HexaMotor velocity-control handout (K, τ, friction, 200 Hz loop; the friction's
//! ripple with the angle, by its effect only) and the Pololu 25D gearmotor (20.4:1 gearbox,
//! 48 CPR encoder: 979.62 counts per output revolution).

/// Encoder counts per output-shaft revolution (48 CPR × 20.4).
pub const COUNTS_PER_REV: f64 = 979.62;
/// Motor supply, V.
pub const SUPPLY_V: f64 = 12.0;
/// Hard limit of |applied voltage|, V.
pub const V_MAX: f64 = 12.0;
/// PWM resolution: duty steps of 1/255 (8-bit PWM).
pub const PWM_LEVELS: u32 = 255;
/// Static gain of the first-order velocity model, rad/s per V.
pub const K_RAD_S_PER_V: f64 = 2.42;
/// Time constant of the first-order velocity model, s.
pub const TAU_S: f64 = 0.0705;
/// Coulomb friction, as the voltage that balances it, V.
pub const COULOMB_V: f64 = 0.28;
/// Stiction (breakaway), as the voltage that overcomes it, V.
pub const STICTION_V: f64 = 0.32;
/// Amplitude of the friction's ripple with the shaft angle, once per output revolution, as a
/// voltage, V: the friction (Coulomb and stiction alike) is `COULOMB_V` (`STICTION_V`) plus
/// `FRICTION_RIPPLE_V·sin(θ + FRICTION_RIPPLE_PHASE_RAD)`. The handout reports what this does
/// (under a constant voltage the speed oscillates at the rotation frequency, and the rotor
/// starts most easily at one angle) but not its size; a few hundredths of a volt is this
/// model's choice, below the spread of the handout's two friction numbers.
pub const FRICTION_RIPPLE_V: f64 = 0.04;
/// Phase of that ripple at the angle the rotor boots at, rad (the model's choice).
pub const FRICTION_RIPPLE_PHASE_RAD: f64 = 0.6;
/// Largest accepted proportional gain (V per rad/s, or V per rad).
pub const KP_MAX: f64 = 50.0;
/// Largest accepted integral gain (V per rad).
pub const KI_MAX: f64 = 500.0;
/// Largest accepted derivative gain (V s per rad).
pub const KD_MAX: f64 = 5.0;
/// Largest |reference| of the velocity loop, rad/s (the no-load speed is about 29 rad/s).
pub const VEL_REF_MAX_RAD_S: f64 = 40.0;
/// Largest |reference| of the position loop, rad (about 16 turns).
pub const POS_REF_MAX_RAD: f64 = 100.0;
/// |V| above this with no encoder motion for a second disarms (stall protection).
pub const STALL_V: f64 = 3.0;
/// The loop rate the bench runs at by default, Hz.
pub const RATE_HZ: u16 = 200;
