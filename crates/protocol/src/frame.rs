//! One frame: header, body, CRC-16/CCITT-FALSE, COBS, 0x00 (`docs/protocol.md`, section 2).

use core::fmt;

use crate::codes::{self, PROTOCOL_VERSION};
use crate::event::{Nack, NackReason};
use crate::message::{BodyError, Message};
use crate::wire::{Reader, Writer};

/// Header length: version, type, sequence number.
pub const HEADER_LEN: usize = 4;
/// CRC length.
pub const CRC_LEN: usize = 2;
/// Largest body of protocol 1.
pub const MAX_BODY: usize = 250;
/// Largest decoded frame (header + body + CRC) a receiver accepts.
pub const MAX_FRAME: usize = 256;
/// Largest COBS-encoded frame, without the delimiter: the receive buffer size.
pub const MAX_ENCODED: usize = 258;
/// Largest frame on the wire, with the delimiter: the size of an [`encode`] buffer that
/// always suffices.
pub const MAX_WIRE: usize = MAX_ENCODED + 1;

const CRC16: crc::Crc<u16> = crc::Crc::<u16>::new(&crc::CRC_16_IBM_3740);

/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0): `crc16(b"123456789")`
/// is 0x29B1.
pub fn crc16(bytes: &[u8]) -> u16 {
    CRC16.checksum(bytes)
}

/// The 4-byte header of every frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Header {
    /// Protocol version of the sender.
    pub version: u8,
    /// Message type code.
    pub msg_type: u8,
    /// Sequence number of the sender.
    pub seq: u16,
}

/// Why encoding failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EncodeError {
    /// The output buffer is too small ([`MAX_WIRE`] bytes always suffice).
    BufferTooSmall,
    /// A `Samples` event must hold at least one sample.
    BatchEmpty,
    /// More than [`MAX_BATCH`](crate::MAX_BATCH) samples.
    BatchTooLarge,
    /// A raw body longer than [`MAX_BODY`].
    BodyTooLong,
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::BufferTooSmall => "output buffer too small for the frame",
            Self::BatchEmpty => "a Samples frame needs at least one sample",
            Self::BatchTooLarge => "a Samples frame holds at most 12 samples",
            Self::BodyTooLong => "a body is at most 250 bytes",
        })
    }
}

impl core::error::Error for EncodeError {}

/// Why a received frame was dropped. Every variant is also counted in
/// [`Stats`](crate::Stats). Variants that passed the CRC carry the header, so that a device can
/// answer with [`FrameError::nack`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrameError {
    /// More than [`MAX_ENCODED`] bytes before a delimiter (or a decoded frame longer than
    /// [`MAX_FRAME`]).
    Oversize,
    /// Invalid COBS (a code byte points past the end of the frame, or a 0x00 inside).
    Cobs,
    /// Decoded frame shorter than header + CRC.
    TooShort {
        /// Decoded length.
        len: usize,
    },
    /// CRC mismatch.
    Crc {
        /// CRC computed over the received header and body.
        computed: u16,
        /// CRC found in the frame.
        received: u16,
    },
    /// Protocol version differs from [`PROTOCOL_VERSION`].
    WrongVersion {
        /// The header as received.
        header: Header,
    },
    /// Type code undefined for this direction.
    UnknownType {
        /// The header as received.
        header: Header,
    },
    /// Body length differs from the layout of the type.
    BadLength {
        /// The header as received.
        header: Header,
        /// Body length received.
        body_len: usize,
    },
    /// An enum field holds an undefined code.
    BadValue {
        /// The header as received.
        header: Header,
        /// Index of the field in the body layout.
        field: u8,
    },
}

impl FrameError {
    /// The header, for errors found after the CRC check passed.
    pub const fn header(&self) -> Option<Header> {
        match *self {
            Self::WrongVersion { header }
            | Self::UnknownType { header }
            | Self::BadLength { header, .. }
            | Self::BadValue { header, .. } => Some(header),
            Self::Oversize | Self::Cobs | Self::TooShort { .. } | Self::Crc { .. } => None,
        }
    }

    /// The `Nack` a device answers this error with, `None` for frames that must not be
    /// answered (their contents are not trustworthy).
    pub const fn nack(&self) -> Option<Nack> {
        let (header, reason, field) = match *self {
            Self::WrongVersion { header } => {
                (header, NackReason::UnsupportedVersion, codes::NO_FIELD)
            }
            Self::UnknownType { header } => (header, NackReason::UnknownType, codes::NO_FIELD),
            Self::BadLength { header, .. } => (header, NackReason::BadLength, codes::NO_FIELD),
            Self::BadValue { header, field } => (header, NackReason::BadEnum, field),
            Self::Oversize | Self::Cobs | Self::TooShort { .. } | Self::Crc { .. } => return None,
        };
        Some(Nack { seq: header.seq, msg_type: header.msg_type, reason, field })
    }

    pub(crate) const fn from_body(header: Header, body_len: usize, e: BodyError) -> Self {
        match e {
            BodyError::UnknownType => Self::UnknownType { header },
            BodyError::BadLength => Self::BadLength { header, body_len },
            BodyError::BadValue { field } => Self::BadValue { header, field },
        }
    }
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Oversize => write!(f, "frame longer than {MAX_ENCODED} bytes"),
            Self::Cobs => f.write_str("invalid COBS encoding"),
            Self::TooShort { len } => write!(f, "frame of {len} bytes is shorter than 6"),
            Self::Crc { computed, received } => {
                write!(f, "CRC mismatch: computed {computed:#06x}, received {received:#06x}")
            }
            Self::WrongVersion { header } => write!(
                f,
                "protocol version {} (this side speaks {PROTOCOL_VERSION})",
                header.version
            ),
            Self::UnknownType { header } => {
                write!(f, "unknown message type {:#04x}", header.msg_type)
            }
            Self::BadLength { header, body_len } => {
                write!(f, "message type {:#04x} with a body of {body_len} bytes", header.msg_type)
            }
            Self::BadValue { header, field } => write!(
                f,
                "message type {:#04x}: field {field} holds an undefined code",
                header.msg_type
            ),
        }
    }
}

impl core::error::Error for FrameError {}

/// Encodes `msg` with sequence number `seq` into `out`: COBS bytes followed by the 0x00
/// delimiter. Returns the number of bytes written.
///
/// # Errors
/// [`EncodeError::BufferTooSmall`] if `out` is shorter than the frame ([`MAX_WIRE`] always
/// suffices); [`EncodeError::BatchEmpty`] for a `Samples` event without samples.
pub fn encode<M: Message>(msg: &M, seq: u16, out: &mut [u8]) -> Result<usize, EncodeError> {
    let mut body = [0_u8; MAX_BODY];
    let body_len = msg.encode_body(&mut body)?;
    let body = body.get(..body_len).ok_or(EncodeError::BodyTooLong)?;
    let header = Header { version: PROTOCOL_VERSION, msg_type: msg.msg_type(), seq };
    encode_raw(header, body, out)
}

/// Encodes an arbitrary header and body (no layout check): for tests that must produce frames
/// a correct sender never would, such as a wrong version or length.
///
/// # Errors
/// [`EncodeError::BodyTooLong`] for a body over [`MAX_BODY`] bytes,
/// [`EncodeError::BufferTooSmall`] if `out` cannot hold the frame.
pub fn encode_raw(header: Header, body: &[u8], out: &mut [u8]) -> Result<usize, EncodeError> {
    if body.len() > MAX_BODY {
        return Err(EncodeError::BodyTooLong);
    }
    let mut frame = [0_u8; MAX_FRAME];
    let mut w = Writer::new(&mut frame);
    w.u8(header.version)?;
    w.u8(header.msg_type)?;
    w.u16(header.seq)?;
    w.bytes(body)?;
    let n = w.len();
    let crc = crc16(frame.get(..n).ok_or(EncodeError::BodyTooLong)?);
    let mut w = Writer::new(frame.get_mut(n..).ok_or(EncodeError::BodyTooLong)?);
    w.u16(crc)?;
    let decoded = frame.get(..n + CRC_LEN).ok_or(EncodeError::BodyTooLong)?;
    let len = cobs::try_encode(decoded, out).map_err(|_| EncodeError::BufferTooSmall)?;
    *out.get_mut(len).ok_or(EncodeError::BufferTooSmall)? = 0;
    Ok(len + 1)
}

/// Encodes into a new `Vec` (COBS bytes and the 0x00 delimiter).
///
/// # Errors
/// As [`encode`], except that the buffer is never too small.
#[cfg(feature = "alloc")]
pub fn encode_vec<M: Message>(msg: &M, seq: u16) -> Result<alloc::vec::Vec<u8>, EncodeError> {
    let mut buf = [0_u8; MAX_WIRE];
    let n = encode(msg, seq, &mut buf)?;
    Ok(buf.get(..n).unwrap_or(&buf).to_vec())
}

/// Checks a COBS-decoded frame (checks 3–5 of section 2.4) and splits it into its header and
/// body.
pub(crate) fn check_decoded(decoded: &[u8]) -> Result<(Header, &[u8]), FrameError> {
    let len = decoded.len();
    if len > MAX_FRAME {
        return Err(FrameError::Oversize);
    }
    let Some((covered, crc_bytes)) = len
        .checked_sub(CRC_LEN)
        .filter(|&n| n >= HEADER_LEN)
        .and_then(|n| decoded.split_at_checked(n))
    else {
        return Err(FrameError::TooShort { len });
    };
    let computed = crc16(covered);
    let received = Reader::new(crc_bytes).u16().ok_or(FrameError::TooShort { len })?;
    if computed != received {
        return Err(FrameError::Crc { computed, received });
    }
    let (head, body) = covered.split_at_checked(HEADER_LEN).ok_or(FrameError::TooShort { len })?;
    let mut r = Reader::new(head);
    let header = match (r.u8(), r.u8(), r.u16()) {
        (Some(version), Some(msg_type), Some(seq)) => Header { version, msg_type, seq },
        _ => return Err(FrameError::TooShort { len }),
    };
    if header.version != PROTOCOL_VERSION {
        return Err(FrameError::WrongVersion { header });
    }
    Ok((header, body))
}

/// COBS-decodes `buf` in place (it must not contain 0x00) and returns the decoded length.
pub(crate) fn cobs_decode_in_place(buf: &mut [u8]) -> Result<usize, FrameError> {
    if buf.len() > MAX_ENCODED {
        return Err(FrameError::Oversize);
    }
    if buf.contains(&0) {
        return Err(FrameError::Cobs);
    }
    cobs::decode_in_place(buf).map_err(|_| FrameError::Cobs)
}

/// Decodes one complete frame (the bytes between two delimiters; one trailing 0x00 is
/// allowed). No sequence tracking: use [`Decoder`](crate::Decoder) for a stream.
///
/// # Errors
/// The first failed check of section 2.4 of the spec.
pub fn decode_frame<M: Message>(encoded: &[u8]) -> Result<(Header, M), FrameError> {
    let encoded = encoded.strip_suffix(&[0]).unwrap_or(encoded);
    if encoded.is_empty() {
        return Err(FrameError::TooShort { len: 0 });
    }
    let mut buf = [0_u8; MAX_ENCODED];
    let dst = buf.get_mut(..encoded.len()).ok_or(FrameError::Oversize)?;
    dst.copy_from_slice(encoded);
    let n = cobs_decode_in_place(dst)?;
    let decoded = dst.get(..n).ok_or(FrameError::Cobs)?;
    let (header, body) = check_decoded(decoded)?;
    let msg = M::decode_body(header.msg_type, body)
        .map_err(|e| FrameError::from_body(header, body.len(), e))?;
    Ok((header, msg))
}
