//! The host side of a bench link, without any I/O: bytes and clicks in, bytes and notices out.
//!
//! The page feeds it what the link delivers ([`Session::on_bytes`]), the heartbeat worker's
//! ticks ([`Session::tick`]) and the student's actions, and sends whatever
//! [`Session::take_outbox`] returns. The same code runs against a real port and against the
//! virtual bench, and natively in the tests below.
//!
//! Safety rules it keeps (`docs/protocol.md` section 3):
//! - it arms only when asked ([`Session::arm`]), and a new connection always starts without a
//!   session: **reconnecting never re-arms**;
//! - heartbeats go out only for the session it opened, and stop as soon as the device reports
//!   that it disarmed (watchdog, stall, another tab);
//! - `Stop` and `Disarm` are sent whenever a link is open, armed or not.

use std::collections::VecDeque;

use loopbook_protocol::{
    Board, Command, CountTracker, Decoder, DeviceHello, DisarmReason, Event, FrameError, MAX_WIRE,
    Message, Nack, NackReason, RateConfig, Sample, SeqCheck, Status, codes, encode,
};

use super::experiment::Experiment;
use super::recording::{Counters, Point, RecState, Recording};

/// How long the live scope keeps samples, s.
pub const SCOPE_S: f64 = 10.0;
/// After a `Hello`, the page is silent at least this long before it asks again, ms, and the
/// silences grow (half the time waited so far, when that is longer). A board that resets as
/// its port opens is in its bootloader meanwhile, and the Mega 2560's stk500v2 bootloader, once
/// it has received a byte, leaves for the sketch only after about 3 s without one
/// (`recchar_timeout` in Arduino's `stk500boot.c`): a `Hello` every 500 ms would keep it there
/// for ever, and growing silences let it go even on a slowed clock (a simulated board on a busy
/// machine). The firmware announces itself once it starts, unasked.
const HELLO_QUIET_MS: f64 = 4000.0;
/// After this long without a `DeviceHello`, the student is told what to check, ms.
const HELLO_PATIENCE_MS: f64 = 5000.0;
/// Commands whose answer is still awaited (older ones are forgotten).
const PENDING_MAX: usize = 32;
/// Samples a recording holds at most (83 min at 200 Hz, about 50 MB): then it stops by itself.
pub const RECORDING_MAX: usize = 1_000_000;

/// Where the link is.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkState {
    /// No link.
    Idle,
    /// The link is open; waiting for the device's `DeviceHello` (a board resets when its port
    /// opens and takes up to 3 s).
    Waiting { since_ms: f64, last_hello_ms: f64, warned: bool },
    /// The device answered; commands may flow.
    Ready,
    /// The link broke (cable pulled, device gone) or the device cannot be used; the text says
    /// why.
    Lost(String),
}

/// How a notice is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info,
    Warn,
    Error,
}

/// A message for the student.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Notice {
    pub level: Level,
    pub text: String,
}

/// The host side of one page's bench link.
#[derive(Debug)]
pub struct Session {
    state: LinkState,
    decoder: Decoder<Event>,
    seq: u16,
    outbox: Vec<u8>,
    notices: Vec<Notice>,
    hello: Option<DeviceHello>,
    status: Option<Status>,
    /// The session this page opened, once the device acknowledged it.
    nonce: Option<u32>,
    /// An `Arm` sent and not yet answered: (seq, nonce).
    arming: Option<(u16, u32)>,
    pending: VecDeque<(u16, u8)>,
    running: Option<Experiment>,
    // Sample stream.
    tracker: CountTracker,
    last_batch: Option<u16>,
    last_t_us: Option<u32>,
    clock_us: u64,
    lost_batches: u32,
    samples: u64,
    scope: VecDeque<Point>,
    recording: Option<Recording>,
    wrong_version: Option<u8>,
    /// A `SetRate` sent and not answered yet: its sequence number and loop rate.
    rate_change: Option<(u16, u16)>,
}

impl Default for Session {
    fn default() -> Self {
        Self::new()
    }
}

/// The board's name for a student.
pub fn board_name(b: Board) -> &'static str {
    match b {
        Board::HexaMotor => "HexaMotor (MKR Zero + MKR Motor Carrier)",
        Board::Uno => "Arduino Uno + H-bridge",
        Board::Mega => "Arduino Mega + H-bridge",
        Board::Simulated => "virtual bench (simulated HexaMotor)",
        Board::Other => "other board",
    }
}

fn command_name(msg_type: u8) -> &'static str {
    match msg_type {
        codes::HELLO => "Hello",
        codes::ARM => "Arm",
        codes::DISARM => "Disarm",
        codes::STOP => "Stop",
        codes::HEARTBEAT => "Heartbeat",
        codes::SET_MODE => "the experiment",
        codes::SET_PARAMS => "the gains and limits",
        codes::SET_RATE => "the sample rate",
        codes::ZERO_ENCODER => "Zero encoder",
        codes::GET_STATUS => "Status",
        _ => "a command",
    }
}

fn field_name(msg_type: u8, field: u8) -> Option<&'static str> {
    let names: &[&str] = match msg_type {
        codes::SET_MODE => {
            &["loop", "signal", "first value", "second value", "third value", "fourth value"]
        }
        codes::SET_PARAMS => &[
            "Kp",
            "Ki",
            "Kd",
            "derivative filter",
            "feed-forward (+)",
            "feed-forward (−)",
            "velocity filter",
            "voltage limit",
            "watchdog timeout",
        ],
        codes::SET_RATE => &["loop rate", "samples per batch", "stream divider"],
        _ => &[],
    };
    names.get(usize::from(field)).copied()
}

fn reason_text(r: NackReason) -> &'static str {
    match r {
        NackReason::UnsupportedVersion => "the device speaks another protocol version",
        NackReason::UnknownType => "the device does not know this command",
        NackReason::BadLength | NackReason::BadEnum => "the device could not read the command",
        NackReason::NotFinite => "a value is not a number",
        NackReason::OutOfRange => "a value is outside the rig's limits",
        NackReason::NotArmed => "the motor is not armed: press Arm first",
        NackReason::NotDisarmed => "this needs the motor disarmed",
        NackReason::WrongSession => "another page holds the session",
        NackReason::AlreadyArmed => "the device is armed by another page",
        NackReason::UnsupportedRate => "the board does not support this loop rate",
        NackReason::LinkBudget => "the sample stream would not fit this link",
    }
}

/// The stream at loop rate `rate_hz`: every tick if the link carries it, else every second,
/// third… tick.
fn stream_config(h: &DeviceHello, rate_hz: u16) -> RateConfig {
    (1..=8)
        .map(|d| RateConfig::recommended(rate_hz, d))
        .map(|c| RateConfig { samples_per_batch: c.samples_per_batch.min(h.max_batch.max(1)), ..c })
        .find(|c| c.fits_link(h.baud))
        .unwrap_or(RateConfig::recommended(rate_hz, 8))
}

impl Session {
    /// A session with no link.
    pub fn new() -> Self {
        Session {
            state: LinkState::Idle,
            decoder: Decoder::new(),
            seq: 0,
            outbox: Vec::new(),
            notices: Vec::new(),
            hello: None,
            status: None,
            nonce: None,
            arming: None,
            pending: VecDeque::new(),
            running: None,
            tracker: CountTracker::new(979.62),
            last_batch: None,
            last_t_us: None,
            clock_us: 0,
            lost_batches: 0,
            samples: 0,
            scope: VecDeque::new(),
            recording: None,
            wrong_version: None,
            rate_change: None,
        }
    }

    // -----------------------------------------------------------------------------------------
    // What the page reads

    pub fn state(&self) -> &LinkState {
        &self.state
    }

    /// A link is open (waiting or ready).
    pub fn connected(&self) -> bool {
        matches!(self.state, LinkState::Waiting { .. } | LinkState::Ready)
    }

    pub fn ready(&self) -> bool {
        self.state == LinkState::Ready
    }

    pub fn hello(&self) -> Option<&DeviceHello> {
        self.hello.as_ref()
    }

    pub fn status(&self) -> Option<&Status> {
        self.status.as_ref()
    }

    /// Armed by this page (the device acknowledged our `Arm` and has not disarmed since).
    pub fn armed(&self) -> bool {
        self.nonce.is_some()
    }

    pub fn samples_received(&self) -> u64 {
        self.samples
    }

    pub fn running(&self) -> Option<&Experiment> {
        self.running.as_ref()
    }

    /// The live samples (the last [`SCOPE_S`] seconds).
    pub fn scope(&self) -> &VecDeque<Point> {
        &self.scope
    }

    pub fn recording(&self) -> Option<&Recording> {
        self.recording.as_ref()
    }

    pub fn recording_mut(&mut self) -> Option<&mut Recording> {
        self.recording.as_mut()
    }

    /// Every counter the status line shows.
    pub fn counters(&self) -> Counters {
        let st = self.decoder.stats();
        let dev = self.status;
        Counters {
            crc_errors: st.crc,
            framing_errors: st
                .cobs
                .wrapping_add(st.too_short)
                .wrapping_add(st.oversize)
                .wrapping_add(st.wrong_version)
                .wrapping_add(st.unknown_type)
                .wrapping_add(st.bad_length)
                .wrapping_add(st.bad_value),
            seq_gaps: st.seq_gaps,
            lost_frames: st.seq_lost,
            lost_batches: self.lost_batches,
            watchdog_trips: dev.map_or(0, |s| s.watchdog_trips),
            overruns: dev.map_or(0, |s| s.tx_overruns.wrapping_add(s.loop_overruns)),
        }
    }

    /// Bytes to send now.
    pub fn take_outbox(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.outbox)
    }

    /// Messages for the student since the last call.
    pub fn take_notices(&mut self) -> Vec<Notice> {
        std::mem::take(&mut self.notices)
    }

    fn notice(&mut self, level: Level, text: impl Into<String>) {
        self.notices.push(Notice { level, text: text.into() });
    }

    fn send(&mut self, cmd: &Command) -> u16 {
        let seq = self.seq;
        self.seq = self.seq.wrapping_add(1);
        let mut buf = [0_u8; MAX_WIRE];
        if let Ok(n) = encode(cmd, seq, &mut buf) {
            self.outbox.extend_from_slice(buf.get(..n).unwrap_or_default());
        }
        let ty = cmd.msg_type();
        if !matches!(cmd, Command::Heartbeat { .. } | Command::Hello | Command::GetStatus) {
            if self.pending.len() >= PENDING_MAX {
                self.pending.pop_front();
            }
            self.pending.push_back((seq, ty));
        }
        seq
    }

    // -----------------------------------------------------------------------------------------
    // The link

    /// The link just opened: forget the previous device and its session, terminate any partial
    /// frame at the device with a lone 0x00, and ask who is there.
    pub fn link_opened(&mut self, now_ms: f64) {
        self.decoder = Decoder::new();
        self.hello = None;
        self.status = None;
        self.nonce = None;
        self.arming = None;
        self.pending.clear();
        self.running = None;
        self.last_batch = None;
        self.last_t_us = None;
        self.lost_batches = 0;
        self.wrong_version = None;
        self.tracker.reset();
        self.scope.clear();
        self.outbox.clear();
        self.outbox.push(0);
        self.send(&Command::Hello);
        self.state = LinkState::Waiting { since_ms: now_ms, last_hello_ms: now_ms, warned: false };
    }

    /// The student closed the link.
    pub fn link_closed(&mut self) {
        if let Some(r) = self.recording.as_mut().filter(|r| r.running()) {
            r.state = RecState::Stopped;
        }
        self.freeze_counters();
        self.state = LinkState::Idle;
        self.nonce = None;
        self.arming = None;
        self.running = None;
        self.outbox.clear();
    }

    /// The link broke (a read failed: the cable was pulled or the device vanished). Everything
    /// received so far is kept.
    pub fn link_lost(&mut self, why: &str) {
        if !self.connected() {
            return;
        }
        let recording = self.recording.as_mut().filter(|r| r.running());
        let kept = recording.map(|r| {
            r.state = RecState::Interrupted(why.to_string());
            r.points.len()
        });
        self.freeze_counters();
        self.state = LinkState::Lost(why.to_string());
        self.nonce = None;
        self.arming = None;
        self.running = None;
        self.outbox.clear();
        let mut text = format!(
            "The connection to the bench was lost ({why}). The device's watchdog stops the \
             motor within its timeout."
        );
        if let Some(n) = kept {
            text.push_str(&format!(
                " The recording was interrupted: its {n} samples are kept and can still be \
                 exported."
            ));
        }
        text.push_str(
            " Check the cable, then connect again (the motor will not restart by itself).",
        );
        self.notice(Level::Error, text);
    }

    fn freeze_counters(&mut self) {
        let c = self.counters();
        if let Some(r) = self.recording.as_mut() {
            r.counters = c;
        }
    }

    /// A tick of the heartbeat worker (every 100 ms, also in a hidden tab).
    pub fn tick(&mut self, now_ms: f64) {
        match self.state {
            LinkState::Waiting { since_ms, last_hello_ms, warned } => {
                let gap = HELLO_QUIET_MS.max((last_hello_ms - since_ms) / 2.0);
                if now_ms - last_hello_ms >= gap {
                    self.send(&Command::Hello);
                    self.state = LinkState::Waiting { since_ms, last_hello_ms: now_ms, warned };
                }
                if !warned && now_ms - since_ms >= HELLO_PATIENCE_MS {
                    self.state =
                        LinkState::Waiting { since_ms, last_hello_ms: now_ms, warned: true };
                    let text = match self.wrong_version {
                        Some(v) => format!(
                            "The device speaks protocol version {v}; this page speaks version {}. \
                             Update the firmware (or the page) so that both match.",
                            codes::PROTOCOL_VERSION
                        ),
                        None => "No answer from the device yet. Is the Loopbook firmware on the \
                                 board, and is the baud rate the one it was built for? (A board \
                                 resets when the port opens; that takes up to 3 s.)"
                            .to_string(),
                    };
                    self.notice(Level::Warn, text);
                }
            }
            LinkState::Ready => {
                if let Some(nonce) = self.nonce {
                    self.send(&Command::Heartbeat { nonce });
                }
            }
            LinkState::Idle | LinkState::Lost(_) => {}
        }
        if self.recording.as_ref().is_some_and(Recording::running) {
            self.freeze_counters();
        }
    }

    /// Bytes from the link.
    pub fn on_bytes(&mut self, bytes: &[u8]) {
        if !self.connected() {
            return;
        }
        let mut items = Vec::new();
        for item in self.decoder.push(bytes) {
            items.push(item);
        }
        for item in items {
            match item {
                Ok(frame) => {
                    if frame.seq == SeqCheck::Reset && self.hello.is_some() {
                        self.device_restarted();
                    }
                    self.on_event(frame.message);
                }
                Err(FrameError::WrongVersion { header }) => {
                    if self.wrong_version.is_none() {
                        self.wrong_version = Some(header.version);
                    }
                }
                // Every other fault is counted by the decoder and shown in the status line.
                Err(_) => {}
            }
        }
    }

    /// The device's sequence numbers restarted: it rebooted (for example after a brown-out).
    fn device_restarted(&mut self) {
        self.tracker.reset();
        self.last_batch = None;
        self.last_t_us = None;
        if self.nonce.take().is_some() {
            self.running = None;
            self.notice(
                Level::Warn,
                "The device restarted, so it is disarmed. Arm it again when you are ready.",
            );
        }
    }

    fn on_event(&mut self, e: Event) {
        match e {
            Event::Hello(h) => self.on_hello(h),
            Event::Samples(b) => {
                let jump =
                    self.last_batch.map(|last| b.batch_seq.wrapping_sub(last).wrapping_sub(1));
                self.last_batch = Some(b.batch_seq);
                if let Some(lost) = jump.filter(|&d| d != 0 && d < 0x8000) {
                    self.lost_batches = self.lost_batches.wrapping_add(u32::from(lost));
                    self.tracker.reset();
                } else if b.flags.dropped_before() {
                    self.lost_batches = self.lost_batches.wrapping_add(1);
                    self.tracker.reset();
                }
                for s in b.samples() {
                    self.on_sample(s);
                }
            }
            Event::Status(s) => self.on_status(s),
            Event::Ack(a) => {
                self.pending.retain(|&(seq, _)| seq != a.seq);
                match a.msg_type {
                    codes::ARM => {
                        if let Some((seq, nonce)) = self.arming
                            && seq == a.seq
                        {
                            self.arming = None;
                            self.nonce = Some(nonce);
                            self.notice(
                                Level::Info,
                                "Armed. The motor moves only when you start an experiment.",
                            );
                        }
                    }
                    codes::ZERO_ENCODER => self.tracker.reset(),
                    codes::SET_RATE => {
                        if let Some((seq, rate_hz)) = self.rate_change
                            && seq == a.seq
                        {
                            self.rate_change = None;
                            if let Some(h) = self.hello.as_mut() {
                                h.rate_hz = rate_hz;
                            }
                        }
                    }
                    _ => {}
                }
            }
            Event::Nack(n) => self.on_nack(n),
        }
    }

    fn on_hello(&mut self, h: DeviceHello) {
        if h.protocol != codes::PROTOCOL_VERSION {
            self.state = LinkState::Lost(format!("protocol version {}", h.protocol));
            self.notice(
                Level::Error,
                format!(
                    "This device speaks protocol version {}, but this page speaks version {}. \
                     Update the firmware so that both match.",
                    h.protocol,
                    codes::PROTOCOL_VERSION
                ),
            );
            return;
        }
        let first = self.hello.is_none();
        self.tracker = CountTracker::new(h.counts_per_rev);
        self.last_batch = None;
        self.last_t_us = None;
        self.hello = Some(h);
        if self.state != LinkState::Ready {
            self.state = LinkState::Ready;
        }
        if first {
            self.notice(Level::Info, format!("Connected to the {}.", board_name(h.board)));
        }
        self.rate_change = None;
        self.send(&Command::SetRate(stream_config(&h, h.rate_hz)));
    }

    fn on_sample(&mut self, s: &Sample) {
        let dt_us = self.last_t_us.map_or(0, |t| s.t_us.wrapping_sub(t));
        self.last_t_us = Some(s.t_us);
        self.clock_us = self.clock_us.wrapping_add(u64::from(dt_us));
        let derived = self.tracker.push(s);
        let velocity = derived.and_then(|d| d.velocity_rad_s).filter(|v| v.is_finite());
        let p = Point {
            t_s: self.clock_us as f64 * 1e-6,
            u_v: s.v_applied,
            count: s.count,
            velocity_rad_s: velocity,
            interval_s: if velocity.is_some() { f64::from(dt_us) * 1e-6 } else { 0.0 },
            device_velocity_rad_s: s.velocity,
            setpoint: s.setpoint,
        };
        self.samples = self.samples.wrapping_add(1);
        self.scope.push_back(p);
        while self.scope.front().is_some_and(|f| p.t_s - f.t_s > SCOPE_S) {
            self.scope.pop_front();
        }
        if let Some(r) = self.recording.as_mut().filter(|r| r.running()) {
            r.push(p);
            if r.points.len() >= RECORDING_MAX {
                r.state = RecState::Stopped;
                self.notice(
                    Level::Warn,
                    format!("The recording is full ({RECORDING_MAX} samples) and has stopped."),
                );
            }
        }
    }

    fn on_status(&mut self, s: Status) {
        let ours = self.nonce;
        self.status = Some(s);
        if let Some(nonce) = ours
            && (!s.armed || s.session_nonce != nonce)
        {
            self.nonce = None;
            self.running = None;
            let text = match s.disarm_reason {
                DisarmReason::Watchdog if !s.armed => {
                    "The device's watchdog disarmed the motor: no heartbeat reached it in time \
                     (a loose cable, or a page that stopped running). Arm again to continue."
                }
                DisarmReason::Stall if !s.armed => {
                    "The device disarmed the motor: it was driven hard but did not turn for a \
                     second (blocked wheel or disconnected encoder)."
                }
                DisarmReason::Fault if !s.armed => {
                    "The device disarmed itself after an internal fault."
                }
                DisarmReason::Host if !s.armed => "Disarmed.",
                _ => "The device is no longer armed by this page.",
            };
            let level =
                if s.disarm_reason == DisarmReason::Host { Level::Info } else { Level::Warn };
            self.notice(level, text);
        }
    }

    fn on_nack(&mut self, n: Nack) {
        let Some(pos) = self.pending.iter().position(|&(seq, _)| seq == n.seq) else {
            // Answers to heartbeats and to commands of an earlier connection.
            if n.msg_type == codes::HEARTBEAT && n.reason == NackReason::WrongSession {
                self.nonce = None;
            }
            return;
        };
        self.pending.remove(pos);
        if self.arming.is_some_and(|(seq, _)| seq == n.seq) {
            self.arming = None;
        }
        if n.msg_type == codes::SET_MODE {
            self.running = None;
        }
        if n.msg_type == codes::SET_RATE {
            self.rate_change = None;
        }
        let what = command_name(n.msg_type);
        let field = field_name(n.msg_type, n.field).map(|f| format!(" ({f})")).unwrap_or_default();
        self.notice(
            Level::Warn,
            format!("The device refused {what}: {}{field}.", reason_text(n.reason)),
        );
    }

    // -----------------------------------------------------------------------------------------
    // The student's actions

    /// Opens a session with `nonce` (random, non-zero). Only on an explicit click.
    pub fn arm(&mut self, nonce: u32) {
        if !self.ready() {
            self.notice(Level::Warn, "Connect to a bench first.");
            return;
        }
        if self.nonce.is_some() || self.arming.is_some() {
            return;
        }
        let nonce = if nonce == 0 { 1 } else { nonce };
        let seq = self.send(&Command::Arm { nonce });
        self.arming = Some((seq, nonce));
    }

    /// Ends the session (accepted by the device in every state).
    pub fn disarm(&mut self) {
        if self.connected() {
            self.send(&Command::Disarm);
            self.running = None;
        }
    }

    /// The device's loop rate, Hz (0 before it has said hello).
    pub fn rate_hz(&self) -> u16 {
        self.hello.map_or(0, |h| h.rate_hz)
    }

    /// Asks the device to run its loop at `rate_hz` (and streams as much of it as the link
    /// carries). The rate changes only while disarmed, as the device requires.
    ///
    /// # Errors
    /// No device, an armed motor, or a rate the board does not support, in words for the
    /// student.
    pub fn set_rate(&mut self, rate_hz: u16) -> Result<(), String> {
        let Some(h) = self.hello.filter(|_| self.ready()) else {
            return Err("connect to a bench first".into());
        };
        if h.rate_hz == rate_hz && self.rate_change.is_none() {
            return Ok(());
        }
        if !h.rates.contains(rate_hz) {
            let rates: Vec<String> = h.rates.iter().map(|r| r.to_string()).collect();
            return Err(format!(
                "this board does not run its loop at {rate_hz} Hz (it runs at {} Hz)",
                rates.join(", ")
            ));
        }
        if self.nonce.is_some() || self.arming.is_some() {
            return Err(format!(
                "the bench samples at {} Hz and changes its rate only while disarmed: press \
                 Disarm, then Arm again",
                h.rate_hz
            ));
        }
        let seq = self.send(&Command::SetRate(stream_config(&h, rate_hz)));
        self.rate_change = Some((seq, rate_hz));
        Ok(())
    }

    /// Halts the experiment and stays armed.
    pub fn stop(&mut self) {
        if self.connected() {
            self.send(&Command::Stop);
            self.running = None;
        }
    }

    /// Starts an experiment (the motor must be armed by this page).
    pub fn run(&mut self, e: &Experiment) {
        let Some(hello) = self.hello.filter(|_| self.ready()) else {
            self.notice(Level::Warn, "Connect to a bench first.");
            return;
        };
        if self.nonce.is_none() {
            self.notice(Level::Warn, "Arm the motor first: it moves only while armed.");
            return;
        }
        match e.commands(&hello) {
            Ok(cmds) => {
                for c in &cmds {
                    self.send(c);
                }
                self.running = Some(*e);
                if let Some(r) = self.recording.as_mut().filter(|r| r.running()) {
                    r.label = e.describe();
                }
            }
            Err(why) => self.notice(Level::Warn, format!("Not started: {why}.")),
        }
    }

    /// New gains (and feed-forward) for the running loop, sent as one `SetParams` without a new
    /// `SetMode`: the device keeps the controller's integral (protocol section 5.3), so the
    /// change is bumpless and the signal goes on where it is.
    pub fn retune(&mut self, e: &Experiment) {
        let Some(hello) = self.hello.filter(|_| self.ready()) else { return };
        if self.nonce.is_none() || self.running.is_none() {
            return;
        }
        match e.commands(&hello) {
            Ok([params, _]) => {
                self.send(&params);
                self.running = Some(*e);
            }
            Err(why) => self.notice(Level::Warn, format!("Gains not changed: {why}.")),
        }
    }

    /// Starts a new recording (the previous one is replaced).
    pub fn start_recording(&mut self) {
        let label =
            self.running.map_or_else(|| "no experiment running".to_string(), |e| e.describe());
        self.recording = Some(Recording::start(&label, self.hello));
    }

    /// Stops the recording; its samples stay for export and fitting.
    pub fn stop_recording(&mut self) {
        self.freeze_counters();
        if let Some(r) = self.recording.as_mut().filter(|r| r.running()) {
            r.state = RecState::Stopped;
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;
    use loopbook_protocol::{Ack, SampleBatch, encode_vec};
    use loopbook_virtual_bench::VirtualBench;

    /// A page and a virtual bench joined by bytes, with a clock in ms.
    pub(crate) struct Rig {
        pub(crate) page: Session,
        pub(crate) bench: VirtualBench,
        pub(crate) now_ms: f64,
        pub(crate) notices: Vec<Notice>,
    }

    impl Rig {
        pub(crate) fn connect() -> Self {
            let mut r = Rig {
                page: Session::new(),
                bench: VirtualBench::hexamotor(),
                now_ms: 0.0,
                notices: Vec::new(),
            };
            r.page.link_opened(0.0);
            r.run_ms(100.0);
            r
        }

        pub(crate) fn flush(&mut self) {
            let out = self.page.take_outbox();
            if !out.is_empty() {
                self.bench.write(&out);
            }
            self.notices.extend(self.page.take_notices());
        }

        /// Runs in 10 ms slices, with a worker tick every 100 ms.
        pub(crate) fn run_ms(&mut self, ms: f64) {
            let end = self.now_ms + ms;
            while self.now_ms < end {
                self.now_ms += 10.0;
                self.bench.advance_to((self.now_ms * 1000.0) as u64);
                let bytes = self.bench.read();
                self.page.on_bytes(&bytes);
                if (self.now_ms as u64).is_multiple_of(100) {
                    self.page.tick(self.now_ms);
                }
                self.flush();
            }
        }

        fn said(&self, part: &str) -> bool {
            self.notices.iter().any(|n| n.text.contains(part))
        }
    }

    #[test]
    fn connecting_reads_the_device_and_starts_the_stream_disarmed() {
        let mut r = Rig::connect();
        assert!(r.page.ready());
        assert_eq!(r.page.hello().unwrap().counts_per_rev, 979.62);
        assert!(r.said("Connected to the virtual bench"));
        r.run_ms(500.0);
        assert!(r.page.scope().len() > 90, "{}", r.page.scope().len());
        assert!(!r.page.armed() && !r.bench.device().armed());
        assert_eq!(r.page.counters(), Counters::default());
    }

    #[test]
    fn arming_needs_a_click_and_heartbeats_keep_it() {
        let mut r = Rig::connect();
        r.run_ms(2000.0);
        assert!(!r.bench.device().armed(), "never armed by itself");
        r.page.arm(0xABCD);
        r.flush();
        r.run_ms(20.0);
        assert!(r.page.armed() && r.bench.device().armed());
        // The worker's heartbeats keep the session past many watchdog periods.
        r.run_ms(3000.0);
        assert!(r.bench.device().armed());
        assert_eq!(r.page.counters().watchdog_trips, 0);
        r.page.disarm();
        r.flush();
        r.run_ms(20.0);
        assert!(!r.page.armed() && !r.bench.device().armed());
    }

    #[test]
    fn a_recorded_step_fits_the_rig() {
        let mut r = Rig::connect();
        r.page.arm(7);
        r.flush();
        r.run_ms(50.0);
        r.page.start_recording();
        r.page.run(&Experiment::STEP_0_7);
        r.flush();
        r.run_ms(3000.0);
        r.page.stop_recording();
        let rec = r.page.recording().unwrap();
        assert_eq!(rec.state, RecState::Stopped);
        assert!(rec.points.len() > 580, "{}", rec.points.len());
        assert_eq!(rec.label, "open loop, step 0 → 7 V at 1 s");
        let f = rec.fit_step().unwrap().fit;
        assert!((f.k - 2.42).abs() < 0.1 * 2.42, "{f:?}");
        assert!((f.tau_s - 0.0705).abs() < 0.1 * 0.0705, "{f:?}");
    }

    #[test]
    fn a_refused_experiment_is_explained() {
        let mut r = Rig::connect();
        r.page.run(&Experiment::STEP_0_7);
        assert!(r.page.take_notices()[0].text.contains("Arm the motor first"));
        assert!(r.page.take_outbox().is_empty());
        // The device's own refusal is reported too (sent behind the page's back).
        r.page.arm(9);
        r.flush();
        r.run_ms(20.0);
        let seq = r.page.send(&Command::SetMode(loopbook_protocol::Mode {
            loop_kind: loopbook_protocol::LoopKind::OpenLoop,
            signal: loopbook_protocol::Signal::Constant { level: 30.0 },
        }));
        assert!(seq > 0);
        r.flush();
        r.run_ms(20.0);
        assert!(r.said("The device refused the experiment: a value is outside the rig's limits"));
    }

    #[test]
    fn the_watchdog_disarm_is_noticed_and_heartbeats_stop() {
        let mut r = Rig::connect();
        r.page.arm(3);
        r.flush();
        r.run_ms(50.0);
        // The page stops ticking (a frozen tab): only bytes flow.
        for _ in 0..80 {
            r.now_ms += 10.0;
            r.bench.advance_to((r.now_ms * 1000.0) as u64);
            let b = r.bench.read();
            r.page.on_bytes(&b);
            r.flush();
        }
        assert!(!r.bench.device().armed());
        assert!(!r.page.armed());
        assert!(r.said("watchdog disarmed the motor"));
        assert_eq!(r.page.counters().watchdog_trips, 1);
        // Ticks resume, but no heartbeat (and no arm) is sent for the dead session.
        r.run_ms(300.0);
        assert!(!r.bench.device().armed());
    }

    #[test]
    fn a_pulled_cable_keeps_every_sample() {
        let mut r = Rig::connect();
        r.page.arm(5);
        r.flush();
        r.run_ms(50.0);
        r.page.start_recording();
        r.page.run(&Experiment::STEP_0_7);
        r.flush();
        r.run_ms(1500.0);
        let before = r.page.recording().unwrap().points.len();
        r.page.link_lost("NetworkError: The device has been lost.");
        let n = r.page.take_notices();
        assert!(n[0].text.contains("connection to the bench was lost"));
        assert!(n[0].text.contains(&format!("its {before} samples are kept")));
        let rec = r.page.recording().unwrap();
        assert!(matches!(rec.state, RecState::Interrupted(_)));
        assert_eq!(rec.points.len(), before);
        // Bytes that still arrive are ignored, nothing is sent, and reconnecting starts
        // disarmed with the interrupted recording still there.
        r.page.on_bytes(&r.bench.read());
        assert_eq!(r.page.recording().unwrap().points.len(), before);
        r.page.tick(5000.0);
        assert!(r.page.take_outbox().is_empty());
        r.page.link_opened(6000.0);
        assert!(!r.page.armed());
        assert_eq!(r.page.recording().unwrap().points.len(), before);
    }

    #[test]
    fn corrupt_frames_are_counted_and_the_stream_goes_on() {
        let mut page = Session::new();
        page.link_opened(0.0);
        let seq = std::cell::Cell::new(0u16);
        let frame = |e: &Event| {
            seq.set(seq.get() + 1);
            encode_vec(e, seq.get()).unwrap()
        };
        let hello = {
            let mut b = VirtualBench::hexamotor();
            let mut d = Decoder::<Event>::new();
            let bytes = b.read();
            let Some(Ok(f)) = d.push(&bytes).next() else { panic!() };
            f.message
        };
        page.on_bytes(&frame(&hello));
        assert!(page.ready());
        let sample = |k: u32| Sample {
            t_us: 5000 * k,
            v_applied: 7.0,
            count: 20 * k as i32,
            velocity: 0.0,
            setpoint: 7.0,
        };
        let batch = |n: u16, k: u32| {
            Event::Samples(
                SampleBatch::from_samples(n, Default::default(), &[sample(k), sample(k + 1)])
                    .unwrap(),
            )
        };
        page.on_bytes(&frame(&batch(0, 0)));
        // Garbage (two frames that are not COBS), then a frame whose CRC is wrong, then the
        // stream again.
        page.on_bytes(&[0x13, 0x37, 0xFF, 0x00, 0x42, 0x00]);
        seq.set(seq.get() + 1);
        page.on_bytes(&bad_crc_frame(&batch(1, 2), seq.get()));
        page.on_bytes(&frame(&batch(2, 4)));
        let c = page.counters();
        assert_eq!(c.crc_errors, 1, "{c:?}");
        assert_eq!(c.framing_errors, 2, "{c:?}");
        assert_eq!(c.lost_batches, 1, "the corrupt batch is missing");
        assert_eq!((c.seq_gaps, c.lost_frames), (1, 1));
        assert_eq!(page.scope().len(), 4);
        // The velocity derivation restarted after the missing batch: no made-up value.
        assert!(page.scope()[2].velocity_rad_s.is_none());
        assert!(page.scope()[3].velocity_rad_s.is_some());
        // An Ack for an unknown command is harmless.
        page.on_bytes(&frame(&Event::Ack(Ack { seq: 999, msg_type: 0x42 })));
    }

    /// A frame of `e` whose CRC is off by one bit, COBS-encoded by hand.
    fn bad_crc_frame(e: &Event, seq: u16) -> Vec<u8> {
        let mut body = [0u8; 256];
        let n = e.encode_body(&mut body).unwrap();
        let [lo, hi] = seq.to_le_bytes();
        let mut decoded = vec![codes::PROTOCOL_VERSION, e.msg_type(), lo, hi];
        decoded.extend_from_slice(&body[..n]);
        let crc = loopbook_protocol::crc16(&decoded) ^ 0x0001;
        decoded.extend_from_slice(&crc.to_le_bytes());
        let mut out = vec![0u8];
        let mut code_at = 0;
        for &b in &decoded {
            if b == 0 {
                out[code_at] = (out.len() - code_at) as u8;
                code_at = out.len();
                out.push(0);
            } else {
                out.push(b);
            }
        }
        out[code_at] = (out.len() - code_at) as u8;
        out.push(0);
        out
    }

    #[test]
    fn a_silent_device_gets_hellos_then_advice() {
        let mut page = Session::new();
        page.link_opened(0.0);
        let first = page.take_outbox();
        assert_eq!(first[0], 0, "a lone delimiter first");
        // Silent while a board that reset on opening may sit in its bootloader…
        for k in 1..40 {
            page.tick(f64::from(k) * 100.0);
        }
        assert!(page.take_outbox().is_empty(), "nothing before 4 s");
        // …then asked again after silences that grow.
        let mut at = Vec::new();
        for k in 40..=300 {
            page.tick(f64::from(k) * 100.0);
            let hellos = Decoder::<Command>::new()
                .push(&page.take_outbox())
                .filter(|f| matches!(f, Ok(f) if f.message == Command::Hello))
                .count();
            if hellos > 0 {
                at.push(k);
            }
        }
        // At 4 s; the advice at 5 s starts a silence of its own; then 4.5 s, then 6.75 s.
        assert_eq!(at, [40, 90, 135, 203], "at 4, 9, 13.5 and 20.3 s");
        let n = page.take_notices();
        assert_eq!(n.len(), 1);
        assert!(n[0].text.contains("No answer from the device yet"));
    }

    #[test]
    fn a_device_of_another_protocol_is_refused() {
        let mut page = Session::new();
        page.link_opened(0.0);
        let mut bench = VirtualBench::hexamotor();
        let mut d = Decoder::<Event>::new();
        let bytes = bench.read();
        let Some(Ok(f)) = d.push(&bytes).next() else { panic!() };
        let Event::Hello(mut h) = f.message else { panic!() };
        h.protocol = 2;
        page.on_bytes(&encode_vec(&Event::Hello(h), 0).unwrap());
        assert!(matches!(page.state(), LinkState::Lost(_)));
        assert!(page.take_notices()[0].text.contains("protocol version 2"));
    }
}
