//! The host side shared by the integration tests: drives a [`VirtualBench`] as the page drives a
//! real bench, bytes in and bytes out through `loopbook_protocol`.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use loopbook_protocol::{
    Command, CountTracker, Decoder, Event, LoopKind, Mode, Nack, NackReason, RateConfig, Sample,
    Signal, Status, encode_vec,
};
use loopbook_virtual_bench::VirtualBench;

// The model of the rig: the one copy of its numbers (docs/platform-notes.md, "The HexaMotor
// bench").
pub use loopbook_virtual_bench::hexamotor::{K_RAD_S_PER_V as K, TAU_S as TAU};
pub const NONCE: u32 = 0xC0FF_EE01;

/// A host: sends commands with its own sequence numbers, reads and decodes everything.
pub struct Host {
    pub bench: VirtualBench,
    pub rx: Decoder<Event>,
    pub seq: u16,
    /// (device time when read, event), in arrival order.
    pub events: Vec<(u64, Event)>,
    pub heartbeat: Option<u32>,
    pub last_beat_us: u64,
}

impl Host {
    pub fn new(bench: VirtualBench) -> Self {
        let mut h = Self {
            bench,
            rx: Decoder::new(),
            seq: 100,
            events: Vec::new(),
            heartbeat: None,
            last_beat_us: 0,
        };
        h.pump();
        h
    }

    pub fn hexamotor() -> Self {
        Self::new(VirtualBench::hexamotor())
    }

    pub fn pump(&mut self) {
        let bytes = self.bench.read();
        let now = self.bench.now_us();
        for f in self.rx.push(&bytes) {
            self.events.push((now, f.expect("the device sends only valid frames").message));
        }
    }

    pub fn send(&mut self, cmd: Command) -> u16 {
        let seq = self.seq;
        self.seq = self.seq.wrapping_add(1);
        self.bench.write(&encode_vec(&cmd, seq).unwrap());
        self.pump();
        seq
    }

    /// The answer to the command sent with `seq`.
    pub fn reply(&self, seq: u16) -> Result<u8, Nack> {
        for (_, e) in &self.events {
            match e {
                Event::Ack(a) if a.seq == seq => return Ok(a.msg_type),
                Event::Nack(n) if n.seq == seq => return Err(*n),
                _ => {}
            }
        }
        panic!("no answer to seq {seq}");
    }

    pub fn nack_of(&mut self, cmd: Command) -> (NackReason, u8) {
        let seq = self.send(cmd);
        let n = self.reply(seq).expect_err("the command should have been refused");
        (n.reason, n.field)
    }

    pub fn ack(&mut self, cmd: Command) {
        let seq = self.send(cmd);
        if let Err(n) = self.reply(seq) {
            panic!("{cmd:?} refused: {n:?}");
        }
    }

    /// Runs to `t_us` in 10 ms slices, with a heartbeat every 100 ms while one is set.
    pub fn run_until(&mut self, t_us: u64) {
        while self.bench.now_us() < t_us {
            let next = (self.bench.now_us() + 10_000).min(t_us);
            self.bench.advance_to(next);
            self.pump();
            if let Some(nonce) = self.heartbeat
                && self.bench.now_us() - self.last_beat_us >= 100_000
            {
                self.last_beat_us = self.bench.now_us();
                self.send(Command::Heartbeat { nonce });
            }
        }
    }

    pub fn statuses(&self) -> Vec<(u64, Status)> {
        self.events
            .iter()
            .filter_map(|(t, e)| match e {
                Event::Status(s) => Some((*t, *s)),
                _ => None,
            })
            .collect()
    }

    pub fn samples(&self) -> Vec<Sample> {
        self.events
            .iter()
            .filter_map(|(_, e)| match e {
                Event::Samples(b) => Some(b.samples().to_vec()),
                _ => None,
            })
            .flatten()
            .collect()
    }

    pub fn arm(&mut self) {
        self.ack(Command::Arm { nonce: NONCE });
        self.heartbeat = Some(NONCE);
        self.last_beat_us = self.bench.now_us();
    }

    pub fn stream(&mut self) {
        self.ack(Command::SetRate(RateConfig::recommended(200, 1)));
    }
}

pub fn open_loop(signal: Signal) -> Command {
    Command::SetMode(Mode { loop_kind: LoopKind::OpenLoop, signal })
}

/// Host velocity from counts and µs (section 8), each value stamped at the midpoint of its
/// interval, with the setpoint of the sample that ends the interval.
pub fn host_velocity(samples: &[Sample], cpr: f32) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut tracker = CountTracker::new(cpr);
    let (mut t, mut w, mut r) = (Vec::new(), Vec::new(), Vec::new());
    let mut t_prev = None;
    for s in samples {
        if let Some(d) = tracker.push(s) {
            if let (Some(v), Some(tp)) = (d.velocity_rad_s, t_prev) {
                t.push(0.5 * (tp + d.t_s));
                w.push(v);
                r.push(f64::from(s.setpoint));
            }
            t_prev = Some(d.t_s);
        }
    }
    (t, w, r)
}
