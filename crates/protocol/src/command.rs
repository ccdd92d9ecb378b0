//! Host → device messages (`docs/protocol.md`, sections 5.1–5.3).

use crate::EncodeError;
use crate::codes;
use crate::event::{FirmwareVersion, NackReason};
use crate::message::{BodyError, Message, sealed};
use crate::wire::{Reader, Writer};

/// A message from the host (the page) to the device (the Arduino).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Version query; the device answers with `Event::Hello`.
    Hello,
    /// Open a session. `nonce` must not be 0.
    Arm {
        /// Host-chosen random session nonce.
        nonce: u32,
    },
    /// End the session: 0 V, bridge disabled, mode reset.
    Disarm,
    /// Halt the experiment: 0 V, mode reset, still armed.
    Stop,
    /// Feed the watchdog of the session `nonce`.
    Heartbeat {
        /// The nonce given to `Arm`.
        nonce: u32,
    },
    /// Select the loop and its reference signal.
    SetMode(Mode),
    /// Gains, feed-forward, filters, limits and watchdog timeout.
    SetParams(Params),
    /// Loop rate and sample streaming.
    SetRate(RateConfig),
    /// Set the raw encoder count to 0 (accepted only while disarmed).
    ZeroEncoder,
    /// Ask for a `Status` now.
    GetStatus,
}

/// Which quantity the signal drives (`SetMode.loop`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LoopKind {
    /// The signal is the applied voltage, in V.
    OpenLoop,
    /// P/PI velocity loop; the signal is the velocity reference, in rad/s.
    Velocity,
    /// P/PD position loop; the signal is the position reference, in rad.
    Position,
}

impl LoopKind {
    /// The wire code.
    pub const fn code(self) -> u8 {
        match self {
            Self::OpenLoop => 0,
            Self::Velocity => 1,
            Self::Position => 2,
        }
    }

    /// The kind for a wire code, `None` if undefined.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::OpenLoop),
            1 => Some(Self::Velocity),
            2 => Some(Self::Position),
            _ => None,
        }
    }
}

/// The shape of a signal without its parameters (as reported in `Status`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SignalKind {
    /// A constant level.
    Constant,
    /// A step.
    Step,
    /// A sine.
    Sine,
    /// A pulse train.
    Square,
    /// A linear chirp.
    Chirp,
    /// A ramp from a level to another at a constant rate (since firmware 0.2.0).
    Ramp,
}

impl SignalKind {
    /// Every kind, in the order of their codes.
    pub const ALL: [Self; 6] =
        [Self::Constant, Self::Step, Self::Sine, Self::Square, Self::Chirp, Self::Ramp];

    /// The wire code.
    pub const fn code(self) -> u8 {
        match self {
            Self::Constant => 0,
            Self::Step => 1,
            Self::Sine => 2,
            Self::Square => 3,
            Self::Chirp => 4,
            Self::Ramp => 5,
        }
    }

    /// The kind for a wire code, `None` if undefined.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::Constant),
            1 => Some(Self::Step),
            2 => Some(Self::Sine),
            3 => Some(Self::Square),
            4 => Some(Self::Chirp),
            5 => Some(Self::Ramp),
            _ => None,
        }
    }

    /// The first Loopbook firmware that generates this signal (`docs/protocol.md` section 4.1).
    /// An older firmware still speaks protocol 1 but answers a `SetMode` with this signal with
    /// `Nack(BadEnum)` on the signal field: compare with [`DeviceHello::firmware`] (see
    /// [`DeviceHello::supports_signal`]) to ask the student to update the firmware instead.
    ///
    /// [`DeviceHello::firmware`]: crate::DeviceHello::firmware
    /// [`DeviceHello::supports_signal`]: crate::DeviceHello::supports_signal
    pub const fn since_firmware(self) -> FirmwareVersion {
        match self {
            Self::Constant | Self::Step | Self::Sine | Self::Square | Self::Chirp => {
                FirmwareVersion::new(0, 1, 0)
            }
            Self::Ramp => FirmwareVersion::new(0, 2, 0),
        }
    }
}

/// A reference signal `r(t)`, `t` in s since the mode was accepted. Levels and amplitudes are
/// in the unit of the loop (V, rad/s or rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Signal {
    /// `r = level`.
    Constant {
        /// The level.
        level: f32,
    },
    /// `r = initial` for `t < t_step_s`, else `final_value`.
    Step {
        /// Level before the step.
        initial: f32,
        /// Level from the step on.
        final_value: f32,
        /// Time of the step, s.
        t_step_s: f32,
    },
    /// `r = offset + amplitude·sin(w_rad_s·t)`.
    Sine {
        /// Amplitude.
        amplitude: f32,
        /// Angular frequency, rad/s.
        w_rad_s: f32,
        /// Offset.
        offset: f32,
    },
    /// `r = amplitude` while `t ≥ delay_s` and `(t − delay_s) mod period_s < width_s`, else 0.
    Square {
        /// Level during the pulse.
        amplitude: f32,
        /// Period, s.
        period_s: f32,
        /// Pulse width, s.
        width_s: f32,
        /// Time of the first pulse, s.
        delay_s: f32,
    },
    /// `r = amplitude·sin(2π(f0·t + (f1 − f0)·t²/(2·duration)))` for `t < duration_s`, else 0.
    Chirp {
        /// Amplitude.
        amplitude: f32,
        /// Start frequency, Hz.
        f0_hz: f32,
        /// End frequency, Hz.
        f1_hz: f32,
        /// Duration of the sweep, s.
        duration_s: f32,
    },
    /// `r = start` for `t < t_start_s`, then `start + rate_per_s·(t − t_start_s)` until it
    /// reaches `end`, then `end`: `r(t) = start + rate_per_s·clamp(t − t_start_s, 0,
    /// (end − start)/rate_per_s)`. `rate_per_s` is in the loop's unit per second and may be
    /// negative; `end` must lie in its direction from `start`.
    Ramp {
        /// Level before and at the start of the ramp.
        start: f32,
        /// Slope, unit of the loop per s (≠ 0; negative ramps down).
        rate_per_s: f32,
        /// Time the ramp starts, s (the signal holds `start` before).
        t_start_s: f32,
        /// Level where the ramp stops and holds.
        end: f32,
    },
}

impl Signal {
    /// The shape of this signal.
    pub const fn kind(&self) -> SignalKind {
        match self {
            Self::Constant { .. } => SignalKind::Constant,
            Self::Step { .. } => SignalKind::Step,
            Self::Sine { .. } => SignalKind::Sine,
            Self::Square { .. } => SignalKind::Square,
            Self::Chirp { .. } => SignalKind::Chirp,
            Self::Ramp { .. } => SignalKind::Ramp,
        }
    }

    /// The four wire parameters `p0..p3`, unused ones 0.
    pub const fn params(&self) -> [f32; 4] {
        match *self {
            Self::Constant { level } => [level, 0.0, 0.0, 0.0],
            Self::Step { initial, final_value, t_step_s } => [initial, final_value, t_step_s, 0.0],
            Self::Sine { amplitude, w_rad_s, offset } => [amplitude, w_rad_s, offset, 0.0],
            Self::Square { amplitude, period_s, width_s, delay_s } => {
                [amplitude, period_s, width_s, delay_s]
            }
            Self::Chirp { amplitude, f0_hz, f1_hz, duration_s } => {
                [amplitude, f0_hz, f1_hz, duration_s]
            }
            Self::Ramp { start, rate_per_s, t_start_s, end } => [start, rate_per_s, t_start_s, end],
        }
    }

    /// Builds a signal from its kind and wire parameters (unused ones are ignored).
    pub const fn from_params(kind: SignalKind, p: [f32; 4]) -> Self {
        let [p0, p1, p2, p3] = p;
        match kind {
            SignalKind::Constant => Self::Constant { level: p0 },
            SignalKind::Step => Self::Step { initial: p0, final_value: p1, t_step_s: p2 },
            SignalKind::Sine => Self::Sine { amplitude: p0, w_rad_s: p1, offset: p2 },
            SignalKind::Square => {
                Self::Square { amplitude: p0, period_s: p1, width_s: p2, delay_s: p3 }
            }
            SignalKind::Chirp => {
                Self::Chirp { amplitude: p0, f0_hz: p1, f1_hz: p2, duration_s: p3 }
            }
            SignalKind::Ramp => Self::Ramp { start: p0, rate_per_s: p1, t_start_s: p2, end: p3 },
        }
    }

    /// How many of `p0..p3` this signal uses.
    pub const fn param_count(&self) -> usize {
        match self {
            Self::Constant { .. } => 1,
            Self::Step { .. } | Self::Sine { .. } => 3,
            Self::Square { .. } | Self::Chirp { .. } | Self::Ramp { .. } => 4,
        }
    }

    /// The largest `|r(t)|` over all `t` (section 6 of the spec).
    pub fn peak(&self) -> f32 {
        match *self {
            Self::Constant { level } => level.abs(),
            Self::Step { initial, final_value, .. } => initial.abs().max(final_value.abs()),
            Self::Sine { amplitude, offset, .. } => offset.abs() + amplitude.abs(),
            Self::Square { amplitude, .. } | Self::Chirp { amplitude, .. } => amplitude.abs(),
            Self::Ramp { start, end, .. } => start.abs().max(end.abs()),
        }
    }

    /// The device's checks of section 6, steps 1–3, for this signal in a loop whose reference
    /// bound is `bound` (`v_limit` open-loop, `vel_ref_max_rad_s` or `pos_ref_max_rad`) at loop
    /// rate `rate_hz`: the used parameters are finite, in the ranges of section 5.2, the peak of
    /// `r(t)` is within `bound`, sines and chirps are below the Nyquist frequency and a ramp
    /// moves at most `bound` per tick. The firmware and the virtual device refuse with exactly
    /// this; a page can check before it sends.
    ///
    /// # Errors
    /// The `Nack` the device answers: its reason and the `SetMode` field to blame (`p0` is
    /// field [`codes::set_mode_field::P0`]).
    ///
    /// ```
    /// use loopbook_protocol::{NackReason, Signal, codes::set_mode_field};
    /// let ramp = Signal::Ramp { start: 0.0, rate_per_s: 0.05, t_start_s: 1.0, end: 1.0 };
    /// assert_eq!(ramp.check(12.0, 200), Ok(()));
    /// let flat = Signal::Ramp { start: 0.0, rate_per_s: 0.0, t_start_s: 1.0, end: 1.0 };
    /// assert_eq!(flat.check(12.0, 200), Err((NackReason::OutOfRange, set_mode_field::P1)));
    /// ```
    #[allow(
        clippy::neg_cmp_op_on_partial_ord,
        reason = "`!(x <= bound)` is the NaN-safe range check: a NaN must fail it"
    )]
    pub fn check(&self, bound: f32, rate_hz: u16) -> Result<(), (NackReason, u8)> {
        let p = self.params();
        let field = |i: u8| codes::set_mode_field::P0.saturating_add(i);
        // Step 1: every parameter that is used is finite.
        for (i, v) in (0_u8..).zip(p.iter()).take(self.param_count()) {
            if !v.is_finite() {
                return Err((NackReason::NotFinite, field(i)));
            }
        }
        let out = |i: u8| Err((NackReason::OutOfRange, field(i)));
        // Step 2: the ranges of section 5.2.
        match *self {
            Self::Constant { .. } => {}
            Self::Step { t_step_s, .. } => {
                if t_step_s < 0.0 {
                    return out(2);
                }
            }
            Self::Sine { w_rad_s, .. } => {
                if w_rad_s < 0.0 {
                    return out(1);
                }
            }
            Self::Square { period_s, width_s, delay_s, .. } => {
                if period_s <= 0.0 {
                    return out(1);
                }
                if width_s < 0.0 || width_s > period_s {
                    return out(2);
                }
                if delay_s < 0.0 {
                    return out(3);
                }
            }
            Self::Chirp { f0_hz, f1_hz, duration_s, .. } => {
                if f0_hz < 0.0 {
                    return out(1);
                }
                if f1_hz < 0.0 {
                    return out(2);
                }
                if duration_s <= 0.0 {
                    return out(3);
                }
            }
            Self::Ramp { start, rate_per_s, t_start_s, end } => {
                if rate_per_s == 0.0 {
                    return out(1);
                }
                if t_start_s < 0.0 {
                    return out(2);
                }
                // `end` lies in the ramp's direction (compared, not subtracted: no overflow).
                if (rate_per_s > 0.0 && end < start) || (rate_per_s < 0.0 && end > start) {
                    return out(3);
                }
            }
        }
        // Step 3: the peak against the loop's bound (blaming the parameter that makes it too
        // large), then the signal's speed against the loop rate.
        if !(self.peak() <= bound) {
            let blame = match *self {
                Self::Step { initial, final_value, .. } if final_value.abs() > initial.abs() => 1,
                Self::Sine { offset, .. } if offset.abs() > bound => 2,
                Self::Ramp { start, end, .. } if end.abs() > start.abs() => 3,
                _ => 0,
            };
            return out(blame);
        }
        let rate = f64::from(rate_hz);
        match *self {
            Self::Sine { w_rad_s, .. } if !(f64::from(w_rad_s) < core::f64::consts::PI * rate) => {
                out(1)
            }
            Self::Chirp { f0_hz, .. } if !(f64::from(f0_hz) < 0.5 * rate) => out(1),
            Self::Chirp { f1_hz, .. } if !(f64::from(f1_hz) < 0.5 * rate) => out(2),
            // Faster than the whole bound in one tick is a step, not a ramp (in f32, as the
            // firmware computes it).
            Self::Ramp { rate_per_s, .. } if !(rate_per_s.abs() <= bound * f32::from(rate_hz)) => {
                out(1)
            }
            _ => Ok(()),
        }
    }
}

/// `SetMode`: a loop and its reference signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// What the signal drives.
    pub loop_kind: LoopKind,
    /// The reference.
    pub signal: Signal,
}

/// `SetParams`: everything the controller and the safety layer are tuned with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Proportional gain.
    pub kp: f32,
    /// Integral gain.
    pub ki: f32,
    /// Derivative gain.
    pub kd: f32,
    /// Derivative filter time constant, s.
    pub tf_s: f32,
    /// Coulomb friction feed-forward added when the controller output is positive, V.
    pub ff_pos_v: f32,
    /// Coulomb friction feed-forward subtracted when the controller output is negative, V
    /// (a magnitude, ≥ 0).
    pub ff_neg_v: f32,
    /// Velocity estimate filter time constant, s.
    pub vel_filter_s: f32,
    /// Symmetric output limit, V.
    pub v_limit: f32,
    /// Heartbeat watchdog timeout, ms.
    pub heartbeat_timeout_ms: u16,
}

impl Params {
    /// The device's boot values for a rig whose hard voltage limit is `v_max`.
    pub const fn boot_defaults(v_max: f32) -> Self {
        Self {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            tf_s: 0.0,
            ff_pos_v: 0.0,
            ff_neg_v: 0.0,
            vel_filter_s: 0.05,
            v_limit: v_max,
            heartbeat_timeout_ms: 500,
        }
    }
}

/// `SetRate`: loop rate and how samples are streamed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RateConfig {
    /// Loop rate, Hz.
    pub rate_hz: u16,
    /// Samples per `Samples` frame.
    pub samples_per_batch: u8,
    /// 0: no streaming; k ≥ 1: stream every k-th tick.
    pub stream_divider: u8,
}

impl RateConfig {
    /// The recommended setting of section 9 of the spec: a batch every 10 ms at most.
    pub fn recommended(rate_hz: u16, stream_divider: u8) -> Self {
        let stream_hz = rate_hz.checked_div(u16::from(stream_divider)).unwrap_or(0);
        let n = (stream_hz / 100).clamp(1, 10);
        Self { rate_hz, samples_per_batch: u8::try_from(n).unwrap_or(10), stream_divider }
    }

    /// Whether this stream fits in 75 % of a UART link at `baud` (always true for native USB,
    /// `baud == 0`, or with streaming off). This is the device's `LinkBudget` rule.
    pub fn fits_link(&self, baud: u32) -> bool {
        if baud == 0 || self.stream_divider == 0 || self.samples_per_batch == 0 {
            return true;
        }
        let n = u64::from(self.samples_per_batch);
        let need = 40 * u64::from(self.rate_hz) * (12 + 20 * n);
        let have = 3 * u64::from(baud) * n * u64::from(self.stream_divider);
        need <= have
    }
}

impl Command {
    /// Index (as in `Nack.field`) of the first used `f32` field that is NaN or infinite.
    pub fn non_finite_field(&self) -> Option<u8> {
        let first_bad = |fields: &[f32], first_index: u8| {
            fields
                .iter()
                .position(|v| !v.is_finite())
                .and_then(|i| u8::try_from(i).ok())
                .map(|i| i.saturating_add(first_index))
        };
        match self {
            Self::SetMode(mode) => {
                let p = mode.signal.params();
                first_bad(
                    p.get(..mode.signal.param_count()).unwrap_or(&p),
                    codes::set_mode_field::P0,
                )
            }
            Self::SetParams(p) => first_bad(
                &[p.kp, p.ki, p.kd, p.tf_s, p.ff_pos_v, p.ff_neg_v, p.vel_filter_s, p.v_limit],
                codes::set_params_field::KP,
            ),
            _ => None,
        }
    }
}

impl sealed::Sealed for Command {}

impl Message for Command {
    fn msg_type(&self) -> u8 {
        match self {
            Self::Hello => codes::HELLO,
            Self::Arm { .. } => codes::ARM,
            Self::Disarm => codes::DISARM,
            Self::Stop => codes::STOP,
            Self::Heartbeat { .. } => codes::HEARTBEAT,
            Self::SetMode(_) => codes::SET_MODE,
            Self::SetParams(_) => codes::SET_PARAMS,
            Self::SetRate(_) => codes::SET_RATE,
            Self::ZeroEncoder => codes::ZERO_ENCODER,
            Self::GetStatus => codes::GET_STATUS,
        }
    }

    fn body_len_for(msg_type: u8) -> Option<usize> {
        match msg_type {
            codes::HELLO
            | codes::DISARM
            | codes::STOP
            | codes::ZERO_ENCODER
            | codes::GET_STATUS => Some(0),
            codes::ARM | codes::HEARTBEAT | codes::SET_RATE => Some(4),
            codes::SET_MODE => Some(18),
            codes::SET_PARAMS => Some(34),
            _ => None,
        }
    }

    fn encode_body(&self, out: &mut [u8]) -> Result<usize, EncodeError> {
        let mut w = Writer::new(out);
        match *self {
            Self::Hello | Self::Disarm | Self::Stop | Self::ZeroEncoder | Self::GetStatus => {}
            Self::Arm { nonce } | Self::Heartbeat { nonce } => w.u32(nonce)?,
            Self::SetMode(mode) => {
                w.u8(mode.loop_kind.code())?;
                w.u8(mode.signal.kind().code())?;
                for p in mode.signal.params() {
                    w.f32(p)?;
                }
            }
            Self::SetParams(p) => {
                for v in
                    [p.kp, p.ki, p.kd, p.tf_s, p.ff_pos_v, p.ff_neg_v, p.vel_filter_s, p.v_limit]
                {
                    w.f32(v)?;
                }
                w.u16(p.heartbeat_timeout_ms)?;
            }
            Self::SetRate(r) => {
                w.u16(r.rate_hz)?;
                w.u8(r.samples_per_batch)?;
                w.u8(r.stream_divider)?;
            }
        }
        Ok(w.len())
    }

    fn decode_body(msg_type: u8, body: &[u8]) -> Result<Self, BodyError> {
        let expected = Self::body_len_for(msg_type).ok_or(BodyError::UnknownType)?;
        if body.len() != expected {
            return Err(BodyError::BadLength);
        }
        let mut r = Reader::new(body);
        let short = BodyError::BadLength;
        let cmd = match msg_type {
            codes::HELLO => Self::Hello,
            codes::DISARM => Self::Disarm,
            codes::STOP => Self::Stop,
            codes::ZERO_ENCODER => Self::ZeroEncoder,
            codes::GET_STATUS => Self::GetStatus,
            codes::ARM => Self::Arm { nonce: r.u32().ok_or(short)? },
            codes::HEARTBEAT => Self::Heartbeat { nonce: r.u32().ok_or(short)? },
            codes::SET_MODE => {
                let loop_code = r.u8().ok_or(short)?;
                let signal_code = r.u8().ok_or(short)?;
                let mut p = [0.0_f32; 4];
                for slot in &mut p {
                    *slot = r.f32().ok_or(short)?;
                }
                let loop_kind = LoopKind::from_code(loop_code)
                    .ok_or(BodyError::BadValue { field: codes::set_mode_field::LOOP })?;
                let kind = SignalKind::from_code(signal_code)
                    .ok_or(BodyError::BadValue { field: codes::set_mode_field::SIGNAL })?;
                Self::SetMode(Mode { loop_kind, signal: Signal::from_params(kind, p) })
            }
            codes::SET_PARAMS => Self::SetParams(Params {
                kp: r.f32().ok_or(short)?,
                ki: r.f32().ok_or(short)?,
                kd: r.f32().ok_or(short)?,
                tf_s: r.f32().ok_or(short)?,
                ff_pos_v: r.f32().ok_or(short)?,
                ff_neg_v: r.f32().ok_or(short)?,
                vel_filter_s: r.f32().ok_or(short)?,
                v_limit: r.f32().ok_or(short)?,
                heartbeat_timeout_ms: r.u16().ok_or(short)?,
            }),
            codes::SET_RATE => Self::SetRate(RateConfig {
                rate_hz: r.u16().ok_or(short)?,
                samples_per_batch: r.u8().ok_or(short)?,
                stream_divider: r.u8().ok_or(short)?,
            }),
            _ => return Err(BodyError::UnknownType),
        };
        Ok(cmd)
    }
}
