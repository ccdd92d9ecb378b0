//! Device → host messages (`docs/protocol.md`, sections 5.4–5.7).

use crate::EncodeError;
use crate::codes;
use crate::command::{LoopKind, SignalKind};
use crate::message::{BodyError, Message, sealed};
use crate::wire::{Reader, Writer};

/// Largest number of samples in one `Samples` frame.
pub const MAX_BATCH: usize = 12;
/// Bytes of one sample on the wire.
pub const SAMPLE_LEN: usize = 20;
/// Bytes of the `Samples` body before the first sample.
pub const BATCH_HEADER_LEN: usize = 4;

/// A message from the device (the Arduino) to the host (the page).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// Identity, versions and limits: sent after boot and in reply to `Command::Hello`.
    Hello(DeviceHello),
    /// A batch of loop samples.
    Samples(SampleBatch),
    /// Armed state and counters.
    Status(Status),
    /// A command was applied.
    Ack(Ack),
    /// A command was refused.
    Nack(Nack),
}

/// The board a device runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Board {
    /// Not one of the boards below.
    Other,
    /// HexaMotor: Arduino MKR Zero with the MKR Motor Carrier.
    HexaMotor,
    /// Arduino Uno with an H-bridge.
    Uno,
    /// Arduino Mega with an H-bridge.
    Mega,
    /// A simulated device (a test double or the simulator).
    Simulated,
}

impl Board {
    /// The wire code.
    pub const fn code(self) -> u8 {
        match self {
            Self::Other => 0,
            Self::HexaMotor => 1,
            Self::Uno => 2,
            Self::Mega => 3,
            Self::Simulated => 4,
        }
    }

    /// The board for a wire code, `None` if undefined.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::Other),
            1 => Some(Self::HexaMotor),
            2 => Some(Self::Uno),
            3 => Some(Self::Mega),
            4 => Some(Self::Simulated),
            _ => None,
        }
    }
}

/// A set of loop rates, bit `i` standing for [`codes::RATES_HZ`]`[i]`. Unknown bits are kept
/// so that a frame re-encodes to the same bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct RateSet(pub u16);

impl RateSet {
    /// The set of the given rates; rates not in [`codes::RATES_HZ`] are left out.
    pub fn from_rates(rates_hz: &[u16]) -> Self {
        let mut bits = 0_u16;
        for (i, r) in codes::RATES_HZ.iter().enumerate() {
            if rates_hz.contains(r) {
                bits |= 1 << i;
            }
        }
        Self(bits)
    }

    /// Whether `rate_hz` is in the set.
    pub fn contains(self, rate_hz: u16) -> bool {
        self.iter().any(|r| r == rate_hz)
    }

    /// The rates in the set, ascending.
    pub fn iter(self) -> impl Iterator<Item = u16> {
        codes::RATES_HZ
            .into_iter()
            .enumerate()
            .filter(move |(i, _)| self.0 & (1 << i) != 0)
            .map(|(_, r)| r)
    }
}

/// Firmware version, semantic (independent of the protocol version). Ordered as versions are:
/// major, then minor, then patch. Displayed as `major.minor.patch`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct FirmwareVersion {
    /// Major.
    pub major: u8,
    /// Minor.
    pub minor: u8,
    /// Patch.
    pub patch: u8,
}

impl FirmwareVersion {
    /// The version `major.minor.patch`.
    pub const fn new(major: u8, minor: u8, patch: u8) -> Self {
        Self { major, minor, patch }
    }
}

impl core::fmt::Display for FirmwareVersion {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}.{}.{}", self.major, self.minor, self.patch)
    }
}

/// `DeviceHello`: who the device is and what it accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceHello {
    /// Protocol version of the device (same as its header's).
    pub protocol: u8,
    /// The board.
    pub board: Board,
    /// Firmware version.
    pub firmware: FirmwareVersion,
    /// Largest accepted `samples_per_batch`.
    pub max_batch: u8,
    /// Supported loop rates.
    pub rates: RateSet,
    /// Encoder counts per output revolution (quadrature, all edges).
    pub counts_per_rev: f32,
    /// Motor supply voltage, V.
    pub supply_v: f32,
    /// Hard limit of |applied voltage|, V.
    pub v_max: f32,
    /// Largest accepted `kp`.
    pub kp_max: f32,
    /// Largest accepted `ki`.
    pub ki_max: f32,
    /// Largest accepted `kd`.
    pub kd_max: f32,
    /// Largest |reference| in the velocity loop, rad/s.
    pub vel_ref_max_rad_s: f32,
    /// Largest |reference| in the position loop, rad.
    pub pos_ref_max_rad: f32,
    /// UART baud rate in use; 0 for native USB.
    pub baud: u32,
    /// Current loop rate, Hz.
    pub rate_hz: u16,
    /// Current heartbeat timeout, ms.
    pub heartbeat_timeout_ms: u16,
}

impl DeviceHello {
    /// Whether this device's firmware generates `kind`: its version is at least
    /// [`SignalKind::since_firmware`]. Signals were added within protocol 1
    /// (`docs/protocol.md` section 4.1), so the protocol version cannot tell; an older firmware
    /// answers `Nack(BadEnum)` on the signal field, and a page that checks first can say
    /// which firmware to flash instead.
    ///
    /// ```
    /// use loopbook_protocol::{FirmwareVersion, SignalKind};
    /// # let mut hello = loopbook_protocol::DeviceHello {
    /// #     protocol: 1, board: loopbook_protocol::Board::Uno,
    /// #     firmware: FirmwareVersion::new(0, 1, 0), max_batch: 12,
    /// #     rates: loopbook_protocol::RateSet(0x3F), counts_per_rev: 979.62, supply_v: 12.0,
    /// #     v_max: 12.0, kp_max: 50.0, ki_max: 500.0, kd_max: 5.0, vel_ref_max_rad_s: 40.0,
    /// #     pos_ref_max_rad: 100.0, baud: 115_200, rate_hz: 200, heartbeat_timeout_ms: 500 };
    /// // A board flashed with firmware 0.1.0 has no ramp.
    /// assert!(!hello.supports_signal(SignalKind::Ramp));
    /// let need = SignalKind::Ramp.since_firmware();
    /// assert_eq!(
    ///     format!("update the firmware from {} to {need} or later", hello.firmware),
    ///     "update the firmware from 0.1.0 to 0.2.0 or later"
    /// );
    /// hello.firmware = FirmwareVersion::new(0, 2, 0);
    /// assert!(hello.supports_signal(SignalKind::Ramp));
    /// ```
    pub fn supports_signal(&self, kind: SignalKind) -> bool {
        self.firmware >= kind.since_firmware()
    }
}

/// One loop tick as streamed by the device.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Device time of the tick, µs (wraps every 2³² µs).
    pub t_us: u32,
    /// Voltage applied at this tick, V.
    pub v_applied: f32,
    /// Raw encoder count (wraps as an `i32`).
    pub count: i32,
    /// On-device velocity estimate, rad/s.
    pub velocity: f32,
    /// Reference of the current mode (V, rad/s or rad).
    pub setpoint: f32,
}

/// `Samples.flags`. Unknown bits are kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct BatchFlags(pub u8);

impl BatchFlags {
    /// Bit 0: armed at the last sample.
    pub const ARMED: u8 = 1 << 0;
    /// Bit 1: the output was clamped in some sample of the batch.
    pub const CLAMPED: u8 = 1 << 1;
    /// Bit 2: samples were dropped just before this batch.
    pub const DROPPED_BEFORE: u8 = 1 << 2;

    /// Armed at the last sample of the batch.
    pub const fn armed(self) -> bool {
        self.0 & Self::ARMED != 0
    }

    /// The output was clamped in some sample of the batch.
    pub const fn clamped(self) -> bool {
        self.0 & Self::CLAMPED != 0
    }

    /// Samples were dropped just before this batch (restart any derivative).
    pub const fn dropped_before(self) -> bool {
        self.0 & Self::DROPPED_BEFORE != 0
    }
}

/// `Samples`: 1 to [`MAX_BATCH`] consecutive streamed samples.
#[derive(Debug, Clone, Copy)]
pub struct SampleBatch {
    /// Counts `Samples` frames, wrapping.
    pub batch_seq: u16,
    /// Flags.
    pub flags: BatchFlags,
    len: u8,
    samples: [Sample; MAX_BATCH],
}

impl PartialEq for SampleBatch {
    fn eq(&self, other: &Self) -> bool {
        self.batch_seq == other.batch_seq
            && self.flags == other.flags
            && self.samples() == other.samples()
    }
}

impl SampleBatch {
    /// An empty batch (it must get at least one sample before it can be encoded).
    pub const fn new(batch_seq: u16, flags: BatchFlags) -> Self {
        Self {
            batch_seq,
            flags,
            len: 0,
            samples: [Sample { t_us: 0, v_applied: 0.0, count: 0, velocity: 0.0, setpoint: 0.0 };
                MAX_BATCH],
        }
    }

    /// A batch holding `samples`.
    ///
    /// # Errors
    /// [`EncodeError::BatchTooLarge`] for more than [`MAX_BATCH`] samples.
    pub fn from_samples(
        batch_seq: u16,
        flags: BatchFlags,
        samples: &[Sample],
    ) -> Result<Self, EncodeError> {
        let mut batch = Self::new(batch_seq, flags);
        for s in samples {
            batch.push(*s).map_err(|_| EncodeError::BatchTooLarge)?;
        }
        Ok(batch)
    }

    /// Appends a sample; gives it back if the batch is full.
    ///
    /// # Errors
    /// The sample itself when the batch already holds [`MAX_BATCH`] samples.
    pub fn push(&mut self, sample: Sample) -> Result<(), Sample> {
        let slot = self.samples.get_mut(usize::from(self.len)).ok_or(sample)?;
        *slot = sample;
        self.len = self.len.saturating_add(1);
        Ok(())
    }

    /// The samples, in tick order.
    pub fn samples(&self) -> &[Sample] {
        self.samples.get(..usize::from(self.len)).unwrap_or(&self.samples)
    }

    /// Number of samples.
    pub const fn len(&self) -> usize {
        self.len as usize
    }

    /// No samples yet.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Holds [`MAX_BATCH`] samples.
    pub const fn is_full(&self) -> bool {
        self.len as usize >= MAX_BATCH
    }
}

/// Why the device last disarmed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DisarmReason {
    /// It has not disarmed since boot.
    None,
    /// The host sent `Disarm`.
    Host,
    /// The heartbeat watchdog expired.
    Watchdog,
    /// Stall protection.
    Stall,
    /// An internal check failed.
    Fault,
}

impl DisarmReason {
    /// The wire code.
    pub const fn code(self) -> u8 {
        match self {
            Self::None => 0,
            Self::Host => 1,
            Self::Watchdog => 2,
            Self::Stall => 3,
            Self::Fault => 4,
        }
    }

    /// The reason for a wire code, `None` if undefined.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::None),
            1 => Some(Self::Host),
            2 => Some(Self::Watchdog),
            3 => Some(Self::Stall),
            4 => Some(Self::Fault),
            _ => None,
        }
    }
}

/// `Status`: state and counters of the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Status {
    /// Armed.
    pub armed: bool,
    /// Current loop.
    pub loop_kind: LoopKind,
    /// Current signal shape.
    pub signal: SignalKind,
    /// Why the device last disarmed.
    pub disarm_reason: DisarmReason,
    /// Current session nonce, 0 when disarmed.
    pub session_nonce: u32,
    /// ms since boot.
    pub uptime_ms: u32,
    /// Current loop rate, Hz.
    pub rate_hz: u16,
    /// Current batch size.
    pub samples_per_batch: u8,
    /// Current stream divider (0: not streaming).
    pub stream_divider: u8,
    /// Heartbeat watchdog disarms since boot.
    pub watchdog_trips: u32,
    /// Stall protection disarms since boot.
    pub stall_trips: u32,
    /// Frames received with a good CRC.
    pub rx_frames: u32,
    /// Frames received with a bad CRC.
    pub rx_crc_errors: u32,
    /// Frames with a COBS error or shorter than header + CRC.
    pub rx_framing_errors: u32,
    /// Frames longer than the receive buffer.
    pub rx_oversize: u32,
    /// Host frames lost, from sequence gaps.
    pub rx_seq_gaps: u32,
    /// Nacks sent.
    pub nacks_sent: u32,
    /// Sample batches dropped because the UART was busy.
    pub tx_overruns: u32,
    /// Ticks that started more than one period late.
    pub loop_overruns: u32,
    /// Max |period − Ts| since the previous `Status`, µs.
    pub jitter_max_us: u16,
    /// Max execution time of one tick since the previous `Status`, µs.
    pub exec_max_us: u16,
}

/// Nack reason codes (`docs/protocol.md`, section 5.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NackReason {
    /// Header version differs from the device's.
    UnsupportedVersion,
    /// Type code undefined for host → device.
    UnknownType,
    /// Body length differs from the layout.
    BadLength,
    /// An enum code is undefined.
    BadEnum,
    /// A used `f32` is NaN or infinite.
    NotFinite,
    /// A value is out of its range.
    OutOfRange,
    /// `SetMode` while disarmed.
    NotArmed,
    /// `ZeroEncoder` or a rate change while armed.
    NotDisarmed,
    /// `Heartbeat` with another session's nonce.
    WrongSession,
    /// `Arm` with another nonce while armed.
    AlreadyArmed,
    /// Rate not supported by the board.
    UnsupportedRate,
    /// The stream would not fit the link.
    LinkBudget,
}

impl NackReason {
    /// The wire code.
    pub const fn code(self) -> u8 {
        match self {
            Self::UnsupportedVersion => 1,
            Self::UnknownType => 2,
            Self::BadLength => 3,
            Self::BadEnum => 4,
            Self::NotFinite => 5,
            Self::OutOfRange => 6,
            Self::NotArmed => 7,
            Self::NotDisarmed => 8,
            Self::WrongSession => 9,
            Self::AlreadyArmed => 10,
            Self::UnsupportedRate => 11,
            Self::LinkBudget => 12,
        }
    }

    /// The reason for a wire code, `None` if undefined.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            1 => Some(Self::UnsupportedVersion),
            2 => Some(Self::UnknownType),
            3 => Some(Self::BadLength),
            4 => Some(Self::BadEnum),
            5 => Some(Self::NotFinite),
            6 => Some(Self::OutOfRange),
            7 => Some(Self::NotArmed),
            8 => Some(Self::NotDisarmed),
            9 => Some(Self::WrongSession),
            10 => Some(Self::AlreadyArmed),
            11 => Some(Self::UnsupportedRate),
            12 => Some(Self::LinkBudget),
            _ => None,
        }
    }
}

/// `Ack`: the command `(seq, msg_type)` was applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Ack {
    /// `seq` of the command.
    pub seq: u16,
    /// Type code of the command.
    pub msg_type: u8,
}

/// `Nack`: the command `(seq, msg_type)` was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Nack {
    /// `seq` of the command.
    pub seq: u16,
    /// Type code of the command, as received.
    pub msg_type: u8,
    /// Why.
    pub reason: NackReason,
    /// Index of the offending field, [`codes::NO_FIELD`] if none.
    pub field: u8,
}

const HELLO_LEN: usize = 48;
const STATUS_LEN: usize = 60;
const ACK_LEN: usize = 3;
const NACK_LEN: usize = 5;

impl sealed::Sealed for Event {}

impl Message for Event {
    fn msg_type(&self) -> u8 {
        match self {
            Self::Hello(_) => codes::DEVICE_HELLO,
            Self::Samples(_) => codes::SAMPLES,
            Self::Status(_) => codes::STATUS,
            Self::Ack(_) => codes::ACK,
            Self::Nack(_) => codes::NACK,
        }
    }

    fn body_len_for(msg_type: u8) -> Option<usize> {
        match msg_type {
            codes::DEVICE_HELLO => Some(HELLO_LEN),
            codes::SAMPLES => Some(BATCH_HEADER_LEN + SAMPLE_LEN * MAX_BATCH),
            codes::STATUS => Some(STATUS_LEN),
            codes::ACK => Some(ACK_LEN),
            codes::NACK => Some(NACK_LEN),
            _ => None,
        }
    }

    fn encode_body(&self, out: &mut [u8]) -> Result<usize, EncodeError> {
        let mut w = Writer::new(out);
        match self {
            Self::Hello(h) => {
                w.u8(h.protocol)?;
                w.u8(h.board.code())?;
                w.u8(h.firmware.major)?;
                w.u8(h.firmware.minor)?;
                w.u8(h.firmware.patch)?;
                w.u8(h.max_batch)?;
                w.u16(h.rates.0)?;
                for v in [
                    h.counts_per_rev,
                    h.supply_v,
                    h.v_max,
                    h.kp_max,
                    h.ki_max,
                    h.kd_max,
                    h.vel_ref_max_rad_s,
                    h.pos_ref_max_rad,
                ] {
                    w.f32(v)?;
                }
                w.u32(h.baud)?;
                w.u16(h.rate_hz)?;
                w.u16(h.heartbeat_timeout_ms)?;
            }
            Self::Samples(b) => {
                if b.is_empty() {
                    return Err(EncodeError::BatchEmpty);
                }
                w.u16(b.batch_seq)?;
                w.u8(b.len)?;
                w.u8(b.flags.0)?;
                for s in b.samples() {
                    w.u32(s.t_us)?;
                    w.f32(s.v_applied)?;
                    w.i32(s.count)?;
                    w.f32(s.velocity)?;
                    w.f32(s.setpoint)?;
                }
            }
            Self::Status(s) => {
                w.u8(u8::from(s.armed))?;
                w.u8(s.loop_kind.code())?;
                w.u8(s.signal.code())?;
                w.u8(s.disarm_reason.code())?;
                w.u32(s.session_nonce)?;
                w.u32(s.uptime_ms)?;
                w.u16(s.rate_hz)?;
                w.u8(s.samples_per_batch)?;
                w.u8(s.stream_divider)?;
                for c in [
                    s.watchdog_trips,
                    s.stall_trips,
                    s.rx_frames,
                    s.rx_crc_errors,
                    s.rx_framing_errors,
                    s.rx_oversize,
                    s.rx_seq_gaps,
                    s.nacks_sent,
                    s.tx_overruns,
                    s.loop_overruns,
                ] {
                    w.u32(c)?;
                }
                w.u16(s.jitter_max_us)?;
                w.u16(s.exec_max_us)?;
            }
            Self::Ack(a) => {
                w.u16(a.seq)?;
                w.u8(a.msg_type)?;
            }
            Self::Nack(n) => {
                w.u16(n.seq)?;
                w.u8(n.msg_type)?;
                w.u8(n.reason.code())?;
                w.u8(n.field)?;
            }
        }
        Ok(w.len())
    }

    fn decode_body(msg_type: u8, body: &[u8]) -> Result<Self, BodyError> {
        let short = BodyError::BadLength;
        let mut r = Reader::new(body);
        let exact = |len: usize| {
            if body.len() == len { Ok(()) } else { Err(BodyError::BadLength) }
        };
        let event = match msg_type {
            codes::DEVICE_HELLO => {
                exact(HELLO_LEN)?;
                let protocol = r.u8().ok_or(short)?;
                let board_code = r.u8().ok_or(short)?;
                let firmware = FirmwareVersion {
                    major: r.u8().ok_or(short)?,
                    minor: r.u8().ok_or(short)?,
                    patch: r.u8().ok_or(short)?,
                };
                let max_batch = r.u8().ok_or(short)?;
                let rates = RateSet(r.u16().ok_or(short)?);
                let mut f = [0.0_f32; 8];
                for slot in &mut f {
                    *slot = r.f32().ok_or(short)?;
                }
                let [
                    counts_per_rev,
                    supply_v,
                    v_max,
                    kp_max,
                    ki_max,
                    kd_max,
                    vel_ref_max_rad_s,
                    pos_ref_max_rad,
                ] = f;
                Self::Hello(DeviceHello {
                    protocol,
                    board: Board::from_code(board_code).ok_or(BodyError::BadValue { field: 1 })?,
                    firmware,
                    max_batch,
                    rates,
                    counts_per_rev,
                    supply_v,
                    v_max,
                    kp_max,
                    ki_max,
                    kd_max,
                    vel_ref_max_rad_s,
                    pos_ref_max_rad,
                    baud: r.u32().ok_or(short)?,
                    rate_hz: r.u16().ok_or(short)?,
                    heartbeat_timeout_ms: r.u16().ok_or(short)?,
                })
            }
            codes::SAMPLES => {
                let batch_seq = r.u16().ok_or(short)?;
                let n = r.u8().ok_or(short)?;
                let flags = BatchFlags(r.u8().ok_or(short)?);
                let count = usize::from(n);
                if count == 0 || count > MAX_BATCH {
                    return Err(BodyError::BadLength);
                }
                exact(BATCH_HEADER_LEN + SAMPLE_LEN * count)?;
                let mut batch = SampleBatch::new(batch_seq, flags);
                for _ in 0..count {
                    let s = Sample {
                        t_us: r.u32().ok_or(short)?,
                        v_applied: r.f32().ok_or(short)?,
                        count: r.i32().ok_or(short)?,
                        velocity: r.f32().ok_or(short)?,
                        setpoint: r.f32().ok_or(short)?,
                    };
                    batch.push(s).map_err(|_| short)?;
                }
                Self::Samples(batch)
            }
            codes::STATUS => {
                exact(STATUS_LEN)?;
                let armed = match r.u8().ok_or(short)? {
                    0 => false,
                    1 => true,
                    _ => return Err(BodyError::BadValue { field: 0 }),
                };
                let loop_kind = LoopKind::from_code(r.u8().ok_or(short)?)
                    .ok_or(BodyError::BadValue { field: 1 })?;
                let signal = SignalKind::from_code(r.u8().ok_or(short)?)
                    .ok_or(BodyError::BadValue { field: 2 })?;
                let disarm_reason = DisarmReason::from_code(r.u8().ok_or(short)?)
                    .ok_or(BodyError::BadValue { field: 3 })?;
                Self::Status(Status {
                    armed,
                    loop_kind,
                    signal,
                    disarm_reason,
                    session_nonce: r.u32().ok_or(short)?,
                    uptime_ms: r.u32().ok_or(short)?,
                    rate_hz: r.u16().ok_or(short)?,
                    samples_per_batch: r.u8().ok_or(short)?,
                    stream_divider: r.u8().ok_or(short)?,
                    watchdog_trips: r.u32().ok_or(short)?,
                    stall_trips: r.u32().ok_or(short)?,
                    rx_frames: r.u32().ok_or(short)?,
                    rx_crc_errors: r.u32().ok_or(short)?,
                    rx_framing_errors: r.u32().ok_or(short)?,
                    rx_oversize: r.u32().ok_or(short)?,
                    rx_seq_gaps: r.u32().ok_or(short)?,
                    nacks_sent: r.u32().ok_or(short)?,
                    tx_overruns: r.u32().ok_or(short)?,
                    loop_overruns: r.u32().ok_or(short)?,
                    jitter_max_us: r.u16().ok_or(short)?,
                    exec_max_us: r.u16().ok_or(short)?,
                })
            }
            codes::ACK => {
                exact(ACK_LEN)?;
                Self::Ack(Ack { seq: r.u16().ok_or(short)?, msg_type: r.u8().ok_or(short)? })
            }
            codes::NACK => {
                exact(NACK_LEN)?;
                let seq = r.u16().ok_or(short)?;
                let nacked_type = r.u8().ok_or(short)?;
                let reason = NackReason::from_code(r.u8().ok_or(short)?)
                    .ok_or(BodyError::BadValue { field: 3 })?;
                Self::Nack(Nack { seq, msg_type: nacked_type, reason, field: r.u8().ok_or(short)? })
            }
            _ => return Err(BodyError::UnknownType),
        };
        Ok(event)
    }
}
