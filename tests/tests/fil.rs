//! Firmware in the loop: the real Uno build of `firmware/loopbook` runs on simavr
//! (`firmware/sim/fil.c`) against a model of the HexaMotor motor, and this test drives it over
//! the harness's pseudo-terminal with `loopbook-protocol`, exactly as the page would.
//!
//! All timing is simulated time: the samples' `t_us` (the AVR's `micros()`) and the harness's
//! event stamps. Wall-clock timeouts only guard against a hang.
//!
//! The model (firmware/sim/fil.c): `tau dw/dt = -w + K (V - Vc sgn w)`, K = 2.42 rad/s/V,
//! tau = 0.0705 s, Coulomb friction Vc = 0.28 V, stiction 0.32 V, V = PWM duty x 12 V. The
//! tests that compare with it run the same model alongside (`harness_motor`).
//!
//! Four runs, each its own harness process (they run side by side): the main run (boot, step
//! identification, P loop, watchdog, garbage, range checks, stall, 1 kHz, text mode), a run
//! with one corrupted byte on the line, the handout's frequency-response sweep, and its
//! unity-feedback square.
//!
//! Run with `cargo xtask firmware`, which builds the harness and the firmware first. Without
//! them the test is skipped with a message (set `LOOPBOOK_FIL_REQUIRED=1` to make that a
//! failure).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing,
    clippy::float_cmp,
    clippy::cast_precision_loss
)]

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command as Process, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::thread;
use std::time::{Duration, Instant};

use loopbook_protocol::{
    Board, Command, CountTracker, Decoder, DeviceHello, DisarmReason, Event, LoopKind, Mode,
    NackReason, Params, RateConfig, Sample, Signal, SignalKind, Status, encode_vec,
};
use loopbook_virtual_bench::{DcMotor, MotorParams};
use sim_core::ident::{FreqPoint, SineOptions, measure_sine};

// The model the harness integrates (firmware/sim/fil.c).
const K: f64 = 2.42;
const TAU: f64 = 0.0705;
const V_COULOMB: f64 = 0.28;
const V_STICTION: f64 = 0.32;
const SUPPLY_V: f64 = 12.0;
const CPR: f64 = 979.62;
/// The harness reads the 8-bit duty of timer 1: one step of the applied voltage, V.
const PWM_STEP_V: f64 = SUPPLY_V / 255.0;

const WALL_LIMIT: Duration = Duration::from_secs(120);

/// Writes past libtest's output capture, so that the figures appear in CI logs.
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn path_from_env(var: &str, default: &str) -> PathBuf {
    std::env::var_os(var).map_or_else(|| root().join(default), PathBuf::from)
}

#[derive(Debug, Clone)]
enum HarnessEvent {
    Pty(String),
    Pwm { t_us: u64, v: f64 },
    Rx0 { t_us: u64 },
    Locked { t_us: u64 },
    End(String),
}

fn field(line: &str, key: &str) -> Option<f64> {
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
        .and_then(|v| v.parse().ok())
}

fn parse_event(line: &str) -> Option<HarnessEvent> {
    let t = || field(line, "t_us").map(|t| t as u64);
    match line.split_whitespace().next()? {
        "pty" => Some(HarnessEvent::Pty(line.split_whitespace().nth(1)?.to_string())),
        "pwm" => Some(HarnessEvent::Pwm { t_us: t()?, v: field(line, "v")? }),
        "rx0" => Some(HarnessEvent::Rx0 { t_us: t()? }),
        "locked" => Some(HarnessEvent::Locked { t_us: t()? }),
        "end" => Some(HarnessEvent::End(line.to_string())),
        _ => None,
    }
}

/// One harness process and the host side of its serial link.
struct Bench {
    child: Child,
    stdin: Option<ChildStdin>,
    port: File,
    bytes: Receiver<Vec<u8>>,
    harness: Receiver<HarnessEvent>,
    decoder: Decoder<Event>,
    seq: u16,
    /// Every sample received, in order.
    samples: Vec<Sample>,
    /// Every other event, in order.
    events: Vec<Event>,
    /// Every byte received, for the text mode.
    raw: Vec<u8>,
    pwm: Vec<(u64, f64)>,
    rx0: Vec<u64>,
    locked_at: Option<u64>,
    /// The session nonce to send heartbeats for, every 100 ms of simulated time.
    heartbeat: Option<u32>,
    last_heartbeat_t: u32,
    started: Instant,
    /// Prefix of the decoder's log lines, naming the run.
    label: String,
}

impl Bench {
    /// Starts the harness on `elf` with extra harness options (`firmware/sim/fil.c`).
    fn start(harness: &Path, elf: &Path, options: &[&str]) -> Self {
        let mut child = Process::new(harness)
            .arg(elf)
            .args(options)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", harness.display()));
        let stdout = child.stdout.take().unwrap();
        let (htx, harness_rx) = channel();
        thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if let Some(ev) = parse_event(&line)
                    && htx.send(ev).is_err()
                {
                    break;
                }
            }
        });
        let pty = loop {
            match harness_rx.recv_timeout(Duration::from_secs(30)) {
                Ok(HarnessEvent::Pty(p)) => break p,
                Ok(_) => {}
                Err(e) => panic!("the harness did not announce its pty: {e}"),
            }
        };
        let port = OpenOptions::new().read(true).write(true).open(&pty).unwrap();
        let mut reader = port.try_clone().unwrap();
        let (btx, bytes) = channel();
        thread::spawn(move || {
            let mut buf = [0_u8; 4096];
            loop {
                match reader.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => {
                        if btx.send(buf[..n].to_vec()).is_err() {
                            break;
                        }
                    }
                }
            }
        });
        let stdin = child.stdin.take();
        Self {
            child,
            stdin,
            port,
            bytes,
            harness: harness_rx,
            decoder: Decoder::new(),
            seq: 0x4000,
            samples: Vec::new(),
            events: Vec::new(),
            raw: Vec::new(),
            pwm: Vec::new(),
            rx0: Vec::new(),
            locked_at: None,
            heartbeat: None,
            last_heartbeat_t: 0,
            started: Instant::now(),
            label: std::iter::once("fil")
                .chain(options.iter().copied())
                .collect::<Vec<_>>()
                .join(" "),
        }
    }

    fn check_wall(&self) {
        assert!(
            self.started.elapsed() < WALL_LIMIT,
            "the firmware-in-the-loop run took more than {WALL_LIMIT:?} of wall time"
        );
    }

    fn write(&mut self, bytes: &[u8]) {
        self.port.write_all(bytes).unwrap();
        self.port.flush().unwrap();
    }

    fn send(&mut self, cmd: &Command) -> u16 {
        let seq = self.seq;
        self.seq = self.seq.wrapping_add(1);
        let wire = encode_vec(cmd, seq).unwrap();
        self.write(&wire);
        seq
    }

    fn harness_command(&mut self, line: &str) {
        if let Some(stdin) = self.stdin.as_mut() {
            writeln!(stdin, "{line}").unwrap();
            stdin.flush().unwrap();
        }
    }

    /// Simulated time of the newest sample, µs.
    fn now(&self) -> u32 {
        self.samples.last().map_or(0, |s| s.t_us)
    }

    /// Takes in whatever arrived within `wait`, and sends the heartbeat if one is due.
    fn pump(&mut self, wait: Duration) {
        self.check_wall();
        match self.bytes.recv_timeout(wait) {
            Ok(chunk) => self.decode(&chunk),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => panic!("the harness closed the serial port"),
        }
        while let Ok(chunk) = self.bytes.try_recv() {
            self.decode(&chunk);
        }
        while let Ok(ev) = self.harness.try_recv() {
            match ev {
                HarnessEvent::Pwm { t_us, v } => self.pwm.push((t_us, v)),
                HarnessEvent::Rx0 { t_us } => self.rx0.push(t_us),
                HarnessEvent::Locked { t_us } => self.locked_at = Some(t_us),
                HarnessEvent::End(l) => panic!("the harness stopped: {l}"),
                HarnessEvent::Pty(_) => {}
            }
        }
        if let Some(nonce) = self.heartbeat
            && self.now().wrapping_sub(self.last_heartbeat_t) >= 100_000
        {
            self.last_heartbeat_t = self.now();
            self.send(&Command::Heartbeat { nonce });
        }
    }

    fn decode(&mut self, chunk: &[u8]) {
        self.raw.extend_from_slice(chunk);
        let mut got = Vec::new();
        for frame in self.decoder.push(chunk) {
            match frame {
                Ok(f) => got.push(f.message),
                Err(e) => say!("{}: host decoder dropped a frame: {e}", self.label),
            }
        }
        for m in got {
            match m {
                Event::Samples(batch) => self.samples.extend_from_slice(batch.samples()),
                other => self.events.push(other),
            }
        }
    }

    /// `None` when every frame the device sent so far reached the host's decoder intact and in
    /// order (its text-mode replies aside); else the decoder's counters.
    fn link_errors(&self) -> Option<String> {
        let s = self.decoder.stats();
        (s.errors() != 0 || s.seq_gaps != 0 || s.seq_resets != 0)
            .then(|| format!("the host decoder dropped or missed frames: {s:?}"))
    }

    fn wait_for<T>(&mut self, what: &str, mut found: impl FnMut(&Self) -> Option<T>) -> T {
        loop {
            if let Some(v) = found(self) {
                return v;
            }
            assert!(self.started.elapsed() < WALL_LIMIT, "timed out waiting for {what}");
            self.pump(Duration::from_millis(20));
        }
    }

    /// Sends a command and returns its answer: Ok(()) for an Ack, Err(reason, field) for a Nack.
    fn request(&mut self, cmd: &Command) -> Result<(), (NackReason, u8)> {
        let from = self.events.len();
        let seq = self.send(cmd);
        self.wait_for("an Ack or Nack", |b| {
            b.events[from..].iter().find_map(|e| match e {
                Event::Ack(a) if a.seq == seq => Some(Ok(())),
                Event::Nack(n) if n.seq == seq => Some(Err((n.reason, n.field))),
                _ => None,
            })
        })
    }

    fn ok(&mut self, cmd: &Command) {
        if let Err(e) = self.request(cmd) {
            panic!("{cmd:?} was refused: {e:?}");
        }
    }

    /// A fresh Status, reflecting everything sent before this call. The device answers in
    /// order, so the answer to GetStatus is the last Status before the DeviceHello that
    /// answers the Hello sent right after it (a periodic Status may come first).
    fn status(&mut self) -> Status {
        let from = self.events.len();
        self.send(&Command::GetStatus);
        self.send(&Command::Hello);
        let hello_at = self.wait_for("the Status answer", |b| {
            b.events[from..].iter().position(|e| matches!(e, Event::Hello(_))).map(|i| from + i)
        });
        self.events[from..hello_at]
            .iter()
            .rev()
            .find_map(|e| match e {
                Event::Status(s) => Some(*s),
                _ => None,
            })
            .expect("GetStatus was not answered before the next command")
    }

    /// The next periodic Status (every 250 ms), without sending anything.
    fn next_status(&mut self) -> Status {
        let from = self.events.len();
        self.wait_for("the periodic Status", |b| {
            b.events[from..].iter().find_map(|e| match e {
                Event::Status(s) => Some(*s),
                _ => None,
            })
        })
    }

    /// Runs until the sample stream has advanced by `dt_us` of simulated time; returns the
    /// index of the first sample of that stretch.
    fn run_for(&mut self, dt_us: u32) -> usize {
        let from = self.samples.len();
        let t0 = self.wait_for("samples", |b| b.samples.get(from).map(|s| s.t_us));
        self.wait_for("simulated time to pass", |b| {
            (b.now().wrapping_sub(t0) >= dt_us).then_some(())
        });
        from
    }

    /// Stops the harness and returns its final report line.
    fn finish(&mut self) -> String {
        self.harness_command("quit");
        loop {
            match self.harness.recv_timeout(Duration::from_secs(30)) {
                Ok(HarnessEvent::End(line)) => return line,
                Ok(_) => {}
                Err(e) => panic!("the harness did not stop: {e}"),
            }
        }
    }

    /// SetParams from the boot defaults, but with a 2 s heartbeat timeout: the host side of this
    /// test shares the machine with the simulator, and only the watchdog stage needs 500 ms.
    fn set_params(&mut self, f: impl FnOnce(&mut Params)) {
        let mut p = Params::boot_defaults(12.0);
        p.heartbeat_timeout_ms = 2000;
        f(&mut p);
        self.ok(&Command::SetParams(p));
    }
}

impl Drop for Bench {
    fn drop(&mut self) {
        drop(self.stdin.take()); // closing stdin stops the harness
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The harness's motor model, for the test to run alongside the firmware: the virtual bench's
/// `DcMotor` integrates the same equations as `firmware/sim/fil.c` (first order, Coulomb
/// friction and stiction, 8-bit PWM on 12 V, 979.62 counts per turn) with the harness's
/// numbers, and without the friction's ripple, which the harness leaves out.
fn harness_motor() -> DcMotor {
    DcMotor::new(MotorParams {
        k_rad_s_per_v: K,
        tau_s: TAU,
        coulomb_v: V_COULOMB,
        stiction_v: V_STICTION,
        ripple_v: 0.0,
        ripple_phase_rad: 0.0,
        supply_v: SUPPLY_V,
        pwm_levels: 255,
        counts_per_rev: CPR,
    })
}

/// The encoder counts the harness's model gives at each sample's tick when it is driven with
/// the voltages the firmware applied (each sample's `v_applied`, held until the next tick),
/// from rest. The firmware reads the encoder before it sets the output, so the count of sample
/// k is the model's angle after the voltages of samples 0..k−1. The firmware sets the bridge a
/// few hundred µs into its tick; the model sets it at the tick, so it leads by that much
/// (0.3 ms is 0.5° at 30 rad/s).
fn model_counts(samples: &[Sample]) -> Vec<i64> {
    let mut m = harness_motor();
    let mut out = vec![i64::from(m.encoder_count())];
    for w in samples.windows(2) {
        m.drive(f64::from(w[0].v_applied), true);
        m.advance(f64::from(w[1].t_us.wrapping_sub(w[0].t_us)) * 1e-6);
        out.push(i64::from(m.encoder_count()));
    }
    out
}

/// Time (s from the first sample), input (the setpoint) and velocity at each interior sample,
/// the velocity as the central difference of `counts` (`c[k+1] − c[k−1]` over the two ticks
/// around sample k, rad/s): centred on the tick, so it adds no phase, and its gain at ω is
/// sin(ωTs)/(ωTs), 0.4 % low at 30 rad/s and 200 Hz (the same for the firmware and the model).
fn central_velocity(samples: &[Sample], counts: &[i64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t0 = samples[0].t_us;
    let t = |k: usize| f64::from(samples[k].t_us.wrapping_sub(t0)) * 1e-6;
    let rad_per_count = std::f64::consts::TAU / CPR;
    let (mut ts, mut u, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for k in 1..samples.len() - 1 {
        ts.push(t(k));
        u.push(f64::from(samples[k].setpoint));
        y.push((counts[k + 1] - counts[k - 1]) as f64 * rad_per_count / (t(k + 1) - t(k - 1)));
    }
    (ts, u, y)
}

/// The raw counts of the samples, unwrapped (differences of the wrapping `i32`).
fn unwrapped_counts(samples: &[Sample]) -> Vec<i64> {
    let mut c = 0_i64;
    let mut out = vec![0];
    for w in samples.windows(2) {
        c += i64::from(w[1].count.wrapping_sub(w[0].count));
        out.push(c);
    }
    out
}

/// Position (rad) and time (s) of each sample from raw counts and µs, relative to the first.
fn positions(samples: &[Sample], counts_per_rev: f32) -> Vec<(f64, f64)> {
    let mut tracker = CountTracker::new(counts_per_rev);
    samples.iter().filter_map(|s| tracker.push(s)).map(|d| (d.t_s, d.position_rad)).collect()
}

/// Least-squares fit of a first-order step response to the shaft position,
/// `theta(t) = w_ss (t - tau (1 - exp(-t/tau)))` for t >= 0 (at rest before the step):
/// for a given tau the best w_ss is linear, and tau is found by golden-section search.
/// Fitting the position rather than a differentiated velocity avoids the quantisation noise of
/// one count per sample (1.28 rad/s at 200 Hz).
fn fit_first_order(points: &[(f64, f64)]) -> (f64, f64) {
    let best_w = |tau: f64| {
        let (mut num, mut den) = (0.0, 0.0);
        for &(t, th) in points {
            let g = t - tau * (1.0 - (-t / tau).exp());
            num += g * th;
            den += g * g;
        }
        let w = num / den;
        let sse: f64 = points
            .iter()
            .map(|&(t, th)| (th - w * (t - tau * (1.0 - (-t / tau).exp()))).powi(2))
            .sum();
        (w, sse)
    };
    let (mut a, mut b) = (0.005_f64, 1.0_f64);
    let phi = (5.0_f64.sqrt() - 1.0) / 2.0;
    for _ in 0..80 {
        let c = b - phi * (b - a);
        let d = a + phi * (b - a);
        if best_w(c).1 < best_w(d).1 {
            b = d;
        } else {
            a = c;
        }
    }
    let tau = 0.5 * (a + b);
    (best_w(tau).0, tau)
}

/// The harness and the Uno firmware, or `None` (with a message) when the test is skipped.
fn harness_and_firmware() -> Option<(PathBuf, PathBuf)> {
    let harness = path_from_env("LOOPBOOK_FIL_HARNESS", "firmware/build/sim/loopbook-fil");
    let elf = path_from_env("LOOPBOOK_FIL_ELF", "firmware/build/uno/loopbook.ino.elf");
    if harness.exists() && elf.exists() {
        return Some((harness, elf));
    }
    let required = std::env::var("LOOPBOOK_FIL_REQUIRED").is_ok_and(|v| v == "1");
    let msg = format!(
        "SKIPPED firmware-in-the-loop test: {} or {} is missing; run `cargo xtask firmware` \
         to build the simavr harness and the Uno firmware and run this test for real",
        harness.display(),
        elf.display()
    );
    assert!(!required, "{msg}");
    say!("{msg}");
    None
}

impl Bench {
    /// Starts a harness, waits for the firmware's `DeviceHello`, streams every tick at 200 Hz
    /// (two samples a batch) and arms a session that the host keeps alive with heartbeats.
    fn armed(harness: &Path, elf: &Path, label: &str, nonce: u32) -> Self {
        let mut bench = Self::start(harness, elf, &[]);
        bench.label = label.to_string();
        bench.write(&[0]);
        bench.wait_for("DeviceHello", |b| {
            b.events.iter().any(|e| matches!(e, Event::Hello(_))).then_some(())
        });
        bench.ok(&Command::SetRate(RateConfig {
            rate_hz: 200,
            samples_per_batch: 2,
            stream_divider: 1,
        }));
        bench.run_for(100_000);
        bench.ok(&Command::Arm { nonce });
        bench.heartbeat = Some(nonce);
        bench
    }

    /// The end of a run: every frame reached the host intact and in order, and the harness
    /// passed on every byte the AVR sent.
    fn finish_clean(&mut self) {
        self.heartbeat = None;
        self.ok(&Command::Disarm);
        if let Some(e) = self.link_errors() {
            panic!("{}: {e}", self.label);
        }
        let end = self.finish();
        assert_eq!(field(&end, "tx_dropped"), Some(0.0), "{end}");
        assert_eq!(field(&end, "tx_corrupted"), Some(0.0), "{end}");
        let host = *self.decoder.stats();
        say!(
            "{}: {} frames, {} dropped, {} lost; {:.1} s of wall time for {:.1} s of simulated time",
            self.label,
            host.frames,
            host.errors(),
            host.seq_lost,
            self.started.elapsed().as_secs_f64(),
            f64::from(self.now()) * 1e-6
        );
    }
}

#[test]
fn firmware_in_the_loop() {
    let Some((harness, elf)) = harness_and_firmware() else { return };
    let mut bench = Bench::start(&harness, &elf, &[]);

    // 1. Hello after reset: the first frame of the boot is DeviceHello with seq 0.
    bench.write(&[0]);
    let hello: DeviceHello = bench.wait_for("DeviceHello", |b| {
        b.events.iter().find_map(|e| match e {
            Event::Hello(h) => Some(*h),
            _ => None,
        })
    });
    assert_eq!(hello.protocol, 1);
    assert_eq!(hello.board, Board::Uno);
    assert_eq!(hello.counts_per_rev, 979.62);
    assert_eq!(hello.supply_v, 12.0);
    assert_eq!(hello.rate_hz, 200);
    assert_eq!(hello.heartbeat_timeout_ms, 500);
    assert!(hello.rates.contains(200) && hello.rates.contains(1000));
    let boot = bench.status();
    assert!(!boot.armed, "the device must boot disarmed");
    assert_eq!(boot.disarm_reason, DisarmReason::None);
    let cpr = hello.counts_per_rev;
    bench.ok(&Command::SetRate(RateConfig {
        rate_hz: 200,
        samples_per_batch: 2,
        stream_divider: 1,
    }));
    bench.run_for(200_000);
    assert!(bench.samples.iter().all(|s| s.v_applied == 0.0), "disarmed, yet a voltage");

    // 2. Open-loop step 0 -> 7 V at t = 0.5 s, with the Coulomb feed-forward set to the
    // friction (0.28 V), as the lab does before its bump test; K and tau from the samples.
    let nonce = 0x5EED_0001;
    bench.ok(&Command::Arm { nonce });
    bench.heartbeat = Some(nonce);
    bench.set_params(|p| {
        p.ff_pos_v = 0.28;
        p.ff_neg_v = 0.28;
    });
    bench.ok(&Command::SetMode(Mode {
        loop_kind: LoopKind::OpenLoop,
        signal: Signal::Step { initial: 0.0, final_value: 7.0, t_step_s: 0.5 },
    }));
    let from = bench.run_for(3_200_000);
    let run = &bench.samples[from..];
    let k0 = run.iter().position(|s| s.setpoint == 7.0).expect("the step never came");
    assert!(k0 > 0 && run[k0 - 1].setpoint == 0.0);
    let step = &run[k0..];
    let pts = positions(step, cpr);
    let window: Vec<(f64, f64)> = pts.iter().copied().filter(|&(t, _)| t <= 2.5).collect();
    let (w_ss, tau) = fit_first_order(&window);
    let k_id = w_ss / 7.0;
    say!(
        "fil: open-loop step 0 -> 7 V (+0.28 V feed-forward): identified K = {k_id:.4} rad/s/V \
         ({:+.2} % of {K}), tau = {tau:.4} s ({:+.2} % of {TAU}), from {} samples",
        100.0 * (k_id / K - 1.0),
        100.0 * (tau / TAU - 1.0),
        window.len()
    );
    assert!((k_id / K - 1.0).abs() < 0.10, "K = {k_id}");
    assert!((tau / TAU - 1.0).abs() < 0.10, "tau = {tau}");
    // The device's own filtered estimate agrees with the host's derivation at steady state.
    let last = step.last().unwrap();
    assert!((f64::from(last.velocity) - w_ss).abs() < 0.05 * w_ss, "{last:?} vs {w_ss}");

    // 3. P velocity loop, Kp = 1, r = 15 rad/s, no feed-forward. At steady state
    // u = Kp (r - w) and w = K (u - Vc) (the motor turns forward, so Coulomb friction takes
    // Vc off the applied voltage), hence e = r - w = (r + K Vc) / (1 + K Kp).
    bench.ok(&Command::Stop);
    bench.set_params(|p| p.kp = 1.0);
    bench.ok(&Command::SetMode(Mode {
        loop_kind: LoopKind::Velocity,
        signal: Signal::Constant { level: 15.0 },
    }));
    let from = bench.run_for(2_500_000);
    let run = bench.samples[from..].to_vec();
    let t_end = run.last().unwrap().t_us;
    let tail: Vec<Sample> =
        run.iter().copied().filter(|s| t_end.wrapping_sub(s.t_us) <= 1_000_000).collect();
    let pts = positions(&tail, cpr);
    let (t1, th1) = *pts.last().unwrap();
    let w_mean = th1 / t1;
    let e_meas = 15.0 - w_mean;
    let kp = 1.0;
    let e_pred = (15.0 + K * V_COULOMB) / (1.0 + K * kp);
    let e_no_friction = 15.0 / (1.0 + K * kp);
    say!(
        "fil: P velocity loop Kp = 1, r = 15 rad/s: steady-state error {e_meas:.4} rad/s, \
         predicted {e_pred:.4} with Coulomb friction ((r + K Vc)/(1 + K Kp)), \
         {e_no_friction:.4} without"
    );
    assert!((e_meas - e_pred).abs() < 0.05, "e = {e_meas}, predicted {e_pred}");
    assert!((e_meas - e_no_friction).abs() > 0.1, "the friction term must show");

    // 4. The heartbeat stops: the firmware's watchdog drives PWM to 0 within its 500 ms
    // timeout of the last heartbeat, in simulated time (harness stamps: the heartbeat's
    // final byte on the AVR's RX pin, and the PWM change).
    let moving = bench.pwm.last().copied().unwrap();
    assert!(moving.1 > 3.0, "the motor should be driven here: {moving:?}");
    // Back to the boot default of 500 ms (a live retune: the loop keeps running).
    bench.set_params(|p| {
        p.kp = 1.0;
        p.heartbeat_timeout_ms = 500;
    });
    // The last frame the host sends is this heartbeat; its delimiter's arrival on the RX pin
    // is the reference time.
    bench.heartbeat = None;
    bench.ok(&Command::Heartbeat { nonce });
    let rx_before = bench.rx0.len();
    bench.wait_for("the watchdog to stop the motor", |b| {
        b.pwm.last().filter(|(_, v)| *v == 0.0).map(|_| ())
    });
    let t_zero = bench.pwm.last().unwrap().0;
    let t_last_hb = *bench.rx0[..].last().unwrap();
    assert!(bench.rx0.len() >= rx_before);
    let latency_ms = (t_zero - t_last_hb) as f64 / 1000.0;
    say!(
        "fil: heartbeat stopped: PWM 0 at {latency_ms:.3} ms (simulated) after the last heartbeat"
    );
    // The firmware feeds its watchdog when its loop handles the heartbeat frame, which can be
    // a few milliseconds after the frame's last byte reached the pin (the loop may be encoding
    // a batch or a Status then): docs/protocol.md, "Heartbeat watchdog".
    assert!(latency_ms >= 499.0, "the watchdog fired early: {latency_ms} ms");
    assert!(latency_ms <= 503.0, "the watchdog fired late: {latency_ms} ms");
    let st = bench.status();
    assert!(!st.armed);
    assert_eq!(st.disarm_reason, DisarmReason::Watchdog);
    assert_eq!(st.watchdog_trips, 1);
    // A reconnect never resumes motion: heartbeats of the old session and a new Arm give 0 V.
    bench.ok(&Command::Heartbeat { nonce });
    let nonce2 = 0x5EED_0002;
    bench.ok(&Command::Arm { nonce: nonce2 });
    bench.heartbeat = Some(nonce2);
    let from = bench.run_for(300_000);
    assert!(bench.samples[from..].iter().all(|s| s.v_applied == 0.0), "motion resumed");

    // 5. Garbage on the line is counted and survived.
    let before = bench.status();
    let mut x = 0x2545_F491_u32;
    let garbage: Vec<u8> = (0..3000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let b = (x >> 24) as u8;
            if b == b'\n' { 0x0B } else { b } // no accidental text-mode line
        })
        .collect();
    bench.write(&garbage);
    bench.write(&[0]);
    let after = bench.status();
    let dropped = (after.rx_crc_errors - before.rx_crc_errors)
        + (after.rx_framing_errors - before.rx_framing_errors)
        + (after.rx_oversize - before.rx_oversize);
    // What the spec says the receiver must count: every non-empty run between delimiters
    // (the last one ends at the 0x00 sent after the garbage) is one dropped frame, and runs of
    // more than 258 bytes count as oversize.
    let runs: Vec<&[u8]> = garbage.split(|&b| b == 0).collect();
    let expected = runs.iter().filter(|r| !r.is_empty()).count() as u32;
    let expected_oversize = runs.iter().filter(|r| r.len() > 258).count() as u32;
    say!(
        "fil: {} bytes of garbage: {dropped} frames dropped and counted (crc {}, framing {}, \
         oversize {}), {expected} expected; the device still answers",
        garbage.len(),
        after.rx_crc_errors - before.rx_crc_errors,
        after.rx_framing_errors - before.rx_framing_errors,
        after.rx_oversize - before.rx_oversize
    );
    assert_eq!(dropped, expected);
    assert_eq!(after.rx_oversize - before.rx_oversize, expected_oversize);
    assert!(after.armed, "garbage must not end a live session");
    bench.ok(&Command::Heartbeat { nonce: nonce2 });
    let from = bench.run_for(100_000);
    assert!(bench.samples[from..].iter().all(|s| s.v_applied == 0.0));

    // 6. Out-of-range commands are refused, and nothing moves.
    let refuse = |b: &mut Bench, cmd: Command, reason: NackReason, field: u8| {
        assert_eq!(b.request(&cmd), Err((reason, field)), "{cmd:?}");
    };
    let open = |level: f32| {
        Command::SetMode(Mode { loop_kind: LoopKind::OpenLoop, signal: Signal::Constant { level } })
    };
    refuse(&mut bench, open(12.5), NackReason::OutOfRange, 2);
    refuse(&mut bench, open(f32::NAN), NackReason::NotFinite, 2);
    refuse(&mut bench, open(f32::INFINITY), NackReason::NotFinite, 2);
    let mut p = Params::boot_defaults(12.0);
    p.kp = -1.0;
    refuse(&mut bench, Command::SetParams(p), NackReason::OutOfRange, 0);
    p.kp = f32::NAN;
    refuse(&mut bench, Command::SetParams(p), NackReason::NotFinite, 0);
    p.kp = 1.0;
    p.v_limit = 13.0;
    refuse(&mut bench, Command::SetParams(p), NackReason::OutOfRange, 7);
    refuse(
        &mut bench,
        Command::SetMode(Mode {
            loop_kind: LoopKind::Velocity,
            signal: Signal::Constant { level: 50.0 },
        }),
        NackReason::OutOfRange,
        2,
    );
    refuse(
        &mut bench,
        Command::SetRate(RateConfig { rate_hz: 1000, samples_per_batch: 2, stream_divider: 1 }),
        NackReason::LinkBudget,
        0xFF,
    );
    refuse(&mut bench, Command::Arm { nonce: 7 }, NackReason::AlreadyArmed, 0);
    let from = bench.run_for(100_000);
    assert!(bench.samples[from..].iter().all(|s| s.v_applied == 0.0));

    // 7. Stall protection: 6 V on a blocked rotor disarms after 1 s without a count.
    bench.harness_command("lock");
    bench.ok(&Command::SetMode(Mode {
        loop_kind: LoopKind::OpenLoop,
        signal: Signal::Constant { level: 6.0 },
    }));
    bench.wait_for("the stall protection", |b| {
        b.events.iter().rev().find_map(|e| match e {
            Event::Status(s) if s.disarm_reason == DisarmReason::Stall => Some(()),
            _ => None,
        })
    });
    let high = bench.pwm.iter().rev().find(|(_, v)| *v > 5.0).copied().unwrap();
    let zero = bench.pwm.last().copied().unwrap();
    assert_eq!(zero.1, 0.0);
    let stall_ms = (zero.0 - high.0) as f64 / 1000.0;
    say!("fil: blocked rotor at 6 V: disarmed after {stall_ms:.1} ms (simulated)");
    assert!(bench.locked_at.is_some());
    // The window starts at the tick that first applied the high voltage; the PWM edges are seen
    // up to one tick's execution time after their tick started.
    assert!((995.0..=1010.0).contains(&stall_ms), "{stall_ms} ms");
    bench.harness_command("free");
    bench.heartbeat = None;
    let st = bench.status();
    assert_eq!(st.stall_trips, 1);

    // 8. 1 kHz: a velocity PI loop with the recommended stream (every 4th tick, 2 per batch)
    // runs without a missed tick; the device's own timing figures are reported.
    bench.ok(&Command::SetRate(RateConfig {
        rate_hz: 1000,
        samples_per_batch: 2,
        stream_divider: 4,
    }));
    let nonce3 = 0x5EED_0003;
    bench.ok(&Command::Arm { nonce: nonce3 });
    bench.heartbeat = Some(nonce3);
    bench.set_params(|p| {
        p.kp = 1.0;
        p.ki = 10.0;
    });
    bench.ok(&Command::SetMode(Mode {
        loop_kind: LoopKind::Velocity,
        signal: Signal::Constant { level: 10.0 },
    }));
    // Only the periodic Status and the heartbeats' Acks in this window, as on a real bench:
    // answering a request (a DeviceHello takes 0.3 ms to encode) can delay one tick.
    bench.run_for(300_000);
    let before = bench.next_status();
    let from = bench.run_for(1_000_000);
    let after = bench.next_status();
    // Every 4th tick is streamed: consecutive samples are 4 ms apart, give or take the jitter.
    let spacing_dev_us = bench.samples[from..]
        .windows(2)
        .map(|w| (i64::from(w[1].t_us.wrapping_sub(w[0].t_us)) - 4000).abs())
        .max()
        .unwrap();
    say!(
        "fil: 1 kHz velocity PI loop: {} loop overruns in 1 s, exec_max {} us, jitter_max {} us \
         (last 250 ms), sample spacing within {spacing_dev_us} us of 4 ms",
        after.loop_overruns - before.loop_overruns,
        after.exec_max_us,
        after.jitter_max_us
    );
    // On failure, the device's own figures of the window say where the time went.
    let window = format!("Status before {before:?}, after {after:?}");
    assert_eq!(after.loop_overruns, before.loop_overruns, "missed ticks at 1 kHz: {window}");
    assert_eq!(after.tx_overruns, before.tx_overruns, "batches dropped at 1 kHz: {window}");
    // Every frame of the run so far, the 1 kHz stream included, arrived intact and in order.
    if let Some(e) = bench.link_errors() {
        panic!("at 1 kHz: {e}");
    }
    assert!(after.exec_max_us < 1000);
    assert!(spacing_dev_us < 1000, "a streamed sample went missing");
    let tail = &bench.samples[bench.samples.len() - 50..];
    let w_mean: f64 = tail.iter().map(|s| f64::from(s.velocity)).sum::<f64>() / 50.0;
    assert!((w_mean - 10.0).abs() < 0.5, "PI at 1 kHz should reach 10 rad/s: {w_mean}");
    bench.heartbeat = None;
    bench.ok(&Command::Disarm);
    // 9. The serial-monitor text mode, on the real AVR (its float printing included). The
    // replies are not frames: the host decoder skips them as text lines (section 10), and the
    // frame after each reply is received intact.
    let raw_from = bench.raw.len();
    bench.write(b"h\n");
    bench.write(b"s\r\n");
    bench.write(b"d\n");
    bench.run_for(100_000);
    let text = String::from_utf8_lossy(&bench.raw[raw_from..]).into_owned();
    let line = text.find("loopbook").map_or("", |i| text[i..].lines().next().unwrap_or(""));
    say!("fil: text mode `h` answers: {line}");
    assert!(
        text.contains(
            "loopbook protocol=1 firmware=0.2.0 board=uno-hbridge cpr=979.62 supply=12.00\r\n"
        ),
        "{text:?}"
    );
    assert!(text.contains("armed=0 loop=0 signal=0 wd=1 crc="), "{text:?}");
    assert!(text.contains("ok\r\n"), "{text:?}");

    // The whole run: no frame was dropped, corrupted or lost between the AVR and the host (the
    // three replies are text lines), and the harness passed on every byte the AVR sent.
    if let Some(e) = bench.link_errors() {
        panic!("{e}");
    }
    let host = *bench.decoder.stats();
    assert_eq!(host.text_lines, 3, "{host:?}");
    say!(
        "fil: the host received {} frames, {} dropped, {} lost in sequence gaps, {} text lines",
        host.frames,
        host.errors(),
        host.seq_lost,
        host.text_lines
    );

    // Stack depth over the whole run, from the harness's RAM painting.
    let end = bench.finish();
    assert_eq!(field(&end, "tx_dropped"), Some(0.0), "{end}");
    assert_eq!(field(&end, "tx_corrupted"), Some(0.0), "{end}");
    let gap = field(&end, "stack_gap").expect("no stack figure") as u32;
    say!("fil: {gap} bytes of the Uno's RAM were never reached by the stack ({end})");
    assert!(gap >= 128, "the stack came within {gap} bytes of the static data");
    say!(
        "fil: done in {:.1} s of wall time for {:.1} s of simulated time",
        bench.started.elapsed().as_secs_f64(),
        f64::from(bench.now()) * 1e-6
    );
}

/// The check above can fail: one bit flipped by the harness in one byte the AVR sends is a
/// dropped frame for the host.
#[test]
fn a_corrupted_byte_on_the_line_is_caught() {
    let Some((harness, elf)) = harness_and_firmware() else { return };
    let mut bench = Bench::start(&harness, &elf, &["--corrupt-tx", "300"]);
    bench.write(&[0]);
    bench.wait_for("DeviceHello", |b| {
        b.events.iter().any(|e| matches!(e, Event::Hello(_))).then_some(())
    });
    bench.ok(&Command::SetRate(RateConfig {
        rate_hz: 200,
        samples_per_batch: 2,
        stream_divider: 1,
    }));
    bench.wait_for("600 bytes from the device", |b| (b.raw.len() >= 600).then_some(()));
    let end = bench.finish();
    assert_eq!(field(&end, "tx_corrupted"), Some(1.0), "{end}");
    let e = bench.link_errors().expect("a corrupted byte went unnoticed");
    say!("fil: one corrupted byte on the line: {e}");
    assert_eq!(bench.decoder.stats().errors(), 1, "{e}");
}

/// The handout's frequency-response experiment on the real firmware: open-loop 7 V sines at
/// frequencies up to 30 rad/s (the corner 1/τ among them), changed by `SetMode` while the motor
/// runs, each held until its transient has died out (5τ) and then for whole periods (at least
/// 0.6 s). Gain and phase (velocity from counts against the setpoint, least-squares sine fits
/// of sim-core) are compared with the harness's motor model driven by the voltages the firmware
/// applied, and reported next to the linear K/(τs + 1) of the handout. The friction
/// feed-forward is the handout's (0.28 V), so the measured points lie near the linear model;
/// what the friction and the PWM still do to them, the model does too.
#[test]
fn fil_sine_sweep_matches_the_motor_model() {
    let Some((harness, elf)) = harness_and_firmware() else { return };
    let mut bench = Bench::armed(&harness, &elf, "fil sine sweep", 0x5EED_0011);
    bench.set_params(|p| {
        p.ff_pos_v = 0.28;
        p.ff_neg_v = 0.28;
    });
    let first = bench.samples.len();
    let settle_s = 5.0 * TAU;
    let sweep = [3.0, 6.0, 10.0, 1.0 / TAU, 20.0, 30.0];
    let mut spans = Vec::new();
    for &w in &sweep {
        bench.ok(&Command::SetMode(Mode {
            loop_kind: LoopKind::OpenLoop,
            signal: Signal::Sine { amplitude: 7.0, w_rad_s: w as f32, offset: 0.0 },
        }));
        let period = std::f64::consts::TAU / w;
        let periods = (0.6 / period).ceil().max(1.0);
        let from = bench.run_for(((settle_s + periods * period) * 1e6).ceil() as u32);
        spans.push((w, periods as usize, from - first, bench.samples.len() - first));
    }
    // Then the dead-zone experiment's signal on the AVR: a ramp that holds 1.5 V for 0.1 s,
    // falls at 20 V/s and holds −3 V (section 5.2), tick by tick; and its range checks.
    let ramp = |rate_per_s: f32, end: f32| {
        Command::SetMode(Mode {
            loop_kind: LoopKind::OpenLoop,
            signal: Signal::Ramp { start: 1.5, rate_per_s, t_start_s: 0.1, end },
        })
    };
    assert_eq!(bench.request(&ramp(0.0, -3.0)), Err((NackReason::OutOfRange, 3)));
    assert_eq!(bench.request(&ramp(20.0, -3.0)), Err((NackReason::OutOfRange, 5)));
    assert_eq!(bench.request(&ramp(-2401.0, -3.0)), Err((NackReason::OutOfRange, 3)));
    bench.ok(&ramp(-20.0, -3.0));
    assert_eq!(bench.status().signal, SignalKind::Ramp);
    let ramp_from = bench.run_for(500_000);
    let r: Vec<f32> = bench.samples[ramp_from..].iter().map(|s| s.setpoint).collect();
    let k0 = r.iter().rposition(|v| *v == 1.5).expect("the ramp's start level");
    assert!(k0 >= 10, "1.5 V is held until the start: {r:?}");
    for (i, v) in r[k0..].iter().enumerate() {
        let want = (1.5 - 20.0 * 0.005 * i as f64).max(-3.0);
        assert!((f64::from(*v) - want).abs() < 1e-5, "tick {i} of the ramp: {v} vs {want}");
    }
    assert_eq!(*r.last().unwrap(), -3.0, "the ramp holds its end");
    say!(
        "fil: ramp 1.5 V -> -3 V at -20 V/s after 0.1 s: {} ticks on the line, as the formula",
        r.len() - k0
    );
    bench.ok(&Command::Stop);
    let run = bench.samples[first..].to_vec();
    // Every tick is there for the model to replay: spaced 5 ms, give or take the loop's jitter
    // (answering a request can delay a tick by a millisecond), never a skipped tick's 10 ms.
    let spacing: Vec<u32> = run.windows(2).map(|p| p[1].t_us.wrapping_sub(p[0].t_us)).collect();
    let (lo, hi) = (spacing.iter().min().unwrap(), spacing.iter().max().unwrap());
    assert!(*lo >= 2500 && *hi <= 7500, "a tick is missing: spacing {lo}..{hi} us");
    let (t, u, y) = central_velocity(&run, &unwrapped_counts(&run));
    let (_, _, y_model) = central_velocity(&run, &model_counts(&run));
    say!(
        "fil: sine sweep, 7 V open loop with 0.28 V feed-forward (velocity from counts; \
         {} ticks, spaced {lo}..{hi} us):",
        run.len()
    );
    say!("   w rad/s | gain firmware  model  linear | phase firmware  model  linear");
    for (w, periods, from, to) in spans {
        // Sample k is interior point k − 1.
        let (a, b) = (from.max(1) - 1, (to - 1).min(t.len()));
        let opts = SineOptions { periods: Some(periods) };
        let fit = |y: &[f64]| -> FreqPoint {
            measure_sine(&t[a..b], &u[a..b], &y[a..b], w, &opts).unwrap()
        };
        let (fw, model) = (fit(&y), fit(&y_model));
        let (gain_lin, phase_lin) =
            (K / (1.0 + (w * TAU).powi(2)).sqrt(), -(w * TAU).atan().to_degrees());
        say!(
            "   {w:7.2} | {:13.4} {:6.4} {gain_lin:7.4} | {:14.2} {:6.2} {phase_lin:7.2}",
            fw.gain,
            model.gain,
            fw.phase_deg,
            model.phase_deg
        );
        // The input is the sine that was asked for.
        assert!((fw.amp_in - 7.0).abs() < 1e-3, "{w}: {}", fw.amp_in);
        // The firmware and the model agree but for what the model leaves out: the firmware's
        // output delay (it sets the bridge up to 0.5 ms into its tick: a lag of up to
        // w·0.5 ms), and the encoder's quantisation, which the fit averages down to a few
        // hundredths of a degree and a tenth of a percent (the two land on different counts).
        let delay_deg = (w * 0.5e-3).to_degrees();
        assert!(
            (fw.gain / model.gain - 1.0).abs() < 0.01,
            "{w} rad/s: gain {} vs {}",
            fw.gain,
            model.gain
        );
        let lag = model.phase_deg - fw.phase_deg;
        assert!(
            (-0.2..0.2 + delay_deg).contains(&lag),
            "{w} rad/s: phase {} vs {}",
            fw.phase_deg,
            model.phase_deg
        );
        // With the friction compensated, the bench is the handout's first-order model to within
        // a few percent: what remains is the feed-forward switching with the command's sign
        // rather than the speed's, which grows with the lag.
        assert!(
            (fw.gain / gain_lin - 1.0).abs() < 0.05,
            "{w} rad/s: gain {} vs {gain_lin}",
            fw.gain
        );
        assert!(
            (fw.phase_deg - phase_lin).abs() < 3.0,
            "{w} rad/s: phase {} vs {phase_lin}",
            fw.phase_deg
        );
    }
    bench.finish_clean();
}

/// The handout's unity-feedback experiment on the real firmware: the velocity loop with
/// Kp = 1, Ki = 0 and the friction feed-forward (0.28 V), following the pulse generator's square
/// (15 rad/s, period 4 s, width 2 s, delay 1 s) for 7 s. On each plateau the steady-state error
/// is the handout's r/(1 + K·Kp), to within what the harness's model adds: with the turning
/// motor, w = K·(v − Vc) and v = Kp·e + ff + δ, δ the PWM's rounding (|δ| ≤ q/2, q = 12/255 V), so
/// e − r/(1 + K·Kp) = K·(Vc − ff − δ)/(1 + K·Kp); at rest the error is 0 (r = 0 and the rotor
/// stuck). The mean speed over the last second of a plateau, from counts, is within one count
/// per second (2π/979.62 rad/s) of the true mean.
#[test]
fn fil_unity_feedback_square_settles_to_the_predicted_error() {
    let Some((harness, elf)) = harness_and_firmware() else { return };
    let mut bench = Bench::armed(&harness, &elf, "fil unity feedback", 0x5EED_0012);
    let (kp, ff) = (1.0, 0.28);
    bench.set_params(|p| {
        p.kp = kp as f32;
        p.ff_pos_v = ff as f32;
        p.ff_neg_v = ff as f32;
    });
    bench.ok(&Command::SetMode(Mode {
        loop_kind: LoopKind::Velocity,
        signal: Signal::Square { amplitude: 15.0, period_s: 4.0, width_s: 2.0, delay_s: 1.0 },
    }));
    let from = bench.run_for(7_000_000);
    bench.ok(&Command::Stop);
    let run = bench.samples[from..].to_vec();
    // The first tick of the first pulse is 1 s into the mode.
    let rise = run.iter().position(|s| s.setpoint == 15.0).expect("no pulse");
    let t_rise = run[rise].t_us;
    let pts = positions(&run, CPR as f32);
    // Seconds from the first rise, negative before it (µs differences wrap like micros()).
    let t_of = |s: &Sample| f64::from(s.t_us.wrapping_sub(t_rise) as i32) * 1e-6;
    let e_lin = |r: f64| r / (1.0 + K * kp);
    let tol_model = K * ((V_COULOMB - ff).abs() + PWM_STEP_V / 2.0) / (1.0 + K * kp);
    say!(
        "fil: unity feedback, Kp = 1, square 15 rad/s (period 4 s, width 2 s, delay 1 s), \
         0.28 V feed-forward: steady-state error per plateau (last second), predicted \
         r/(1 + K Kp) within K (|Vc - ff| + q/2)/(1 + K Kp) = {tol_model:.4} rad/s and a count \
         over the window:"
    );
    // Plateaus, in seconds from the first rise: [start, end) and the reference.
    for (start, end, r) in [(-1.0, 0.0, 0.0), (0.0, 2.0, 15.0), (2.0, 4.0, 0.0), (4.0, 6.0, 15.0)] {
        let window: Vec<usize> = (0..run.len())
            .filter(|&k| (end - 0.95..end - 0.001).contains(&t_of(&run[k])))
            .collect();
        let (k0, k1) = (*window.first().unwrap(), *window.last().unwrap());
        assert!(window.iter().all(|&k| f64::from(run[k].setpoint) == r), "plateau {start}..{end}");
        let span_s = pts[k1].0 - pts[k0].0;
        let w_mean = (pts[k1].1 - pts[k0].1) / span_s;
        let e = r - w_mean;
        let tol = tol_model + std::f64::consts::TAU / CPR / span_s;
        say!(
            "   {start:4.1}..{end:3.1} s, r = {r:4.1}: e = {e:7.4} rad/s, r/(1 + K Kp) = {:.4}, \
             difference {:+.4}",
            e_lin(r),
            e - e_lin(r)
        );
        assert!(
            (e - e_lin(r)).abs() <= tol,
            "plateau {start}..{end}: e = {e}, predicted {}",
            e_lin(r)
        );
    }
    bench.finish_clean();
}
