//! Every code that appears on the wire, in one place (`docs/protocol.md`, section 4).

/// The protocol version this crate speaks, sent in byte 0 of every header.
pub const PROTOCOL_VERSION: u8 = 1;

/// Host → device: version query, answered by `DeviceHello`.
pub const HELLO: u8 = 0x01;
/// Host → device: open a session with a nonce.
pub const ARM: u8 = 0x02;
/// Host → device: end the session, output 0 V, bridge disabled.
pub const DISARM: u8 = 0x03;
/// Host → device: halt the experiment, output 0 V, stay armed.
pub const STOP: u8 = 0x04;
/// Host → device: feed the watchdog of the session.
pub const HEARTBEAT: u8 = 0x05;
/// Host → device: select the loop and its signal.
pub const SET_MODE: u8 = 0x06;
/// Host → device: gains, feed-forward, filters and limits.
pub const SET_PARAMS: u8 = 0x07;
/// Host → device: loop rate and sample streaming.
pub const SET_RATE: u8 = 0x08;
/// Host → device: set the raw encoder count to 0 (disarmed only).
pub const ZERO_ENCODER: u8 = 0x09;
/// Host → device: ask for a `Status` now.
pub const GET_STATUS: u8 = 0x0A;

/// Device → host: identity, version and limits.
pub const DEVICE_HELLO: u8 = 0x81;
/// Device → host: a batch of samples.
pub const SAMPLES: u8 = 0x82;
/// Device → host: armed state and counters.
pub const STATUS: u8 = 0x83;
/// Device → host: a command was applied.
pub const ACK: u8 = 0x84;
/// Device → host: a command was refused.
pub const NACK: u8 = 0x85;

/// The loop rates a device may announce, bit `i` of `DeviceHello.rates` standing for
/// `RATES_HZ[i]`.
pub const RATES_HZ: [u16; 6] = [50, 100, 200, 250, 500, 1000];

/// `Nack.field` of a refused `Arm` or `Heartbeat`: the nonce, their only field.
pub const NONCE_FIELD: u8 = 0;

/// Value of `Nack.field` when no single field is to blame.
pub const NO_FIELD: u8 = 0xFF;

/// Indices of `SetMode`'s fields as quoted in `Nack.field` (section 5.4: the index in the body
/// layout, 0 for the first field). The firmware's copy is `SetModeField` in `protocol.h`.
pub mod set_mode_field {
    /// The loop kind.
    pub const LOOP: u8 = 0;
    /// The signal kind.
    pub const SIGNAL: u8 = 1;
    /// The signal's first parameter (`p0`); `p1` … `p3` follow.
    pub const P0: u8 = 2;
    /// `p1`.
    pub const P1: u8 = 3;
    /// `p2`.
    pub const P2: u8 = 4;
    /// `p3`.
    pub const P3: u8 = 5;
}

/// Indices of `SetParams`' fields as quoted in `Nack.field`. The firmware's copy is
/// `SetParamsField` in `protocol.h`.
pub mod set_params_field {
    /// `kp`.
    pub const KP: u8 = 0;
    /// `ki`.
    pub const KI: u8 = 1;
    /// `kd`.
    pub const KD: u8 = 2;
    /// `tf_s`, the derivative filter.
    pub const TF: u8 = 3;
    /// `ff_pos_v`, the friction feed-forward for positive speed.
    pub const FF_POS: u8 = 4;
    /// `ff_neg_v`, the friction feed-forward for negative speed.
    pub const FF_NEG: u8 = 5;
    /// `vel_filter_s`, the velocity estimator's filter.
    pub const VEL_FILTER: u8 = 6;
    /// `v_limit`.
    pub const V_LIMIT: u8 = 7;
    /// `heartbeat_timeout_ms`.
    pub const HEARTBEAT: u8 = 8;
}

/// Indices of `SetRate`'s fields as quoted in `Nack.field`. The firmware's copy is
/// `SetRateField` in `protocol.h`.
pub mod set_rate_field {
    /// `rate_hz`.
    pub const RATE: u8 = 0;
    /// `samples_per_batch`.
    pub const BATCH: u8 = 1;
    /// `stream_divider`.
    pub const DIVIDER: u8 = 2;
}
