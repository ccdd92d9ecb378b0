//! The firmware part of the bench bar: what the board runs against what the book ships, and
//! the installer (`docs/flashing.md`).
//!
//! It appears once a serial port is known (a board connected, or one that stayed silent). The
//! student names the board (preselected from its `DeviceHello` or its USB ids) and the file (the
//! book's, or their own `.hex`, or the MKR Zero's `.bin`). Installing closes the bench link but
//! keeps the tab's lock on the port, opens the port at the bootloader's rate, restarts the board
//! into its bootloader (DTR off then on; the MKR Zero through the 1200-baud touch, after which
//! it comes back as its bootloader's own port), runs `flasher::Programmer` to its end against
//! the pump clock (the answer's deadline), then opens the port for the bench again so the new
//! firmware's `DeviceHello` shows in the bar. A failure closes the port and says why; the
//! bootloader is never overwritten, so installing again works.

use std::rc::Rc;

use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlInputElement, HtmlSelectElement};

use super::{AppRef, LabBench, Level, with};
use crate::bench::flasher::{self, Offer, Programmer, Shipped, Status, Target};
use crate::bench::link::Link;
use crate::bench::lock;
use crate::dom::{self, Fail, Res};
use crate::serial::{self, LinkEvent, PortRequest, SerialLink};

/// How long the board's DTR line stays off before it is turned on (the reset), ms: avrdude's
/// `arduino` programmer waits 250 ms.
const DTR_OFF_MS: i32 = 250;
/// After the reset, before the first sync, ms (the bootloader starts in a few).
const AFTER_RESET_MS: i32 = 50;
/// After the 1200-baud touch, before looking for the bootloader's port, ms (the board
/// restarts and its USB comes back as another device).
const AFTER_TOUCH_MS: i32 = 1500;

/// The firmware part of the bar.
pub(super) struct Ui {
    root: Element,
    line: Element,
    open: Element,
    panel: Element,
    board: HtmlSelectElement,
    source: HtmlSelectElement,
    file: HtmlInputElement,
    help: Element,
    go: Element,
    boot_port: Element,
    progress: web_sys::HtmlProgressElement,
    status: Element,
}

/// Where an installation is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Step {
    /// Reading the file (fetching the book's, or the student's).
    Loading,
    /// Opening the port at the bootloader's rate and resetting the board.
    Resetting,
    /// Waiting for the student to choose the MKR Zero bootloader's port.
    ChoosingPort,
    /// Talking to the bootloader.
    Talking,
    /// Written and verified; the port is being closed and opened again for the bench.
    Reconnecting,
}

struct Job {
    id: u32,
    target: Target,
    step: Step,
    programmer: Option<Programmer>,
    link: Option<SerialLink>,
    /// When the answer to what was sent last is late, ms.
    deadline_ms: f64,
}

/// The installer's state.
pub(super) struct Flash {
    ui: Ui,
    shipped: Option<Shipped>,
    /// `firmware.json` asked for (once per page).
    asked: bool,
    job: Option<Job>,
    id: u32,
    /// The last installation's outcome, for `data-state`: `done` or `failed`.
    outcome: Option<&'static str>,
    /// The version written last, to greet the board that says hello with it.
    installed: Option<String>,
}

fn select(el: &Element) -> Res<HtmlSelectElement> {
    el.clone().dyn_into::<HtmlSelectElement>().map_err(|_| Fail("not a select".into()))
}

fn option(select: &Element, value: &str, label: &str) -> Res<()> {
    let o = dom::text_el("option", "", label)?;
    o.set_attribute("value", value)?;
    select.append_child(&o)?;
    Ok(())
}

/// Builds the firmware part under the bench bar, hidden until a port is known.
pub(super) fn build(bar: &Element) -> Res<Flash> {
    let root = dom::el("div", "lb-flash")?;
    root.set_attribute("data-state", "idle")?;
    let line = dom::el("p", "lb-flash-line")?;
    let open = dom::button("Install firmware…", "lb-btn lb-flash-open")?;
    open.set_attribute("aria-expanded", "false")?;
    let panel = dom::el("fieldset", "lb-flash-panel")?;
    panel.append_child(dom::text_el("legend", "", "Install the bench firmware")?.as_ref())?;
    let board_label = dom::text_el("label", "lb-flash-field", "Board ")?;
    let board_el = dom::el("select", "lb-flash-board")?;
    for t in Target::ALL {
        option(&board_el, t.key(), t.label())?;
    }
    board_label.append_child(&board_el)?;
    let source_label = dom::text_el("label", "lb-flash-field", "Firmware ")?;
    let source_el = dom::el("select", "lb-flash-source")?;
    option(&source_el, "book", "the book's")?;
    option(&source_el, "file", "a file of my own")?;
    source_label.append_child(&source_el)?;
    let file_label = dom::text_el("label", "lb-flash-field lb-flash-file-field", "File ")?;
    let file = dom::input(&dom::el("input", "lb-flash-file")?)?;
    file.set_type("file");
    file.set_accept(".hex,.bin");
    file_label.append_child(&file)?;
    let help = dom::el("p", "lb-flash-help")?;
    let go = dom::button("Install", "lb-btn lb-flash-go")?;
    let boot_port = dom::button("Choose the bootloader's port", "lb-btn lb-flash-boot-port")?;
    dom::set_hidden(&boot_port, true)?;
    let progress = dom::el("progress", "lb-flash-progress")?
        .dyn_into::<web_sys::HtmlProgressElement>()
        .map_err(|_| Fail("not a progress".into()))?;
    progress.set_max(1.0);
    progress.set_value(0.0);
    let status = dom::el("p", "lb-flash-status")?;
    status.set_attribute("role", "status")?;
    for e in [&board_label, &source_label, &file_label, &help] {
        panel.append_child(e)?;
    }
    for e in [&go, &boot_port] {
        panel.append_child(e)?;
    }
    panel.append_child(&progress)?;
    panel.append_child(&status)?;
    dom::set_hidden(&panel, true)?;
    for e in [&line, &open, &panel] {
        root.append_child(e)?;
    }
    dom::set_hidden(&root, true)?;
    // Under the bar rather than in it: the bar stays on screen as the page scrolls, and the
    // installer is rarely open. Its style sheet comes with it.
    bar.after_with_node_1(&root)?;
    let doc = dom::document()?;
    if doc.query_selector("link[data-flash-css]")?.is_none() {
        let css = doc.create_element("link")?;
        css.set_attribute("rel", "stylesheet")?;
        css.set_attribute("href", "flash.css")?;
        css.set_attribute("data-flash-css", "")?;
        if let Some(head) = doc.head() {
            head.append_child(&css)?;
        }
    }
    Ok(Flash {
        ui: Ui {
            root,
            line,
            open,
            panel,
            board: select(&board_el)?,
            source: select(&source_el)?,
            file,
            help,
            go,
            boot_port,
            progress,
            status,
        },
        shipped: None,
        asked: false,
        job: None,
        id: 0,
        outcome: None,
        installed: None,
    })
}

/// Wires the part's controls.
pub(super) fn wire(app: &AppRef) -> Res<()> {
    let (open, go, boot_port, board, source) = {
        let b = app.bench.borrow();
        let u = &b.flash.ui;
        (u.open.clone(), u.go.clone(), u.boot_port.clone(), u.board.clone(), u.source.clone())
    };
    let a = app.clone();
    dom::on(&open, "click", move |_| {
        with(&a, |b, app| {
            let shown = b.flash.ui.panel.has_attribute("hidden");
            let _ = dom::set_hidden(&b.flash.ui.panel, !shown);
            let _ = b
                .flash
                .ui
                .open
                .set_attribute("aria-expanded", if shown { "true" } else { "false" });
            if shown {
                b.preselect_board();
            }
            b.settle(app);
        })
    })?;
    let a = app.clone();
    dom::on(&go, "click", move |_| with(&a, |b, app| b.install(app)))?;
    // The bootloader's port needs the chooser, which the browser opens only inside a click.
    let a = app.clone();
    dom::on(&boot_port, "click", move |_| {
        let request = serial::request_port();
        with(&a, |b, app| b.boot_port_chosen(app, request));
    })?;
    for s in [board, source] {
        let a = app.clone();
        dom::on(&s, "change", move |_| with(&a, |b, app| b.settle(app)))?;
    }
    Ok(())
}

/// Runs `f` after `ms` milliseconds.
fn after_ms(ms: i32, f: impl FnOnce() + 'static) {
    let cb = wasm_bindgen::closure::Closure::once_into_js(f);
    if let Ok(w) = dom::window() {
        let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(cb.unchecked_ref(), ms);
    }
}

/// The bytes at `url` (relative to the page).
fn fetch_bytes(url: String, done: Box<dyn FnOnce(Res<Vec<u8>>)>) {
    js_sys::futures::spawn_local(async move {
        let result = async {
            let window = dom::window()?;
            let response: web_sys::Response = window.fetch_with_str(&url).await?.unchecked_into();
            if !response.ok() {
                return Err(Fail(format!("{url} answered {}", response.status())));
            }
            let buffer = response.array_buffer()?.await?;
            Ok(js_sys::Uint8Array::new(&buffer).to_vec())
        }
        .await;
        done(result);
    });
}

/// The SHA-256 of `bytes` as lower-case hex (the browser's SubtleCrypto).
fn sha256(bytes: Vec<u8>, done: Box<dyn FnOnce(Res<String>)>) {
    js_sys::futures::spawn_local(async move {
        let result = async {
            let subtle = dom::window()?.crypto()?.subtle();
            let data = js_sys::Uint8Array::from(bytes.as_slice());
            let digest = subtle.digest_with_str_and_buffer_source("SHA-256", &data)?.await?;
            let hex: String = js_sys::Uint8Array::new(&digest)
                .to_vec()
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            Ok(hex)
        }
        .await;
        done(result);
    });
}

/// The bytes of the file chosen in `input`.
/// Told a file's name and bytes, or why there are none.
type FileDone = Box<dyn FnOnce(Res<(String, Vec<u8>)>)>;

fn file_bytes(input: &HtmlInputElement, done: FileDone) {
    let Some(file) = input.files().and_then(|f| f.get(0)) else {
        // The caller checked; later, as the file's bytes would come.
        js_sys::futures::spawn_local(
            async move { done(Err(Fail("choose the file first".into()))) },
        );
        return;
    };
    let name = file.name();
    let promise = file.array_buffer();
    js_sys::futures::spawn_local(async move {
        let result = promise
            .await
            .map(|b| (name, js_sys::Uint8Array::new(&b).to_vec()))
            .map_err(|e| Fail(format!("the file cannot be read ({})", Fail::from(e))));
        done(result);
    });
}

impl LabBench {
    /// Whether an installation is under way (the bench's controls are off meanwhile).
    pub(super) fn flashing(&self) -> bool {
        self.flash.job.is_some()
    }

    fn chosen_target(&self) -> Target {
        Target::from_key(&self.flash.ui.board.value()).unwrap_or(Target::Uno)
    }

    /// Chooses the board the device named, or its USB ids tell.
    fn preselect_board(&self) {
        let known =
            self.session.hello().and_then(|h| Target::from_device(h.board)).or_else(|| {
                self.port.as_ref().and_then(|(_, usb)| (*usb).and_then(Target::from_usb))
            });
        if let Some(t) = known {
            self.flash.ui.board.set_value(t.key());
        }
    }

    /// Asks for `firmware.json` once.
    fn ask_shipped(&mut self, app: &AppRef) {
        if self.flash.asked {
            return;
        }
        self.flash.asked = true;
        let a = app.clone();
        fetch_bytes(
            "firmware/firmware.json".into(),
            Box::new(move |r| {
                with(&a, |b, app| {
                    match r.map_err(|e| e.0).and_then(|bytes| {
                        Shipped::parse(&String::from_utf8_lossy(&bytes))
                    }) {
                        Ok(s) => b.flash.shipped = Some(s),
                        Err(e) => b.say(
                            Level::Warn,
                            &format!("The book's firmware list could not be read ({e}): a file of your own can still be installed."),
                        ),
                    }
                    b.settle(app);
                })
            }),
        );
    }

    /// The student pressed Install.
    fn install(&mut self, app: &AppRef) {
        if self.flash.job.is_some() {
            return;
        }
        let Some((port, usb)) = self.port.clone() else {
            self.flash_status(
                "Connect the board first (Connect the Arduino), so that the page knows its port.",
            );
            return;
        };
        let target = self.chosen_target();
        let own = self.flash.ui.source.value() == "file" || target == Target::MkrZero;
        if own && self.flash.ui.file.files().and_then(|f| f.get(0)).is_none() {
            self.flash.outcome = Some("failed");
            self.flash_status(&format!("Choose the {} file first.", target.file_kind()));
            self.settle(app);
            return;
        }
        self.flash.id = self.flash.id.wrapping_add(1);
        let id = self.flash.id;
        self.flash.outcome = None;
        self.flash.job = Some(Job {
            id,
            target,
            step: Step::Loading,
            programmer: None,
            link: None,
            deadline_ms: f64::INFINITY,
        });
        let a = app.clone();
        let have: FileDone = Box::new(move |r| {
            with(&a, |b, app| {
                match r {
                    Ok((name, bytes)) => b.have_file(app, id, &name, &bytes, port, usb),
                    Err(e) => b.flash_failed(id, &e.0),
                }
                b.settle(app);
            })
        });
        if own {
            self.flash_status("Reading the file…");
            file_bytes(&self.flash.ui.file, have);
        } else {
            let image = self.flash.shipped.as_ref().and_then(|s| s.image(target).cloned());
            let Some(image) = image else {
                let why = if self.flash.shipped.is_none() {
                    "the book's firmware list is not loaded: choose a file of your own".to_string()
                } else {
                    format!(
                        "the book ships no firmware for the {}: build it with the Arduino IDE \
                         and choose its {} file",
                        target.label(),
                        target.file_kind()
                    )
                };
                self.flash_failed(id, &why);
                self.settle(app);
                return;
            };
            self.flash_status("Fetching the book's firmware…");
            let name = image.file.clone();
            fetch_bytes(
                format!("firmware/{}", image.file),
                Box::new(move |r| match r {
                    Err(e) => {
                        have(Err(Fail(format!("the book's firmware could not be fetched ({e})"))))
                    }
                    Ok(bytes) => sha256(
                        bytes.clone(),
                        Box::new(move |h| match h {
                            Ok(h) if h == image.sha256 => have(Ok((name, bytes))),
                            Ok(_) => have(Err(Fail(
                                "the book's firmware file is damaged (its SHA-256 is not the one \
                                 the book lists): reload the page while online"
                                    .into(),
                            ))),
                            Err(e) => have(Err(e)),
                        }),
                    ),
                }),
            );
        }
        self.settle(app);
    }

    /// The file is read: check it, stop the bench, open the bootloader.
    fn have_file(
        &mut self,
        app: &AppRef,
        id: u32,
        name: &str,
        bytes: &[u8],
        port: PortRequest,
        usb: Option<(u16, u16)>,
    ) {
        let Some(target) = self.flash.job.as_ref().filter(|j| j.id == id).map(|j| j.target) else {
            return;
        };
        let programmer = match Programmer::new(target, bytes) {
            Ok(p) => p,
            Err(e) => {
                self.flash_failed(id, &format!("{name}: {e}"));
                return;
            }
        };
        if let Some(job) = self.flash.job.as_mut() {
            job.programmer = Some(programmer);
            job.step = Step::Resetting;
        }
        self.flash_status(&format!("Installing {name} on the {}…", target.label()));
        // The bench stops first: the motor disarmed, the recording kept, the link closed. The
        // lock stays with this tab for the whole installation.
        self.abandon("the firmware is being installed");
        if self.session.connected() {
            self.session.disarm();
            self.flush();
        }
        self.link_id = self.link_id.wrapping_add(1);
        self.connecting = false;
        self.session.link_closed();
        // (Called from inside the bench's state: what runs now runs here, not through `with`.)
        match self.link.take() {
            Some(Link::Serial(link)) => {
                let a = app.clone();
                link.close_then(Box::new(move || {
                    with(&a, |b, app| {
                        b.open_bootloader(app, id, port, usb);
                        b.settle(app);
                    })
                }));
            }
            other => {
                if let Some(link) = other {
                    link.close();
                }
                self.open_bootloader(app, id, port, usb);
            }
        }
    }

    /// With the port closed: the lock, then the port at the bootloader's rate.
    fn open_bootloader(
        &mut self,
        app: &AppRef,
        id: u32,
        port: PortRequest,
        usb: Option<(u16, u16)>,
    ) {
        if self.lock.is_none() {
            let a = app.clone();
            lock::acquire(
                &lock::name(usb),
                Box::new(move |g| {
                    with(&a, |b, app| {
                        match g {
                            lock::Granted::Yes(held) => {
                                b.lock = Some(held);
                                b.open_bootloader(app, id, port, usb);
                            }
                            lock::Granted::Taken => b.flash_failed(
                                id,
                                "the bench is connected in another tab: disconnect it there first",
                            ),
                        }
                        b.settle(app);
                    })
                }),
            );
            return;
        }
        let Some(target) = self.flash.job.as_ref().filter(|j| j.id == id).map(|j| j.target) else {
            return;
        };
        if target.touch_reset() {
            self.flash_status("Restarting the MKR Zero into its bootloader (the 1200-baud reset)…");
            let a = app.clone();
            serial::touch_1200(
                port,
                Box::new(move |r| {
                    let a2 = a.clone();
                    match r {
                        Err(e) => with(&a, |b, app| {
                            b.flash_failed(id, &e.0);
                            b.settle(app);
                        }),
                        Ok(()) => after_ms(AFTER_TOUCH_MS, move || {
                            let a3 = a2.clone();
                            serial::find_granted(
                                (flasher::ARDUINO_VID, flasher::MKR_ZERO_BOOTLOADER_PID),
                                Box::new(move |found| {
                                    with(&a3, |b, app| {
                                        match found {
                                            Some(p) => b.open_for_talk(app, id, p, false),
                                            None => b.ask_boot_port(id),
                                        }
                                        b.settle(app);
                                    })
                                }),
                            );
                        }),
                    }
                }),
            );
        } else {
            self.open_for_talk(app, id, port, true);
        }
    }

    /// The MKR Zero's bootloader came back as a port this site may not use yet: the student
    /// chooses it (the chooser needs a click).
    fn ask_boot_port(&mut self, id: u32) {
        if let Some(job) = self.flash.job.as_mut().filter(|j| j.id == id) {
            job.step = Step::ChoosingPort;
        }
        let _ = dom::set_hidden(&self.flash.ui.boot_port, false);
        self.flash_status(
            "The board restarted into its bootloader, which is another port: choose it \
             (“Arduino MKR Zero” or “bootloader”) with the button below. If the board's LED does \
             not pulse, press its reset button twice quickly.",
        );
    }

    fn boot_port_chosen(&mut self, app: &AppRef, request: Option<PortRequest>) {
        let Some(job) = self.flash.job.as_ref().filter(|j| j.step == Step::ChoosingPort) else {
            return;
        };
        let id = job.id;
        let _ = dom::set_hidden(&self.flash.ui.boot_port, true);
        let Some(request) = request else {
            self.flash_failed(id, "this browser has no Web Serial");
            return;
        };
        let a = app.clone();
        serial::chosen_port(
            request,
            Box::new(move |r| {
                with(&a, |b, app| {
                    match r {
                        Ok((p, _)) => b.open_for_talk(app, id, p, false),
                        Err(e) => b.flash_failed(id, &e.0),
                    }
                    b.settle(app);
                })
            }),
        );
    }

    /// Opens `port` at the bootloader's rate; with `dtr_reset`, restarts the board through DTR
    /// first; then the conversation starts.
    fn open_for_talk(&mut self, app: &AppRef, id: u32, port: PortRequest, dtr_reset: bool) {
        let Some(target) = self.flash.job.as_ref().filter(|j| j.id == id).map(|j| j.target) else {
            return;
        };
        let opened = app.clone();
        let events = app.clone();
        serial::open_bootloader(
            port,
            target.baud(),
            Box::new(move |r| {
                with(&opened, |b, app| {
                    let Some(job) = b.flash.job.as_mut().filter(|j| j.id == id) else {
                        if let Ok(link) = r {
                            link.close();
                        }
                        return;
                    };
                    match r {
                        Err(e) => b.flash_failed(id, &e.0),
                        Ok(link) => {
                            job.link = Some(link);
                            if dtr_reset {
                                b.dtr(app, id, false);
                            } else {
                                b.talk(id);
                            }
                        }
                    }
                    b.settle(app);
                })
            }),
            Rc::new(move |ev| {
                events.flash_inbox.borrow_mut().push_back((id, ev));
                super::drain(&events);
            }),
        );
    }

    /// The DTR reset, as avrdude makes it: DTR off, [`DTR_OFF_MS`], DTR on (the board
    /// resets), [`AFTER_RESET_MS`], then the first sync.
    fn dtr(&mut self, app: &AppRef, id: u32, on: bool) {
        let Some(link) =
            self.flash.job.as_ref().filter(|j| j.id == id).and_then(|j| j.link.as_ref())
        else {
            return;
        };
        let a = app.clone();
        link.set_signals(
            on,
            on,
            Box::new(move |r| {
                if let Err(e) = r {
                    with(&a, |b, app| {
                        b.flash_failed(id, &e.0);
                        b.settle(app);
                    });
                    return;
                }
                let wait = if on { AFTER_RESET_MS } else { DTR_OFF_MS };
                after_ms(wait, move || {
                    with(&a, |b, app| {
                        if on {
                            b.talk(id);
                        } else {
                            b.dtr(app, id, true);
                        }
                        b.settle(app);
                    })
                });
            }),
        );
    }

    /// The board is in its bootloader: the first sync goes out.
    fn talk(&mut self, id: u32) {
        if let Some(job) = self.flash.job.as_mut().filter(|j| j.id == id) {
            job.step = Step::Talking;
        }
        self.flash_send();
    }

    /// Sends what the programmer has to send, and sets the answer's deadline.
    fn flash_send(&mut self) {
        let now = dom::now_ms();
        let Some(job) = self.flash.job.as_mut() else { return };
        let Some(p) = job.programmer.as_mut() else { return };
        let out = p.transmit();
        if !out.is_empty() {
            if let Some(link) = &job.link {
                link.write(&out);
            }
            job.deadline_ms = now + p.wait_ms();
        }
    }

    /// What the bootloader's port reported (queued by the port, handed over by `drain`).
    pub(super) fn flash_events(&mut self, app: &AppRef) -> bool {
        let events: Vec<(u32, LinkEvent)> = app.flash_inbox.borrow_mut().drain(..).collect();
        let mut any = false;
        for (id, ev) in events {
            let Some(job) = self.flash.job.as_mut().filter(|j| j.id == id) else { continue };
            any = true;
            match ev {
                LinkEvent::Bytes(bytes) => {
                    if let Some(p) = job.programmer.as_mut().filter(|_| job.step == Step::Talking) {
                        p.receive(&bytes);
                        job.deadline_ms = dom::now_ms() + p.wait_ms();
                    }
                    self.flash_send();
                }
                LinkEvent::Lost(why) => {
                    job.link = None;
                    if job.step != Step::Reconnecting {
                        self.flash_failed(
                            id,
                            &format!(
                                "the link to the board broke while installing ({why}): plug the \
                                 board in again and install again (its bootloader is untouched)"
                            ),
                        );
                    }
                }
                LinkEvent::Closed => job.link = None,
            }
        }
        if any {
            self.flash_check(app);
        }
        any
    }

    /// The pump clock: a late answer is the programmer's timeout.
    pub(super) fn flash_tick(&mut self, app: &AppRef) -> bool {
        let now = dom::now_ms();
        let Some(job) = self.flash.job.as_mut() else { return false };
        if job.step != Step::Talking || now < job.deadline_ms {
            return false;
        }
        if let Some(p) = job.programmer.as_mut() {
            p.timeout();
        }
        job.deadline_ms = f64::INFINITY;
        self.flash_send();
        self.flash_check(app);
        true
    }

    /// After any step: progress, and the end.
    fn flash_check(&mut self, app: &AppRef) {
        let Some(job) = self.flash.job.as_mut() else { return };
        let Some((status, unit)) = job.programmer.as_ref().map(|p| (p.status(), p.unit())) else {
            return;
        };
        if job.step != Step::Talking {
            return;
        }
        let (fraction, text) = flasher::progress(&status, unit);
        self.flash.ui.progress.set_value(fraction);
        let _ = self.flash.ui.progress.set_attribute("data-phase", &format!("{status:?}"));
        match status {
            Status::Working { .. } => self.flash_status(&text),
            Status::Failed(e) => {
                let id = job.id;
                self.flash_failed(id, &e.to_string());
            }
            Status::Done => {
                job.step = Step::Reconnecting;
                let id = job.id;
                let target = job.target;
                let link = job.link.take();
                self.flash.installed = self
                    .flash
                    .shipped
                    .as_ref()
                    .filter(|_| self.flash.ui.source.value() == "book")
                    .map(|s| s.version.clone());
                self.flash.outcome = Some("done");
                self.flash_status("Written and verified. Starting the new firmware…");
                self.say(
                    Level::Info,
                    &format!("The firmware is installed on the {}.", target.label()),
                );
                match link {
                    Some(l) => {
                        let a = app.clone();
                        l.close_then(Box::new(move || {
                            with(&a, |b, app| {
                                b.reconnect_after_flash(app, id, target);
                                b.settle(app);
                            })
                        }));
                    }
                    None => self.reconnect_after_flash(app, id, target),
                }
            }
        }
    }

    /// The port is closed after a good installation: open it for the bench again (an AVR
    /// board's port stays the same; the MKR Zero comes back as its sketch's port).
    fn reconnect_after_flash(&mut self, app: &AppRef, id: u32, target: Target) {
        if self.flash.job.as_ref().is_none_or(|j| j.id != id) {
            return;
        }
        self.flash.job = None;
        if target.touch_reset() {
            if let Some(held) = self.lock.take() {
                held.release();
            }
            self.flash_status(
                "Installed and verified. The MKR Zero restarts into the new firmware: connect the \
                 Arduino again.",
            );
            return;
        }
        let Some((port, usb)) = self.port.clone() else { return };
        self.link_id = self.link_id.wrapping_add(1);
        let link_id = self.link_id;
        self.connecting = true;
        let baud = self.bench_baud();
        self.flash_status("Installed and verified. Connecting to the new firmware…");
        // `open_port` reads the bench's state itself: it runs once this call has returned.
        let a = app.clone();
        let held = self.lock.take();
        after_ms(0, move || super::open_port(&a, link_id, port, baud, held, usb));
    }

    /// An installation that stopped: why, the port closed and the lock given back.
    fn flash_failed(&mut self, id: u32, why: &str) {
        let Some(job) = self.flash.job.take_if(|j| j.id == id) else { return };
        if let Some(link) = job.link {
            link.close();
        }
        if self.link.is_none()
            && let Some(held) = self.lock.take()
        {
            held.release();
        }
        self.flash.outcome = Some("failed");
        let _ = dom::set_hidden(&self.flash.ui.boot_port, true);
        let text = format!("Not installed: {why}.");
        self.flash_status(&text);
        self.say(Level::Error, &text);
    }

    fn flash_status(&self, text: &str) {
        self.flash.ui.status.set_text_content(Some(text));
    }

    /// Shows the part as things stand (called by `settle`).
    pub(super) fn show_firmware(&mut self, app: &AppRef) {
        let serial = self.port.is_some();
        let ui = &self.flash.ui;
        let _ = dom::set_hidden(&ui.root, !serial);
        if !serial {
            return;
        }
        self.ask_shipped(app);
        let ui = &self.flash.ui;
        let virtual_link = matches!(self.link, Some(Link::Virtual(_)));
        let (offer_key, line) = if virtual_link {
            ("none", String::new())
        } else if let Some(h) = self.session.hello() {
            match &self.flash.shipped {
                Some(s) => {
                    let o = flasher::offer(h, s);
                    let mut text = o.text();
                    if o == Offer::Current && self.flash.installed.as_deref() == Some(&s.version) {
                        text = format!("Firmware {} installed and running.", s.version);
                    }
                    (o.key(), text)
                }
                None => ("none", String::new()),
            }
        } else if matches!(
            self.session.state(),
            crate::bench::session::LinkState::Waiting { warned: true, .. }
        ) {
            (
                "silent",
                "The board says nothing: if it has no Loopbook firmware yet (a new board, or \
                 another sketch), install it from here."
                    .to_string(),
            )
        } else {
            ("none", String::new())
        };
        let _ = ui.root.set_attribute("data-offer", offer_key);
        ui.line.set_text_content(Some(&line));
        let label = match offer_key {
            "update" => "Update firmware…",
            "current" | "newer" => "Reinstall firmware…",
            _ => "Install firmware…",
        };
        ui.open.set_text_content(Some(label));
        let state = match (&self.flash.job, self.flash.outcome) {
            (Some(_), _) => "working",
            (None, Some(o)) => o,
            (None, None) => "idle",
        };
        let _ = ui.root.set_attribute("data-state", state);
        let busy = self.flash.job.is_some();
        let target = self.chosen_target();
        let own = ui.source.value() == "file" || target == Target::MkrZero;
        if target == Target::MkrZero {
            ui.source.set_value("file");
        }
        let _ = dom::set_hidden(
            &ui.file.parent_element().unwrap_or_else(|| ui.file.clone().into()),
            !own,
        );
        let version = self.flash.shipped.as_ref().map_or("", |s| s.version.as_str());
        ui.help.set_text_content(Some(&if target == Target::MkrZero {
            "The book cannot build the MKR Zero firmware. In the Arduino IDE install “Arduino SAMD \
             Boards”, open firmware/loopbook/loopbook.ino, choose the board “Arduino MKR ZERO”, \
             then Sketch → Export Compiled Binary, and choose the .bin it writes here. The board \
             restarts into its bootloader; the browser may then ask for its port."
                .to_string()
        } else if own {
            format!("Choose a {} file built for the {}.", target.file_kind(), target.label())
        } else {
            format!(
                "Writes firmware {version} and reads every page back. The board's bootloader \
                 stays, so a failed installation can simply be done again."
            )
        }));
        for e in [&ui.go, &ui.open] {
            let _ =
                if busy { e.set_attribute("disabled", "") } else { e.remove_attribute("disabled") };
        }
        for e in [ui.board.unchecked_ref::<Element>(), ui.source.unchecked_ref::<Element>()] {
            let _ =
                if busy { e.set_attribute("disabled", "") } else { e.remove_attribute("disabled") };
        }
    }
}
