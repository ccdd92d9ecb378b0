//! # loopbook-flash: the firmware onto the board, without I/O
//!
//! What the page needs to program an Arduino through its bootloader, as data in and bytes out,
//! so that every step is tested natively: [`image`] reads an Intel HEX file (or a raw `.bin`)
//! into the bytes of flash it programs and checks them against the board, and [`stk500v1`] is the conversation
//! with the Uno's optiboot bootloader (Atmel's AVR061, the subset optiboot answers) as a state
//! machine: the caller writes what [`stk500v1::Session::transmit`] gives to the port, feeds what
//! the port reads to [`stk500v1::Session::receive`], and calls
//! [`stk500v1::Session::timeout`] when nothing arrives in time. [`stk500v2`] is the same for the
//! Mega 2560's bootloader (Atmel's AVR068, framed and checksummed messages), and [`samba`] for
//! the MKR Zero's: SAM-BA as Arduino's SAMD bootloader speaks it on the chip's USB port (ASCII
//! commands, Arduino's erase, write-buffer and CRC extensions, as bossac drives them), fed the
//! raw `.bin` image that [`Image::from_bin`] reads.
//!
//! No STK500 or SAM-BA implementation fits: those on crates.io own the serial port (a blocking
//! `serialport` handle), which a browser's Web Serial stream is not, and none answers to a
//! caller that drives it sample by sample. The protocols are small; each state machine here is
//! tested against a model of its bootloader (their modules' `tests`), and the STK500 ones
//! against the real bootloaders under simavr.

pub mod board;
pub mod image;
pub mod samba;
mod session;
pub mod stk500v1;
pub mod stk500v2;

pub use board::Board;
pub use image::{Image, ImageError};
