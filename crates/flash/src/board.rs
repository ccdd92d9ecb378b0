//! The boards the flasher programs, with what their bootloaders need.

/// A board's chip and bootloader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Board {
    /// The name a student knows it by.
    pub name: &'static str,
    /// The chip's three signature bytes (its datasheet's "signature bytes").
    pub signature: [u8; 3],
    /// Flash bytes the sketch may use (the chip's flash less the bootloader).
    pub app_bytes: usize,
    /// The flash page, bytes.
    pub page_bytes: usize,
    /// The bootloader's baud rate.
    pub baud: u32,
}

/// The Arduino Uno: ATmega328P with optiboot (512 bytes at the top of its 32 KiB), 115200 baud.
pub const UNO: Board = Board {
    name: "Arduino Uno (ATmega328P)",
    signature: [0x1e, 0x95, 0x0f],
    app_bytes: 32 * 1024 - 512,
    page_bytes: 128,
    baud: 115_200,
};

/// The Arduino Mega 2560: ATmega2560 with the stk500v2 bootloader (8 KiB at the top of its
/// 256 KiB), 115200 baud.
pub const MEGA2560: Board = Board {
    name: "Arduino Mega 2560 (ATmega2560)",
    signature: [0x1e, 0x98, 0x01],
    app_bytes: 256 * 1024 - 8 * 1024,
    page_bytes: 256,
    baud: 115_200,
};

/// An ATmega328P board with the older Arduino bootloader, ATmegaBOOT (the Duemilanove's and
/// the older Nanos'): 2 KiB at the top of the flash, 57600 baud, the same STK500v1 commands.
pub const DUEMILANOVE: Board = Board {
    name: "Arduino Duemilanove or older Nano (ATmega328P)",
    signature: [0x1e, 0x95, 0x0f],
    app_bytes: 32 * 1024 - 2048,
    page_bytes: 128,
    baud: 57_600,
};

/// The Arduino MKR Zero: SAMD21G18A with Arduino's SAM-BA bootloader in the first 8 KiB of its
/// 256 KiB, so the sketch is linked at 0x2000 (ArduinoCore-samd `bootloaders/zero/README.md`
/// and the variant's `flash_with_bootloader.ld`); flash pages of 64 bytes, erased four at a time
/// in rows of 256 (SAM D21 datasheet, NVMCTRL). The layout is [`crate::samba::SAMD21G18A`]'s.
///
/// SAM-BA has no signature bytes: `signature` is zero and nothing compares it (the SAM-BA
/// session checks the bootloader's version instead). The bootloader speaks over the chip's own
/// USB port, where the baud rate means nothing but 1200 (the sketch's port takes that as the
/// request to reset into the bootloader, [`crate::samba::TOUCH_BAUD`]); 115200 is the rate the
/// bootloader's USB port reports (`sam_ba_cdc.c`).
pub const MKR_ZERO: Board = Board {
    name: "Arduino MKR Zero (SAMD21G18A)",
    signature: [0, 0, 0],
    app_bytes: crate::samba::SAMD21G18A.flash_bytes - crate::samba::SAMD21G18A.sketch_start,
    page_bytes: crate::samba::SAMD21G18A.page_bytes,
    baud: 115_200,
};

/// The chip a signature names, when it is one the book knows.
pub fn chip_name(signature: [u8; 3]) -> Option<&'static str> {
    match signature {
        [0x1e, 0x95, 0x0f] => Some("ATmega328P (Arduino Uno, Nano)"),
        [0x1e, 0x95, 0x14] => Some("ATmega328 (not P)"),
        [0x1e, 0x94, 0x06] => Some("ATmega168 (older Arduino boards)"),
        [0x1e, 0x98, 0x01] => Some("ATmega2560 (Arduino Mega 2560)"),
        [0x1e, 0x95, 0x87] => Some("ATmega32U4 (Arduino Leonardo, Micro)"),
        _ => None,
    }
}
