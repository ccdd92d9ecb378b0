//! STK500 version 1 as the Uno's optiboot speaks it (Atmel AVR061): the host sends a command
//! ending in `CRC_EOP` (0x20) and the bootloader answers `INSYNC` (0x14), any data, then `OK`
//! (0x10). The session synchronises, reads the chip's signature, writes every page of the image
//! (load the word address, program the page), reads every page back and compares it, and leaves
//! programming mode, which makes optiboot start the new sketch.
//!
//! The sync is the one step that must survive noise: after a reset the line may still hold what
//! the old sketch sent. It counts only two clean `INSYNC OK` answers in a row.
//!
//! The session does no I/O and keeps no clock: [`Session::transmit`] gives the bytes to write,
//! [`Session::receive`] takes what the port read, [`Session::timeout`] says that an answer did
//! not come in time (the caller's clock: a few hundred milliseconds), and [`Session::status`]
//! says where it is.

use std::collections::VecDeque;

use crate::session::Core;
use crate::{Board, Image};

const GET_SYNC: u8 = 0x30;
const ENTER_PROGMODE: u8 = 0x50;
const LEAVE_PROGMODE: u8 = 0x51;
const LOAD_ADDRESS: u8 = 0x55;
const PROG_PAGE: u8 = 0x64;
const READ_PAGE: u8 = 0x74;
const READ_SIGN: u8 = 0x75;
const CRC_EOP: u8 = 0x20;
const INSYNC: u8 = 0x14;
const OK: u8 = 0x10;
/// Flash memory, in the page commands.
const FLASH: u8 = b'F';

/// How many times the first sync is tried before the board is declared silent (optiboot waits
/// about a second after a reset before it starts the old sketch).
pub const SYNC_TRIES: u32 = 10;

/// Why programming stopped, in words for a student.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FlashError {
    /// The board never answered like a bootloader.
    NoBootloader,
    /// The chip is not the one chosen.
    WrongChip { found: [u8; 3], expected: &'static str },
    /// An answer broke the protocol (noise on the line, another program on the port).
    OutOfSync { during: &'static str, byte: u8 },
    /// An answer did not come (a pulled cable, a reset board).
    Silent { during: &'static str },
    /// A page read back differs from what was written (on SAM-BA: the checksum of the chunk
    /// that starts at `address`).
    Verify { address: usize },
    /// The port never answered like the MKR's SAM-BA bootloader.
    NoSambaBootloader,
    /// A SAM-BA bootloader answered, but not Arduino's, with the commands the page needs.
    NotArduinoSamba { version: String },
}

impl std::fmt::Display for FlashError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FlashError::NoBootloader => write!(
                f,
                "the board did not answer as an Arduino bootloader: check that this port is the board, that no other program (the Arduino IDE's serial monitor) holds it, and that the board is an Uno"
            ),
            FlashError::WrongChip { found, expected } => {
                let name = crate::board::chip_name(*found).unwrap_or("an unknown chip");
                write!(
                    f,
                    "this board's chip is {name} (signature {:02X} {:02X} {:02X}), not the {expected} chosen: choose the board it is",
                    found[0], found[1], found[2]
                )
            }
            FlashError::OutOfSync { during, byte } => write!(
                f,
                "the bootloader answered 0x{byte:02X} out of turn while {during}: the line is noisy or another program uses the port; unplug the board, plug it in and try again"
            ),
            FlashError::Silent { during } => write!(
                f,
                "the board stopped answering while {during}: was the cable pulled? Plug it in and flash again (the bootloader is still there)"
            ),
            FlashError::Verify { address } => write!(
                f,
                "the flash read back at address 0x{address:04X} differs from the file: flash again; if it happens again the chip may be worn"
            ),
            FlashError::NoSambaBootloader => write!(
                f,
                "the board did not answer as the MKR's bootloader: press its reset button twice quickly (the LED then fades in and out) and choose the port that appears, or, after the page's 1200-baud reset, choose the bootloader's new port; check that no other program (the Arduino IDE's serial monitor) holds it"
            ),
            FlashError::NotArduinoSamba { version } => write!(
                f,
                "the board's bootloader answered \"{version}\", not Arduino's SAMD bootloader with the commands the page uses ([Arduino:XYZ]): is the board a MKR Zero? Choose the board it is, or upload with the Arduino IDE"
            ),
        }
    }
}

impl std::error::Error for FlashError {}

/// The part of the work going on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Waiting for the bootloader's first answer.
    Syncing,
    /// Reading the signature and entering programming mode (on SAM-BA: reading the
    /// bootloader's version).
    Checking,
    /// Writing pages.
    Writing,
    /// Reading pages back.
    Verifying,
    /// Leaving programming mode (the board then starts the new sketch).
    Finishing,
}

/// Where the session is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    /// At work: the phase, and the pages done out of all (written, then verified).
    Working { phase: Phase, done: usize, total: usize },
    /// Written and verified; the board runs the new sketch.
    Done,
    /// Stopped, and why.
    Failed(FlashError),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    /// `INSYNC OK`.
    Ok,
    /// `INSYNC` three signature bytes `OK`.
    Signature,
    /// `INSYNC` a page of `n` bytes `OK`, to compare with the image at `address`.
    Page { address: usize, n: usize },
}

#[derive(Debug, Clone)]
struct Step {
    bytes: Vec<u8>,
    expect: Expect,
    phase: Phase,
    during: &'static str,
}

/// One programming session (see the module doc).
#[derive(Debug, Clone)]
pub struct Session {
    board: Board,
    image: Image,
    /// What every session keeps (the steps, the bytes to send, the progress, the end).
    core: Core<Step>,
    /// Bytes received towards the current answer.
    rx: Vec<u8>,
    /// Clean answers to a sync so far in a row.
    good_syncs: u32,
    /// Synced, and the signature's answer not begun: late sync answers are dropped.
    draining: bool,
    sync_tries: u32,
}

impl crate::session::Step for Step {
    fn phase(&self) -> Phase {
        self.phase
    }
}

fn simple(cmd: &[u8], phase: Phase, during: &'static str) -> Step {
    let mut bytes = cmd.to_vec();
    bytes.push(CRC_EOP);
    Step { bytes, expect: Expect::Ok, phase, during }
}

fn load_address(address: usize, phase: Phase, during: &'static str) -> Step {
    // The address is in 16-bit words.
    let word = address / 2;
    simple(&[LOAD_ADDRESS, (word & 0xff) as u8, ((word >> 8) & 0xff) as u8], phase, during)
}

impl Session {
    /// A session that will program `image` (checked with [`Image::for_board`]) into `board`,
    /// its first sync ready to send. The caller resets the board into its bootloader first
    /// (DTR low then high on an Uno).
    pub fn new(board: &Board, image: &Image) -> Session {
        let mut steps = VecDeque::new();
        steps.push_back(Step {
            bytes: vec![READ_SIGN, CRC_EOP],
            expect: Expect::Signature,
            phase: Phase::Checking,
            during: "reading the chip's signature",
        });
        steps.push_back(simple(&[ENTER_PROGMODE], Phase::Checking, "entering programming mode"));
        let pb = board.page_bytes;
        let mut pages = 0;
        for (address, page) in image.pages(pb) {
            steps.push_back(load_address(address, Phase::Writing, "writing"));
            let mut bytes =
                vec![PROG_PAGE, ((page.len() >> 8) & 0xff) as u8, (page.len() & 0xff) as u8, FLASH];
            bytes.extend_from_slice(page);
            bytes.push(CRC_EOP);
            steps.push_back(Step {
                bytes,
                expect: Expect::Ok,
                phase: Phase::Writing,
                during: "writing",
            });
            pages += 1;
        }
        for (address, page) in image.pages(pb) {
            steps.push_back(load_address(address, Phase::Verifying, "verifying"));
            let n = page.len();
            steps.push_back(Step {
                bytes: vec![READ_PAGE, ((n >> 8) & 0xff) as u8, (n & 0xff) as u8, FLASH, CRC_EOP],
                expect: Expect::Page { address, n },
                phase: Phase::Verifying,
                during: "verifying",
            });
        }
        steps.push_back(simple(&[LEAVE_PROGMODE], Phase::Finishing, "starting the new sketch"));
        Session {
            board: *board,
            image: image.clone(),
            core: Core::new(steps, vec![GET_SYNC, CRC_EOP], pages),
            rx: Vec::new(),
            good_syncs: 0,
            draining: false,
            sync_tries: 1,
        }
    }

    /// The bytes to write to the port now (empty when there is nothing to send).
    pub fn transmit(&mut self) -> Vec<u8> {
        self.core.transmit()
    }

    /// Where the session is.
    pub fn status(&self) -> Status {
        self.core.status()
    }

    fn fail(&mut self, e: FlashError) {
        self.core.fail(e);
    }

    fn send_next(&mut self) {
        if let Some(step) = self.core.next_step() {
            let bytes = step.bytes.clone();
            self.core.out = bytes;
        }
    }

    /// No answer came in time: the sync is sent again (up to [`SYNC_TRIES`] times), and a
    /// silence after it stops the session.
    pub fn timeout(&mut self) {
        if self.core.over() {
            return;
        }
        if !self.core.ready {
            if self.sync_tries >= SYNC_TRIES {
                self.fail(FlashError::NoBootloader);
            } else {
                self.sync_tries += 1;
                self.rx.clear();
                self.good_syncs = 0;
                self.core.out = vec![GET_SYNC, CRC_EOP];
            }
            return;
        }
        let during = self.core.steps.front().map_or("finishing", |s| s.during);
        self.fail(FlashError::Silent { during });
    }

    /// Bytes the port read.
    pub fn receive(&mut self, bytes: &[u8]) {
        for &b in bytes {
            if self.core.over() {
                return;
            }
            self.byte(b);
        }
    }

    fn byte(&mut self, b: u8) {
        if !self.core.ready {
            // The answer to a sync counts only when it is exactly `INSYNC OK`, and two in a
            // row are needed: what the old sketch or an earlier session left on the line (its
            // frames can hold those two bytes too) must not pass for the bootloader. Anything
            // else waits for the timeout, which sends the sync again.
            self.rx.push(b);
            if self.rx.len() > 2 || self.rx.first() != Some(&INSYNC) {
                self.good_syncs = 0;
                return;
            }
            if self.rx == [INSYNC, OK] {
                self.rx.clear();
                self.good_syncs += 1;
                if self.good_syncs >= 2 {
                    self.core.ready = true;
                    self.draining = true;
                    self.send_next();
                } else {
                    self.core.out = vec![GET_SYNC, CRC_EOP];
                }
            }
            return;
        }
        // The answers to syncs sent again while the first was on its way may still arrive:
        // before the signature's answer (`INSYNC 0x1E …`, Atmel's maker code), a lone
        // `INSYNC OK` is one of those and is dropped.
        if self.draining && self.rx == [INSYNC] {
            if b == OK {
                self.rx.clear();
                return;
            }
            self.draining = false;
        }
        let Some(step) = self.core.steps.front() else { return };
        let (expect, during) = (step.expect, step.during);
        let programs_a_page = step.bytes.first() == Some(&PROG_PAGE);
        if self.rx.is_empty() && b != INSYNC {
            self.fail(FlashError::OutOfSync { during, byte: b });
            return;
        }
        self.rx.push(b);
        let len = match expect {
            Expect::Ok => 2,
            Expect::Signature => 5,
            Expect::Page { n, .. } => n + 2,
        };
        if self.rx.len() < len {
            return;
        }
        let answer = std::mem::take(&mut self.rx);
        if answer.last() != Some(&OK) {
            self.fail(FlashError::OutOfSync { during, byte: answer.last().copied().unwrap_or(0) });
            return;
        }
        match expect {
            Expect::Ok => {
                if programs_a_page {
                    self.core.written += 1;
                }
            }
            Expect::Signature => {
                let found = [
                    answer.get(1).copied().unwrap_or(0),
                    answer.get(2).copied().unwrap_or(0),
                    answer.get(3).copied().unwrap_or(0),
                ];
                if found != self.board.signature {
                    self.fail(FlashError::WrongChip { found, expected: self.board.name });
                    return;
                }
            }
            Expect::Page { address, n } => {
                let want = self.image.bytes.get(address..address + n);
                if answer.get(1..1 + n) != want {
                    self.fail(FlashError::Verify { address });
                    return;
                }
                self.core.verified += 1;
            }
        }
        self.core.steps.pop_front();
        self.send_next();
    }
}

#[cfg(test)]
pub(crate) mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;
    use crate::board::UNO;

    /// A model of optiboot's side, from its source's command loop: it answers `INSYNC … OK`,
    /// keeps a 32 KiB flash, and counts what it was asked.
    pub struct Optiboot {
        pub flash: Vec<u8>,
        pub signature: [u8; 3],
        address: usize,
        rx: Vec<u8>,
        pub started: bool,
    }

    impl Optiboot {
        pub fn new() -> Optiboot {
            Optiboot {
                flash: vec![0xff; 32 * 1024],
                signature: UNO.signature,
                address: 0,
                rx: vec![],
                started: false,
            }
        }

        /// The answer to the bytes received so far, once a command is complete.
        pub fn feed(&mut self, bytes: &[u8]) -> Vec<u8> {
            let mut out = Vec::new();
            for &b in bytes {
                self.rx.push(b);
                let cmd = self.rx[0];
                let need = match cmd {
                    LOAD_ADDRESS => 4,
                    PROG_PAGE if self.rx.len() >= 3 => {
                        5 + ((self.rx[1] as usize) << 8 | self.rx[2] as usize)
                    }
                    PROG_PAGE => usize::MAX,
                    READ_PAGE => 5,
                    _ => 2,
                };
                if self.rx.len() < need {
                    continue;
                }
                let c = std::mem::take(&mut self.rx);
                out.push(INSYNC);
                match cmd {
                    LOAD_ADDRESS => self.address = 2 * (c[1] as usize | (c[2] as usize) << 8),
                    PROG_PAGE => {
                        let n = need - 5;
                        self.flash[self.address..self.address + n].copy_from_slice(&c[4..4 + n]);
                    }
                    READ_PAGE => {
                        let n = (c[1] as usize) << 8 | c[2] as usize;
                        out.extend_from_slice(&self.flash[self.address..self.address + n]);
                    }
                    READ_SIGN => out.extend_from_slice(&self.signature),
                    LEAVE_PROGMODE => self.started = true,
                    _ => {}
                }
                out.push(OK);
            }
            out
        }
    }

    fn image(n: usize) -> Image {
        let bytes: Vec<u8> = (0..n).map(|k| (k * 7 % 251) as u8).collect();
        Image { bytes }.for_board(&UNO).unwrap()
    }

    /// Runs a session against `boot` until it stops, with `garbage` on the line before the
    /// bootloader's first answer.
    fn run(s: &mut Session, boot: &mut Optiboot, garbage: &[u8]) -> Status {
        s.receive(garbage);
        for _ in 0..100_000 {
            let out = s.transmit();
            if out.is_empty() {
                if !matches!(s.status(), Status::Working { .. }) {
                    break;
                }
                s.timeout();
                continue;
            }
            let answer = boot.feed(&out);
            s.receive(&answer);
        }
        s.status()
    }

    #[test]
    fn a_sketch_is_written_verified_and_started() {
        let img = image(5000);
        let mut boot = Optiboot::new();
        let mut s = Session::new(&UNO, &img);
        assert_eq!(s.status(), Status::Working { phase: Phase::Syncing, done: 0, total: 80 });
        assert_eq!(run(&mut s, &mut boot, b"\x00hello from the old sketch\x14"), Status::Done);
        assert_eq!(&boot.flash[..img.bytes.len()], &img.bytes[..]);
        assert!(boot.started, "leaving programming mode starts the sketch");
    }

    #[test]
    fn a_silent_board_a_wrong_chip_and_a_flipped_bit_are_explained() {
        let img = image(300);
        let mut s = Session::new(&UNO, &img);
        for _ in 0..SYNC_TRIES {
            assert_eq!(s.transmit(), [GET_SYNC, CRC_EOP]);
            s.timeout();
        }
        assert_eq!(s.status(), Status::Failed(FlashError::NoBootloader));
        assert!(FlashError::NoBootloader.to_string().contains("no other program"));

        let mut boot = Optiboot::new();
        boot.signature = [0x1e, 0x98, 0x01];
        let mut s = Session::new(&UNO, &img);
        let Status::Failed(e) = run(&mut s, &mut boot, &[]) else { panic!() };
        assert!(e.to_string().contains("ATmega2560 (Arduino Mega 2560)"), "{e}");
        assert!(boot.flash.iter().all(|&b| b == 0xff), "nothing is written to the wrong chip");

        // A cable pulled during the writing: the session says so, and a second session on the
        // same bootloader finishes the job.
        let mut boot = Optiboot::new();
        let mut s = Session::new(&UNO, &img);
        for _ in 0..7 {
            let out = s.transmit();
            let a = boot.feed(&out);
            s.receive(&a);
        }
        s.transmit();
        s.timeout();
        assert_eq!(s.status(), Status::Failed(FlashError::Silent { during: "writing" }));
        let mut again = Session::new(&UNO, &img);
        assert_eq!(run(&mut again, &mut boot, &[]), Status::Done);

        // A bit that does not stick: the verification finds it.
        let mut boot = Optiboot::new();
        let mut s = Session::new(&UNO, &img);
        let mut flipped = false;
        loop {
            let out = s.transmit();
            if out.first() == Some(&READ_PAGE) && !flipped {
                boot.flash[130] ^= 0x04;
                flipped = true;
            }
            let a = boot.feed(&out);
            s.receive(&a);
            if !matches!(s.status(), Status::Working { .. }) {
                break;
            }
        }
        assert_eq!(s.status(), Status::Failed(FlashError::Verify { address: 128 }));
    }

    #[test]
    fn stale_bytes_that_look_like_an_answer_do_not_pass_for_the_sync() {
        let img = image(300);
        let mut boot = Optiboot::new();
        let mut s = Session::new(&UNO, &img);
        // An old sketch's frame holding INSYNC OK arrives before the bootloader's answer.
        s.receive(&[0x00, 0x14, 0x10, 0x42]);
        assert!(matches!(s.status(), Status::Working { phase: Phase::Syncing, .. }));
        assert_eq!(run(&mut s, &mut boot, &[]), Status::Done);
        assert_eq!(&boot.flash[..img.bytes.len()], &img.bytes[..]);
    }

    #[test]
    fn late_answers_to_repeated_syncs_are_dropped() {
        let img = image(300);
        let mut boot = Optiboot::new();
        let mut s = Session::new(&UNO, &img);
        // Two syncs answered, then the answers to two more that a timeout had sent again.
        for _ in 0..2 {
            let a = boot.feed(&s.transmit());
            s.receive(&a);
        }
        s.receive(&[INSYNC, OK, INSYNC, OK]);
        assert_eq!(run(&mut s, &mut boot, &[]), Status::Done);
    }

    #[test]
    fn noise_after_the_sync_stops_the_session() {
        let img = image(200);
        let mut boot = Optiboot::new();
        let mut s = Session::new(&UNO, &img);
        for _ in 0..2 {
            let a = boot.feed(&s.transmit());
            s.receive(&a);
        }
        s.transmit();
        s.receive(&[0x55]);
        let Status::Failed(e) = s.status() else { panic!() };
        assert!(
            e.to_string().contains("0x55 out of turn while reading the chip's signature"),
            "{e}"
        );
    }
}
