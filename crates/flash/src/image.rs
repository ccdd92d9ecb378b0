//! A firmware image: the bytes of flash a sketch occupies from where the board's sketch starts
//! (address 0 on the AVR boards, 0x2000 after the MKR Zero's bootloader), checked against a
//! board. From an Intel HEX file (the AVR boards), the gaps between its records are filled with
//! 0xFF (erased flash); from a raw `.bin` (the MKR Zero) the bytes are the file's.

use crate::Board;
use crate::board::MKR_ZERO;
use crate::samba::SAMD21G18A;

/// Why a file cannot be flashed, in words for a student.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImageError {
    /// Not an Intel HEX file, or a damaged one.
    NotHex { line: usize, reason: String },
    /// It holds nothing to program.
    Empty,
    /// It is larger than the sketch space of the board.
    TooLarge { bytes: usize, board: &'static str, room: usize },
    /// Intel HEX text where a raw binary was wanted.
    HexNotBin,
    /// A binary that does not start with the vector table of a sketch for the board.
    NotASketch { board: &'static str, reason: String },
}

impl std::fmt::Display for ImageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ImageError::NotHex { line, reason } => write!(
                f,
                "line {line} of the file is not Intel HEX ({reason}): choose the .hex file the Arduino tools wrote"
            ),
            ImageError::Empty => write!(f, "the file holds no program bytes"),
            ImageError::TooLarge { bytes, board, room } => write!(
                f,
                "the program is {bytes} bytes, more than the {room} bytes a sketch may use on the {board}: is it built for another board?"
            ),
            ImageError::HexNotBin => write!(
                f,
                "this file is Intel HEX text, and the MKR Zero takes the binary: choose the .bin file (Sketch > Export Compiled Binary in the Arduino IDE writes it next to the sketch)"
            ),
            ImageError::NotASketch { board, reason } => write!(
                f,
                "this .bin is not a sketch built for the {board} ({reason}): in the Arduino IDE choose the board (Tools > Board), export the compiled binary again and choose the .bin it writes"
            ),
        }
    }
}

impl std::error::Error for ImageError {}

/// What a board's flash holds from the sketch's start, page-aligned at the end.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// The bytes from the sketch's start: address 0 for [`Image::from_hex`] (0xFF where the
    /// file has none), 0x2000 for [`Image::from_bin`].
    pub bytes: Vec<u8>,
}

impl Image {
    /// Reads an Intel HEX text (data, end-of-file and address records; start-address records
    /// are ignored, as the bootloader starts the sketch at 0 anyway).
    ///
    /// # Errors
    /// Text that is not Intel HEX, or that programs nothing.
    pub fn from_hex(text: &str) -> Result<Image, ImageError> {
        let mut bytes: Vec<u8> = Vec::new();
        let mut base: usize = 0;
        let mut any = false;
        for (k, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            let record = ihex::Record::from_record_string(line)
                .map_err(|e| ImageError::NotHex { line: k + 1, reason: e.to_string() })?;
            match record {
                ihex::Record::Data { offset, value } => {
                    let at = base + usize::from(offset);
                    let end = at + value.len();
                    // A sketch lives in the first megabyte of any AVR's flash.
                    if end > 1 << 20 {
                        return Err(ImageError::NotHex {
                            line: k + 1,
                            reason: "an address beyond an AVR's flash".into(),
                        });
                    }
                    if bytes.len() < end {
                        bytes.resize(end, 0xff);
                    }
                    if let Some(slot) = bytes.get_mut(at..end) {
                        slot.copy_from_slice(&value);
                    }
                    any |= !value.is_empty();
                }
                ihex::Record::ExtendedSegmentAddress(s) => base = usize::from(s) << 4,
                ihex::Record::ExtendedLinearAddress(h) => base = usize::from(h) << 16,
                ihex::Record::EndOfFile => break,
                ihex::Record::StartSegmentAddress { .. } | ihex::Record::StartLinearAddress(_) => {}
            }
        }
        if !any {
            return Err(ImageError::Empty);
        }
        Ok(Image { bytes })
    }

    /// Reads a raw binary for the MKR Zero: what the Arduino IDE's "Export Compiled Binary"
    /// writes, linked at 0x2000, so its bytes are the flash from there (the SAM-BA session
    /// writes them at 0x2000). The image comes back checked against [`MKR_ZERO`] and padded to
    /// whole pages, ready for [`crate::samba::Session::new`].
    ///
    /// A sketch for the MKR starts with an ARM Cortex-M vector table: its first word is the
    /// initial stack pointer, in the SRAM (0x2000_0000 to 0x2000_8000, the top being the usual
    /// value), and its second the reset handler, a Thumb address (odd) in the sketch's flash
    /// (0x2000 to 0x3_FFFF). A file that does not is refused: the bootloader would start it and
    /// the board would hang.
    ///
    /// # Errors
    /// An empty file, Intel HEX text, a file larger than the sketch space (256 KiB less the
    /// bootloader's 8 KiB), or one that does not start like a sketch linked at 0x2000 (a sketch
    /// for another board, or the `with_bootloader` binary that starts at 0).
    pub fn from_bin(bytes: &[u8]) -> Result<Image, ImageError> {
        if bytes.is_empty() {
            return Err(ImageError::Empty);
        }
        if bytes.first() == Some(&b':') {
            return Err(ImageError::HexNotBin);
        }
        let image = Image { bytes: bytes.to_vec() }.for_board(&MKR_ZERO)?;
        let not = |reason: String| ImageError::NotASketch { board: MKR_ZERO.name, reason };
        let word = |k: usize| {
            bytes
                .get(4 * k..4 * k + 4)
                .and_then(|w| <[u8; 4]>::try_from(w).ok())
                .map(u32::from_le_bytes)
        };
        let (Some(sp), Some(reset)) = (word(0), word(1)) else {
            return Err(not("it is too short to hold a vector table".into()));
        };
        let chip = &SAMD21G18A;
        let sram_end = chip.sram_start + chip.sram_bytes;
        if !(chip.sram_start..=sram_end).contains(&sp) {
            return Err(not(format!(
                "its first word, the stack pointer, is 0x{sp:08X}, not in the SRAM (0x{:08X} to 0x{sram_end:08X})",
                chip.sram_start
            )));
        }
        let sketch = chip.sketch_start as u32..chip.flash_bytes as u32;
        if reset & 1 == 1 && reset < sketch.start {
            return Err(not(format!(
                "its reset vector 0x{reset:08X} is in the bootloader: this is the binary with the bootloader in front, choose the .bin without \"with_bootloader\" in its name"
            )));
        }
        if reset & 1 == 0 || !sketch.contains(&reset) {
            return Err(not(format!(
                "its reset vector 0x{reset:08X} is not a Thumb address (odd) in the sketch's flash, 0x{:X} to 0x{:X}",
                sketch.start,
                sketch.end - 1
            )));
        }
        Ok(image)
    }

    /// Checks that the image fits `board`, and pads it to whole pages.
    ///
    /// # Errors
    /// An image larger than the board's sketch space.
    pub fn for_board(mut self, board: &Board) -> Result<Image, ImageError> {
        if self.bytes.len() > board.app_bytes {
            return Err(ImageError::TooLarge {
                bytes: self.bytes.len(),
                board: board.name,
                room: board.app_bytes,
            });
        }
        let pages = self.bytes.len().div_ceil(board.page_bytes);
        self.bytes.resize(pages * board.page_bytes, 0xff);
        Ok(self)
    }

    /// The pages to program: (byte address, bytes).
    pub fn pages(&self, page_bytes: usize) -> impl Iterator<Item = (usize, &[u8])> {
        self.bytes.chunks(page_bytes.max(1)).enumerate().map(move |(k, c)| (k * page_bytes, c))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::board::UNO;

    #[test]
    fn records_land_at_their_addresses_with_erased_gaps() {
        // Two data records with a gap, an extended linear address of 0, end of file.
        let hex = ":020000040000FA\n:0400000001020304F2\n:02000800AABB91\n:00000001FF\n";
        let img = Image::from_hex(hex).unwrap();
        assert_eq!(img.bytes, [1, 2, 3, 4, 0xff, 0xff, 0xff, 0xff, 0xaa, 0xbb]);
        let padded = img.for_board(&UNO).unwrap();
        assert_eq!(padded.bytes.len(), 128);
        assert_eq!(padded.pages(128).count(), 1);
    }

    #[test]
    fn bad_files_are_refused_in_words() {
        let e = Image::from_hex("hello\n").unwrap_err();
        assert!(e.to_string().contains("line 1 of the file is not Intel HEX"), "{e}");
        let e = Image::from_hex(":0400000001020304F3\n").unwrap_err();
        assert!(matches!(e, ImageError::NotHex { line: 1, .. }), "a wrong checksum: {e}");
        assert_eq!(Image::from_hex(":00000001FF\n").unwrap_err(), ImageError::Empty);
        let big = Image { bytes: vec![0; 40_000] }.for_board(&UNO).unwrap_err();
        assert!(big.to_string().contains("more than the 32256 bytes"), "{big}");
    }

    /// A binary that starts like a sketch linked at 0x2000: the stack at the top of the SRAM,
    /// the reset handler at `reset`, then `n` bytes in all.
    fn bin(sp: u32, reset: u32, n: usize) -> Vec<u8> {
        let mut b: Vec<u8> = (0..n).map(|k| (k * 29 % 241) as u8).collect();
        b[..4].copy_from_slice(&sp.to_le_bytes());
        b[4..8].copy_from_slice(&reset.to_le_bytes());
        b
    }

    #[test]
    fn a_bin_for_the_mkr_is_taken_whole_and_padded_to_pages() {
        let bytes = bin(0x2000_8000, 0x0000_2a5d, 1000);
        let img = Image::from_bin(&bytes).unwrap();
        assert_eq!(img.bytes.len(), 1024, "16 pages of 64 bytes");
        assert_eq!(&img.bytes[..1000], &bytes[..]);
        assert!(img.bytes[1000..].iter().all(|&b| b == 0xff), "padded as erased flash");
        // The largest sketch: 256 KiB less the bootloader's 8 KiB.
        assert!(Image::from_bin(&bin(0x2000_7ff0, 0x0003_fff1, 253_952)).is_ok());
    }

    #[test]
    fn files_that_are_not_a_mkr_sketch_are_refused_in_words() {
        assert_eq!(Image::from_bin(&[]).unwrap_err(), ImageError::Empty);
        let hex = Image::from_bin(b":100000000C9434000C9446000C9446000C9446006A\n").unwrap_err();
        assert_eq!(hex, ImageError::HexNotBin);
        assert!(hex.to_string().contains("choose the .bin file"), "{hex}");
        let big = Image::from_bin(&bin(0x2000_8000, 0x2a5d, 253_953)).unwrap_err();
        assert!(big.to_string().contains("more than the 253952 bytes"), "{big}");
        let short = Image::from_bin(&[0x00, 0x80, 0x00, 0x20, 0x5d]).unwrap_err();
        assert!(short.to_string().contains("too short to hold a vector table"), "{short}");
        // An AVR's binary: its first bytes are jumps, not an SRAM address.
        let avr = Image::from_bin(&[0x0c, 0x94, 0x34, 0x00, 0x0c, 0x94, 0x46, 0x00]).unwrap_err();
        assert!(
            avr.to_string().starts_with("this .bin is not a sketch built for the Arduino MKR Zero"),
            "{avr}"
        );
        assert!(avr.to_string().contains("stack pointer, is 0x0034940C"), "{avr}");
        let even = Image::from_bin(&bin(0x2000_8000, 0x2a5c, 64)).unwrap_err();
        assert!(even.to_string().contains("not a Thumb address"), "{even}");
        let beyond = Image::from_bin(&bin(0x2000_8000, 0x0004_0001, 64)).unwrap_err();
        assert!(beyond.to_string().contains("0x00040001 is not a Thumb address"), "{beyond}");
        // The export that puts the bootloader in front: its vectors are the bootloader's.
        let whole = Image::from_bin(&bin(0x2000_7ffc, 0x0000_0a21, 20_000)).unwrap_err();
        assert!(whole.to_string().contains("without \"with_bootloader\""), "{whole}");
        let erased = Image::from_bin(&[0xff; 64]).unwrap_err();
        assert!(matches!(erased, ImageError::NotASketch { .. }), "{erased}");
    }
}
