//! Web Serial in the browser (module doc of `serial` for the rules it follows).
//!
//! Calls that may throw (`getReader`, `releaseLock`, `cancel`, `close`) go through
//! [`call`], which turns a JS exception into an `Err` instead of letting it cross the wasm
//! frames.

use std::cell::Cell;
use std::rc::Rc;

use js_sys::{Function, Promise, Reflect, Uint8Array};
use wasm_bindgen::{JsCast, JsValue};
use web_sys::{SerialOptions, SerialPort, WritableStreamDefaultWriter};

use super::{BUFFER_SIZE, Chosen, LinkEvent, checked_baud, checked_bootloader_baud};
use crate::dom::{Fail, Res};

/// A `requestPort()` made inside a click handler, not yet settled, or a port already known
/// (a settled promise may be awaited again, so the same port opens again at another rate).
#[derive(Debug, Clone)]
pub struct PortRequest(Promise);

struct Inner {
    port: SerialPort,
    reader: JsValue,
    writer: WritableStreamDefaultWriter,
    closing: Cell<bool>,
    released: Cell<bool>,
    on_event: Rc<dyn Fn(LinkEvent)>,
}

/// An open port.
pub struct SerialLink {
    inner: Rc<Inner>,
}

impl std::fmt::Debug for SerialLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SerialLink").field("closing", &self.inner.closing.get()).finish()
    }
}

/// `obj.name()` with JS exceptions caught.
fn call(obj: &JsValue, name: &str) -> Result<JsValue, JsValue> {
    let f: Function = Reflect::get(obj, &JsValue::from_str(name))?.dyn_into()?;
    f.call0(obj)
}

/// Awaits `obj.name()` if it returns a promise; every failure is swallowed (used while
/// closing, when the port may already be gone).
async fn call_and_wait(obj: &JsValue, name: &str) {
    if let Ok(v) = call(obj, name)
        && let Ok(p) = v.dyn_into::<Promise>()
    {
        let _ = p.await;
    }
}

/// A browser error as text: `NetworkError: The device has been lost.`
fn describe(e: &JsValue) -> String {
    let get = |k: &str| Reflect::get(e, &JsValue::from_str(k)).ok().and_then(|v| v.as_string());
    match (get("name"), get("message")) {
        (Some(n), Some(m)) if !m.is_empty() => format!("{n}: {m}"),
        (Some(n), _) => n,
        (None, Some(m)) => m,
        (None, None) => e.as_string().unwrap_or_else(|| "unknown error".into()),
    }
}

/// A `requestPort()` that `main.js` made inside the click (before this module was loaded).
pub fn port_request(promise: Promise) -> PortRequest {
    PortRequest(promise)
}

/// Waits for the port of `request` and hands it on with its USB vendor and product ids (when
/// the browser gives them): the page names its lock after them before it opens the port.
pub fn chosen_port(request: PortRequest, done: Box<dyn FnOnce(Res<Chosen>)>) {
    js_sys::futures::spawn_local(async move {
        match request.0.await {
            Ok(port) => {
                let info = call(&port, "getInfo").ok();
                let id = |k: &str| {
                    info.as_ref()
                        .and_then(|i| Reflect::get(i, &JsValue::from_str(k)).ok())
                        .and_then(|v| v.as_f64())
                        .map(|v| v as u16)
                };
                let usb = id("usbVendorId").zip(id("usbProductId"));
                done(Ok((PortRequest(Promise::resolve(&port)), usb)));
            }
            Err(e) => {
                let text = describe(&e);
                done(Err(Fail(if text.starts_with("NotFoundError") {
                    "no port was chosen".into()
                } else {
                    text
                })));
            }
        }
    });
}

/// The port a request names.
async fn settle(request: PortRequest) -> Res<SerialPort> {
    Ok(request
        .0
        .await
        .map_err(|e| {
            let text = describe(&e);
            if text.starts_with("NotFoundError") {
                Fail("no port was chosen".into())
            } else {
                Fail(text)
            }
        })?
        .unchecked_into())
}

/// Why `open()` failed, for a student: a port another program holds is the usual cause.
fn open_failed(e: &JsValue) -> Fail {
    let text = describe(e);
    if text.starts_with("InvalidStateError") {
        return Fail(format!("the port is already open in this page ({text})"));
    }
    Fail(format!(
        "the port did not open ({text}): if another program has it open (the Arduino IDE's \
         Serial Monitor or upload, a terminal), close that program and try again"
    ))
}

/// Opens `port` at `baud` (already checked) and takes its reader and writer.
async fn open_port(
    request: PortRequest,
    baud: u32,
) -> Res<(SerialPort, JsValue, WritableStreamDefaultWriter)> {
    let port = settle(request).await?;
    let options = SerialOptions::new(baud);
    options.set_buffer_size(BUFFER_SIZE);
    port.open(&options).await.map_err(|e| open_failed(&e))?;
    let readable =
        Reflect::get(&port, &JsValue::from_str("readable")).map_err(|e| Fail(describe(&e)))?;
    let reader = call(&readable, "getReader").map_err(|e| Fail(describe(&e)))?;
    let writable =
        Reflect::get(&port, &JsValue::from_str("writable")).map_err(|e| Fail(describe(&e)))?;
    let writer: WritableStreamDefaultWriter =
        call(&writable, "getWriter").map_err(|e| Fail(describe(&e)))?.unchecked_into();
    Ok((port, reader, writer))
}

/// Waits for the port chosen in `request`, opens it at `baud` with a 64 KiB buffer, then
/// reports the link to `on_open` and everything that arrives to `on_event`.
pub fn open(
    request: PortRequest,
    baud: u32,
    on_open: Box<dyn FnOnce(Res<SerialLink>)>,
    on_event: Rc<dyn Fn(LinkEvent)>,
) {
    match checked_baud(baud) {
        Some(baud) => open_checked(request, baud, on_open, on_event),
        None => on_open(Err(Fail(format!("{baud} baud is not offered")))),
    }
}

/// Opens the port for a board's bootloader, at one of [`super::BOOTLOADER_BAUDS`]; otherwise
/// as [`open`].
pub fn open_bootloader(
    request: PortRequest,
    baud: u32,
    on_open: Box<dyn FnOnce(Res<SerialLink>)>,
    on_event: Rc<dyn Fn(LinkEvent)>,
) {
    match checked_bootloader_baud(baud) {
        Some(baud) => open_checked(request, baud, on_open, on_event),
        None => js_sys::futures::spawn_local(async move {
            on_open(Err(Fail(format!("{baud} baud is no bootloader's rate"))))
        }),
    }
}

fn open_checked(
    request: PortRequest,
    baud: u32,
    on_open: Box<dyn FnOnce(Res<SerialLink>)>,
    on_event: Rc<dyn Fn(LinkEvent)>,
) {
    js_sys::futures::spawn_local(async move {
        match open_port(request, baud).await {
            Ok((port, reader, writer)) => {
                let inner = Rc::new(Inner {
                    port,
                    reader,
                    writer,
                    closing: Cell::new(false),
                    released: Cell::new(false),
                    on_event,
                });
                on_open(Ok(SerialLink { inner: inner.clone() }));
                js_sys::futures::spawn_local(read_loop(inner));
            }
            Err(e) => on_open(Err(e)),
        }
    });
}

async fn read_loop(inner: Rc<Inner>) {
    loop {
        let Ok(read) = call(&inner.reader, "read").and_then(|p| p.dyn_into::<Promise>()) else {
            (inner.on_event)(LinkEvent::Lost("the port cannot be read".into()));
            release(&inner).await;
            return;
        };
        match read.await {
            Ok(chunk) => {
                let done = Reflect::get(&chunk, &JsValue::from_str("done"))
                    .map(|v| v.is_truthy())
                    .unwrap_or(true);
                if done {
                    let ev = if inner.closing.get() {
                        LinkEvent::Closed
                    } else {
                        LinkEvent::Lost("the port closed".into())
                    };
                    release(&inner).await;
                    (inner.on_event)(ev);
                    return;
                }
                if let Ok(value) = Reflect::get(&chunk, &JsValue::from_str("value"))
                    && let Ok(bytes) = value.dyn_into::<Uint8Array>()
                {
                    (inner.on_event)(LinkEvent::Bytes(bytes.to_vec()));
                }
            }
            Err(e) => {
                let ev = if inner.closing.get() {
                    LinkEvent::Closed
                } else {
                    LinkEvent::Lost(describe(&e))
                };
                if !inner.closing.get() {
                    web_sys::console::warn_1(
                        &format!("serial port: read failed: {}", describe(&e)).into(),
                    );
                }
                release(&inner).await;
                (inner.on_event)(ev);
                return;
            }
        }
    }
}

/// `reader.cancel()` → `reader.releaseLock()` → `writer.releaseLock()` → `port.close()`, once.
async fn release(inner: &Inner) {
    if inner.released.replace(true) {
        return;
    }
    call_and_wait(&inner.reader, "cancel").await;
    let _ = call(&inner.reader, "releaseLock");
    let _ = call(&inner.writer, "releaseLock");
    call_and_wait(&inner.port, "close").await;
}

impl SerialLink {
    /// Sends bytes. A failed write (the port is gone) is logged as a warning; the read side
    /// reports the loss.
    pub fn write(&self, bytes: &[u8]) {
        if bytes.is_empty() || self.inner.closing.get() || self.inner.released.get() {
            return;
        }
        let chunk = Uint8Array::from(bytes);
        let promise = match Reflect::get(&self.inner.writer, &JsValue::from_str("write"))
            .and_then(|f| f.dyn_into::<Function>())
            .and_then(|f| f.call1(&self.inner.writer, &chunk))
            .and_then(|p| p.dyn_into::<Promise>())
        {
            Ok(p) => p,
            Err(e) => {
                web_sys::console::warn_1(
                    &format!("serial port: write failed: {}", describe(&e)).into(),
                );
                return;
            }
        };
        js_sys::futures::spawn_local(async move {
            if let Err(e) = promise.await {
                web_sys::console::warn_1(
                    &format!("serial port: write failed: {}", describe(&e)).into(),
                );
            }
        });
    }

    /// Sets the port's DTR and RTS lines (`setSignals`), then reports to `done`. An Arduino
    /// resets when DTR goes from off to on (its reset line is coupled to DTR through a
    /// capacitor).
    pub fn set_signals(&self, dtr: bool, rts: bool, done: Box<dyn FnOnce(Res<()>)>) {
        let signals = js_sys::Object::new();
        let _ = Reflect::set(&signals, &"dataTerminalReady".into(), &dtr.into());
        let _ = Reflect::set(&signals, &"requestToSend".into(), &rts.into());
        let promise = Reflect::get(&self.inner.port, &JsValue::from_str("setSignals"))
            .and_then(|f| f.dyn_into::<Function>())
            .and_then(|f| f.call1(&self.inner.port, &signals))
            .and_then(|p| p.dyn_into::<Promise>());
        js_sys::futures::spawn_local(async move {
            let result = match promise {
                Ok(p) => p.await.map(|_| ()),
                Err(e) => Err(e),
            };
            done(result.map_err(|e| {
                Fail(format!("the port's DTR line cannot be set ({})", describe(&e)))
            }));
        });
    }

    /// Closes the port as [`SerialLink::close`] does, then calls `then` once it is closed (the
    /// port may be opened again from there). No [`LinkEvent::Closed`] is reported.
    pub fn close_then(&self, then: Box<dyn FnOnce()>) {
        self.inner.closing.set(true);
        let inner = self.inner.clone();
        js_sys::futures::spawn_local(async move {
            release(&inner).await;
            then();
        });
    }

    /// Closes the port; [`LinkEvent::Closed`] follows when the reader has stopped.
    pub fn close(&self) {
        if self.inner.closing.replace(true) {
            return;
        }
        let inner = self.inner.clone();
        js_sys::futures::spawn_local(async move {
            let was_released = inner.released.get();
            release(&inner).await;
            if was_released {
                (inner.on_event)(LinkEvent::Closed);
            }
        });
    }
}

/// The 1200-baud touch: opening the port at 1200 baud and closing it makes a SAMD board (the
/// MKR Zero) restart into its bootloader, which shows up as another USB port. The only place
/// that opens a port at 1200 baud; `done` is told once the port is closed again.
pub fn touch_1200(request: PortRequest, done: Box<dyn FnOnce(Res<()>)>) {
    js_sys::futures::spawn_local(async move {
        let result = async {
            let port = settle(request).await?;
            let options = SerialOptions::new(1200);
            port.open(&options).await.map_err(|e| open_failed(&e))?;
            let _ = port.close().await;
            Ok(())
        }
        .await;
        done(result);
    });
}

/// `navigator.serial` when the browser has Web Serial.
fn web_serial() -> Option<web_sys::Serial> {
    let navigator = web_sys::window()?.navigator();
    let serial = Reflect::get(&navigator, &JsValue::from_str("serial")).ok()?;
    serial.is_object().then(|| serial.unchecked_into())
}

/// Asks the browser for the ports this site may already use (`getPorts()`) and reports the
/// first with the USB vendor and product id `usb`.
pub fn find_granted(usb: (u16, u16), done: Box<dyn FnOnce(Option<PortRequest>)>) {
    let Some(serial) = web_serial() else {
        done(None);
        return;
    };
    let ports = serial.get_ports();
    js_sys::futures::spawn_local(async move {
        let Ok(list) = ports.await else {
            done(None);
            return;
        };
        let found = js_sys::Array::from(&list).iter().find(|port| {
            let info = call(port, "getInfo").ok();
            let id = |k: &str| {
                info.as_ref()
                    .and_then(|i| Reflect::get(i, &JsValue::from_str(k)).ok())
                    .and_then(|v| v.as_f64())
                    .map(|v| v as u16)
            };
            id("usbVendorId").zip(id("usbProductId")) == Some(usb)
        });
        done(found.map(|p| PortRequest(Promise::resolve(&p))));
    });
}

/// `requestPort()`, which the browser allows only inside a click: call it from the click's
/// handler. `None` without Web Serial.
pub fn request_port() -> Option<PortRequest> {
    let serial = web_serial()?;
    Some(PortRequest(serial.request_port().unchecked_into()))
}
