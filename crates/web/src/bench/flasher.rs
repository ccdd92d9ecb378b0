//! Putting the bench firmware on the board from the bench bar, without DOM or I/O: which board
//! it is (from what its firmware says, from the USB ids, or as the student names it), what the
//! site ships (`firmware/firmware.json`, written by `cargo xtask build`), what to offer (install,
//! update, nothing), and the bootloader conversation of that board (`loopbook_flash`) behind
//! one type. `lab/firmware` is the DOM and the port around it.

use loopbook_flash::{Image, board, samba, stk500v1, stk500v2};
use loopbook_protocol::{Board as DeviceBoard, DeviceHello};
use serde::Deserialize;

pub use loopbook_flash::stk500v1::{FlashError, Phase, Status};

/// A board the flasher programs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Arduino Uno (optiboot, STK500v1, 115200 baud).
    Uno,
    /// Arduino Mega 2560 (stk500v2, 115200 baud).
    Mega,
    /// Arduino Duemilanove or an older Nano (ATmegaBOOT, STK500v1, 57600 baud).
    Duemilanove,
    /// Arduino MKR Zero, the HexaMotor's board (SAM-BA after the 1200-baud reset).
    MkrZero,
}

/// Arduino's USB vendor id.
pub const ARDUINO_VID: u16 = 0x2341;
/// The MKR Zero's USB product id while its bootloader runs (the sketch's is 0x804F): after
/// the 1200-baud reset the board comes back as this port.
pub const MKR_ZERO_BOOTLOADER_PID: u16 = 0x004f;

impl Target {
    /// Every board, in the order the page lists them.
    pub const ALL: [Target; 4] = [Target::Uno, Target::Mega, Target::Duemilanove, Target::MkrZero];

    /// The board's key in the page (`<option value>`).
    pub fn key(self) -> &'static str {
        match self {
            Target::Uno => "uno",
            Target::Mega => "mega",
            Target::Duemilanove => "duemilanove",
            Target::MkrZero => "mkrzero",
        }
    }

    /// The board a key names.
    pub fn from_key(key: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.key() == key)
    }

    /// The name a student knows it by.
    pub fn label(self) -> &'static str {
        match self {
            Target::Uno => "Arduino Uno",
            Target::Mega => "Arduino Mega 2560",
            Target::Duemilanove => "Arduino Duemilanove or older Nano (ATmega328P, 57600 baud)",
            Target::MkrZero => "Arduino MKR Zero (HexaMotor)",
        }
    }

    /// The baud rate its bootloader listens at.
    pub fn baud(self) -> u32 {
        match self {
            Target::Uno => board::UNO.baud,
            Target::Mega => board::MEGA2560.baud,
            Target::Duemilanove => board::DUEMILANOVE.baud,
            // Native USB: the rate is ignored; 1200 would restart the bootloader.
            Target::MkrZero => 115_200,
        }
    }

    /// Whether it restarts into its bootloader through the 1200-baud touch (and comes back as
    /// another port) rather than through DTR on the same port.
    pub fn touch_reset(self) -> bool {
        self == Target::MkrZero
    }

    /// The board as the firmware's `DeviceHello` names it.
    pub fn from_device(board: DeviceBoard) -> Option<Target> {
        match board {
            DeviceBoard::Uno => Some(Target::Uno),
            DeviceBoard::Mega => Some(Target::Mega),
            DeviceBoard::HexaMotor => Some(Target::MkrZero),
            DeviceBoard::Other | DeviceBoard::Simulated => None,
        }
    }

    /// The board a USB port belongs to, when its ids say (genuine Arduino boards; a clone's
    /// USB chip, a CH340 say, does not tell).
    pub fn from_usb(usb: (u16, u16)) -> Option<Target> {
        match usb {
            (ARDUINO_VID, 0x0001 | 0x0043 | 0x0243) => Some(Target::Uno),
            (ARDUINO_VID, 0x0010 | 0x0042 | 0x0242) => Some(Target::Mega),
            (ARDUINO_VID, 0x804f | MKR_ZERO_BOOTLOADER_PID) => Some(Target::MkrZero),
            _ => None,
        }
    }

    /// Its name in `firmware.json` (the firmware's board names).
    fn shipped_name(self) -> &'static str {
        match self {
            Target::Uno | Target::Duemilanove => "Uno",
            Target::Mega => "Mega",
            Target::MkrZero => "HexaMotor",
        }
    }

    /// What file the student brings for it when it is their own.
    pub fn file_kind(self) -> &'static str {
        if self == Target::MkrZero { ".bin" } else { ".hex" }
    }
}

/// One image the site ships.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub struct ShippedImage {
    /// The board, as its firmware's `DeviceHello` names it.
    pub board: String,
    /// `stk500v1` or `stk500v2`.
    pub bootloader: String,
    /// The file beside `firmware.json`.
    pub file: String,
    /// Its length, bytes.
    pub bytes: usize,
    /// Its SHA-256, lower-case hex.
    pub sha256: String,
}

/// `firmware/firmware.json`: the firmware version the site ships and its images.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub struct Shipped {
    /// `major.minor.patch`.
    pub version: String,
    pub images: Vec<ShippedImage>,
}

impl Shipped {
    /// Reads `firmware.json`.
    ///
    /// # Errors
    /// Text that is not the file `cargo xtask build` writes.
    pub fn parse(json: &str) -> Result<Shipped, String> {
        serde_json::from_str(json).map_err(|e| format!("firmware.json is damaged ({e})"))
    }

    /// The image for `target`, if the site ships one (not for the MKR Zero, whose toolchain
    /// the build does not have).
    pub fn image(&self, target: Target) -> Option<&ShippedImage> {
        self.images.iter().find(|i| i.board == target.shipped_name())
    }

    /// The version as numbers.
    pub fn triple(&self) -> Option<(u8, u8, u8)> {
        let mut it = self.version.split('.').map(str::parse::<u8>);
        match (it.next(), it.next(), it.next(), it.next()) {
            (Some(Ok(a)), Some(Ok(b)), Some(Ok(c)), None) => Some((a, b, c)),
            _ => None,
        }
    }
}

/// What the bar offers for a board that said hello.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Offer {
    /// It runs the firmware the site ships.
    Current,
    /// It runs an older one: update.
    Update { on_board: String, shipped: String },
    /// It runs a newer one than this site ships (a newer book exists, or a student's build).
    Newer { on_board: String, shipped: String },
    /// The site has no image for this board (the MKR Zero, or a board the book does not know).
    NotShipped,
}

impl Offer {
    /// Its name in the page's `data-offer`.
    pub fn key(&self) -> &'static str {
        match self {
            Offer::Current => "current",
            Offer::Update { .. } => "update",
            Offer::Newer { .. } => "newer",
            Offer::NotShipped => "not-shipped",
        }
    }

    /// In words, for the bar.
    pub fn text(&self) -> String {
        match self {
            Offer::Current => "The board runs the book's firmware.".to_string(),
            Offer::Update { on_board, shipped } => format!(
                "The board runs firmware {on_board}; the book has {shipped}. Update it to use \
                 every experiment."
            ),
            Offer::Newer { on_board, shipped } => {
                format!("The board runs firmware {on_board}, newer than this book's {shipped}.")
            }
            Offer::NotShipped => "The book ships no firmware for this board: build it with the \
                                  Arduino IDE and install the file here."
                .to_string(),
        }
    }
}

/// What to offer the board that said `hello`, given what the site ships.
pub fn offer(hello: &DeviceHello, shipped: &Shipped) -> Offer {
    let f = hello.firmware;
    let on_board = format!("{}.{}.{}", f.major, f.minor, f.patch);
    let target = Target::from_device(hello.board);
    let (Some(target), Some(v)) = (target, shipped.triple()) else { return Offer::NotShipped };
    if shipped.image(target).is_none() {
        return Offer::NotShipped;
    }
    let shipped_v = shipped.version.clone();
    match (f.major, f.minor, f.patch).cmp(&v) {
        std::cmp::Ordering::Equal => Offer::Current,
        std::cmp::Ordering::Less => Offer::Update { on_board, shipped: shipped_v },
        std::cmp::Ordering::Greater => Offer::Newer { on_board, shipped: shipped_v },
    }
}

/// The conversation with one board's bootloader.
#[derive(Debug, Clone)]
pub enum Programmer {
    Stk500v1(stk500v1::Session),
    Stk500v2(stk500v2::Session),
    SamBa(samba::Session),
}

/// How long an answer to a sync may take before it is sent again, ms (a bootloader gives up
/// on a silent line after about a second).
pub const SYNC_WAIT_MS: f64 = 250.0;
/// How long any other answer may take, ms (a page is written in under 10 ms).
pub const ANSWER_WAIT_MS: f64 = 1000.0;

impl Programmer {
    /// The session that writes `file` (the book's HEX, or the student's `.hex` or, for the MKR
    /// Zero, `.bin`) into `target`.
    ///
    /// # Errors
    /// A file that is not an image for that board, in words for the student.
    pub fn new(target: Target, file: &[u8]) -> Result<Programmer, String> {
        if target == Target::MkrZero {
            let image = Image::from_bin(file).map_err(|e| e.to_string())?;
            return Ok(Programmer::SamBa(samba::Session::new(&image)));
        }
        let text = std::str::from_utf8(file).map_err(|_| {
            format!(
                "the file is not a text file: choose the {} file for the board",
                target.file_kind()
            )
        })?;
        let b = match target {
            Target::Uno => board::UNO,
            Target::Mega => board::MEGA2560,
            Target::Duemilanove | Target::MkrZero => board::DUEMILANOVE,
        };
        let image =
            Image::from_hex(text).and_then(|i| i.for_board(&b)).map_err(|e| e.to_string())?;
        Ok(match target {
            Target::Mega => Programmer::Stk500v2(stk500v2::Session::new(&b, &image)),
            _ => Programmer::Stk500v1(stk500v1::Session::new(&b, &image)),
        })
    }

    /// The bytes to write now.
    pub fn transmit(&mut self) -> Vec<u8> {
        match self {
            Programmer::Stk500v1(s) => s.transmit(),
            Programmer::Stk500v2(s) => s.transmit(),
            Programmer::SamBa(s) => s.transmit(),
        }
    }

    /// Bytes the port read.
    pub fn receive(&mut self, bytes: &[u8]) {
        match self {
            Programmer::Stk500v1(s) => s.receive(bytes),
            Programmer::Stk500v2(s) => s.receive(bytes),
            Programmer::SamBa(s) => s.receive(bytes),
        }
    }

    /// The answer is late.
    pub fn timeout(&mut self) {
        match self {
            Programmer::Stk500v1(s) => s.timeout(),
            Programmer::Stk500v2(s) => s.timeout(),
            Programmer::SamBa(s) => s.timeout(),
        }
    }

    /// Where it is.
    pub fn status(&self) -> Status {
        match self {
            Programmer::Stk500v1(s) => s.status(),
            Programmer::Stk500v2(s) => s.status(),
            Programmer::SamBa(s) => s.status(),
        }
    }

    /// What it writes one at a time: an AVR's flash page, or a SAM-BA block of up to 4 KiB
    /// (checked by its CRC).
    pub fn unit(&self) -> &'static str {
        if matches!(self, Programmer::SamBa(_)) { "block" } else { "page" }
    }

    /// How long to wait for the answer to what was just sent, ms.
    pub fn wait_ms(&self) -> f64 {
        if let Programmer::SamBa(s) = self {
            // Erasing the sketch area takes seconds: the session says how long to wait.
            return f64::from(s.wait_ms());
        }
        match self.status() {
            Status::Working { phase: Phase::Syncing, .. } => SYNC_WAIT_MS,
            _ => ANSWER_WAIT_MS,
        }
    }
}

/// A status as the fraction done (0 to 1) and a line for the student; `unit` is what is
/// written one at a time ([`Programmer::unit`]).
pub fn progress(status: &Status, unit: &str) -> (f64, String) {
    match status {
        Status::Working { phase, done, total } => {
            let f = if *total == 0 { 0.0 } else { *done as f64 / *total as f64 };
            let half = total / 2;
            let text = match phase {
                Phase::Syncing => "Waiting for the bootloader…".to_string(),
                Phase::Checking => "Checking the chip…".to_string(),
                Phase::Writing => format!("Writing {unit} {} of {half}…", (*done + 1).min(half)),
                Phase::Verifying => format!(
                    "Reading back and comparing {unit} {} of {half}…",
                    (done.saturating_sub(half) + 1).min(half)
                ),
                Phase::Finishing => "Starting the new firmware…".to_string(),
            };
            (f, text)
        }
        Status::Done => (1.0, "Written and verified.".to_string()),
        Status::Failed(e) => (0.0, format!("Not installed: {e}.")),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use loopbook_protocol::FirmwareVersion;

    use super::*;

    /// What `cargo xtask build` writes (crates/xtask/src/firmware.rs, `ship`).
    const SHIPPED: &str = r#"{"version":"0.2.0","images":[{"board":"Uno","bootloader":"stk500v1","file":"loopbook-uno-0.2.0.hex","bytes":40000,"sha256":"ab"},{"board":"Mega","bootloader":"stk500v2","file":"loopbook-mega-0.2.0.hex","bytes":41000,"sha256":"cd"}]}"#;

    fn hello(board: DeviceBoard, v: (u8, u8, u8)) -> DeviceHello {
        let mut h = crate::bench::experiment::tests::hello();
        h.board = board;
        h.firmware = FirmwareVersion::new(v.0, v.1, v.2);
        h
    }

    #[test]
    fn the_offer_follows_the_board_and_its_version() {
        let s = Shipped::parse(SHIPPED).unwrap();
        assert_eq!(s.triple(), Some((0, 2, 0)));
        assert_eq!(s.image(Target::Duemilanove).unwrap().file, "loopbook-uno-0.2.0.hex");
        assert_eq!(offer(&hello(DeviceBoard::Uno, (0, 2, 0)), &s), Offer::Current);
        let old = offer(&hello(DeviceBoard::Mega, (0, 1, 9)), &s);
        assert_eq!(old.key(), "update");
        assert!(old.text().contains("0.1.9") && old.text().contains("0.2.0"), "{}", old.text());
        assert_eq!(offer(&hello(DeviceBoard::Uno, (1, 0, 0)), &s).key(), "newer");
        // The HexaMotor's MKR Zero: no image on the site.
        assert_eq!(offer(&hello(DeviceBoard::HexaMotor, (0, 1, 0)), &s), Offer::NotShipped);
        assert_eq!(offer(&hello(DeviceBoard::Simulated, (0, 1, 0)), &s), Offer::NotShipped);
        assert!(Shipped::parse("{").unwrap_err().contains("damaged"));
    }

    #[test]
    fn boards_are_known_by_their_usb_ids_and_keys() {
        assert_eq!(Target::from_usb((0x2341, 0x0043)), Some(Target::Uno));
        assert_eq!(Target::from_usb((0x2341, 0x0042)), Some(Target::Mega));
        assert_eq!(Target::from_usb((0x2341, 0x804f)), Some(Target::MkrZero));
        assert_eq!(Target::from_usb((0x1a86, 0x7523)), None, "a clone's CH340 says nothing");
        for t in Target::ALL {
            assert_eq!(Target::from_key(t.key()), Some(t));
            assert!(crate::serial::checked_bootloader_baud(t.baud()).is_some());
        }
    }

    #[test]
    fn files_for_the_wrong_board_are_refused_in_words() {
        let e = Programmer::new(Target::Uno, &[0x00, 0x80, 0xff, 0xfe]).unwrap_err();
        assert!(e.contains("not a text file"), "{e}");
        let e = Programmer::new(Target::Uno, b"hello\n").unwrap_err();
        assert!(e.contains("not Intel HEX"), "{e}");
        let e = Programmer::new(Target::MkrZero, b":100000000C945C000C946E000C946E000C946E00CA\n")
            .unwrap_err();
        assert!(e.contains(".bin"), "{e}");
        // A real Uno image starts with a sync wait.
        let mut p = Programmer::new(
            Target::Uno,
            b":100000000C945C000C946E000C946E000C946E00CA\n:00000001FF\n",
        )
        .unwrap();
        assert_eq!(p.transmit(), [0x30, 0x20]);
        assert_eq!(p.wait_ms(), SYNC_WAIT_MS);
        let (f, text) = progress(&p.status(), p.unit());
        assert_eq!((f, text.as_str()), (0.0, "Waiting for the bootloader…"));
    }
}
