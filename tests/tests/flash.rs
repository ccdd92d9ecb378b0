//! The flasher against the real bootloader: simavr runs an ATmega328P whose flash holds only
//! Debian's optiboot (`optiboot_atmega328.hex`, at the top of the flash, the reset vector on it
//! as the Uno's high fuse sets it), a blank board. `loopbook-flash`'s STK500v1 session programs
//! the Uno firmware's HEX over the harness's pseudo-terminal, as the page will over Web Serial:
//! optiboot writes every page with its own SPM code, the session reads every page back through
//! optiboot and compares it, and leaves programming mode.
//!
//! Not here yet: a flash interrupted halfway and then done again on the same simulated board.
//! The session's side of it is tested natively (`stk500v1` tests); on simavr about one run in
//! eight lost a command after the second reset, until optiboot's watchdog ended the run, and the
//! cause is not found yet.
//!
//! The sketch starting is checked with the other bootloader Debian ships for this chip,
//! ATmegaBOOT (the Duemilanove's, 57600 baud, same commands): after the session it jumps to
//! the new firmware, whose `DeviceHello` arrives with the firmware's version. Debian's optiboot
//! build is 532 bytes, 20 more than its 512-byte boot section: its last routine, the one that
//! starts the sketch, lies past the end of the flash (its `rcall` wraps to address 4 on the
//! chip too), so with that file no sketch starts, on simavr or on a board.
//!
//! Needs what `cargo xtask firmware` builds (the harness and the Uno firmware) and Debian's
//! arduino-core-avr; skipped with a message otherwise (`LOOPBOOK_FIL_REQUIRED=1` makes that a
//! failure).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::thread;
use std::time::{Duration, Instant};

use loopbook_flash::Image;
use loopbook_flash::board::{DUEMILANOVE, MEGA2560, UNO};
use loopbook_flash::stk500v1::{Phase, Session, Status};
use loopbook_protocol::{Board, Decoder, Event, FirmwareVersion};

const OPTIBOOT: &str =
    "/usr/share/arduino/hardware/arduino/avr/bootloaders/optiboot/optiboot_atmega328.hex";
const STK500V2_MEGA: &str =
    "/usr/share/arduino/hardware/arduino/avr/bootloaders/stk500v2/stk500boot_v2_mega2560.hex";
const ATMEGABOOT: &str =
    "/usr/share/arduino/hardware/arduino/avr/bootloaders/atmega/ATmegaBOOT_168_atmega328.hex";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// The harness, the firmware's HEX and the bootloader, or `None` (with a message).
fn inputs() -> Option<(PathBuf, PathBuf, PathBuf)> {
    let harness = root().join("firmware/build/sim/loopbook-fil");
    let hex = root().join("firmware/build/uno/loopbook.ino.hex");
    let boot = PathBuf::from(OPTIBOOT);
    if harness.exists() && hex.exists() && boot.exists() {
        return Some((harness, hex, boot));
    }
    let msg = format!(
        "SKIPPED flashing test: {}, {} or {} is missing; run `cargo xtask firmware`",
        harness.display(),
        hex.display(),
        boot.display()
    );
    let required = std::env::var("LOOPBOOK_FIL_REQUIRED").is_ok_and(|v| v == "1");
    assert!(!required, "{msg}");
    let _ = writeln!(std::io::stderr(), "{msg}");
    None
}

/// What both bootloader sessions offer.
trait Flasher {
    fn status(&self) -> Status;
    fn transmit(&mut self) -> Vec<u8>;
    fn receive(&mut self, bytes: &[u8]);
    fn timeout(&mut self);
}

impl Flasher for Session {
    fn status(&self) -> Status {
        Session::status(self)
    }
    fn transmit(&mut self) -> Vec<u8> {
        Session::transmit(self)
    }
    fn receive(&mut self, bytes: &[u8]) {
        Session::receive(self, bytes);
    }
    fn timeout(&mut self) {
        Session::timeout(self);
    }
}

impl Flasher for loopbook_flash::stk500v2::Session {
    fn status(&self) -> Status {
        loopbook_flash::stk500v2::Session::status(self)
    }
    fn transmit(&mut self) -> Vec<u8> {
        loopbook_flash::stk500v2::Session::transmit(self)
    }
    fn receive(&mut self, bytes: &[u8]) {
        loopbook_flash::stk500v2::Session::receive(self, bytes);
    }
    fn timeout(&mut self) {
        loopbook_flash::stk500v2::Session::timeout(self);
    }
}

/// A blank board with a bootloader under simavr, and its serial port.
struct Board328 {
    child: Child,
    stdin: ChildStdin,
    port: File,
    bytes: Receiver<Vec<u8>>,
    started: Instant,
}

impl Board328 {
    fn start(harness: &Path, boot: &Path, baud: u32) -> Board328 {
        Board328::start_mcu(harness, boot, baud, "atmega328p")
    }

    fn start_mcu(harness: &Path, boot: &Path, baud: u32, mcu: &str) -> Board328 {
        let mut child = Command::new(harness)
            .args(["--bootloader", boot.to_str().unwrap(), "--speed", "1"])
            .args(["--baud", &baud.to_string(), "--mcu", mcu])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", harness.display()));
        let stdout = child.stdout.take().unwrap();
        let (ptx, prx) = channel();
        thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if let Some(p) = line.strip_prefix("pty ") {
                    let _ = ptx.send(p.to_string());
                }
                // How the harness ended, for a failure's log.
                if line.starts_with("end ") || line.starts_with("reset ") {
                    let _ = writeln!(std::io::stderr(), "flash harness: {line}");
                }
            }
        });
        let pty = prx.recv_timeout(Duration::from_secs(30)).expect("the harness's pty");
        let port = OpenOptions::new().read(true).write(true).open(&pty).unwrap();
        let mut reader = port.try_clone().unwrap();
        let (btx, bytes) = channel();
        thread::spawn(move || {
            let mut buf = [0_u8; 4096];
            while let Ok(n) = reader.read(&mut buf) {
                if n == 0 || btx.send(buf[..n].to_vec()).is_err() {
                    break;
                }
            }
        });
        let stdin = child.stdin.take().unwrap();
        Board328 { child, stdin, port, bytes, started: Instant::now() }
    }

    /// The reset a host makes by pulsing DTR as it opens the port.
    fn reset(&mut self) {
        writeln!(self.stdin, "reset").unwrap();
        self.stdin.flush().unwrap();
        while self.bytes.try_recv().is_ok() {}
    }

    /// Runs `session` until it ends, or until `stop_after` transmissions when given (the link
    /// breaks there: nothing more is sent or read). Wall-clock waits: the harness keeps simulated
    /// time at most at wall-clock speed, and slower on a loaded machine.
    fn flash(&mut self, session: &mut impl Flasher, stop_after: Option<usize>) -> Status {
        let mut sent = 0;
        loop {
            assert!(self.started.elapsed() < Duration::from_secs(240), "flashing took too long");
            if let Status::Done | Status::Failed(_) = session.status() {
                return session.status();
            }
            let out = session.transmit();
            if !out.is_empty() {
                if stop_after == Some(sent) {
                    // The cable is pulled: whatever the board answers is lost.
                    session.timeout();
                    continue;
                }
                self.port.write_all(&out).unwrap();
                self.port.flush().unwrap();
                sent += 1;
            }
            // A sync is repeated every 250 ms (a bootloader gives up on a silent line after
            // about a second); other answers are waited for 2 s.
            let syncing = matches!(session.status(), Status::Working { phase: Phase::Syncing, .. });
            let wait = Duration::from_millis(if syncing { 250 } else { 2000 });
            match self.bytes.recv_timeout(wait) {
                Ok(chunk) => session.receive(&chunk),
                Err(RecvTimeoutError::Timeout) => session.timeout(),
                Err(RecvTimeoutError::Disconnected) => {
                    panic!("the harness closed the port while {:?}", session.status())
                }
            }
        }
    }
}

impl Board328 {
    /// The `DeviceHello` of the sketch that runs now.
    fn hello(&mut self) -> loopbook_protocol::DeviceHello {
        let mut decoder: Decoder<Event> = Decoder::new();
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline {
            if let Ok(chunk) = self.bytes.recv_timeout(Duration::from_millis(200)) {
                for frame in decoder.push(&chunk) {
                    if let Ok(f) = frame
                        && let Event::Hello(h) = f.message
                    {
                        return h;
                    }
                }
            }
        }
        panic!("no DeviceHello from the new firmware within 20 s");
    }
}

fn firmware_version() -> FirmwareVersion {
    let text =
        std::fs::read_to_string(root().join("firmware/loopbook/src/core/version.h")).unwrap();
    let get = |name: &str| -> u8 {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("#define {name} ")))
            .and_then(|v| v.trim().parse().ok())
            .unwrap()
    };
    FirmwareVersion::new(
        get("LOOPBOOK_FW_MAJOR"),
        get("LOOPBOOK_FW_MINOR"),
        get("LOOPBOOK_FW_PATCH"),
    )
}

impl Drop for Board328 {
    fn drop(&mut self) {
        let _ = writeln!(self.stdin, "quit");
        let _ = self.child.wait();
    }
}

#[test]
fn the_firmware_is_written_and_verified_through_optiboot() {
    let Some((harness, hex, boot)) = inputs() else { return };
    let image =
        Image::from_hex(&std::fs::read_to_string(&hex).unwrap()).unwrap().for_board(&UNO).unwrap();
    let mut board = Board328::start(&harness, &boot, UNO.baud);
    board.reset();
    let mut session = Session::new(&UNO, &image);
    let t = Instant::now();
    let status = board.flash(&mut session, None);
    assert_eq!(status, Status::Done, "{status:?}");
    let _ = writeln!(
        std::io::stderr(),
        "flash: {} bytes written and verified through optiboot in {:.1} s (wall)",
        image.bytes.len(),
        t.elapsed().as_secs_f64()
    );
}

#[test]
fn the_firmware_flashed_through_atmegaboot_starts_and_says_hello() {
    let Some((harness, hex, _)) = inputs() else { return };
    let image = Image::from_hex(&std::fs::read_to_string(&hex).unwrap())
        .unwrap()
        .for_board(&DUEMILANOVE)
        .unwrap();
    let mut board = Board328::start(&harness, Path::new(ATMEGABOOT), DUEMILANOVE.baud);
    board.reset();
    let mut session = Session::new(&DUEMILANOVE, &image);
    assert_eq!(board.flash(&mut session, None), Status::Done);
    // Leaving programming mode starts the sketch, which introduces itself.
    let hello = board.hello();
    assert_eq!(hello.board, Board::Uno);
    assert_eq!(hello.firmware, firmware_version());
}

#[test]
fn the_mega_firmware_is_flashed_through_stk500v2_and_says_hello() {
    let Some((harness, _, _)) = inputs() else { return };
    let hex = root().join("firmware/build/mega/loopbook.ino.hex");
    if !hex.exists() || !Path::new(STK500V2_MEGA).exists() {
        let required = std::env::var("LOOPBOOK_FIL_REQUIRED").is_ok_and(|v| v == "1");
        assert!(!required, "{} or {STK500V2_MEGA} is missing", hex.display());
        return;
    }
    let image = Image::from_hex(&std::fs::read_to_string(&hex).unwrap())
        .unwrap()
        .for_board(&MEGA2560)
        .unwrap();
    let mut board =
        Board328::start_mcu(&harness, Path::new(STK500V2_MEGA), MEGA2560.baud, "atmega2560");
    board.reset();
    let mut session = loopbook_flash::stk500v2::Session::new(&MEGA2560, &image);
    let t = Instant::now();
    assert_eq!(board.flash(&mut session, None), Status::Done);
    let _ = writeln!(
        std::io::stderr(),
        "flash: {} bytes written and verified through the Mega's stk500v2 bootloader in {:.1} s (wall)",
        image.bytes.len(),
        t.elapsed().as_secs_f64()
    );
    let hello = board.hello();
    assert_eq!(hello.board, Board::Mega);
    assert_eq!(hello.firmware, firmware_version());
}
