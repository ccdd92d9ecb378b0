//! A firmware image: the bytes of flash an Intel HEX file programs, from address 0, with the
//! gaps between its records filled with 0xFF (erased flash), checked against a board.

use crate::Board;

/// Why a file cannot be flashed, in words for a student.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImageError {
    /// Not an Intel HEX file, or a damaged one.
    NotHex { line: usize, reason: String },
    /// It holds nothing to program.
    Empty,
    /// It is larger than the sketch space of the board.
    TooLarge { bytes: usize, board: &'static str, room: usize },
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
        }
    }
}

impl std::error::Error for ImageError {}

/// What a board's flash holds from address 0, page-aligned at the end.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// The bytes from address 0 (0xFF where the file has none).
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
    #![allow(clippy::unwrap_used)]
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
}
