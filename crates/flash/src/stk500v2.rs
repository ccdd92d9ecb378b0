//! STK500 version 2 as the Mega 2560's bootloader speaks it (Atmel AVR068): every message is
//! framed as `0x1B`, a sequence number, a 16-bit big-endian body length, `0x0E`, the body and
//! an XOR checksum of all the bytes before it; an answer repeats the command's id, then
//! `STATUS_CMD_OK` (0x00) and any data. The session signs on, reads the three signature bytes,
//! enters programming mode, writes every page (load the word address, program the page), reads
//! every page back and compares it, and leaves programming mode, which starts the sketch.
//!
//! Like [`crate::stk500v1`], no I/O and no clock: [`Session::transmit`], [`Session::receive`],
//! [`Session::timeout`], [`Session::status`]. The errors and the progress are the same types.

use std::collections::VecDeque;

use crate::session::Core;
use crate::stk500v1::{FlashError, Phase, Status};
use crate::{Board, Image};

const START: u8 = 0x1b;
const TOKEN: u8 = 0x0e;
const SIGN_ON: u8 = 0x01;
const LOAD_ADDRESS: u8 = 0x06;
const ENTER_PROGMODE: u8 = 0x10;
const LEAVE_PROGMODE: u8 = 0x11;
const PROGRAM_FLASH: u8 = 0x13;
const READ_FLASH: u8 = 0x14;
const READ_SIGNATURE: u8 = 0x1b;
const STATUS_OK: u8 = 0x00;

/// How many times the sign-on is tried before the board is declared silent.
pub const SIGN_ON_TRIES: u32 = 10;

/// A framed message: start, sequence, length, token, body, checksum.
pub fn frame(seq: u8, body: &[u8]) -> Vec<u8> {
    let n = body.len().min(usize::from(u16::MAX));
    let mut out = Vec::with_capacity(n + 6);
    out.extend_from_slice(&[START, seq, (n >> 8) as u8, (n & 0xff) as u8, TOKEN]);
    out.extend_from_slice(body.get(..n).unwrap_or(body));
    let sum = out.iter().fold(0u8, |a, b| a ^ b);
    out.push(sum);
    out
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    Ok,
    SignatureByte(usize),
    Page { address: usize, n: usize },
}

#[derive(Debug, Clone)]
struct Step {
    body: Vec<u8>,
    expect: Expect,
    phase: Phase,
    during: &'static str,
}

impl crate::session::Step for Step {
    fn phase(&self) -> Phase {
        self.phase
    }
}

/// One programming session of a board with an STK500v2 bootloader.
#[derive(Debug, Clone)]
pub struct Session {
    board: Board,
    image: Image,
    /// What every session keeps (the steps, the bytes to send, the progress, the end).
    core: Core<Step>,
    rx: Vec<u8>,
    seq: u8,
    tries: u32,
    signature: [u8; 3],
}

fn load_address(address: usize) -> Vec<u8> {
    // In words; bit 31 asks for the extended address that flash above 128 KiB needs.
    let word = (address / 2) as u32 | if address >= 1 << 17 { 1 << 31 } else { 0 };
    let [a, b, c, d] = word.to_be_bytes();
    vec![LOAD_ADDRESS, a, b, c, d]
}

impl Session {
    /// A session that will program `image` (checked with [`Image::for_board`]) into `board`,
    /// its first sign-on ready to send, after the caller's reset of the board.
    pub fn new(board: &Board, image: &Image) -> Session {
        let mut steps = VecDeque::new();
        for k in 0..3 {
            steps.push_back(Step {
                body: vec![READ_SIGNATURE, 0, 0, 0, k as u8, 0],
                expect: Expect::SignatureByte(k),
                phase: Phase::Checking,
                during: "reading the chip's signature",
            });
        }
        steps.push_back(Step {
            // Timeout, stabilisation delay, command execution delay, sync loops, byte delay,
            // poll value and index, and the four bytes of "programming enable" (AVR068).
            body: vec![ENTER_PROGMODE, 200, 100, 25, 32, 0, 0x53, 3, 0xac, 0x53, 0, 0],
            expect: Expect::Ok,
            phase: Phase::Checking,
            during: "entering programming mode",
        });
        let pb = board.page_bytes;
        let mut pages = 0;
        for (address, page) in image.pages(pb) {
            steps.push_back(Step {
                body: load_address(address),
                expect: Expect::Ok,
                phase: Phase::Writing,
                during: "writing",
            });
            let n = page.len();
            let mut body = vec![
                PROGRAM_FLASH,
                (n >> 8) as u8,
                (n & 0xff) as u8,
                0xc1,
                10,
                0x40,
                0x4c,
                0x20,
                0,
                0,
            ];
            body.extend_from_slice(page);
            steps.push_back(Step {
                body,
                expect: Expect::Ok,
                phase: Phase::Writing,
                during: "writing",
            });
            pages += 1;
        }
        for (address, page) in image.pages(pb) {
            steps.push_back(Step {
                body: load_address(address),
                expect: Expect::Ok,
                phase: Phase::Verifying,
                during: "verifying",
            });
            let n = page.len();
            steps.push_back(Step {
                body: vec![READ_FLASH, (n >> 8) as u8, (n & 0xff) as u8, 0x20],
                expect: Expect::Page { address, n },
                phase: Phase::Verifying,
                during: "verifying",
            });
        }
        steps.push_back(Step {
            body: vec![LEAVE_PROGMODE, 1, 1],
            expect: Expect::Ok,
            phase: Phase::Finishing,
            during: "starting the new sketch",
        });
        Session {
            board: *board,
            image: image.clone(),
            core: Core::new(steps, frame(0, &[SIGN_ON]), pages),
            rx: Vec::new(),
            seq: 0,
            tries: 1,
            signature: [0; 3],
        }
    }

    /// The bytes to write to the port now.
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
        self.seq = self.seq.wrapping_add(1);
        let seq = self.seq;
        if let Some(step) = self.core.next_step() {
            let bytes = frame(seq, &step.body);
            self.core.out = bytes;
        }
    }

    /// No answer came in time: the sign-on is sent again (up to [`SIGN_ON_TRIES`] times); a
    /// silence after it stops the session.
    pub fn timeout(&mut self) {
        if self.core.over() {
            return;
        }
        if !self.core.ready {
            if self.tries >= SIGN_ON_TRIES {
                self.fail(FlashError::NoBootloader);
            } else {
                self.tries += 1;
                self.rx.clear();
                self.core.out = frame(self.seq, &[SIGN_ON]);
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
            if self.rx.is_empty() && b != START {
                // Before the sign-on, what the old sketch left is skipped; after it, a stray
                // byte between answers breaks the protocol.
                if self.core.ready {
                    let during = self.core.steps.front().map_or("finishing", |s| s.during);
                    self.fail(FlashError::OutOfSync { during, byte: b });
                }
                continue;
            }
            self.rx.push(b);
            if self.rx.len() < 5 {
                continue;
            }
            let n = usize::from(self.rx.get(2).copied().unwrap_or(0)) << 8
                | usize::from(self.rx.get(3).copied().unwrap_or(0));
            if self.rx.get(4) != Some(&TOKEN) || n == 0 {
                self.rx.clear();
                continue;
            }
            if self.rx.len() < n + 6 {
                continue;
            }
            let msg = std::mem::take(&mut self.rx);
            let sum = msg.iter().fold(0u8, |a, b| a ^ b);
            let body = msg.get(5..5 + n).unwrap_or(&[]).to_vec();
            if sum != 0 {
                // A damaged answer: before the sign-on it is skipped.
                if self.core.ready {
                    let during = self.core.steps.front().map_or("finishing", |s| s.during);
                    let byte = msg.last().copied().unwrap_or(0);
                    self.fail(FlashError::OutOfSync { during, byte });
                }
                continue;
            }
            if msg.get(1) != Some(&self.seq) {
                // The late answer to a message sent again (a repeated sign-on): its sequence
                // number is not the current one, and it is dropped.
                continue;
            }
            self.answer(&body);
        }
    }

    fn answer(&mut self, body: &[u8]) {
        if !self.core.ready {
            if body.first() == Some(&SIGN_ON) && body.get(1) == Some(&STATUS_OK) {
                self.core.ready = true;
                self.send_next();
            }
            return;
        }
        let Some(step) = self.core.steps.front() else { return };
        let (expect, during, id) = (step.expect, step.during, step.body.first().copied());
        if body.first().copied() != id || body.get(1) != Some(&STATUS_OK) {
            self.fail(FlashError::OutOfSync { during, byte: body.get(1).copied().unwrap_or(0) });
            return;
        }
        match expect {
            Expect::Ok => {
                if id == Some(PROGRAM_FLASH) {
                    self.core.written += 1;
                }
            }
            Expect::SignatureByte(k) => {
                if let Some(slot) = self.signature.get_mut(k) {
                    *slot = body.get(2).copied().unwrap_or(0);
                }
                if k == 2 && self.signature != self.board.signature {
                    self.fail(FlashError::WrongChip {
                        found: self.signature,
                        expected: self.board.name,
                    });
                    return;
                }
            }
            Expect::Page { address, n } => {
                if body.get(2..2 + n) != self.image.bytes.get(address..address + n) {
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
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;
    use crate::board::MEGA2560;

    /// A model of the Mega's stk500boot, from its source's message loop.
    struct Stk500boot {
        flash: Vec<u8>,
        signature: [u8; 3],
        address: usize,
        rx: Vec<u8>,
        left: bool,
    }

    impl Stk500boot {
        fn new() -> Stk500boot {
            Stk500boot {
                flash: vec![0xff; 256 * 1024],
                signature: MEGA2560.signature,
                address: 0,
                rx: vec![],
                left: false,
            }
        }

        fn feed(&mut self, bytes: &[u8]) -> Vec<u8> {
            let mut out = Vec::new();
            for &b in bytes {
                self.rx.push(b);
                if self.rx.len() < 5 {
                    continue;
                }
                let n = (self.rx[2] as usize) << 8 | self.rx[3] as usize;
                if self.rx.len() < n + 6 {
                    continue;
                }
                let msg = std::mem::take(&mut self.rx);
                assert_eq!(msg.iter().fold(0u8, |a, b| a ^ b), 0, "a bad checksum from the host");
                let (seq, body) = (msg[1], &msg[5..5 + n]);
                let reply: Vec<u8> = match body[0] {
                    SIGN_ON => [&[SIGN_ON, STATUS_OK, 8][..], b"AVRISP_2"].concat(),
                    READ_SIGNATURE => {
                        vec![READ_SIGNATURE, STATUS_OK, self.signature[body[4] as usize], STATUS_OK]
                    }
                    LOAD_ADDRESS => {
                        let w = u32::from_be_bytes([body[1] & 0x7f, body[2], body[3], body[4]]);
                        self.address = 2 * w as usize;
                        vec![LOAD_ADDRESS, STATUS_OK]
                    }
                    PROGRAM_FLASH => {
                        let k = (body[1] as usize) << 8 | body[2] as usize;
                        self.flash[self.address..self.address + k]
                            .copy_from_slice(&body[10..10 + k]);
                        self.address += k;
                        vec![PROGRAM_FLASH, STATUS_OK]
                    }
                    READ_FLASH => {
                        let k = (body[1] as usize) << 8 | body[2] as usize;
                        let mut r = vec![READ_FLASH, STATUS_OK];
                        r.extend_from_slice(&self.flash[self.address..self.address + k]);
                        r.push(STATUS_OK);
                        self.address += k;
                        r
                    }
                    LEAVE_PROGMODE => {
                        self.left = true;
                        vec![LEAVE_PROGMODE, STATUS_OK]
                    }
                    id => vec![id, STATUS_OK],
                };
                out.extend(frame(seq, &reply));
            }
            out
        }
    }

    fn image(n: usize) -> Image {
        Image { bytes: (0..n).map(|k| (k * 13 % 253) as u8).collect() }
            .for_board(&MEGA2560)
            .unwrap()
    }

    fn run(s: &mut Session, boot: &mut Stk500boot) -> Status {
        for _ in 0..200_000 {
            let out = s.transmit();
            if out.is_empty() {
                if !matches!(s.status(), Status::Working { .. }) {
                    break;
                }
                s.timeout();
                continue;
            }
            let a = boot.feed(&out);
            s.receive(&a);
        }
        s.status()
    }

    #[test]
    fn frames_carry_their_xor_checksum() {
        assert_eq!(frame(1, &[SIGN_ON]), [0x1b, 0x01, 0x00, 0x01, 0x0e, 0x01, 0x14]);
    }

    #[test]
    fn a_sketch_above_128_kib_is_written_verified_and_started() {
        // 150 KiB: its upper pages need the extended address.
        let img = image(150 * 1024);
        let mut boot = Stk500boot::new();
        let mut s = Session::new(&MEGA2560, &img);
        s.receive(b"old sketch output");
        assert_eq!(run(&mut s, &mut boot), Status::Done);
        assert_eq!(&boot.flash[..img.bytes.len()], &img.bytes[..]);
        assert!(boot.left);
    }

    #[test]
    fn a_late_answer_to_a_repeated_sign_on_is_dropped() {
        let img = image(2000);
        let mut boot = Stk500boot::new();
        let mut s = Session::new(&MEGA2560, &img);
        let first = s.transmit();
        s.timeout();
        let again = s.transmit();
        assert_eq!(first, again, "the same sign-on, sent again");
        let mut answers = boot.feed(&first);
        answers.extend(boot.feed(&again));
        s.receive(&answers);
        assert_eq!(run(&mut s, &mut boot), Status::Done);
    }

    #[test]
    fn an_uno_chip_on_the_mega_setting_is_refused() {
        let mut boot = Stk500boot::new();
        boot.signature = [0x1e, 0x95, 0x0f];
        let mut s = Session::new(&MEGA2560, &image(1000));
        let Status::Failed(e) = run(&mut s, &mut boot) else { panic!() };
        assert!(e.to_string().contains("ATmega328P"), "{e}");
        let mut silent = Session::new(&MEGA2560, &image(1000));
        for _ in 0..SIGN_ON_TRIES {
            silent.transmit();
            silent.timeout();
        }
        assert_eq!(silent.status(), Status::Failed(FlashError::NoBootloader));
    }
}
