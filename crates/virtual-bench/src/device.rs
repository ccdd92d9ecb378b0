//! The device side of `docs/protocol.md`: sessions, watchdog, modes, loops, streaming.
//!
//! It follows the firmware's portable core (`firmware/loopbook/src/core/device.cpp`) step for
//! step, with the clock and the hardware handed in by [`crate::VirtualBench`]: the caller tells
//! it the time, the encoder count, and reads back what the bridge must apply.

use loopbook_protocol::{
    Ack, BatchFlags, Board, Command, Decoder, DeviceHello, DisarmReason, Event, FirmwareVersion,
    LoopKind, MAX_WIRE, Mode, Nack, NackReason, Params, RateConfig, RateSet, Sample, SampleBatch,
    Signal, Status, codes, encode,
};
use sim_core::control::{Pid, PidConfig};

use crate::signal::Generator;

/// What the simulated rig announces in its `DeviceHello` and enforces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceConfig {
    /// Encoder counts per output revolution.
    pub counts_per_rev: f32,
    /// Motor supply, V.
    pub supply_v: f32,
    /// Hard limit of |applied V|.
    pub v_max: f32,
    /// Largest accepted `kp`.
    pub kp_max: f32,
    /// Largest accepted `ki`.
    pub ki_max: f32,
    /// Largest accepted `kd`.
    pub kd_max: f32,
    /// Largest |reference| of the velocity loop, rad/s.
    pub vel_ref_max_rad_s: f32,
    /// Largest |reference| of the position loop, rad.
    pub pos_ref_max_rad: f32,
    /// |V| above this with no encoder motion for [`STALL_WINDOW_US`] disarms.
    pub stall_threshold_v: f32,
    /// Baud rate announced (0: native USB, no link budget).
    pub baud: u32,
    /// Supported loop rates.
    pub rates: RateSet,
    /// Largest `samples_per_batch`.
    pub max_batch: u8,
    /// What the device's `micros()` reads at boot; its sample timestamps are this plus the
    /// time since boot, wrapping at 2³² µs (start near the wrap to exercise a host's unwrapping).
    pub micros_at_boot: u32,
}

impl DeviceConfig {
    /// The HexaMotor rig's limits, as in `firmware/loopbook/config.h`, on a link without a baud
    /// limit.
    pub fn hexamotor() -> Self {
        use crate::hexamotor as h;
        Self {
            counts_per_rev: h::COUNTS_PER_REV as f32,
            supply_v: h::SUPPLY_V as f32,
            v_max: h::V_MAX as f32,
            kp_max: h::KP_MAX as f32,
            ki_max: h::KI_MAX as f32,
            kd_max: h::KD_MAX as f32,
            vel_ref_max_rad_s: h::VEL_REF_MAX_RAD_S as f32,
            pos_ref_max_rad: h::POS_REF_MAX_RAD as f32,
            stall_threshold_v: h::STALL_V as f32,
            baud: 0,
            rates: RateSet(0x3F),
            max_batch: 12,
            micros_at_boot: 0,
        }
    }
}

/// Stall protection window, µs (section 3).
pub const STALL_WINDOW_US: u64 = 1_000_000;
const STATUS_PERIOD_US: u64 = 250_000;
const DEFAULT_RATE_HZ: u16 = crate::hexamotor::RATE_HZ;
const DEFAULT_BATCH: u8 = 2;
/// Output beyond this many unread bytes is dropped as a TX overrun (a host that stopped
/// reading).
const TX_LIMIT: usize = 1 << 20;

/// The device: everything of the firmware except the hardware.
#[derive(Debug, Clone)]
pub struct VirtualDevice {
    cfg: DeviceConfig,
    rx: Decoder<Command>,
    tx: Vec<u8>,
    tx_seq: u16,
    // Session and mode.
    armed: bool,
    nonce: u32,
    disarm_reason: DisarmReason,
    mode: Mode,
    generator: Generator,
    pid: Option<Pid>,
    params: Params,
    zero_offset: i32,
    rad_per_count: f64,
    v_applied: f32,
    // Velocity estimate (section 7), in f32 like the firmware.
    vel_prev: Option<i32>,
    vel_w: f32,
    // Timing, in µs since boot.
    rate_hz: u16,
    ts_us: u64,
    last_feed_us: u64,
    last_status_us: u64,
    stall_since: Option<(u64, i32)>,
    // Streaming.
    batch_size: u8,
    divider: u8,
    divider_count: u8,
    batch: SampleBatch,
    batch_seq: u16,
    dropped: bool,
    // Counters.
    watchdog_trips: u32,
    stall_trips: u32,
    nacks_sent: u32,
    tx_overruns: u32,
}

fn idle_mode() -> Mode {
    Mode { loop_kind: LoopKind::OpenLoop, signal: Signal::Constant { level: 0.0 } }
}

/// The firmware whose behaviour the virtual device follows, and which it announces in its
/// `DeviceHello`: a page asks the same questions of it as of a real board
/// ([`DeviceHello::supports_signal`](loopbook_protocol::DeviceHello::supports_signal)).
/// `tests/bench.rs` checks it against `firmware/loopbook/src/core/version.h`.
pub const FIRMWARE: FirmwareVersion = FirmwareVersion::new(0, 2, 0);

impl VirtualDevice {
    /// Boots: disarmed, 0 V, boot defaults of section 5.3, and the `DeviceHello` queued.
    pub fn boot(cfg: DeviceConfig) -> Self {
        let ts_us = 1_000_000 / u64::from(DEFAULT_RATE_HZ);
        let mut d = Self {
            cfg,
            rx: Decoder::new(),
            tx: Vec::new(),
            tx_seq: 0,
            armed: false,
            nonce: 0,
            disarm_reason: DisarmReason::None,
            mode: idle_mode(),
            generator: Generator::new(idle_mode().signal, 0.005),
            pid: None,
            params: Params::boot_defaults(cfg.v_max),
            zero_offset: 0,
            rad_per_count: core::f64::consts::TAU / f64::from(cfg.counts_per_rev),
            v_applied: 0.0,
            vel_prev: None,
            vel_w: 0.0,
            rate_hz: DEFAULT_RATE_HZ,
            ts_us,
            last_feed_us: 0,
            last_status_us: 0,
            stall_since: None,
            batch_size: DEFAULT_BATCH,
            divider: 0,
            divider_count: 0,
            batch: SampleBatch::new(0, BatchFlags(0)),
            batch_seq: 0,
            dropped: false,
            watchdog_trips: 0,
            stall_trips: 0,
            nacks_sent: 0,
            tx_overruns: 0,
        };
        d.select_idle();
        d.send_hello();
        d
    }

    /// Armed.
    pub const fn armed(&self) -> bool {
        self.armed
    }

    /// The voltage the loop asks the bridge for (0 when disarmed), V.
    pub const fn v_applied(&self) -> f32 {
        self.v_applied
    }

    /// The loop period, µs.
    pub const fn ts_us(&self) -> u64 {
        self.ts_us
    }

    /// The current parameters.
    pub const fn params(&self) -> &Params {
        &self.params
    }

    /// The `Status` the device would send now.
    pub fn status(&self, now_us: u64) -> Status {
        let st = self.rx.stats();
        let passed_crc = st
            .frames
            .wrapping_add(st.wrong_version)
            .wrapping_add(st.unknown_type)
            .wrapping_add(st.bad_length)
            .wrapping_add(st.bad_value);
        Status {
            armed: self.armed,
            loop_kind: self.mode.loop_kind,
            signal: self.mode.signal.kind(),
            disarm_reason: self.disarm_reason,
            session_nonce: self.nonce,
            uptime_ms: (now_us / 1000) as u32,
            rate_hz: self.rate_hz,
            samples_per_batch: self.batch_size,
            stream_divider: self.divider,
            watchdog_trips: self.watchdog_trips,
            stall_trips: self.stall_trips,
            rx_frames: passed_crc,
            rx_crc_errors: st.crc,
            rx_framing_errors: st.cobs.wrapping_add(st.too_short),
            rx_oversize: st.oversize,
            rx_seq_gaps: st.seq_lost,
            nacks_sent: self.nacks_sent,
            tx_overruns: self.tx_overruns,
            loop_overruns: 0,
            jitter_max_us: 0,
            exec_max_us: 0,
        }
    }

    /// Takes every byte sent so far.
    pub fn take_output(&mut self) -> Vec<u8> {
        core::mem::take(&mut self.tx)
    }

    /// Bytes waiting to be read.
    pub fn output_len(&self) -> usize {
        self.tx.len()
    }

    /// The time of the next watchdog expiry, if armed.
    pub fn watchdog_deadline_us(&self) -> Option<u64> {
        self.armed.then(|| {
            self.last_feed_us.saturating_add(u64::from(self.params.heartbeat_timeout_ms) * 1000)
        })
    }

    /// Disarms if the watchdog expired at `now_us`. Returns whether it did.
    pub fn check_watchdog(&mut self, now_us: u64, count: i32) -> bool {
        match self.watchdog_deadline_us() {
            Some(deadline) if now_us >= deadline => {
                self.watchdog_trips = self.watchdog_trips.wrapping_add(1);
                self.disarm(DisarmReason::Watchdog, now_us, count);
                true
            }
            _ => false,
        }
    }

    // -----------------------------------------------------------------------------------------
    // Receiving

    /// Bytes from the host, received at `now_us` while the encoder reads `raw_count`.
    pub fn receive(&mut self, bytes: &[u8], now_us: u64, raw_count: i32) {
        let mut frames = Vec::new();
        for item in self.rx.push(bytes) {
            frames.push(item);
        }
        for item in frames {
            match item {
                Ok(frame) => self.handle(frame.header.seq, frame.message, now_us, raw_count),
                Err(e) => {
                    if let Some(n) = e.nack() {
                        self.send_nack(n.msg_type, n.seq, n.reason, n.field);
                    }
                }
            }
        }
    }

    fn handle(&mut self, seq: u16, cmd: Command, now_us: u64, raw_count: i32) {
        let count = raw_count.wrapping_sub(self.zero_offset);
        let ty = {
            use loopbook_protocol::Message;
            cmd.msg_type()
        };
        match cmd {
            Command::Hello => self.send_hello(),
            Command::GetStatus => self.send_status(now_us),
            Command::Arm { nonce } => {
                if nonce == 0 {
                    self.send_nack(ty, seq, NackReason::OutOfRange, codes::NONCE_FIELD);
                } else if self.armed {
                    if nonce == self.nonce {
                        self.send_ack(ty, seq);
                    } else {
                        self.send_nack(ty, seq, NackReason::AlreadyArmed, codes::NONCE_FIELD);
                    }
                } else {
                    self.armed = true;
                    self.nonce = nonce;
                    self.select_idle();
                    self.vel_prev = None;
                    self.last_feed_us = now_us;
                    self.send_ack(ty, seq);
                    self.send_status(now_us);
                }
            }
            Command::Heartbeat { nonce } => {
                if self.armed {
                    if nonce != self.nonce {
                        self.send_nack(ty, seq, NackReason::WrongSession, codes::NONCE_FIELD);
                        return;
                    }
                    self.last_feed_us = now_us;
                }
                self.send_ack(ty, seq);
            }
            Command::Disarm => {
                if self.armed {
                    self.disarm(DisarmReason::Host, now_us, count);
                }
                self.send_ack(ty, seq);
            }
            Command::Stop => {
                if self.armed {
                    self.select_idle();
                    self.v_applied = 0.0;
                }
                self.send_ack(ty, seq);
            }
            Command::ZeroEncoder => {
                if self.armed {
                    self.send_nack(ty, seq, NackReason::NotDisarmed, codes::NO_FIELD);
                } else {
                    self.zero_offset = raw_count;
                    self.vel_prev = None;
                    self.send_ack(ty, seq);
                }
            }
            Command::SetMode(mode) => self.on_set_mode(seq, mode),
            Command::SetParams(p) => self.on_set_params(seq, p),
            Command::SetRate(r) => self.on_set_rate(seq, r),
        }
    }

    fn on_set_mode(&mut self, seq: u16, mode: Mode) {
        let bound = match mode.loop_kind {
            LoopKind::OpenLoop => self.params.v_limit,
            LoopKind::Velocity => self.cfg.vel_ref_max_rad_s,
            LoopKind::Position => self.cfg.pos_ref_max_rad,
        };
        if let Err((reason, field)) = mode.signal.check(bound, self.rate_hz) {
            self.send_nack(codes::SET_MODE, seq, reason, field);
            return;
        }
        if !self.armed {
            self.send_nack(codes::SET_MODE, seq, NackReason::NotArmed, codes::NO_FIELD);
            return;
        }
        self.mode = mode;
        self.generator = Generator::new(mode.signal, self.ts_s());
        self.stall_since = None;
        self.build_pid();
        self.send_ack(codes::SET_MODE, seq);
    }

    fn on_set_params(&mut self, seq: u16, p: Params) {
        if let Some(field) = Command::SetParams(p).non_finite_field() {
            self.send_nack(codes::SET_PARAMS, seq, NackReason::NotFinite, field);
            return;
        }
        let c = &self.cfg;
        let fields = [p.kp, p.ki, p.kd, p.tf_s, p.ff_pos_v, p.ff_neg_v, p.vel_filter_s, p.v_limit];
        let highs = [c.kp_max, c.ki_max, c.kd_max, 1.0, p.v_limit, p.v_limit, 1.0, c.v_max];
        for (i, (v, hi)) in fields.iter().zip(highs).enumerate() {
            if *v < 0.0 || *v > hi {
                let field = u8::try_from(i).unwrap_or(codes::NO_FIELD);
                self.send_nack(codes::SET_PARAMS, seq, NackReason::OutOfRange, field);
                return;
            }
        }
        if !(p.v_limit > 0.0) {
            self.send_nack(
                codes::SET_PARAMS,
                seq,
                NackReason::OutOfRange,
                codes::set_params_field::V_LIMIT,
            );
            return;
        }
        if !(100..=2000).contains(&p.heartbeat_timeout_ms) {
            self.send_nack(
                codes::SET_PARAMS,
                seq,
                NackReason::OutOfRange,
                codes::set_params_field::HEARTBEAT,
            );
            return;
        }
        self.params = p;
        // The controller keeps its state (live tuning): only its gains change.
        self.retune_pid();
        self.send_ack(codes::SET_PARAMS, seq);
    }

    fn on_set_rate(&mut self, seq: u16, r: RateConfig) {
        if !self.cfg.rates.contains(r.rate_hz) {
            self.send_nack(
                codes::SET_RATE,
                seq,
                NackReason::UnsupportedRate,
                codes::set_rate_field::RATE,
            );
            return;
        }
        if r.samples_per_batch < 1 || r.samples_per_batch > self.cfg.max_batch {
            self.send_nack(
                codes::SET_RATE,
                seq,
                NackReason::OutOfRange,
                codes::set_rate_field::BATCH,
            );
            return;
        }
        if !r.fits_link(self.cfg.baud) {
            self.send_nack(codes::SET_RATE, seq, NackReason::LinkBudget, codes::NO_FIELD);
            return;
        }
        if r.rate_hz != self.rate_hz && self.armed {
            self.send_nack(
                codes::SET_RATE,
                seq,
                NackReason::NotDisarmed,
                codes::set_rate_field::RATE,
            );
            return;
        }
        self.flush_batch();
        self.batch_size = r.samples_per_batch;
        self.divider = r.stream_divider;
        self.divider_count = 0;
        if r.rate_hz != self.rate_hz {
            self.rate_hz = r.rate_hz;
            self.ts_us = 1_000_000 / u64::from(r.rate_hz.max(1));
            self.vel_prev = None;
            self.generator = Generator::new(self.mode.signal, self.ts_s());
            self.build_pid();
        }
        self.send_ack(codes::SET_RATE, seq);
    }

    // -----------------------------------------------------------------------------------------
    // Control

    fn ts_s(&self) -> f64 {
        self.ts_us as f64 * 1e-6
    }

    fn pid_config(&self) -> PidConfig {
        let p = &self.params;
        let lim = f64::from(p.v_limit);
        PidConfig {
            kp: f64::from(p.kp),
            ki: if self.mode.loop_kind == LoopKind::Velocity { f64::from(p.ki) } else { 0.0 },
            kd: if self.mode.loop_kind == LoopKind::Position { f64::from(p.kd) } else { 0.0 },
            tf: f64::from(p.tf_s),
            ts: self.ts_s(),
            u_min: -lim,
            u_max: lim,
        }
    }

    /// A controller at rest for the current mode and parameters.
    fn build_pid(&mut self) {
        self.pid = Pid::new(self.pid_config()).ok();
    }

    /// New gains while running: the controller keeps its integral and filter state (section
    /// 5.3 of the protocol), exactly as the firmware's `Pid::set_gains` does.
    fn retune_pid(&mut self) {
        let cfg = self.pid_config();
        match self.pid.as_mut() {
            Some(pid) if pid.config() != &cfg => {
                if pid.retune(cfg).is_err() {
                    self.pid = None;
                }
            }
            Some(_) => {}
            None => self.build_pid(),
        }
    }

    fn select_idle(&mut self) {
        self.mode = idle_mode();
        self.generator = Generator::new(self.mode.signal, self.ts_s());
        self.stall_since = None;
        self.build_pid();
    }

    fn disarm(&mut self, reason: DisarmReason, now_us: u64, _count: i32) {
        self.v_applied = 0.0;
        self.armed = false;
        self.nonce = 0;
        self.disarm_reason = reason;
        self.select_idle();
        self.send_status(now_us);
    }

    /// One loop tick at `now_us` with the encoder at `raw_count`. Returns the voltage the bridge
    /// must apply and whether it is enabled.
    pub fn tick(&mut self, now_us: u64, raw_count: i32) -> (f32, bool) {
        let count = raw_count.wrapping_sub(self.zero_offset);
        let w = self.velocity_update(count);
        let mut r = 0.0_f64;
        let mut v = 0.0_f64;
        let mut clamped = false;
        if self.armed {
            r = self.generator.sample();
            let u = match (self.mode.loop_kind, self.pid.as_mut()) {
                (LoopKind::OpenLoop, _) => r,
                (LoopKind::Velocity, Some(pid)) => pid.update(r, f64::from(w)),
                (LoopKind::Position, Some(pid)) => {
                    pid.update(r, f64::from(count) * self.rad_per_count)
                }
                (_, None) => 0.0,
            };
            let lim = f64::from(self.params.v_limit);
            clamped = self.mode.loop_kind != LoopKind::OpenLoop && u.abs() >= lim;
            if u > 0.0 {
                v = u + f64::from(self.params.ff_pos_v);
            } else if u < 0.0 {
                v = u - f64::from(self.params.ff_neg_v);
            }
            if v > lim || v < -lim {
                v = v.clamp(-lim, lim);
                clamped = true;
            }
            if !v.is_finite() {
                self.disarm(DisarmReason::Fault, now_us, count);
                v = 0.0;
                r = 0.0;
            } else if self.stalled(now_us, v, count) {
                self.stall_trips = self.stall_trips.wrapping_add(1);
                self.disarm(DisarmReason::Stall, now_us, count);
                v = 0.0;
                r = 0.0;
            }
        }
        self.v_applied = v as f32;
        if self.divider != 0 {
            self.divider_count = self.divider_count.saturating_add(1);
            if self.divider_count >= self.divider {
                self.divider_count = 0;
                let sample = Sample {
                    t_us: (now_us as u32).wrapping_add(self.cfg.micros_at_boot),
                    v_applied: self.v_applied,
                    count,
                    velocity: if w.is_finite() { w } else { 0.0 },
                    setpoint: if r.is_finite() { r as f32 } else { 0.0 },
                };
                self.add_sample(sample, clamped);
            }
        }
        if now_us.saturating_sub(self.last_status_us) >= STATUS_PERIOD_US {
            self.send_status(now_us);
        }
        (self.v_applied, self.armed)
    }

    fn velocity_update(&mut self, count: i32) -> f32 {
        let prev = self.vel_prev.unwrap_or_else(|| {
            self.vel_w = 0.0;
            count
        });
        self.vel_prev = Some(count);
        let dtheta = count.wrapping_sub(prev) as f32 * self.rad_per_count as f32;
        let t = self.params.vel_filter_s;
        let ts = self.ts_s() as f32;
        self.vel_w = (t * self.vel_w + dtheta) / (t + ts);
        self.vel_w
    }

    fn stalled(&mut self, now_us: u64, v: f64, count: i32) -> bool {
        if !(v.abs() > f64::from(self.cfg.stall_threshold_v)) {
            self.stall_since = None;
            return false;
        }
        match self.stall_since {
            Some((since, c)) if c == count => now_us.saturating_sub(since) > STALL_WINDOW_US,
            _ => {
                self.stall_since = Some((now_us, count));
                false
            }
        }
    }

    // -----------------------------------------------------------------------------------------
    // Streaming and sending

    fn add_sample(&mut self, sample: Sample, clamped: bool) {
        if self.batch.push(sample).is_err() {
            self.flush_batch();
            let _ = self.batch.push(sample);
        }
        let mut flags = self.batch.flags.0;
        if clamped {
            flags |= BatchFlags::CLAMPED;
        }
        if self.armed {
            flags |= BatchFlags::ARMED;
        } else {
            flags &= !BatchFlags::ARMED;
        }
        self.batch.flags = BatchFlags(flags);
        if self.batch.len() >= usize::from(self.batch_size) {
            self.flush_batch();
        }
    }

    fn flush_batch(&mut self) {
        if self.batch.is_empty() {
            return;
        }
        let mut batch = core::mem::replace(&mut self.batch, SampleBatch::new(0, BatchFlags(0)));
        batch.batch_seq = self.batch_seq;
        self.batch_seq = self.batch_seq.wrapping_add(1);
        if self.tx.len() > TX_LIMIT {
            self.tx_overruns = self.tx_overruns.wrapping_add(1);
            self.dropped = true;
            return;
        }
        if self.dropped {
            batch.flags = BatchFlags(batch.flags.0 | BatchFlags::DROPPED_BEFORE);
        }
        self.dropped = false;
        self.send(&Event::Samples(batch));
    }

    fn send(&mut self, event: &Event) {
        let mut buf = [0_u8; MAX_WIRE];
        if let Ok(n) = encode(event, self.tx_seq, &mut buf) {
            self.tx.extend_from_slice(buf.get(..n).unwrap_or_default());
            self.tx_seq = self.tx_seq.wrapping_add(1);
        }
    }

    fn send_ack(&mut self, msg_type: u8, seq: u16) {
        self.send(&Event::Ack(Ack { seq, msg_type }));
    }

    fn send_nack(&mut self, msg_type: u8, seq: u16, reason: NackReason, field: u8) {
        self.nacks_sent = self.nacks_sent.wrapping_add(1);
        self.send(&Event::Nack(Nack { seq, msg_type, reason, field }));
    }

    fn send_hello(&mut self) {
        let c = self.cfg;
        let hello = DeviceHello {
            protocol: codes::PROTOCOL_VERSION,
            board: Board::Simulated,
            firmware: FIRMWARE,
            max_batch: c.max_batch,
            rates: c.rates,
            counts_per_rev: c.counts_per_rev,
            supply_v: c.supply_v,
            v_max: c.v_max,
            kp_max: c.kp_max,
            ki_max: c.ki_max,
            kd_max: c.kd_max,
            vel_ref_max_rad_s: c.vel_ref_max_rad_s,
            pos_ref_max_rad: c.pos_ref_max_rad,
            baud: c.baud,
            rate_hz: self.rate_hz,
            heartbeat_timeout_ms: self.params.heartbeat_timeout_ms,
        };
        self.send(&Event::Hello(hello));
    }

    fn send_status(&mut self, now_us: u64) {
        self.last_status_us = now_us;
        let s = self.status(now_us);
        self.send(&Event::Status(s));
    }
}
