#![no_std]
#![cfg_attr(
    test,
    allow(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::float_cmp
    )
)]
//! The Loopbook bench link codec: the Rust side of `docs/protocol.md`.
//!
//! Conventions (from the spec): every multi-byte field is little-endian, floats are IEEE-754
//! `f32`, units are SI (V, s, rad, rad/s; `_hz` fields in Hz). A frame on the wire is
//! `COBS(header ‖ body ‖ crc16_le) ‖ 0x00`, the CRC being CRC-16/CCITT-FALSE.
//!
//! - [`Command`]: host → device messages; [`Event`]: device → host messages.
//! - [`encode`] writes one frame into a caller buffer ([`MAX_WIRE`] bytes always suffice);
//!   `encode_vec` (feature `alloc`) returns a `Vec`.
//! - [`Decoder`] is the streaming receiver: push bytes in any chunking, get [`Frame`]s or typed
//!   [`FrameError`]s; every error and every sequence gap is counted in [`Stats`].
//! - [`CountTracker`] unwraps raw counts and µs timestamps into position and velocity.
//!
//! The codec is structural: it checks framing, CRC, version, type, length and enum codes. The
//! device's semantic checks (finite values, ranges, state) are in the firmware; the host can
//! pre-check with [`Signal::check`] (the device's checks of a signal, with the `Nack` it would
//! answer), [`Command::non_finite_field`], [`Signal::peak`] and [`RateConfig::fits_link`], and
//! ask [`DeviceHello::supports_signal`] whether the firmware is new enough for a signal.
//!
//! ```
//! use loopbook_protocol::{Command, Decoder, Event, Ack, encode, codes, MAX_WIRE};
//!
//! let mut wire = [0_u8; MAX_WIRE];
//! let n = encode(&Command::Arm { nonce: 0x1234_5678 }, 7, &mut wire).unwrap();
//! assert_eq!(wire[n - 1], 0x00); // the delimiter
//!
//! // Device side: the same bytes, in two chunks.
//! let mut rx = Decoder::<Command>::new();
//! assert_eq!(rx.push(&wire[..3]).count(), 0);
//! let frame = rx.push(&wire[3..n]).next().unwrap().unwrap();
//! assert_eq!(frame.message, Command::Arm { nonce: 0x1234_5678 });
//!
//! // Host side: the device's answer.
//! let ack = Event::Ack(Ack { seq: frame.header.seq, msg_type: codes::ARM });
//! let n = encode(&ack, 0, &mut wire).unwrap();
//! let mut host = Decoder::<Event>::new();
//! let got: Vec<_> = host.push(&wire[..n]).collect();
//! assert_eq!(got[0].as_ref().unwrap().message, ack);
//! assert_eq!(host.stats().errors(), 0);
//! ```

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod codes;
mod command;
mod decoder;
mod derive;
mod event;
mod frame;
mod message;
mod wire;

pub use codes::PROTOCOL_VERSION;
pub use command::{Command, LoopKind, Mode, Params, RateConfig, Signal, SignalKind};
pub use decoder::{Decoder, Frame, Frames, SeqCheck, Stats};
pub use derive::{CountTracker, Derived};
pub use event::{
    Ack, BATCH_HEADER_LEN, BatchFlags, Board, DeviceHello, DisarmReason, Event, FirmwareVersion,
    MAX_BATCH, Nack, NackReason, RateSet, SAMPLE_LEN, Sample, SampleBatch, Status,
};
#[cfg(feature = "alloc")]
pub use frame::encode_vec;
pub use frame::{
    CRC_LEN, EncodeError, FrameError, HEADER_LEN, Header, MAX_BODY, MAX_ENCODED, MAX_FRAME,
    MAX_WIRE, crc16, decode_frame, encode, encode_raw,
};
pub use message::{BodyError, Message};
