//! The streaming receiver (`docs/protocol.md`, sections 2.3, 2.4 and 10).

use core::marker::PhantomData;

use crate::frame::{self, FrameError, Header, MAX_ENCODED};
use crate::message::Message;

/// Counters of everything a [`Decoder`] saw. Counters wrap (at 2³² they have long stopped
/// meaning anything to a student).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Stats {
    /// Bytes pushed.
    pub bytes: u64,
    /// Frames delivered.
    pub frames: u32,
    /// Empty frames (two delimiters in a row); not an error.
    pub empty: u32,
    /// Text lines (section 10), such as the device's replies to a serial monitor's `h`: skipped,
    /// not an error, and the frame after one is received intact.
    pub text_lines: u32,
    /// [`FrameError::Oversize`].
    pub oversize: u32,
    /// [`FrameError::Cobs`].
    pub cobs: u32,
    /// [`FrameError::TooShort`].
    pub too_short: u32,
    /// [`FrameError::Crc`].
    pub crc: u32,
    /// [`FrameError::WrongVersion`].
    pub wrong_version: u32,
    /// [`FrameError::UnknownType`].
    pub unknown_type: u32,
    /// [`FrameError::BadLength`].
    pub bad_length: u32,
    /// [`FrameError::BadValue`].
    pub bad_value: u32,
    /// Sequence gaps (events).
    pub seq_gaps: u32,
    /// Frames lost according to the gaps.
    pub seq_lost: u32,
    /// Sequence resets (the sender restarted, or a frame repeated or went backwards).
    pub seq_resets: u32,
}

impl Stats {
    /// All dropped frames: the sum of the error counters.
    pub const fn errors(&self) -> u32 {
        self.oversize
            .wrapping_add(self.cobs)
            .wrapping_add(self.too_short)
            .wrapping_add(self.crc)
            .wrapping_add(self.wrong_version)
            .wrapping_add(self.unknown_type)
            .wrapping_add(self.bad_length)
            .wrapping_add(self.bad_value)
    }

    fn count(&mut self, e: &FrameError) {
        let c = match e {
            FrameError::Oversize => &mut self.oversize,
            FrameError::Cobs => &mut self.cobs,
            FrameError::TooShort { .. } => &mut self.too_short,
            FrameError::Crc { .. } => &mut self.crc,
            FrameError::WrongVersion { .. } => &mut self.wrong_version,
            FrameError::UnknownType { .. } => &mut self.unknown_type,
            FrameError::BadLength { .. } => &mut self.bad_length,
            FrameError::BadValue { .. } => &mut self.bad_value,
        };
        *c = c.wrapping_add(1);
    }
}

/// How a frame's sequence number relates to the previous one of the same sender.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SeqCheck {
    /// The first frame seen: nothing to compare with.
    First,
    /// The next number.
    InOrder,
    /// `lost` frames are missing before this one.
    Gap {
        /// Number of missing frames, 1..=32767.
        lost: u16,
    },
    /// The number repeated or went backwards: the sender restarted (for example a reboot).
    Reset,
}

/// A delivered frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame<M> {
    /// Its header.
    pub header: Header,
    /// The message.
    pub message: M,
    /// Its sequence number relative to the previous frame.
    pub seq: SeqCheck,
}

/// Where the bytes since the last frame boundary stand against the text-line rule of section
/// 10: a line starts with a letter and holds only printable bytes (0x20–0x7E); a `\r` is
/// ignored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Line {
    /// No byte yet but `\r`.
    Empty,
    /// A letter, then printable bytes only: a `\n` now ends a text line.
    Text,
    /// Not a text line: a `\n` is an ordinary byte of a frame.
    Binary,
}

impl Line {
    const fn after(self, byte: u8) -> Self {
        match (self, byte) {
            (line, b'\r') => line,
            (Self::Empty, b) if b.is_ascii_alphabetic() => Self::Text,
            (Self::Text, 0x20..=0x7E) => Self::Text,
            _ => Self::Binary,
        }
    }
}

/// The streaming receiver: push bytes in any chunking, get frames or typed errors out.
///
/// `M` is the direction being received: `Decoder<Event>` on the host, `Decoder<Command>` on
/// a (simulated) device. It never panics and never allocates; after garbage it is back in step
/// at the next 0x00. Text lines (section 10) are skipped and counted in
/// [`Stats::text_lines`]: a frame never looks like one, because its second byte on the wire is
/// the protocol version, which is not printable.
#[derive(Debug, Clone)]
pub struct Decoder<M> {
    buf: [u8; MAX_ENCODED],
    len: usize,
    overflow: bool,
    line: Line,
    last_seq: Option<u16>,
    stats: Stats,
    _direction: PhantomData<fn() -> M>,
}

impl<M: Message> Default for Decoder<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: Message> Decoder<M> {
    /// A decoder with empty counters, expecting any sequence number.
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_ENCODED],
            len: 0,
            overflow: false,
            line: Line::Empty,
            last_seq: None,
            stats: Stats {
                bytes: 0,
                frames: 0,
                empty: 0,
                text_lines: 0,
                oversize: 0,
                cobs: 0,
                too_short: 0,
                crc: 0,
                wrong_version: 0,
                unknown_type: 0,
                bad_length: 0,
                bad_value: 0,
                seq_gaps: 0,
                seq_lost: 0,
                seq_resets: 0,
            },
            _direction: PhantomData,
        }
    }

    /// The counters so far.
    pub const fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Forgets the partial frame and the last sequence number (for example after reopening
    /// the port), keeping the counters.
    pub fn resync(&mut self) {
        self.len = 0;
        self.overflow = false;
        self.line = Line::Empty;
        self.last_seq = None;
    }

    /// Pushes one byte. Returns `Some` when the byte was a delimiter that ended a non-empty
    /// frame; a `\n` that ends a text line returns `None`.
    pub fn push_byte(&mut self, byte: u8) -> Option<Result<Frame<M>, FrameError>> {
        self.stats.bytes = self.stats.bytes.wrapping_add(1);
        if byte == b'\n' && self.line == Line::Text {
            // A text line, however long: its bytes were never a frame.
            self.len = 0;
            self.overflow = false;
            self.line = Line::Empty;
            self.stats.text_lines = self.stats.text_lines.wrapping_add(1);
            return None;
        }
        if byte != 0 {
            self.line = self.line.after(byte);
            match self.buf.get_mut(self.len) {
                Some(slot) if !self.overflow => {
                    *slot = byte;
                    self.len += 1;
                }
                _ => self.overflow = true,
            }
            return None;
        }
        let len = core::mem::take(&mut self.len);
        self.line = Line::Empty;
        if core::mem::take(&mut self.overflow) {
            return Some(Err(self.fail(FrameError::Oversize)));
        }
        if len == 0 {
            self.stats.empty = self.stats.empty.wrapping_add(1);
            return None;
        }
        Some(self.finish(len))
    }

    /// Pushes a chunk; iterate the result to get the frames and errors it completed. Bytes
    /// after the last delimiter stay buffered for the next chunk. Dropping the iterator early
    /// leaves the remaining bytes unread.
    pub fn push<'d, 'b>(&'d mut self, bytes: &'b [u8]) -> Frames<'d, 'b, M> {
        Frames { decoder: self, rest: bytes }
    }

    fn fail(&mut self, e: FrameError) -> FrameError {
        self.stats.count(&e);
        e
    }

    fn finish(&mut self, len: usize) -> Result<Frame<M>, FrameError> {
        let result = self.decode_buffered(len);
        if let Err(e) = &result {
            self.stats.count(e);
        }
        result
    }

    fn decode_buffered(&mut self, len: usize) -> Result<Frame<M>, FrameError> {
        let encoded = self.buf.get_mut(..len).ok_or(FrameError::Oversize)?;
        let n = frame::cobs_decode_in_place(encoded)?;
        let decoded = encoded.get(..n).ok_or(FrameError::Cobs)?;
        let (header, body) = frame::check_decoded(decoded)?;
        let seq = track(&mut self.last_seq, &mut self.stats, header.seq);
        let message = M::decode_body(header.msg_type, body)
            .map_err(|e| FrameError::from_body(header, body.len(), e))?;
        self.stats.frames = self.stats.frames.wrapping_add(1);
        Ok(Frame { header, message, seq })
    }
}

fn track(last: &mut Option<u16>, stats: &mut Stats, seq: u16) -> SeqCheck {
    let check = match last.replace(seq) {
        None => SeqCheck::First,
        Some(prev) => match seq.wrapping_sub(prev).wrapping_sub(1) {
            0 => SeqCheck::InOrder,
            d @ 1..0x8000 => SeqCheck::Gap { lost: d },
            _ => SeqCheck::Reset,
        },
    };
    match check {
        SeqCheck::Gap { lost } => {
            stats.seq_gaps = stats.seq_gaps.wrapping_add(1);
            stats.seq_lost = stats.seq_lost.wrapping_add(u32::from(lost));
        }
        SeqCheck::Reset => stats.seq_resets = stats.seq_resets.wrapping_add(1),
        SeqCheck::First | SeqCheck::InOrder => {}
    }
    check
}

/// The frames and errors completed by one [`Decoder::push`].
#[derive(Debug)]
#[must_use = "the bytes are only decoded while the iterator is consumed"]
pub struct Frames<'d, 'b, M> {
    decoder: &'d mut Decoder<M>,
    rest: &'b [u8],
}

impl<M: Message> Iterator for Frames<'_, '_, M> {
    type Item = Result<Frame<M>, FrameError>;

    fn next(&mut self) -> Option<Self::Item> {
        while let Some((&byte, tail)) = self.rest.split_first() {
            self.rest = tail;
            if let Some(item) = self.decoder.push_byte(byte) {
                return Some(item);
            }
        }
        None
    }
}
