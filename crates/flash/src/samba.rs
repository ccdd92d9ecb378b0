//! SAM-BA as Arduino's SAMD bootloader speaks it on the MKR Zero's own USB port
//! (ArduinoCore-samd, `bootloaders/zero/sam_ba_monitor.c`), driven the way `bossac` drives it
//! when the bootloader's version names Arduino's extension commands, `[Arduino:XYZ]`
//! (shumatech/BOSSA and Arduino's fork arduino/BOSSA, `src/Samba.cpp`).
//!
//! Conventions: a command is ASCII, a letter, hexadecimal numbers without `0x` (eight digits,
//! upper case, as bossac writes them; the bootloader reads either case), a comma between two
//! numbers, and `#`. Addresses are the chip's: flash from 0 (the sketch from 0x2000, after the
//! bootloader's 8 KiB), SRAM from 0x2000_0000. In the binary mode that `N#` selects the
//! bootloader neither echoes nor prompts, and answers:
//!
//! | sent | answer |
//! |---|---|
//! | `N#` (binary mode) | `\n\r` |
//! | `V#` (version) | `v2.0 [Arduino:XYZ] Apr 11 2019 …`, then `\n\r` |
//! | `X<addr>#` (erase from `addr` to the end of flash, row by row) | `X\n\r` |
//! | `S<addr>,<len>#` then `len` raw bytes (into SRAM) | nothing |
//! | `Y<addr>,0#` (the SRAM buffer to copy from) | `Y\n\r` |
//! | `Y<addr>,<len>#` (copy `len` bytes of the buffer to flash at `addr`) | `Y\n\r` |
//! | `Z<addr>,<len>#` (CRC-16/XMODEM of memory) | `Z`, eight hex digits, `#\n\r` |
//! | `W<addr>,<value>#` (write a word) | nothing |
//!
//! The session sends `N#` until `\n\r` comes back, reads the version and requires Arduino's
//! `X`, `Y` and `Z`, erases the sketch's flash from 0x2000, writes the image in chunks of up to
//! [`CHUNK_BYTES`] (into the SRAM buffer at [`Samd::buffer`], then buffer to flash), compares
//! the bootloader's CRC of every chunk with the image's, and resets the chip by writing the
//! Cortex-M0+'s AIRCR (`W E000ED0C,05FA0004#`, bossac's `Device::reset` for the SAMD21), which
//! starts the new sketch. That write has no answer (the chip resets under it): the session is
//! done once [`Session::transmit`] has handed it out. Progress counts chunks, written then
//! verified.
//!
//! The chunk that holds the vector table (at 0x2000) is written last, after every other chunk
//! is verified: the bootloader starts a sketch only when the word at 0x2000 is not erased
//! (`main.c`, `check_start_application`), so a flash that stops early (a pulled cable, a chunk
//! that fails to verify) leaves the board in its bootloader at every reset, ready for the next
//! try. Arduino's 1200-baud reset leaves it the same way: it erases the row at 0x2000 before it
//! resets (`cores/arduino/Reset.cpp`).
//!
//! Two faults of the bootloader shape the bytes:
//! - It reads its USB port a packet (64 bytes) at a time. When the data of an `S` arrives in
//!   the packet of the command, it stores that part, then reads the rest over it from the
//!   buffer's start; and a packet it reads for data beyond the bytes it wants loses its tail.
//!   Bossac flushes the port between the command and the data; a browser cannot make a USB
//!   packet end. So the command is padded in front with 0xFF, which the monitor loop skips, to
//!   fill one packet by itself, and chunks are whole pages: the data, and the next command,
//!   start on packet boundaries however the host packs its writes.
//! - A port opened again without a reset may find the bootloader in the middle of an `S`,
//!   waiting for data that never came. From the second try on, the sync is sent after
//!   [`CHUNK_BYTES`] of 0xFF: enough to end any such wait, and skipped otherwise.
//!
//! Answers: what arrives before `N#` goes out is stale and skipped, and so is everything up to
//! the first `\n\r` after it. Until the version, lines that hold none are dropped (late answers
//! to a repeated `N#`, noise that looked like one). After it, an answer must start with its
//! letter: anything else stops the session as out of sync (in binary mode nothing else talks).
//!
//! Like [`crate::stk500v1`], no I/O and no clock: [`Session::transmit`] gives the bytes to
//! write (everything up to the next answer, as one write), [`Session::receive`] takes what the
//! port read, [`Session::timeout`] says that an answer did not come within
//! [`Session::wait_ms`] (the erase of the whole sketch flash takes seconds), and
//! [`Session::status`] says where it is. The errors and the progress are the same types. The
//! caller brings the bootloader up first: opening the sketch's port at [`TOUCH_BAUD`] and
//! closing it resets the board into the bootloader, which comes back as another USB device (a
//! port to choose again); so does a double tap of the reset button.

use std::collections::VecDeque;

use crate::Image;
use crate::session::Core;
use crate::stk500v1::{FlashError, Phase, Status};

/// A SAMD chip's memory as Arduino's bootloader leaves it to the sketch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Samd {
    /// The chip's name.
    pub name: &'static str,
    /// The flash, bytes from address 0.
    pub flash_bytes: usize,
    /// Where the sketch starts: the bootloader's size.
    pub sketch_start: usize,
    /// The flash page, bytes (the unit of a write).
    pub page_bytes: usize,
    /// The flash row, bytes: four pages, the unit of an erase.
    pub row_bytes: usize,
    /// The SRAM's first address.
    pub sram_start: u32,
    /// The SRAM, bytes.
    pub sram_bytes: u32,
    /// The SRAM buffer the chunks go through on their way to flash.
    pub buffer: u32,
}

/// The MKR Zero's chip. 256 KiB of flash in 4096 pages of 64 bytes, rows of four pages, and
/// 32 KiB of SRAM at 0x2000_0000 (SAM D21 datasheet: "Memories", NVMCTRL; bossac's
/// `Device.cpp` lists the G18A as 4096 pages of 64 bytes). The bootloader keeps the first
/// 8 KiB (ArduinoCore-samd `bootloaders/zero/README.md`: sketches start at 0x2000). The buffer
/// at 0x2000_5000 is the one Arduino's bossac uses with this bootloader: its page buffer sits
/// `ATSAM_APPLET_MAX_SIZE` (0x1000) above the SAMD21's `BUFFER_ADDR` (0x2000_4000)
/// (arduino/BOSSA, branch `arduino`, `src/Devices.h` and `src/Flash.cpp`), clear of the
/// bootloader's variables at the bottom of the SRAM and of its stack and double-tap word at
/// the top.
pub const SAMD21G18A: Samd = Samd {
    name: "SAMD21G18A",
    flash_bytes: 256 * 1024,
    sketch_start: 0x2000,
    page_bytes: 64,
    row_bytes: 256,
    sram_start: 0x2000_0000,
    sram_bytes: 32 * 1024,
    buffer: 0x2000_5000,
};

/// How many times the sync is tried before the port is declared silent.
pub const SYNC_TRIES: u32 = 10;

/// The most bytes one chunk writes or checks: bossac's `writeBufferSize` and
/// `checksumBufferSize`, and its `Flasher::write` block.
pub const CHUNK_BYTES: usize = 4096;

/// The baud rate at which opening and closing the sketch's port resets the board into its
/// bootloader (ArduinoCore-samd `cores/arduino/USB/CDC.cpp`).
pub const TOUCH_BAUD: u32 = 1200;

/// The wait for a quick answer (the sync, the version, setting the buffer): bossac's
/// `TIMEOUT_QUICK` is 100 ms; a browser's event loop gets more.
pub const QUICK_MS: u32 = 500;

/// The wait for an answer that follows flash work (the erase, a chunk's write, its CRC):
/// bossac's `TIMEOUT_LONG`.
pub const LONG_MS: u32 = 5_000;

/// The bytes of one USB packet on the chip's full-speed port, the most the bootloader reads
/// at once (`SIZEBUFMAX` in `sam_ba_monitor.h`).
const USB_PACKET: usize = 64;
/// A byte the monitor loop skips (`if (*ptr == 0xff) continue;`).
const SKIPPED: u8 = 0xff;
/// The Cortex-M0+'s Application Interrupt and Reset Control Register, and the value that asks
/// for a system reset (its key 0x05FA and SYSRESETREQ).
const AIRCR: u32 = 0xe000_ed0c;
const SYSRESETREQ: u32 = 0x05fa_0004;
/// The longest version line kept while looking for one.
const MAX_LINE: usize = 256;

/// CRC-16/XMODEM (polynomial 0x1021, initial 0, neither reflected nor inverted), the checksum
/// the bootloader's `Z` computes (`serial_add_crc` in `sam_ba_serial.c`) and bossac's
/// `crc16Calc`. Its check value, of `"123456789"`, is 0x31C3.
pub fn crc16_xmodem(bytes: &[u8]) -> u16 {
    let mut crc: u16 = 0;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 { (crc << 1) ^ 0x1021 } else { crc << 1 };
        }
    }
    crc
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    /// A line holding the version.
    Version,
    /// The command's letter, then `\n\r`.
    Ack(u8),
    /// `Z`, eight hex digits, `#\n\r`: the CRC of the chunk at `address`, to compare with `crc`.
    Crc { address: usize, crc: u16 },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Count {
    Nothing,
    Written,
    Verified,
}

#[derive(Debug, Clone)]
struct Step {
    bytes: Vec<u8>,
    /// `None`: no answer comes (the reset).
    expect: Option<Expect>,
    count: Count,
    phase: Phase,
    during: &'static str,
    wait_ms: u32,
}

impl crate::session::Step for Step {
    fn phase(&self) -> Phase {
        self.phase
    }
}

/// One programming session of a MKR Zero through its SAM-BA bootloader (see the module doc).
#[derive(Debug, Clone)]
pub struct Session {
    /// What every session keeps (the steps, the bytes to send, the progress, the end).
    core: Core<Step>,
    /// Bytes received towards the current answer.
    rx: Vec<u8>,
    /// A sync has gone out: what arrives from now on may answer it.
    sync_sent: bool,
    tries: u32,
}

fn step(text: &str, expect: Expect, phase: Phase, during: &'static str, wait_ms: u32) -> Step {
    Step {
        bytes: text.as_bytes().to_vec(),
        expect: Some(expect),
        count: Count::Nothing,
        phase,
        during,
        wait_ms,
    }
}

/// The sync: `N#`, after a drain from the second try on (see the module doc).
fn sync(first: bool) -> Vec<u8> {
    let mut bytes = if first { Vec::new() } else { vec![SKIPPED; CHUNK_BYTES] };
    bytes.extend_from_slice(b"N#");
    bytes
}

/// Writing `data` to flash at `address`: into the SRAM buffer (the command alone in a padded
/// packet, the data after it) and the buffer's address set, then the copy to flash.
fn write_chunk(chip: &Samd, address: usize, data: &[u8], steps: &mut VecDeque<Step>) {
    let cmd = format!("S{:08X},{:08X}#", chip.buffer, data.len());
    let mut bytes = vec![SKIPPED; USB_PACKET.saturating_sub(cmd.len())];
    bytes.extend_from_slice(cmd.as_bytes());
    bytes.extend_from_slice(data);
    bytes.extend_from_slice(format!("Y{:08X},0#", chip.buffer).as_bytes());
    steps.push_back(Step {
        bytes,
        expect: Some(Expect::Ack(b'Y')),
        count: Count::Nothing,
        phase: Phase::Writing,
        during: "writing",
        wait_ms: QUICK_MS,
    });
    let mut copy = step(
        &format!("Y{address:08X},{:08X}#", data.len()),
        Expect::Ack(b'Y'),
        Phase::Writing,
        "writing",
        LONG_MS,
    );
    copy.count = Count::Written;
    steps.push_back(copy);
}

fn verify_chunk(address: usize, data: &[u8], steps: &mut VecDeque<Step>) {
    let mut check = step(
        &format!("Z{address:08X},{:08X}#", data.len()),
        Expect::Crc { address, crc: crc16_xmodem(data) },
        Phase::Verifying,
        "verifying",
        LONG_MS,
    );
    check.count = Count::Verified;
    steps.push_back(check);
}

/// The version in a line the bootloader sent: from a `v` and a digit, its printable text.
fn version_in(line: &[u8]) -> Option<String> {
    let start = line.windows(2).position(|w| matches!(w, [b'v', d] if d.is_ascii_digit()))?;
    let text = line
        .get(start..)?
        .iter()
        .take_while(|c| c.is_ascii_graphic() || **c == b' ')
        .map(|&c| char::from(c))
        .collect();
    Some(text)
}

/// Whether a version names Arduino's erase (`X`), write-buffer (`Y`) and checksum (`Z`)
/// commands, as bossac's `Samba::init` reads them: the letters between `[Arduino:` and `]`.
fn has_arduino_commands(version: &str) -> bool {
    version
        .split_once("[Arduino:")
        .and_then(|(_, rest)| rest.split_once(']'))
        .is_some_and(|(letters, _)| ['X', 'Y', 'Z'].iter().all(|c| letters.contains(*c)))
}

impl Session {
    /// A session that will program `image` (from [`Image::from_bin`], checked and whole pages)
    /// into a MKR Zero, its first sync ready to send. The caller has brought the bootloader up
    /// (the 1200-baud reset, or a double tap) and opened its port.
    pub fn new(image: &Image) -> Session {
        let chip = SAMD21G18A;
        let mut bytes = image.bytes.clone();
        bytes.resize(bytes.len().div_ceil(chip.page_bytes) * chip.page_bytes, 0xff);
        let chunks: Vec<(usize, &[u8])> = bytes
            .chunks(CHUNK_BYTES)
            .enumerate()
            .map(|(k, c)| (chip.sketch_start + k * CHUNK_BYTES, c))
            .collect();
        let mut steps = VecDeque::new();
        steps.push_back(step(
            "V#",
            Expect::Version,
            Phase::Checking,
            "reading the bootloader's version",
            QUICK_MS,
        ));
        steps.push_back(step(
            &format!("X{:08X}#", chip.sketch_start),
            Expect::Ack(b'X'),
            Phase::Writing,
            "erasing the old sketch",
            LONG_MS,
        ));
        // The chunk with the vector table last (see the module doc).
        if let Some((first, rest)) = chunks.split_first() {
            for &(address, data) in rest {
                write_chunk(&chip, address, data, &mut steps);
            }
            for &(address, data) in rest {
                verify_chunk(address, data, &mut steps);
            }
            write_chunk(&chip, first.0, first.1, &mut steps);
            verify_chunk(first.0, first.1, &mut steps);
        }
        steps.push_back(Step {
            bytes: format!("W{AIRCR:08X},{SYSRESETREQ:08X}#").into_bytes(),
            expect: None,
            count: Count::Nothing,
            phase: Phase::Finishing,
            during: "starting the new sketch",
            wait_ms: QUICK_MS,
        });
        Session {
            core: Core::new(steps, sync(true), chunks.len()),
            rx: Vec::new(),
            sync_sent: false,
            tries: 1,
        }
    }

    /// The bytes to write to the port now, as one write (empty when there is nothing to send).
    /// Handing out the reset, the last of them, ends the session: [`Status::Done`].
    pub fn transmit(&mut self) -> Vec<u8> {
        let out = std::mem::take(&mut self.core.out);
        if out.is_empty() || self.core.over() {
            return out;
        }
        if !self.core.ready {
            self.sync_sent = true;
        } else if self.core.steps.front().is_some_and(|s| s.expect.is_none()) {
            self.core.steps.pop_front();
            self.send_next();
        }
        out
    }

    /// How long to wait for the answer to what was sent last before calling
    /// [`Session::timeout`]: [`QUICK_MS`], or [`LONG_MS`] after flash work.
    pub fn wait_ms(&self) -> u32 {
        if !self.core.ready {
            return QUICK_MS;
        }
        self.core.steps.front().map_or(QUICK_MS, |s| s.wait_ms)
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
            let bytes = std::mem::take(&mut step.bytes);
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
            if self.tries >= SYNC_TRIES {
                self.fail(FlashError::NoSambaBootloader);
            } else {
                self.tries += 1;
                self.rx.clear();
                self.core.out = sync(false);
            }
            return;
        }
        if let Some(step) = self.core.steps.front()
            && step.expect.is_some()
        {
            let during = step.during;
            self.fail(FlashError::Silent { during });
        }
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
            // Before the sync goes out, what the line holds is stale; after it, the first
            // `\n\r` is taken for its answer (noise that holds one only makes the version's
            // wait drop the real answer).
            if !self.sync_sent {
                return;
            }
            self.rx.push(b);
            if self.rx.ends_with(b"\n\r") {
                self.rx.clear();
                self.core.ready = true;
                self.send_next();
            } else if self.rx.len() >= 2 {
                let last = self.rx.last().copied();
                self.rx.clear();
                self.rx.extend(last);
            }
            return;
        }
        let Some(step) = self.core.steps.front() else { return };
        let Some(expect) = step.expect else { return };
        let during = step.during;
        match expect {
            Expect::Version => {
                self.rx.push(b);
                if let Some(line) = self.rx.strip_suffix(b"\n\r") {
                    let version = version_in(line);
                    self.rx.clear();
                    match version {
                        // A late answer to a repeated sync, or noise: the version is still to come.
                        None => {}
                        Some(v) if has_arduino_commands(&v) => self.answered(),
                        Some(version) => self.fail(FlashError::NotArduinoSamba { version }),
                    }
                } else if self.rx.len() > MAX_LINE {
                    let cut = self.rx.len() - MAX_LINE;
                    self.rx.drain(..cut);
                }
            }
            Expect::Ack(letter) => {
                if [letter, b'\n', b'\r'].get(self.rx.len()) != Some(&b) {
                    self.fail(FlashError::OutOfSync { during, byte: b });
                    return;
                }
                self.rx.push(b);
                if self.rx.len() == 3 {
                    self.rx.clear();
                    self.answered();
                }
            }
            Expect::Crc { address, crc } => {
                let fits = match self.rx.len() {
                    0 => b == b'Z',
                    1..=8 => b.is_ascii_hexdigit(),
                    9 => b == b'#',
                    10 => b == b'\n',
                    11 => b == b'\r',
                    _ => false,
                };
                if !fits {
                    self.fail(FlashError::OutOfSync { during, byte: b });
                    return;
                }
                self.rx.push(b);
                if self.rx.len() < 12 {
                    return;
                }
                let found = self
                    .rx
                    .get(1..9)
                    .and_then(|h| std::str::from_utf8(h).ok())
                    .and_then(|h| u32::from_str_radix(h, 16).ok());
                self.rx.clear();
                match found {
                    Some(v) if v == u32::from(crc) => self.answered(),
                    Some(_) => self.fail(FlashError::Verify { address }),
                    None => self.fail(FlashError::OutOfSync { during, byte: b }),
                }
            }
        }
    }

    /// The current step's answer came, whole and right.
    fn answered(&mut self) {
        match self.core.steps.pop_front().map(|s| s.count) {
            Some(Count::Written) => self.core.written += 1,
            Some(Count::Verified) => self.core.verified += 1,
            Some(Count::Nothing) | None => {}
        }
        self.send_next();
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use proptest::prelude::*;

    use super::*;

    const FLASH: usize = 256 * 1024;
    const SRAM: u32 = 0x2000_0000;
    const SRAM_BYTES: usize = 32 * 1024;
    const ROW: usize = 256;

    /// CRC-16/XMODEM the bootloader's way, from a table (`serial_add_crc`): a second
    /// implementation to check the session's against.
    fn crc_by_table(data: &[u8]) -> u16 {
        let mut table = [0_u16; 256];
        for (i, t) in table.iter_mut().enumerate() {
            let mut c = (i as u16) << 8;
            for _ in 0..8 {
                c = if c & 0x8000 != 0 { (c << 1) ^ 0x1021 } else { c << 1 };
            }
            *t = c;
        }
        data.iter()
            .fold(0, |crc, &b| (crc << 8) ^ table[usize::from((crc >> 8) ^ u16::from(b)) & 0xff])
    }

    /// A model of Arduino's SAMD bootloader on its USB port, from `sam_ba_monitor.c`: the host's
    /// write arrives in packets of 64 bytes; the monitor loop reads them one at a time and
    /// parses them byte by byte (0xFF skipped, hex digits into the number, `,` moves it to the
    /// address, `#` runs the command, any other byte names the command), with the packet faults
    /// of `S` described in the module doc. It holds 256 KiB of flash (the bootloader's 8 KiB
    /// filled with bytes other than 0xFF) that writes only turn from 1 to 0, like NOR flash,
    /// and 32 KiB of SRAM.
    #[derive(Debug)]
    struct Bootloader {
        flash: Vec<u8>,
        sram: Vec<u8>,
        /// The answer to `V#`, without its `\n\r`.
        version: String,
        terminal: bool,
        command: u8,
        number: u32,
        address: u32,
        /// The SRAM buffer that `Y` copies from.
        buffer: u32,
        /// An `S` waiting for data: the bytes still wanted, where they go, how many came.
        wait: Option<(usize, u32, usize)>,
        /// A flash byte whose bits in the mask flip as they are written.
        fault: Option<(usize, u8)>,
        /// Reset with a sketch at 0x2000: the sketch runs, SAM-BA is gone.
        sketch_runs: bool,
        /// The commands run, as text (`X00002000`).
        log: Vec<String>,
        text: String,
    }

    fn bootloader_byte(k: usize) -> u8 {
        (k % 251) as u8
    }

    impl Bootloader {
        fn new() -> Bootloader {
            let mut flash = vec![0xff; FLASH];
            for (k, b) in flash[..0x2000].iter_mut().enumerate() {
                *b = bootloader_byte(k);
            }
            Bootloader {
                flash,
                sram: vec![0; SRAM_BYTES],
                version: "v2.0 [Arduino:XYZ] Apr 11 2019 13:09:49".into(),
                terminal: false,
                command: b'z',
                number: 0,
                address: 0,
                buffer: 0,
                wait: None,
                fault: None,
                sketch_runs: false,
                log: vec![],
                text: String::new(),
            }
        }

        fn bootloader_intact(&self) -> bool {
            self.flash[..0x2000].iter().enumerate().all(|(k, &b)| b == bootloader_byte(k))
        }

        fn word(&self, at: usize) -> u32 {
            u32::from_le_bytes(self.flash[at..at + 4].try_into().unwrap())
        }

        /// A reset: the monitor starts again, or the sketch when the word at 0x2000 is set.
        fn reset(&mut self) {
            self.terminal = false;
            self.command = b'z';
            self.number = 0;
            self.wait = None;
            self.text.clear();
            self.sketch_runs = self.word(0x2000) != 0xffff_ffff;
        }

        /// A double tap of the reset button: the bootloader stays, whatever the flash holds.
        fn double_tap(&mut self) {
            self.reset();
            self.sketch_runs = false;
        }

        fn memory(&self, at: u32, n: usize) -> &[u8] {
            let a = at as usize;
            if a + n <= FLASH {
                &self.flash[a..a + n]
            } else if at >= SRAM && (at - SRAM) as usize + n <= SRAM_BYTES {
                &self.sram[(at - SRAM) as usize..(at - SRAM) as usize + n]
            } else {
                panic!("a read of {n} bytes at 0x{at:08X}, outside flash and SRAM")
            }
        }

        fn store(&mut self, at: u32, data: &[u8]) {
            assert!(at >= SRAM && (at - SRAM) as usize + data.len() <= SRAM_BYTES, "S at {at:#x}");
            let a = (at - SRAM) as usize;
            self.sram[a..a + data.len()].copy_from_slice(data);
        }

        /// One write of the host: what the bootloader answers.
        fn feed(&mut self, transfer: &[u8]) -> Vec<u8> {
            let mut out = Vec::new();
            for packet in transfer.chunks(64) {
                if self.sketch_runs {
                    break;
                }
                self.packet(packet, &mut out);
            }
            out
        }

        fn packet(&mut self, p: &[u8], out: &mut Vec<u8>) {
            if let Some((wanted, to, came)) = self.wait {
                // `cdc_read_buf_xmd`: at most the bytes wanted; the packet's rest is lost.
                let n = wanted.min(p.len());
                self.store(to + came as u32, &p[..n]);
                self.wait = (wanted > n).then_some((wanted - n, to, came + n));
                return;
            }
            let mut i = 0;
            while i < p.len() {
                let c = p[i];
                i += 1;
                match c {
                    0xff => {}
                    b'#' => {
                        self.log.push(std::mem::take(&mut self.text));
                        if self.terminal {
                            out.extend_from_slice(b"\n\r");
                        }
                        if self.command == b'S' {
                            // The data in this packet goes to the address; the rest is read
                            // from the following packets, over it from the address again.
                            let n = (p.len() - i).min(self.number as usize);
                            self.store(self.address, &p[i..i + n]);
                            i += n;
                            let j = n as u8;
                            if u32::from(j) < self.number {
                                self.wait =
                                    Some((self.number as usize - usize::from(j), self.address, 0));
                            }
                        } else if self.run(out) {
                            // The chip reset: the rest of the packet is lost with the monitor.
                            return;
                        }
                        self.command = b'z';
                        self.number = 0;
                        if self.terminal {
                            out.push(b'>');
                        }
                    }
                    b'0'..=b'9' | b'A'..=b'F' | b'a'..=b'f' => {
                        self.text.push(char::from(c));
                        let d = char::from(c).to_digit(16).unwrap();
                        self.number = (self.number << 4) | d;
                    }
                    b',' => {
                        self.text.push(',');
                        self.address = self.number;
                        self.number = 0;
                    }
                    _ => {
                        self.text = char::from(c).to_string();
                        self.command = c;
                        self.number = 0;
                    }
                }
            }
        }

        /// Runs the command; true when it reset the chip.
        fn run(&mut self, out: &mut Vec<u8>) -> bool {
            let (at, n) = (self.address, self.number);
            match self.command {
                b'N' => {
                    if !self.terminal {
                        out.extend_from_slice(b"\n\r");
                    }
                    self.terminal = false;
                }
                b'T' => {
                    self.terminal = true;
                    out.extend_from_slice(b"\n\r");
                }
                b'V' => {
                    out.extend_from_slice(self.version.as_bytes());
                    out.extend_from_slice(b"\n\r");
                }
                b'X' => {
                    let mut a = n as usize;
                    while a < FLASH {
                        let row = a / ROW * ROW;
                        self.flash[row..row + ROW].fill(0xff);
                        a += ROW;
                    }
                    out.extend_from_slice(b"X\n\r");
                }
                b'Y' if n == 0 => {
                    self.buffer = at;
                    out.extend_from_slice(b"Y\n\r");
                }
                b'Y' => {
                    let (to, n) = (at as usize, n as usize);
                    assert!(to + n <= FLASH && n % 4 == 0, "Y to {to:#x}, {n} bytes");
                    let data = self.memory(self.buffer, n).to_vec();
                    for (k, &v) in data.iter().enumerate() {
                        let mask = match self.fault {
                            Some((a, m)) if a == to + k => m,
                            _ => 0,
                        };
                        self.flash[to + k] &= v ^ mask;
                    }
                    out.extend_from_slice(b"Y\n\r");
                }
                b'Z' => {
                    let crc = crc_by_table(self.memory(at, n as usize));
                    out.extend_from_slice(format!("Z{:08X}#\n\r", u32::from(crc)).as_bytes());
                }
                b'W' if at == AIRCR && n == SYSRESETREQ => {
                    self.reset();
                    return true;
                }
                b'W' if at >= SRAM => self.store(at, &n.to_le_bytes()),
                b'w' => {
                    let v = u32::from_le_bytes(self.memory(at, 4).try_into().unwrap());
                    if self.terminal {
                        out.extend_from_slice(format!("0x{v:08X}\n\r").as_bytes());
                    } else {
                        out.extend_from_slice(&v.to_le_bytes());
                    }
                }
                // `G` runs an applet in SRAM and answers nothing over USB; the others here are
                // not used (an unknown command does nothing).
                _ => {}
            }
            false
        }
    }

    /// A pseudo-random sketch of `n` bytes with a vector table: the stack at the top of the
    /// SRAM, the reset handler in the sketch (Thumb).
    fn sketch(n: usize, seed: u32) -> Image {
        let mut x = seed;
        let mut b: Vec<u8> = (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                (x >> 24) as u8
            })
            .collect();
        b[..4].copy_from_slice(&0x2000_8000_u32.to_le_bytes());
        b[4..8].copy_from_slice(&0x0000_2a5d_u32.to_le_bytes());
        Image::from_bin(&b).unwrap()
    }

    /// Runs a session against `boot` until it stops, every status on the way in `seen`. A
    /// write with no answer waits for the timeout, as the caller's clock would.
    fn run_seen(s: &mut Session, boot: &mut Bootloader, seen: &mut Vec<Status>) -> Status {
        for _ in 0..10_000 {
            let status = s.status();
            seen.push(status.clone());
            if !matches!(status, Status::Working { .. }) {
                return status;
            }
            let out = s.transmit();
            if out.is_empty() {
                s.timeout();
                continue;
            }
            let answer = boot.feed(&out);
            s.receive(&answer);
        }
        panic!("the session did not end: {:?}", s.status())
    }

    fn run(s: &mut Session, boot: &mut Bootloader) -> Status {
        run_seen(s, boot, &mut Vec::new())
    }

    /// Runs a session until its write number `cut` (from 0), of which only the first
    /// `packets` USB packets arrive: the cable is pulled there, nothing more is read.
    fn run_cut(s: &mut Session, boot: &mut Bootloader, cut: usize, packets: usize) -> Status {
        let mut sent = 0;
        for _ in 0..10_000 {
            if !matches!(s.status(), Status::Working { .. }) {
                return s.status();
            }
            let out = s.transmit();
            if out.is_empty() {
                s.timeout();
                continue;
            }
            if sent == cut {
                boot.feed(&out[..(packets * 64).min(out.len())]);
                s.timeout();
                return s.status();
            }
            sent += 1;
            let answer = boot.feed(&out);
            s.receive(&answer);
        }
        panic!("the session did not end")
    }

    fn flashed(boot: &Bootloader, img: &Image) -> bool {
        boot.flash[0x2000..0x2000 + img.bytes.len()] == img.bytes[..]
            && boot.flash[0x2000 + img.bytes.len()..].iter().all(|&b| b == 0xff)
    }

    #[test]
    fn crc16_xmodem_has_its_check_value_and_the_bootloaders_table() {
        // The check value of the CRC catalogue's CRC-16/XMODEM.
        assert_eq!(crc16_xmodem(b"123456789"), 0x31c3);
        let img = sketch(5000, 99);
        assert_eq!(crc16_xmodem(&img.bytes), crc_by_table(&img.bytes));
        assert_eq!(crc16_xmodem(&[]), 0);
    }

    #[test]
    fn a_sketch_is_erased_written_verified_and_started() {
        // 41,000 bytes: ten chunks of 4096 and one of 40, padded to a page.
        let img = sketch(41_000, 1);
        assert_eq!(img.bytes.len(), 41_024);
        let mut boot = Bootloader::new();
        let mut s = Session::new(&img);
        assert_eq!(s.status(), Status::Working { phase: Phase::Syncing, done: 0, total: 22 });
        assert_eq!(run(&mut s, &mut boot), Status::Done);
        assert!(flashed(&boot, &img), "the flash from 0x2000 is the image, erased after it");
        assert!(boot.bootloader_intact(), "the bootloader's 8 KiB never change");
        assert!(boot.sketch_runs, "the reset written to AIRCR starts the sketch");
        assert_eq!(boot.log[..3], ["N", "V", "X00002000"]);
        assert_eq!(boot.log.last().unwrap(), "WE000ED0C,05FA0004");
        // The chunk with the vector table is written last, just before its check.
        let writes: Vec<&String> =
            boot.log.iter().filter(|c| c.starts_with('Y') && !c.ends_with(",0")).collect();
        assert_eq!(writes.len(), 11);
        assert_eq!(writes[0], "Y00003000,00001000");
        assert_eq!(writes[9], "Y0000C000,00000040", "the last chunk: 40 bytes padded to 64");
        assert_eq!(writes[10], "Y00002000,00001000");
    }

    #[test]
    fn the_commands_are_bossacs_with_the_s_command_alone_in_its_packet() {
        let img = sketch(6000, 2);
        let mut boot = Bootloader::new();
        let mut s = Session::new(&img);
        let mut talk = |s: &mut Session| {
            let out = s.transmit();
            let answer = boot.feed(&out);
            s.receive(&answer);
            out
        };
        assert_eq!(talk(&mut s), b"N#");
        assert_eq!(s.wait_ms(), QUICK_MS);
        assert_eq!(talk(&mut s), b"V#");
        assert_eq!(s.wait_ms(), LONG_MS, "the erase takes seconds");
        assert_eq!(talk(&mut s), b"X00002000#");
        let load = talk(&mut s);
        assert_eq!(load.len(), 64 + 6016 - 4096 + 12, "the second chunk: 1920 bytes");
        assert!(load[..45].iter().all(|&b| b == 0xff));
        assert_eq!(&load[45..64], b"S20005000,00000780#");
        assert_eq!(&load[64..64 + 1920], &img.bytes[4096..]);
        assert_eq!(&load[64 + 1920..], b"Y20005000,0#");
        assert_eq!(talk(&mut s), b"Y00003000,00000780#");
        assert_eq!(talk(&mut s), b"Z00003000,00000780#");
        assert_eq!(s.status(), Status::Working { phase: Phase::Writing, done: 2, total: 4 });
        assert_eq!(&talk(&mut s)[45..64], b"S20005000,00001000#");
        assert_eq!(talk(&mut s), b"Y00002000,00001000#");
        assert_eq!(talk(&mut s), b"Z00002000,00001000#");
        assert_eq!(s.status(), Status::Working { phase: Phase::Finishing, done: 4, total: 4 });
        assert_eq!(talk(&mut s), b"WE000ED0C,05FA0004#");
        assert_eq!(s.status(), Status::Done, "done once the reset is handed out");
        assert!(s.transmit().is_empty());
    }

    #[test]
    fn the_model_has_the_bootloaders_packet_fault_that_the_padding_avoids() {
        // Command and data in one packet: the data after the first 45 bytes lands over them.
        let data: Vec<u8> = (0..128).map(|k| k as u8).collect();
        let mut boot = Bootloader::new();
        boot.feed(&[b"S20005000,00000080#".as_slice(), &data].concat());
        assert_ne!(&boot.sram[0x5000..0x5080], &data[..]);
        assert_eq!(&boot.sram[0x5000..0x5000 + 83], &data[45..]);
        // The command alone in its packet: the data arrives whole.
        let mut boot = Bootloader::new();
        let mut padded = vec![0xff; 45];
        padded.extend_from_slice(b"S20005000,00000080#");
        boot.feed(&[padded.as_slice(), &data].concat());
        assert_eq!(&boot.sram[0x5000..0x5080], &data[..]);
    }

    #[test]
    fn progress_only_grows_and_reaches_the_total() {
        let img = sketch(20_000, 3);
        let mut boot = Bootloader::new();
        let mut seen = Vec::new();
        assert_eq!(run_seen(&mut Session::new(&img), &mut boot, &mut seen), Status::Done);
        let progress: Vec<(Phase, usize, usize)> = seen
            .iter()
            .filter_map(|s| match s {
                Status::Working { phase, done, total } => Some((*phase, *done, *total)),
                _ => None,
            })
            .collect();
        assert!(progress.windows(2).all(|w| w[0].1 <= w[1].1), "done never goes back");
        assert!(progress.iter().all(|p| p.2 == 10), "5 chunks, written then verified");
        assert_eq!(progress.last().unwrap(), &(Phase::Finishing, 10, 10));
        let phases: Vec<Phase> = progress.iter().map(|p| p.0).collect();
        for phase in [Phase::Syncing, Phase::Checking, Phase::Writing, Phase::Verifying] {
            assert!(phases.contains(&phase), "{phase:?}");
        }
    }

    #[test]
    fn a_silent_port_is_no_bootloader_after_the_tries() {
        let mut s = Session::new(&sketch(300, 4));
        assert_eq!(s.transmit(), b"N#");
        s.timeout();
        for _ in 1..SYNC_TRIES {
            let again = s.transmit();
            assert_eq!(again.len(), CHUNK_BYTES + 2, "a drain, then the sync");
            assert!(again.ends_with(b"N#") && again[..CHUNK_BYTES].iter().all(|&b| b == 0xff));
            s.timeout();
        }
        assert_eq!(s.status(), Status::Failed(FlashError::NoSambaBootloader));
        let e = FlashError::NoSambaBootloader.to_string();
        assert!(e.contains("reset button twice") && e.contains("1200-baud"), "{e}");
    }

    #[test]
    fn another_sam_ba_is_refused_by_its_version() {
        for version in ["v1.1 Dec 15 2010 19:25:04", "v1.1 [Arduino:X] Nov 14 2016 10:00:00"] {
            let mut boot = Bootloader::new();
            boot.version = version.into();
            let mut s = Session::new(&sketch(300, 5));
            let status = run(&mut s, &mut boot);
            assert_eq!(
                status,
                Status::Failed(FlashError::NotArduinoSamba { version: version.into() })
            );
            let Status::Failed(e) = status else { panic!() };
            assert!(e.to_string().contains(&format!("answered \"{version}\"")), "{e}");
            assert_eq!(boot.log, ["N", "V"], "nothing is erased");
        }
    }

    #[test]
    fn noise_before_the_first_answer_is_skipped() {
        let img = sketch(9000, 6);
        let mut boot = Bootloader::new();
        let mut s = Session::new(&img);
        // Before the sync goes out: stale, even when it holds the answer's bytes.
        s.receive(b"\r\n\r\nold sketch\n\r");
        let first = s.transmit();
        assert_eq!(first, b"N#");
        // Between the sync and its answer: noise that holds `\n\r`, then a prompt.
        s.receive(b"\x00\xfe line noise \n\r> ");
        let answer = boot.feed(&first);
        s.receive(&answer);
        assert_eq!(run(&mut s, &mut boot), Status::Done);
        assert!(flashed(&boot, &img));
    }

    #[test]
    fn late_answers_to_repeated_syncs_and_terminal_mode_are_passed() {
        let img = sketch(3000, 7);
        let mut boot = Bootloader::new();
        let mut s = Session::new(&img);
        let first = s.transmit();
        s.timeout();
        let again = s.transmit();
        let mut answers = boot.feed(&first);
        answers.extend(boot.feed(&again));
        assert_eq!(answers, b"\n\r\n\r");
        s.receive(&answers);
        assert_eq!(run(&mut s, &mut boot), Status::Done);

        // A serial monitor left the bootloader in terminal mode (`T#`): `N#` leaves it.
        let mut boot = Bootloader::new();
        boot.terminal = true;
        assert_eq!(run(&mut Session::new(&img), &mut boot), Status::Done);
        assert!(flashed(&boot, &img));
    }

    #[test]
    fn an_answer_out_of_turn_stops_the_session() {
        let mut boot = Bootloader::new();
        let mut s = Session::new(&sketch(300, 8));
        for _ in 0..2 {
            let a = boot.feed(&s.transmit());
            s.receive(&a);
        }
        assert_eq!(s.transmit(), b"X00002000#");
        s.receive(b"Q");
        let Status::Failed(e) = s.status() else { panic!() };
        assert_eq!(e, FlashError::OutOfSync { during: "erasing the old sketch", byte: b'Q' });
        assert!(e.to_string().contains("0x51 out of turn while erasing the old sketch"), "{e}");
    }

    #[test]
    fn a_pulled_cable_then_a_fresh_session_finishes_the_job() {
        let img = sketch(41_000, 9);
        let mut boot = Bootloader::new();
        let mut s = Session::new(&img);
        // Write 7 carries the third chunk's data; 10 of its packets arrive.
        assert_eq!(
            run_cut(&mut s, &mut boot, 7, 10),
            Status::Failed(FlashError::Silent { during: "writing" })
        );
        assert!(boot.wait.is_some(), "the bootloader still waits for the chunk's data");
        assert_eq!(boot.word(0x2000), 0xffff_ffff, "the vector table is not written yet");
        // The port opened again without a reset: the drain ends the bootloader's wait.
        let mut again = Session::new(&img);
        assert_eq!(run(&mut again, &mut boot), Status::Done);
        assert!(flashed(&boot, &img));
        assert!(boot.bootloader_intact());
    }

    #[test]
    fn a_bit_that_does_not_program_is_found_in_its_chunk() {
        let img = sketch(41_000, 10);
        let mut boot = Bootloader::new();
        boot.fault = Some((0x2000 + 5 * 4096 + 100, 0x04));
        let status = run(&mut Session::new(&img), &mut boot);
        assert_eq!(status, Status::Failed(FlashError::Verify { address: 0x7000 }));
        boot.reset();
        assert!(!boot.sketch_runs, "a sketch that failed its check is never started");

        let mut boot = Bootloader::new();
        boot.fault = Some((0x2010, 0x80));
        let status = run(&mut Session::new(&img), &mut boot);
        assert_eq!(status, Status::Failed(FlashError::Verify { address: 0x2000 }));
        let Status::Failed(e) = status else { panic!() };
        assert!(e.to_string().contains("at address 0x2000"), "{e}");
    }

    fn noise() -> impl Strategy<Value = u8> {
        prop_oneof![
            any::<u8>(),
            prop::sample::select(b"\n\rvXYZ#0123456789ABCDEF[Arduino:] ".to_vec())
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x5a3b_a000),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        /// Whatever the port reads, the session neither panics nor claims the job is done.
        #[test]
        fn garbage_never_panics_nor_finishes(
            reads in prop::collection::vec((prop::collection::vec(noise(), 0..120), any::<bool>()), 0..40),
        ) {
            let mut s = Session::new(&sketch(2000, 11));
            for (bytes, late) in &reads {
                s.transmit();
                s.receive(bytes);
                if *late {
                    s.timeout();
                }
                prop_assert!(s.wait_ms() >= QUICK_MS);
                prop_assert_ne!(s.status(), Status::Done);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 48,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x0b0a_c100),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        /// A flash cut anywhere, with or without a reset after it: the board runs the old
        /// sketch or the whole new one, never a part, and the next session (after the double
        /// tap a running sketch needs) writes the new one.
        #[test]
        fn a_flash_cut_anywhere_is_finished_by_the_next(
            cut in 0_usize..24, packets in 0_usize..80, reset in any::<bool>(),
        ) {
            let old = sketch(7000, 12);
            let img = sketch(3 * 4096 + 500, 13);
            let mut boot = Bootloader::new();
            boot.flash[0x2000..0x2000 + old.bytes.len()].copy_from_slice(&old.bytes);
            run_cut(&mut Session::new(&img), &mut boot, cut, packets);
            if reset {
                boot.reset();
            }
            if boot.sketch_runs {
                prop_assert!(flashed(&boot, &img) || flashed(&boot, &old), "a part of a sketch runs");
                boot.double_tap();
            }
            prop_assert_eq!(run(&mut Session::new(&img), &mut boot), Status::Done);
            prop_assert!(flashed(&boot, &img));
            prop_assert!(boot.bootloader_intact());
        }
    }
}
