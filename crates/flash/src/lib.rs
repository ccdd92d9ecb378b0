//! # loopbook-flash: the firmware onto the board, without I/O
//!
//! What the page needs to program an Arduino through its bootloader, as data in and bytes out,
//! so that every step is tested natively: [`image`] reads an Intel HEX file into the bytes of
//! flash it programs and checks them against the board, and [`stk500v1`] is the conversation
//! with the Uno's optiboot bootloader (Atmel's AVR061, the subset optiboot answers) as a state
//! machine: the caller writes what [`stk500v1::Session::transmit`] gives to the port, feeds what
//! the port reads to [`stk500v1::Session::receive`], and calls
//! [`stk500v1::Session::timeout`] when nothing arrives in time. [`stk500v2`] is the same for the
//! Mega 2560's bootloader (Atmel's AVR068, framed and checksummed messages).
//!
//! No STK500 implementation fits: those on crates.io own the serial port (a blocking
//! `serialport` handle), which a browser's Web Serial stream is not, and none answers to a
//! caller that drives it sample by sample. The protocol is small; the state machine here is
//! tested against a model of optiboot (`tests` below) and against the real bootloader under
//! simavr.

pub mod board;
pub mod image;
pub mod stk500v1;
pub mod stk500v2;

pub use board::Board;
pub use image::{Image, ImageError};
