//! The only code that touches the (unstable) Web Serial API.
//!
//! A [`SerialLink`] is an open port with its reader and writer. It reports what happens on
//! the line through one callback ([`LinkEvent`]), the same events the virtual bench produces,
//! so the page handles a real and a simulated rig with the same code.
//!
//! What the platform needs (`docs/platform-notes.md`, "Web Serial"):
//! - `requestPort()` needs a user gesture: `main.js` calls it synchronously inside the click
//!   (or takes a port `getPorts()` found, which needs none) and hands its promise over;
//! - the port opens with a 64 KiB buffer (the default 255 B overruns at 1 kHz);
//! - reading uses the port's own reader, never `pipeThrough`;
//! - a disconnect shows up as a rejected `read()` (`NetworkError`), reported as
//!   [`LinkEvent::Lost`]; `ondisconnect` is not relied upon;
//! - closing is `reader.cancel()` → `reader.releaseLock()` → `writer.releaseLock()` →
//!   `port.close()`, each failure ignored (after a disconnect every step may fail);
//! - 1200 baud reboots SAMD boards into their bootloader, so [`BAUD_RATES`] never offers it and
//!   [`checked_baud`] refuses anything else; the flasher's `touch_1200` is the one place that
//!   opens a port at 1200 baud, on purpose, and bootloaders are opened at
//!   [`BOOTLOADER_BAUDS`] only.
//!
//! Outside wasm32 the API does not exist: nothing is ever opened,
//! so the crate still builds and tests natively.

/// The baud rates the page offers. 1200 is never among them.
pub const BAUD_RATES: [u32; 4] = [115_200, 250_000, 500_000, 1_000_000];

/// The baud rates of the bootloaders the flasher talks to (ATmegaBOOT's 57600; optiboot's and
/// the Mega's stk500v2 115200; the SAMD bootloader's native USB ignores the rate).
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code, reason = "used by the wasm32 link"))]
pub const BOOTLOADER_BAUDS: [u32; 2] = [57_600, 115_200];

/// `baud` if it is one of [`BOOTLOADER_BAUDS`].
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code, reason = "used by the wasm32 link"))]
pub fn checked_bootloader_baud(baud: u32) -> Option<u32> {
    BOOTLOADER_BAUDS.contains(&baud).then_some(baud)
}

/// Receive buffer of the port, bytes.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code, reason = "used by the wasm32 link"))]
pub const BUFFER_SIZE: u32 = 64 * 1024;

/// `baud` if it is one of [`BAUD_RATES`].
pub fn checked_baud(baud: u32) -> Option<u32> {
    BAUD_RATES.contains(&baud).then_some(baud)
}

/// A chosen port, ready to open, and its USB vendor and product ids when the browser gives
/// them.
pub type Chosen = (PortRequest, Option<(u16, u16)>);

/// What a link reports.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code, reason = "produced by the wasm32 link"))]
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkEvent {
    /// Bytes arrived.
    Bytes(Vec<u8>),
    /// The link broke: a read failed (cable pulled, device reset away). The text is the
    /// browser's reason.
    Lost(String),
    /// The link was closed on request.
    Closed,
}

#[cfg(target_arch = "wasm32")]
mod web_serial;
#[cfg(target_arch = "wasm32")]
pub use web_serial::{
    PortRequest, SerialLink, chosen_port, find_granted, open, open_bootloader, port_request,
    request_port, touch_1200,
};

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::rc::Rc;

    use super::{Chosen, LinkEvent};
    use crate::dom::Res;

    /// A pending `requestPort()` (never made outside the browser).
    #[derive(Debug, Clone)]
    pub struct PortRequest(());

    /// An open port (never opened outside the browser).
    #[derive(Debug)]
    pub struct SerialLink(());

    impl SerialLink {
        /// Sends bytes.
        pub fn write(&self, _bytes: &[u8]) {}

        /// Closes the port.
        pub fn close(&self) {}

        /// Never called (there is no link).
        pub fn set_signals(&self, _dtr: bool, _rts: bool, _done: Box<dyn FnOnce(Res<()>)>) {}

        /// Never called (there is no link).
        pub fn close_then(&self, _then: Box<dyn FnOnce()>) {}
    }

    /// Never called (there is no [`PortRequest`]).
    pub fn open_bootloader(
        _request: PortRequest,
        _baud: u32,
        _on_open: Box<dyn FnOnce(Res<SerialLink>)>,
        _on_event: Rc<dyn Fn(LinkEvent)>,
    ) {
    }

    /// Never called (there is no [`PortRequest`]).
    pub fn touch_1200(_request: PortRequest, _done: Box<dyn FnOnce(Res<()>)>) {}

    /// Outside the browser no port is known.
    pub fn find_granted(_usb: (u16, u16), done: Box<dyn FnOnce(Option<PortRequest>)>) {
        done(None);
    }

    /// Outside the browser there is no port to ask for.
    pub fn request_port() -> Option<PortRequest> {
        None
    }

    /// Never called (there is no [`PortRequest`]).
    pub fn chosen_port(_request: PortRequest, _done: Box<dyn FnOnce(Res<Chosen>)>) {}

    /// Outside the browser there are no promises to wrap; never called.
    pub fn port_request(_promise: js_sys::Promise) -> PortRequest {
        PortRequest(())
    }

    /// Never called (there is no [`PortRequest`]).
    pub fn open(
        _request: PortRequest,
        _baud: u32,
        _on_open: Box<dyn FnOnce(Res<SerialLink>)>,
        _on_event: Rc<dyn Fn(LinkEvent)>,
    ) {
    }
}
#[cfg(not(target_arch = "wasm32"))]
pub use native::{
    PortRequest, SerialLink, chosen_port, find_granted, open, open_bootloader, port_request,
    request_port, touch_1200,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twelve_hundred_baud_is_never_offered() {
        assert!(!BAUD_RATES.contains(&1200));
        assert_eq!(checked_baud(1200), None);
        assert_eq!(checked_baud(115_200), Some(115_200));
        assert_eq!(checked_baud(9600), None);
    }
}
