//! What [`Command`](crate::Command) and [`Event`](crate::Event) have in common.

use crate::EncodeError;

pub(crate) mod sealed {
    pub trait Sealed {}
}

/// Why a body (the bytes after the header) does not decode as a message of one direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyError {
    /// The type code is undefined for this direction.
    UnknownType,
    /// The body length differs from the layout of the type.
    BadLength,
    /// An enum field holds an undefined code; `field` is its index in the layout.
    BadValue {
        /// Index of the field, 0 for the first.
        field: u8,
    },
}

/// A message of one direction: [`Command`](crate::Command) (host → device) or
/// [`Event`](crate::Event) (device → host). Sealed: the wire format is defined by this crate.
pub trait Message: Sized + sealed::Sealed {
    /// The type code of this message (byte 1 of the header).
    fn msg_type(&self) -> u8;

    /// The fixed body length of a type of this direction, `None` if the type is undefined
    /// here. Variable-length bodies (`Samples`) return their largest length.
    fn body_len_for(msg_type: u8) -> Option<usize>;

    /// Writes the body into `out` and returns its length.
    ///
    /// # Errors
    /// [`EncodeError`] when `out` is too small or the message cannot be represented.
    fn encode_body(&self, out: &mut [u8]) -> Result<usize, EncodeError>;

    /// Decodes a body of type `msg_type`.
    ///
    /// # Errors
    /// [`BodyError`] for an undefined type, a wrong length or an undefined enum code.
    fn decode_body(msg_type: u8, body: &[u8]) -> Result<Self, BodyError>;
}
