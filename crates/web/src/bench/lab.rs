//! The bench on a lab page: the bar under the lab's title (connect the Arduino, at the baud
//! rate chosen, or the virtual bench; the device and its description, the link's state and
//! counters, armed or not, a Stop that stays on screen and answers Esc, Disarm, the messages)
//! and each `experiment` section brought to life (Run, progress, the recording drawn, the
//! measurements filled in; a free-form block's form read on Run). This module loads only when
//! the student connects (`main.js`), so a lab page carries none of it until then.
//!
//! A serial port is opened only while this tab holds the port's Web Lock (`lock`), so a second
//! tab is told that the bench is connected elsewhere instead of sharing the port; the lock goes
//! back when the port closes or is lost.
//!
//! Measurements are kept per lab in the browser (`store::save_measurements`) and become values
//! for the experiments after them: the dead zone found first is the step runs' feed-forward.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use loopbook_labs::ExperimentSpec;
use sim_core::expr::Env;
use web_sys::Element;

use super::experiment::Experiment;
use super::export::{About, bytes, recording};
use super::link::{Link, apply_events, describe, random_nonce, start_clocks};
use super::lock;
use super::procedure::{Measured, Outcome, Progress, Runner};
use super::recording::Recording as Samples;
use super::session::{Level, Notice, Session};
use crate::dom::{self, Fail, Res};
use crate::plot::Chart;
use crate::plot::format::num;
use crate::serial::{self, LinkEvent};
use crate::view::{ChartView, ViewRef};
use loopbook_recording::Format;

mod firmware;
mod recordings;
pub use recordings::{fragment, import, show};

struct ExpCtl {
    spec: ExperimentSpec,
    root: Element,
    run: Element,
    status: Element,
    chart: ViewRef,
    /// The export buttons (CSV, JSON, MAT), shown once there is a recording.
    exports: Element,
    /// The last recording and what its first run ran.
    last: Option<(Samples, Option<Experiment>)>,
    /// A constant signal's level, changeable while the run goes on.
    level: Option<web_sys::HtmlInputElement>,
    /// Kp and Ki of a `live-gains` velocity loop, changeable while the run goes on.
    gains: Option<(web_sys::HtmlInputElement, web_sys::HtmlInputElement)>,
    /// The last analysis (its marks are drawn; a sweep's rows are tabled and drawn on Bode axes).
    outcome: Option<Outcome>,
    /// A sweep's table and its two Bode charts, made at its first result.
    sweep: Option<(Element, [ViewRef; 2])>,
    /// A free-form block's form (`loopbook_labs::free_form`).
    form: Option<Element>,
    /// What the last run ran (a free-form block's form, read when Run was pressed).
    ran: Option<ExperimentSpec>,
}

/// A labelled range input with its value shown beside it, appended to `parent`.
fn slider(
    parent: &Element,
    class: &str,
    name: &str,
    unit: &str,
    (min, max, step): (f64, f64, f64),
    start: f64,
) -> Res<web_sys::HtmlInputElement> {
    let label = dom::el("label", class)?;
    label.append_child(dom::text_el("span", "", &format!("{name} ({unit})"))?.as_ref())?;
    let input = dom::input(&dom::el("input", &format!("{class}-input"))?)?;
    input.set_type("range");
    input.set_min(&format!("{min}"));
    input.set_max(&format!("{max}"));
    input.set_step(&format!("{step}"));
    input.set_value(&format!("{start}"));
    let shown = dom::text_el("output", &format!("{class}-value"), &format!("{start} {unit}"))?;
    label.append_child(&input)?;
    label.append_child(&shown)?;
    parent.append_child(&label)?;
    let i2 = input.clone();
    let unit = unit.to_string();
    dom::on(&input, "input", move |_| {
        shown.set_text_content(Some(&format!("{} {unit}", i2.value())));
    })?;
    Ok(input)
}

/// The browser's journal of recordings (`www/recordings.js`, IndexedDB): each batch of samples
/// is written as it arrives.
struct Journal {
    js: wasm_bindgen::JsValue,
    /// The recording being written, and how many of its samples are written.
    key: Option<String>,
    saved: usize,
    /// Failures reported by the browser (a full disk), shown at the next settle.
    errors: Rc<RefCell<Vec<String>>>,
}

impl Journal {
    /// Calls `name(args…)` of the journal module; a rejection lands in `errors`.
    fn call(&self, name: &str, args: &[wasm_bindgen::JsValue]) {
        use wasm_bindgen::JsCast;
        let f = js_sys::Reflect::get(&self.js, &name.into())
            .ok()
            .and_then(|f| f.dyn_into::<js_sys::Function>().ok());
        let Some(f) = f else {
            self.errors.borrow_mut().push(format!("the journal has no `{name}`"));
            return;
        };
        let list = js_sys::Array::new();
        for a in args {
            list.push(a);
        }
        match f.apply(&wasm_bindgen::JsValue::NULL, &list) {
            Ok(p) => {
                if let Ok(p) = p.dyn_into::<js_sys::Promise>() {
                    let errors = self.errors.clone();
                    let on_err =
                        wasm_bindgen::closure::Closure::once(move |e: wasm_bindgen::JsValue| {
                            let text = js_sys::Reflect::get(&e, &"message".into())
                                .ok()
                                .and_then(|m| m.as_string())
                                .unwrap_or_else(|| format!("{e:?}"));
                            errors.borrow_mut().push(text);
                        });
                    let _ = p.catch(&on_err);
                    on_err.forget();
                }
            }
            Err(e) => self.errors.borrow_mut().push(format!("{e:?}")),
        }
    }
}

struct LabBench {
    slug: String,
    journal: Option<Journal>,
    session: Session,
    link: Option<Link>,
    link_id: u32,
    connecting: bool,
    /// This tab's lock on the serial port it has open (`lock`).
    lock: Option<lock::Held>,
    bar: Bar,
    experiments: Vec<ExpCtl>,
    running: Option<(usize, Runner)>,
    /// The lab's parameters in use (the page's `data-values`).
    params: Env,
    /// Measurements made so far on this lab.
    measured: Env,
    /// When the running experiment's recording was last drawn, ms.
    drawn_ms: f64,
    /// The serial port of the last connection and its USB ids, kept for the firmware
    /// installer (and open again after it).
    port: Option<(serial::PortRequest, Option<(u16, u16)>)>,
    /// The firmware part of the bar and an installation under way.
    flash: firmware::Flash,
}

/// How often a running experiment's recording is redrawn, ms.
const LIVE_DRAW_MS: f64 = 250.0;
/// How much of a running experiment's recording is drawn: the last seconds, s.
const LIVE_WINDOW_S: f64 = 10.0;

struct Bar {
    state: Element,
    device: Element,
    armed: Element,
    arm: Element,
    stop: Element,
    disarm: Element,
    disconnect: Element,
    connect: Vec<Element>,
    /// The Arduino's baud rate (the page's `select[data-bench-baud]`).
    baud: Option<Element>,
    /// The link's counters: samples, bad frames, gaps, watchdog trips.
    counters: Element,
    /// Everything the device said about itself.
    about: Element,
    /// The latest messages, newest first.
    message: Element,
}

/// Messages kept in the bar.
const MESSAGES_MAX: u32 = 6;

struct App {
    bench: RefCell<LabBench>,
    inbox: RefCell<VecDeque<(u32, LinkEvent)>>,
    /// What the bootloader's port reported during an installation.
    flash_inbox: RefCell<VecDeque<(u32, LinkEvent)>>,
}

type AppRef = Rc<App>;

fn with(app: &AppRef, f: impl FnOnce(&mut LabBench, &AppRef)) {
    match app.bench.try_borrow_mut() {
        Ok(mut b) => f(&mut b, app),
        Err(_) => web_sys::console::warn_1(&"bench: state busy, event skipped".into()),
    }
}

thread_local! {
    static APP: RefCell<Option<AppRef>> = const { RefCell::new(None) };
}

/// Brings the lab page's bench to life and connects: `kind` is `virtual` or `serial` (then
/// `port` is the `requestPort()` promise that `main.js` made inside the click). A second call
/// (the other button, after a disconnect) connects again on the same state.
pub fn mount(
    kind: &str,
    port: Option<js_sys::Promise>,
    journal: Option<wasm_bindgen::JsValue>,
) -> Res<()> {
    let app = app(journal)?;
    match kind {
        "virtual" => with(&app, |b, app| {
            b.connect_virtual();
            b.settle(app);
        }),
        "serial" => connect_serial(&app, port),
        other => return Err(Fail(format!("unknown bench `{other}`"))),
    }
    Ok(())
}

/// The lab page's bench, brought to life on first use (a connect, the recordings library, a
/// recording file loaded, the report) without connecting.
fn app(journal: Option<wasm_bindgen::JsValue>) -> Res<AppRef> {
    if let Some(app) = APP.with(|a| a.borrow().clone()) {
        return Ok(app);
    }
    let app = build(journal)?;
    APP.with(|a| *a.borrow_mut() = Some(app.clone()));
    Ok(app)
}

fn build(journal: Option<wasm_bindgen::JsValue>) -> Res<AppRef> {
    let doc = dom::document()?;
    let article = doc.query_selector("article.lb-lab")?.ok_or("the page has no lab")?;
    let slug = article.get_attribute("data-lab").unwrap_or_default();
    let params: Env = article
        .get_attribute("data-values")
        .and_then(|j| serde_json::from_str(&j).ok())
        .unwrap_or_default();
    let bar_el = doc.query_selector(".lb-bench-bar")?.ok_or("the page has no bench bar")?;
    let bar = build_bar(&bar_el)?;
    let flash = firmware::build(&bar_el)?;
    let mut experiments = Vec::new();
    for el in dom::query_all(&article, "section.lb-experiment")? {
        let json = el.get_attribute("data-spec").unwrap_or_default();
        let spec: ExperimentSpec =
            serde_json::from_str(&json).map_err(|e| Fail(format!("experiment spec JSON: {e}")))?;
        let controls = dom::el("div", "lb-experiment-controls")?;
        let run = dom::button("Run", "lb-btn lb-experiment-run")?;
        run.set_attribute("disabled", "")?;
        let status =
            dom::text_el("p", "lb-experiment-status", "Connect a bench and arm it to run this.")?;
        status.set_attribute("role", "status")?;
        status.set_attribute("data-state", "idle")?;
        controls.append_child(&run)?;
        let form = el.query_selector("form.lb-experiment-form")?.filter(|_| spec.free_form);
        let level = if spec.signal == loopbook_labs::SignalShape::Constant && !spec.free_form {
            let unit = spec.loop_kind.unit();
            let bound = if unit == "V" { 12.0 } else { 40.0 };
            let start =
                spec.level.as_ref().and_then(loopbook_labs::Scalar::as_number).unwrap_or(0.0);
            let class = "lb-experiment-level";
            Some(slider(&controls, class, "level", unit, (-bound, bound, 0.1), start)?)
        } else {
            None
        };
        let gains = if spec.live_gains {
            let kp0 = f64::from(super::procedure::value(&spec.kp, "kp", &params).unwrap_or(0.0));
            let ki0 = f64::from(super::procedure::value(&spec.ki, "ki", &params).unwrap_or(0.0));
            let kp = slider(
                &controls,
                "lb-experiment-kp",
                "Kp",
                "V·s/rad",
                (0.0, (2.0 * kp0).max(3.0), 0.01),
                kp0,
            )?;
            let ki = slider(
                &controls,
                "lb-experiment-ki",
                "Ki",
                "V/rad",
                (0.0, (2.0 * ki0).max(60.0), 0.1),
                ki0,
            )?;
            Some((kp, ki))
        } else {
            None
        };
        controls.append_child(&status)?;
        let plan = match &form {
            Some(f) => Some(f.clone()),
            None => el.query_selector(".lb-experiment-plan")?,
        };
        match plan {
            Some(p) => p.after_with_node_1(&controls)?,
            None => el.append_child(&controls).map(|_| ())?,
        }
        let chart_box = dom::el("div", "lb-experiment-chart")?;
        controls.after_with_node_1(&chart_box)?;
        let chart = ChartView::new(&chart_box, &format!("exp-{}", spec.id), 0.4)?;
        chart.borrow().set_placeholder("The recording appears here after the run.");
        let exports = dom::el("div", "lb-experiment-exports")?;
        exports.append_child(dom::text_el("span", "", "Save the recording:")?.as_ref())?;
        for (format, label) in
            [(Format::Csv, "CSV"), (Format::Json, "JSON"), (Format::Mat, "MAT-file (ScopeData)")]
        {
            let b = dom::button(label, "lb-btn lb-experiment-export")?;
            b.set_attribute("data-format", format.extension())?;
            exports.append_child(&b)?;
        }
        dom::set_hidden(&exports, true)?;
        chart_box.after_with_node_1(&exports)?;
        if let Some(f) = &form {
            wire_form(f)?;
        }
        experiments.push(ExpCtl {
            spec,
            root: el,
            run,
            status,
            chart,
            exports,
            last: None,
            level,
            gains,
            outcome: None,
            sweep: None,
            form,
            ran: None,
        });
    }
    let measured = crate::store::load_measurements(&slug);
    let app: AppRef = Rc::new(App {
        bench: RefCell::new(LabBench {
            slug,
            journal: journal.filter(|j| !j.is_undefined() && !j.is_null()).map(|js| Journal {
                js,
                key: None,
                saved: 0,
                errors: Rc::new(RefCell::new(Vec::new())),
            }),
            session: Session::new(),
            link: None,
            link_id: 0,
            connecting: false,
            lock: None,
            bar,
            experiments,
            running: None,
            params,
            measured,
            drawn_ms: 0.0,
            port: None,
            flash,
        }),
        inbox: RefCell::new(VecDeque::new()),
        flash_inbox: RefCell::new(VecDeque::new()),
    });
    with(&app, |b, _| {
        for i in 0..b.experiments.len() {
            b.show_measured(i);
        }
    });
    wire(&app)?;
    firmware::wire(&app)?;
    let a = app.clone();
    let p = app.clone();
    start_clocks(
        move || with(&a, |b, app| b.tick(app)),
        move || {
            with(&p, |b, app| {
                let late = b.flash_tick(app);
                if b.pump() || late {
                    b.settle(app);
                }
            })
        },
    )?;
    Ok(app)
}

fn build_bar(bar: &Element) -> Res<Bar> {
    let connect = dom::query_all(bar, "[data-bench-connect]")?;
    let state = match bar.query_selector(".lb-bench-state")? {
        Some(s) => s,
        None => {
            let s = dom::el("span", "lb-bench-state")?;
            bar.append_child(&s)?;
            s
        }
    };
    let device = dom::el("span", "lb-bench-device")?;
    let armed = dom::text_el("span", "lb-bench-armed", "disarmed")?;
    armed.set_attribute("data-armed", "false")?;
    let arm = dom::button("Arm", "lb-btn lb-bench-arm")?;
    let stop = dom::button("Stop (Esc)", "lb-btn lb-bench-stop")?;
    stop.set_attribute("aria-keyshortcuts", "Escape")?;
    let disarm = dom::button("Disarm", "lb-btn lb-bench-disarm")?;
    let disconnect = dom::button("Disconnect", "lb-btn lb-bench-disconnect")?;
    let counters = dom::el("p", "lb-bench-counters")?;
    let details = dom::el("details", "lb-bench-about")?;
    details.append_child(dom::text_el("summary", "", "About the device")?.as_ref())?;
    let about = dom::el("dl", "lb-bench-about-list")?;
    details.append_child(&about)?;
    dom::set_hidden(&details, true)?;
    let message = dom::el("div", "lb-bench-message")?;
    message.set_attribute("role", "log")?;
    message.set_attribute("aria-live", "polite")?;
    for e in [&device, &armed, &arm, &stop, &disarm, &disconnect, &counters, &details, &message] {
        bar.append_child(e)?;
    }
    let baud = bar.query_selector("select[data-bench-baud]")?;
    bar.set_attribute("data-ready", "true")?;
    Ok(Bar {
        state,
        device,
        armed,
        arm,
        stop,
        disarm,
        disconnect,
        connect,
        baud,
        counters,
        about,
        message,
    })
}

fn on(app: &AppRef, el: &Element, f: fn(&mut LabBench, &AppRef)) -> Res<()> {
    let a = app.clone();
    dom::on(el, "click", move |_| {
        with(&a, |b, app| {
            f(b, app);
            b.settle(app);
        })
    })
}

fn wire(app: &AppRef) -> Res<()> {
    let (arm, stop, disconnect, runs) = {
        let b = app.bench.borrow();
        (
            b.bar.arm.clone(),
            b.bar.stop.clone(),
            b.bar.disconnect.clone(),
            b.experiments.iter().map(|e| e.run.clone()).collect::<Vec<_>>(),
        )
    };
    on(app, &arm, |b, _| {
        b.apply_rate();
        b.session.arm(random_nonce());
    })?;
    on(app, &stop, LabBench::stop)?;
    let disarm = app.bench.borrow().bar.disarm.clone();
    on(app, &disarm, |b, app| {
        b.stop(app);
        b.session.disarm();
    })?;
    // A free-form block's sample rate applies as soon as it is chosen, if the motor is
    // disarmed (else when it is next armed).
    let rates: Vec<Element> = {
        let b = app.bench.borrow();
        b.experiments
            .iter()
            .filter_map(|e| e.form.as_ref()?.query_selector("select[name=\"sample-rate\"]").ok()?)
            .collect()
    };
    for r in rates {
        let a = app.clone();
        dom::on(&r, "change", move |_| {
            with(&a, |b, app| {
                if b.session.ready() && !b.session.armed() {
                    b.apply_rate();
                }
                b.settle(app);
            })
        })?;
    }
    on(app, &disconnect, LabBench::disconnect)?;
    let exports: Vec<Vec<Element>> = {
        let b = app.bench.borrow();
        b.experiments
            .iter()
            .map(|e| dom::query_all(&e.exports, "[data-format]").unwrap_or_default())
            .collect()
    };
    for (i, buttons) in exports.into_iter().enumerate() {
        for button in buttons {
            let format = button.get_attribute("data-format").unwrap_or_default();
            let a = app.clone();
            dom::on(&button, "click", move |_| with(&a, |b, _| b.export(i, &format)))?;
        }
    }
    let levels: Vec<(usize, web_sys::HtmlInputElement)> = {
        let b = app.bench.borrow();
        b.experiments.iter().enumerate().filter_map(|(i, e)| Some((i, e.level.clone()?))).collect()
    };
    for (i, input) in levels {
        let a = app.clone();
        let inp = input.clone();
        dom::on(&input, "input", move |_| {
            let Ok(v) = inp.value().parse::<f32>() else { return };
            with(&a, |b, app| {
                b.set_level(i, v);
                b.settle(app);
            })
        })?;
    }
    let gains: Vec<(usize, [web_sys::HtmlInputElement; 2])> = {
        let b = app.bench.borrow();
        b.experiments
            .iter()
            .enumerate()
            .filter_map(|(i, e)| Some((i, e.gains.clone().map(|(p, q)| [p, q])?)))
            .collect()
    };
    for (i, inputs) in gains {
        for input in inputs {
            let a = app.clone();
            dom::on(&input, "input", move |_| {
                with(&a, |b, app| {
                    b.set_gains(i);
                    b.settle(app);
                })
            })?;
        }
    }
    for (i, run) in runs.iter().enumerate() {
        let a = app.clone();
        dom::on(run, "click", move |_| {
            with(&a, |b, app| {
                b.start(i);
                b.settle(app);
            })
        })?;
    }
    // Esc stops the motor from anywhere on the page.
    let a = app.clone();
    let window = dom::window()?;
    dom::on(&window, "keydown", move |e| {
        if let Some(k) = wasm_bindgen::JsCast::dyn_ref::<web_sys::KeyboardEvent>(&e)
            && k.key() == "Escape"
        {
            with(&a, |b, app| {
                b.stop(app);
                b.settle(app);
            });
        }
    })?;
    Ok(())
}

fn connect_serial(app: &AppRef, port: Option<js_sys::Promise>) {
    let Some(port) = port else {
        with(app, |b, _| {
            b.say(Level::Warn, "This browser has no Web Serial: use the virtual bench, or Chrome or Edge for the Arduino.")
        });
        return;
    };
    let request = serial::port_request(port);
    with(app, |b, app| {
        if b.link.is_some() || b.connecting {
            return;
        }
        let Some(baud) = serial::checked_baud(b.bench_baud()) else {
            b.say(
                Level::Warn,
                &format!("{} baud is not offered: choose another rate.", b.bench_baud()),
            );
            return;
        };
        b.link_id = b.link_id.wrapping_add(1);
        let id = b.link_id;
        b.connecting = true;
        b.say(Level::Info, &format!("Opening the board's port ({baud} baud)…"));
        let chosen = app.clone();
        serial::chosen_port(
            request,
            Box::new(move |result| {
                let granted = chosen.clone();
                match result {
                    Err(e) => with(&chosen, |b, app| b.not_connected(id, &e.0, app)),
                    Ok((request, usb)) => lock::acquire(
                        &lock::name(usb),
                        Box::new(move |g| match g {
                            lock::Granted::Taken => with(&granted, |b, app| {
                                b.not_connected(
                                    id,
                                    "the bench is connected in another tab; disconnect it there, \
                                     or close that tab, and connect here again",
                                    app,
                                )
                            }),
                            lock::Granted::Yes(held) => {
                                open_port(&granted, id, request, baud, Some(held), usb)
                            }
                        }),
                    ),
                }
            }),
        );
        b.settle(app);
    });
}

/// Opens the port once this tab holds its lock (`held`, or the one it holds already).
fn open_port(
    app: &AppRef,
    id: u32,
    request: serial::PortRequest,
    baud: u32,
    held: Option<lock::Held>,
    usb: Option<(u16, u16)>,
) {
    let stale = app.bench.try_borrow().map(|b| b.link_id != id).unwrap_or(true);
    if stale {
        if let Some(held) = held {
            held.release();
        }
        return;
    }
    with(app, |b, _| {
        if let Some(held) = held {
            b.lock = Some(held);
        }
    });
    let opened = app.clone();
    let events = app.clone();
    let known = request.clone();
    serial::open(
        request,
        baud,
        Box::new(move |result| {
            with(&opened, |b, app| {
                if b.link_id != id {
                    if let Ok(link) = result {
                        link.close();
                    }
                    return;
                }
                match result {
                    Ok(link) => {
                        b.connecting = false;
                        b.link = Some(Link::Serial(link));
                        b.port = Some((known, usb));
                        b.session.link_opened(dom::now_ms());
                    }
                    Err(e) => b.not_connected(id, &e.0, app),
                }
                b.settle(app);
            })
        }),
        Rc::new(move |ev| {
            events.inbox.borrow_mut().push_back((id, ev));
            drain(&events);
        }),
    );
}

fn drain(app: &AppRef) {
    let Ok(mut b) = app.bench.try_borrow_mut() else { return };
    let b = &mut *b;
    let flashed = b.flash_events(app);
    let changed = apply_events(&app.inbox, b.link_id, &mut b.session, &mut b.link);
    if flashed && !changed {
        b.settle(app);
    }
    if changed {
        if b.link.is_none()
            && !b.connecting
            && let Some(held) = b.lock.take()
        {
            held.release();
        }
        b.poll();
        b.settle(app);
    }
}

/// Shows the fields of the chosen signal and loop of a free-form block's form, in its unit.
fn show_form_fields(form: &Element) -> Res<()> {
    let value = |name: &str| -> String {
        form.query_selector(&format!("select[name=\"{name}\"]"))
            .ok()
            .flatten()
            .and_then(|e| wasm_bindgen::JsCast::dyn_into::<web_sys::HtmlSelectElement>(e).ok())
            .map(|s| s.value())
            .unwrap_or_default()
    };
    let signal = value("signal");
    let lp = value("loop");
    let kind = match lp.as_str() {
        "velocity" => loopbook_labs::LoopKind::Velocity,
        "position" => loopbook_labs::LoopKind::Position,
        _ => loopbook_labs::LoopKind::Open,
    };
    for fs in dom::query_all(form, "fieldset[data-signal]")? {
        let mine = fs.get_attribute("data-signal").is_some_and(|s| s == signal);
        dom::set_hidden(&fs, !mine)?;
    }
    for fs in dom::query_all(form, "fieldset[data-loops]")? {
        let mine = fs.get_attribute("data-loops").is_some_and(|l| l.split(' ').any(|x| x == lp));
        dom::set_hidden(&fs, !mine)?;
    }
    for u in dom::query_all(form, "[data-unit=\"signal\"]")? {
        u.set_text_content(Some(kind.unit()));
    }
    for u in dom::query_all(form, "[data-gain]")? {
        let gain = u.get_attribute("data-gain").unwrap_or_default();
        u.set_text_content(Some(loopbook_labs::free_form::gain_unit(&gain, kind)));
    }
    Ok(())
}

fn wire_form(form: &Element) -> Res<()> {
    for select in dom::query_all(form, "select[name=\"signal\"], select[name=\"loop\"]")? {
        let f = form.clone();
        dom::on(&select, "change", move |_| {
            let _ = show_form_fields(&f);
        })?;
    }
    // Enter in a field does not submit the form (the page has nowhere to submit to).
    dom::on(form, "submit", |e| e.prevent_default())?;
    show_form_fields(form)
}

/// The values of a free-form block's form that its chosen signal and loop use, by field name.
fn read_form(form: &Element) -> Res<std::collections::BTreeMap<String, String>> {
    let mut fields = std::collections::BTreeMap::new();
    for select in dom::query_all(form, "select[name]")? {
        if let Ok(s) = wasm_bindgen::JsCast::dyn_into::<web_sys::HtmlSelectElement>(select) {
            fields.insert(s.name(), s.value());
        }
    }
    let signal = fields.get("signal").cloned().unwrap_or_default();
    let groups = [
        format!("fieldset[data-signal=\"{signal}\"] input"),
        "fieldset[data-common] input".to_string(),
    ];
    let lp = fields.get("loop").cloned().unwrap_or_default();
    for fs in dom::query_all(form, "fieldset[data-loops]")? {
        if fs.get_attribute("data-loops").is_some_and(|l| l.split(' ').any(|x| x == lp)) {
            for i in dom::query_all(&fs, "input")? {
                let input = dom::input(&i)?;
                fields.insert(input.name(), input.value());
            }
        }
    }
    for g in groups {
        for i in dom::query_all(form, &g)? {
            let input = dom::input(&i)?;
            fields.insert(input.name(), input.value());
        }
    }
    Ok(fields)
}

impl LabBench {
    fn say(&self, level: Level, text: &str) {
        let level = match level {
            Level::Info => "info",
            Level::Warn => "warn",
            Level::Error => "error",
        };
        let log = &self.bar.message;
        let _ = log.set_attribute("data-level", level);
        if let Ok(p) = dom::text_el("p", "lb-bench-note", text) {
            let _ = p.set_attribute("data-level", level);
            let _ = log.prepend_with_node_1(&p);
        }
        while log.child_element_count() > MESSAGES_MAX {
            match log.last_element_child() {
                Some(last) => last.remove(),
                None => break,
            }
        }
    }

    /// A serial connection that did not come about: why, and the lock given back.
    fn not_connected(&mut self, id: u32, why: &str, app: &AppRef) {
        if self.link_id != id {
            return;
        }
        self.connecting = false;
        if let Some(held) = self.lock.take() {
            held.release();
        }
        self.say(Level::Warn, &format!("Not connected: {why}."));
        self.settle(app);
    }

    /// The baud rate chosen in the bar (the page's `select[data-bench-baud]`), or the first
    /// offered.
    fn bench_baud(&self) -> u32 {
        self.bar
            .baud
            .as_ref()
            .and_then(|s| wasm_bindgen::JsCast::dyn_ref::<web_sys::HtmlSelectElement>(s))
            .and_then(|s| s.value().parse::<u32>().ok())
            .unwrap_or(serial::BAUD_RATES[0])
    }

    /// Asks the device for the sample rate a free-form block chose (the first that chose
    /// one), while the motor is disarmed.
    fn apply_rate(&mut self) {
        let chosen = self.experiments.iter().find_map(|e| {
            let form = e.form.as_ref()?;
            let select = form.query_selector("select[name=\"sample-rate\"]").ok()??;
            let select =
                wasm_bindgen::JsCast::dyn_into::<web_sys::HtmlSelectElement>(select).ok()?;
            select.value().parse::<u16>().ok()
        });
        if let Some(rate) = chosen
            && rate != self.session.rate_hz()
            && self.session.ready()
            && let Err(e) = self.session.set_rate(rate)
        {
            self.say(Level::Warn, &format!("The sample rate stays: {e}."));
        }
    }

    fn connect_virtual(&mut self) {
        if self.link.is_some() || self.connecting {
            return;
        }
        self.link_id = self.link_id.wrapping_add(1);
        self.link = Some(Link::new_virtual());
        self.session.link_opened(dom::now_ms());
    }

    fn disconnect(&mut self, _app: &AppRef) {
        self.abandon("the bench was disconnected");
        if self.session.connected() {
            self.session.disarm();
            self.flush();
        }
        if let Some(link) = self.link.take() {
            link.close();
        }
        self.link_id = self.link_id.wrapping_add(1);
        self.connecting = false;
        if let Some(held) = self.lock.take() {
            held.release();
        }
        self.session.link_closed();
        self.say(Level::Info, "Disconnected.");
    }

    fn stop(&mut self, _app: &AppRef) {
        self.abandon("stopped");
        self.session.stop();
    }

    /// Ends a run early: its samples stay in the recording, nothing is measured.
    fn abandon(&mut self, why: &str) {
        if let Some((i, runner)) = self.running.take() {
            self.session.stop_recording();
            self.journal_end("stopped", runner.starts_s());
            self.keep(i, runner.first(), runner.starts_s());
            self.set_status(i, "stopped", &format!("Not finished ({why}): nothing was measured."));
        }
    }

    fn pump(&mut self) -> bool {
        let LabBench { link, session, .. } = self;
        let arrived = link.as_mut().is_some_and(|l| l.pump(session));
        if arrived {
            self.poll();
        }
        arrived
    }

    fn tick(&mut self, app: &AppRef) {
        self.pump();
        self.session.tick(dom::now_ms());
        self.poll();
        self.settle(app);
    }

    fn flush(&mut self) {
        let bytes = self.session.take_outbox();
        if !bytes.is_empty()
            && let Some(link) = &mut self.link
        {
            link.write(&bytes);
        }
    }

    /// The values an experiment's expressions see: the lab's parameters and every
    /// measurement so far.
    fn values(&self) -> Env {
        let mut v = self.params.clone();
        v.extend(self.measured.iter().map(|(k, x)| (k.clone(), *x)));
        v
    }

    /// Moves experiment `i`'s level while it runs (the slider before a run sets where it starts).
    fn set_level(&mut self, i: usize, level: f32) {
        if let Some((j, runner)) = self.running.as_mut()
            && *j == i
        {
            runner.set_level(level, &mut self.session);
        }
    }

    /// Kp and Ki of experiment `i` from its sliders, when it has them and they read.
    fn gains(&self, i: usize) -> Option<(f32, f32)> {
        let (kp, ki) = self.experiments.get(i)?.gains.as_ref()?;
        Some((kp.value().parse().ok()?, ki.value().parse().ok()?))
    }

    /// Retunes experiment `i`'s loop while it runs (before a run the sliders set where it starts).
    fn set_gains(&mut self, i: usize) {
        let Some((kp, ki)) = self.gains(i) else { return };
        if let Some((j, runner)) = self.running.as_mut()
            && *j == i
            && runner.set_gains(kp, ki, &mut self.session)
        {
            self.poll();
        }
    }

    fn start(&mut self, i: usize) {
        if self.running.is_some() {
            self.say(Level::Warn, "Another experiment is running: stop it first.");
            return;
        }
        let Some(mut spec) = self.experiments.get(i).map(|e| e.spec.clone()) else { return };
        if let Some(form) = self.experiments.get(i).and_then(|e| e.form.as_ref()) {
            let read = read_form(form).map_err(|e| e.0);
            match read.and_then(|f| loopbook_labs::free_form::apply(&spec, &f)) {
                Ok(s) => spec = s,
                Err(e) => {
                    self.set_status(i, "refused", &format!("Not started: {e}."));
                    return;
                }
            }
        }
        if let Some(rate) = spec.sample_rate
            && rate != self.session.rate_hz()
        {
            let text = match self.session.set_rate(rate) {
                Ok(()) => {
                    format!("the bench is changing to {rate} Hz: press Run again in a moment")
                }
                Err(e) => e,
            };
            self.set_status(i, "refused", &format!("Not started: {text}."));
            return;
        }
        // A constant signal starts where its slider is.
        if let Some(v) = self
            .experiments
            .get(i)
            .and_then(|e| e.level.as_ref())
            .and_then(|l| l.value().parse::<f64>().ok())
        {
            spec.level = Some(loopbook_labs::Scalar::Number(v));
        }
        // A live-tuned loop starts with its sliders' gains.
        if let Some((kp, ki)) = self.gains(i) {
            spec.kp = Some(loopbook_labs::Scalar::Number(f64::from(kp)));
            spec.ki = Some(loopbook_labs::Scalar::Number(f64::from(ki)));
        }
        let values = self.values();
        match Runner::start(&spec, &values, &mut self.session) {
            Ok(r) => {
                if let Some(e) = self.experiments.get_mut(i) {
                    e.ran = Some(spec.clone());
                }
                let total = r.total_s();
                self.journal_begin(i, r.first());
                self.running = Some((i, r));
                self.set_status(i, "running", &format!("Running… 0 of {} s.", num(total, 3)));
            }
            Err(e) => self.set_status(i, "refused", &format!("Not started: {e}.")),
        }
    }

    /// Moves the running experiment on; at its end, analyses and shows the results.
    fn poll(&mut self) {
        self.journal_write();
        let interrupted = self.session.recording().and_then(|r| match &r.state {
            super::recording::RecState::Interrupted(why) => Some((why.clone(), r.points.len())),
            _ => None,
        });
        if let (Some((why, n)), Some(_)) = (interrupted, self.running.as_ref()) {
            let Some((i, runner)) = self.running.take() else { return };
            self.journal_end("interrupted", runner.starts_s());
            self.keep(i, runner.first(), runner.starts_s());
            self.set_status(
                i,
                "interrupted",
                &format!(
                    "Interrupted ({why}): the {n} samples received are kept and can be saved."
                ),
            );
            self.draw(i);
            return;
        }
        let Some((i, runner)) = self.running.as_mut() else { return };
        let i = *i;
        match runner.poll(&mut self.session) {
            Progress::Running(f) => {
                let total = runner.total_s();
                let mut text = format!("Running… {} of {} s.", num(f * total, 2), num(total, 3));
                if let Some((t, kp, ki)) = runner.retunes().last() {
                    text.push_str(&format!(
                        " Kp = {} V·s/rad, Ki = {} V/rad since t = {} s.",
                        num(f64::from(*kp), 3),
                        num(f64::from(*ki), 3),
                        num(*t, 2)
                    ));
                }
                self.set_status(i, "running", &text);
                // The recording so far, as on a scope.
                let now = dom::now_ms();
                if now - self.drawn_ms >= LIVE_DRAW_MS {
                    self.drawn_ms = now;
                    self.draw_recording(i, false);
                }
            }
            Progress::Done => {
                let Some((_, runner)) = self.running.take() else { return };
                let first = runner.first();
                let starts = runner.starts_s().to_vec();
                let result = runner.finish(&mut self.session);
                self.journal_end("complete", &starts);
                self.flush();
                self.keep(i, first, &starts);
                match &result {
                    Ok(out) => self.record(i, out),
                    Err(e) => self.set_status(i, "failed", &format!("Recorded, but: {e}.")),
                }
                // After the measurements: an overlay may use what this run measured.
                self.draw(i);
                self.report_live(i, result.as_ref().ok());
            }
        }
    }

    /// Opens the journal's entry for experiment `i`'s recording.
    fn journal_begin(&mut self, i: usize, first: Option<Experiment>) {
        let Some(e) = self.experiments.get(i) else { return };
        let date = String::from(js_sys::Date::new_0().to_iso_string());
        let about = About {
            label: e.spec.title.clone(),
            lab: self.slug.clone(),
            experiment: e.spec.id.clone(),
            date: date.clone(),
            virtual_bench: matches!(self.link, Some(Link::Virtual(_))),
            vel_filter_s: 0.05,
            notes: String::new(),
        };
        let meta = super::export::JournalMeta {
            about,
            device: self.session.hello().map(super::export::Device::from),
            experiment: first.as_ref().map(super::export::encode_experiment),
            run_starts_s: Vec::new(),
        };
        let key = format!("{}/{}/{date}", self.slug, e.spec.id);
        let (Some(j), Ok(meta)) = (self.journal.as_mut(), serde_json::to_string(&meta)) else {
            return;
        };
        let run = js_sys::Object::new();
        for (k, v) in [
            ("key", key.as_str()),
            ("lab", self.slug.as_str()),
            ("exp", e.spec.id.as_str()),
            ("title", e.spec.title.as_str()),
            ("date", date.as_str()),
            ("meta", meta.as_str()),
        ] {
            let _ = js_sys::Reflect::set(&run, &k.into(), &v.into());
        }
        j.call("begin", &[run.into()]);
        j.key = Some(key);
        j.saved = 0;
    }

    /// Writes the samples that arrived since the last write, as one batch.
    fn journal_write(&mut self) {
        let (Some(j), Some(rec)) = (self.journal.as_mut(), self.session.recording()) else {
            return;
        };
        let Some(key) = j.key.clone() else { return };
        let new = rec.points.get(j.saved..).unwrap_or_default();
        if new.is_empty() {
            return;
        }
        let data = js_sys::Float64Array::from(super::export::encode_points(new).as_slice());
        j.saved = rec.points.len();
        j.call("append", &[key.into(), data.into()]);
    }

    /// Writes the last samples and closes the entry as `state`, with when each run began.
    fn journal_end(&mut self, state: &str, starts: &[f64]) {
        self.journal_write();
        if let Some(j) = self.journal.as_mut()
            && let Some(key) = j.key.take()
        {
            let starts = js_sys::Float64Array::from(starts);
            j.call("end", &[key.into(), state.into(), starts.into()]);
        }
    }

    /// Keeps the session's recording with experiment `i` (its runs begun at `starts`), for
    /// export.
    fn keep(&mut self, i: usize, first: Option<Experiment>, starts: &[f64]) {
        let rec = self.session.recording().cloned().map(|mut r| {
            r.run_starts_s = starts.to_vec();
            r
        });
        if let (Some(e), Some(rec)) = (self.experiments.get_mut(i), rec) {
            let _ = e.status.set_attribute("data-samples", &rec.points.len().to_string());
            e.last = Some((rec, first));
            let _ = dom::set_hidden(&e.exports, false);
        }
    }

    /// Downloads experiment `i`'s last recording as `format` (`csv`, `json`, `mat`).
    fn export(&self, i: usize, format: &str) {
        let Some(e) = self.experiments.get(i) else { return };
        let Some((samples, first)) = &e.last else { return };
        let Ok(fmt) = Format::from_name(&format!("x.{format}")) else { return };
        let ran = e.ran.as_ref().unwrap_or(&e.spec);
        let mut notes = if ran.frequencies.is_empty() {
            String::new()
        } else {
            let ws: Vec<String> = ran.frequencies.iter().map(|w| format!("{w}")).collect();
            format!("sine sweep at {} rad/s; the signal above is the first", ws.join(", "))
        };
        if let super::recording::RecState::Interrupted(why) = &samples.state {
            if !notes.is_empty() {
                notes.push_str("; ");
            }
            notes.push_str(&format!("interrupted ({why}): every sample received is kept"));
        }
        let about = About {
            label: e.spec.title.clone(),
            lab: self.slug.clone(),
            experiment: e.spec.id.clone(),
            date: String::from(js_sys::Date::new_0().to_iso_string()),
            virtual_bench: matches!(self.link, Some(Link::Virtual(_))),
            vel_filter_s: 0.05,
            notes,
        };
        let file = format!("{}-{}.{}", self.slug, e.spec.id, fmt.extension());
        let mime = match fmt {
            Format::Csv => "text/csv",
            Format::Json => "application/json",
            Format::Mat => "application/octet-stream",
        };
        let device = self.session.hello().map(super::export::Device::from);
        match recording(samples, first.as_ref(), device.as_ref(), &about)
            .and_then(|r| bytes(&r, fmt))
        {
            Ok(b) => {
                if let Err(err) = dom::download_bytes(&file, mime, &b) {
                    self.say(Level::Error, &format!("The download did not start: {}.", err.0));
                }
            }
            Err(err) => self.say(Level::Warn, &format!("Not saved: {err}.")),
        }
    }

    fn record(&mut self, i: usize, out: &Outcome) {
        // What the block names is kept for the lab; a free-form run's other outputs are shown.
        let named: Vec<String> = self
            .experiments
            .get(i)
            .map(|e| e.spec.measurements.iter().map(|m| m.name.clone()).collect())
            .unwrap_or_default();
        for Measured { name, value, .. } in &out.measured {
            if named.contains(name) {
                self.measured.insert(name.clone(), *value);
            }
        }
        match crate::store::save_measurements(&self.slug, &self.measured) {
            Ok(()) => {
                // The lab module checks answers against them.
                if let Ok(Some(article)) =
                    dom::document().map(|d| d.query_selector("article.lb-lab").ok().flatten())
                {
                    let _ = dom::emit(&article, "lb-measured", &[]);
                }
            }
            Err(e) => self.say(Level::Error, &format!("The measurements could not be saved: {e}.")),
        }
        self.show_measured(i);
        if let Some(e) = self.experiments.get_mut(i) {
            e.outcome = Some(out.clone());
        }
        if let Err(e) = self.show_sweep(i) {
            self.say(Level::Warn, &format!("The sweep's table could not be shown: {e:?}."));
        }
        let text = if out.measured.is_empty() {
            "Done: the recording is drawn below.".to_string()
        } else {
            let parts: Vec<String> =
                out.measured.iter().map(|m| format!("{} = {}", m.name, num(m.value, 4))).collect();
            format!("Done: {}.", parts.join(", "))
        };
        self.set_status(i, "done", &text);
    }

    /// A sweep's rows as the handout tables them (frequency, input amplitude, largest speed,
    /// delay, gain, gain in dB, phase), or a chirp's estimated points, drawn on Bode axes over
    /// the fitted model.
    fn show_sweep(&mut self, i: usize) -> Res<()> {
        let Some(e) = self.experiments.get_mut(i) else { return Ok(()) };
        let Some(out) = e.outcome.as_ref() else { return Ok(()) };
        let points = out.bode_rows();
        // A free-form block's earlier sweep or chirp is hidden when this run has neither.
        let wrap = e.sweep.as_ref().and_then(|(table, _)| table.parent_element());
        if let Some(w) = &wrap {
            dom::set_hidden(w, points.is_empty())?;
        }
        if points.is_empty() {
            return Ok(());
        }
        if e.sweep.is_none() {
            let wrap = dom::el("div", "lb-experiment-sweep")?;
            let table = dom::el("div", "lb-freq-table")?;
            wrap.append_child(&table)?;
            let charts = dom::el("div", "lb-experiment-bode")?;
            wrap.append_child(&charts)?;
            e.chart.borrow().root.after_with_node_1(&wrap)?;
            let id = format!("exp-{}", e.spec.id);
            let mag = ChartView::new(&charts, &format!("{id}-gain"), 0.45)?;
            let phase = ChartView::new(&charts, &format!("{id}-phase"), 0.45)?;
            e.sweep = Some((table, [mag, phase]));
        }
        let Some((table, [mag, phase])) = e.sweep.as_ref() else { return Ok(()) };
        let (head, rows) = out.freq_table();
        let caption = if out.rows.is_empty() {
            "The chirp's frequency response, estimated at these frequencies"
        } else {
            "The sweep, one row per frequency"
        };
        let mut html = format!(
            "<table class=\"lb-table lb-sweep-rows\"><caption>{caption}</caption><thead><tr>"
        );
        for h in head {
            html.push_str(&format!("<th scope=\"col\">{h}</th>"));
        }
        html.push_str("</tr></thead><tbody>");
        for (p, cells) in points.iter().zip(&rows) {
            html.push_str(&format!(
                "<tr data-w=\"{}\" data-gain-db=\"{}\" data-phase-deg=\"{}\">",
                p.w_rad_s,
                p.gain_db,
                // The unwrapped phase: the last column of a sweep's row, the fourth of a chirp's.
                cells.get(if out.rows.is_empty() { 3 } else { 6 }).copied().unwrap_or(p.phase_deg),
            ));
            for c in cells {
                html.push_str(&format!("<td>{}</td>", num(*c, 3)));
            }
            html.push_str("</tr>");
        }
        html.push_str("</tbody></table>");
        table.set_inner_html(&html);
        match loopbook_figures::recording::sweep_charts(&points, out.sweep_fit) {
            Ok([m, p]) => {
                ChartView::set_chart(mag, m);
                ChartView::set_chart(phase, p);
            }
            Err(why) => mag.borrow().set_placeholder(&why),
        }
        Ok(())
    }

    fn show_measured(&self, i: usize) {
        let Some(e) = self.experiments.get(i) else { return };
        for m in &e.spec.measurements {
            let Some(v) = self.measured.get(&m.name) else { continue };
            let Ok(rows) = dom::query_all(&e.root, &format!("tr[data-measurement=\"{}\"]", m.name))
            else {
                continue;
            };
            for row in rows {
                let _ = row.set_attribute("data-value", &format!("{v}"));
                if let Ok(Some(cell)) = row.query_selector(".lb-measured") {
                    cell.set_text_content(Some(&num(*v, 4)));
                }
            }
        }
    }

    fn set_status(&self, i: usize, state: &str, text: &str) {
        if let Some(e) = self.experiments.get(i) {
            e.status.set_text_content(Some(text));
            let _ = e.status.set_attribute("data-state", state);
            let _ = e.root.set_attribute("data-state", state);
        }
    }

    /// The recording of experiment `i`: the speed and the reference over time, with the
    /// block's model overlays and the analysis's marks.
    fn draw(&self, i: usize) {
        self.draw_recording(i, true);
    }

    /// Draws experiment `i`'s recording: whole, with overlays and marks, when `full` (at the
    /// end of a run); the last [`LIVE_WINDOW_S`] alone while it runs.
    fn draw_recording(&self, i: usize, full: bool) {
        if let Some(c) = self.session.recording().and_then(|rec| self.chart(i, rec, full)) {
            self.draw_chart(i, c);
        }
    }

    fn draw_chart(&self, i: usize, c: Chart) {
        if let Some(e) = self.experiments.get(i) {
            ChartView::set_chart(&e.chart, c);
        }
    }

    /// The chart of recording `rec` in experiment `i` (see [`LabBench::draw_recording`]).
    fn chart(&self, i: usize, rec: &Samples, full: bool) -> Option<Chart> {
        let e = self.experiments.get(i)?;
        let ran = e.ran.as_ref().unwrap_or(&e.spec);
        let t0 = rec.points.first().map_or(0.0, |p| p.t_s);
        // While running, the last [`LIVE_WINDOW_S`] only, so a long run at 1 kHz stays cheap.
        let from = if full {
            0
        } else {
            let t_end = rec.points.last().map_or(0.0, |p| p.t_s);
            rec.points.partition_point(|p| p.t_s < t_end - LIVE_WINDOW_S)
        };
        let shown = rec.points.get(from..).unwrap_or_default();
        let angle = ran.loop_kind == loopbook_labs::LoopKind::Position;
        let per_count = rec
            .device
            .map_or(0.0, |h| std::f64::consts::TAU / f64::from(h.counts_per_rev.max(1.0)));
        let c0 = rec.points.first().map_or(0, |p| p.count);
        let w: Vec<(f64, f64)> = shown
            .iter()
            .map(|p| {
                let y = if angle {
                    f64::from(p.count.wrapping_sub(c0)) * per_count
                } else {
                    f64::from(p.device_velocity_rad_s)
                };
                (p.t_s - t0, y)
            })
            .collect();
        let r: Vec<(f64, f64)> =
            shown.iter().map(|p| (p.t_s - t0, f64::from(p.setpoint))).collect();
        let mut overlays = Vec::new();
        if full {
            for (src, pts) in super::procedure::overlays(ran, &self.values(), rec) {
                match pts {
                    Ok(p) => overlays.push((src, p)),
                    Err(why) => {
                        self.say(Level::Warn, &format!("The overlay {src} is not drawn: {why}."))
                    }
                }
            }
        }
        let marks = match (&e.outcome, full) {
            (Some(o), true) => &o.marks[..],
            _ => &[][..],
        };
        // A closed loop's applied voltage (in open loop it is the signal).
        let voltage = (ran.loop_kind != loopbook_labs::LoopKind::Open)
            .then(|| shown.iter().map(|p| (p.t_s - t0, f64::from(p.u_v))).collect());
        let traces = loopbook_figures::recording::RunTraces { speed: w, signal: r, voltage, angle };
        Some(loopbook_figures::recording::run_chart(
            &e.spec.title,
            ran.loop_kind.unit(),
            traces,
            overlays,
            marks,
        ))
    }

    /// After anything happened: send, show the messages and the controls.
    fn settle(&mut self, app: &AppRef) {
        self.flush();
        let failed: Vec<String> = self
            .journal
            .as_ref()
            .map(|j| j.errors.borrow_mut().drain(..).collect())
            .unwrap_or_default();
        if let Some(e) = failed.last() {
            self.say(
                Level::Error,
                &format!("The recording is not being kept in the browser ({e}): save it as a file when the run ends."),
            );
        }
        for Notice { level, text } in self.session.take_notices() {
            self.say(level, &text);
        }
        let s = &self.session;
        let linked = self.link.is_some() || self.connecting || self.flashing();
        let (state, text) = describe(s, self.connecting);
        let b = &self.bar;
        let _ = b.state.set_attribute("data-state", state);
        b.state.set_text_content(Some(&text));
        if let Some(h) = s.hello() {
            b.device.set_text_content(Some(&format!(
                "firmware {}.{}.{}, protocol {}, {} Hz",
                h.firmware.major, h.firmware.minor, h.firmware.patch, h.protocol, h.rate_hz
            )));
            let _ = b.device.set_attribute("data-rate", &h.rate_hz.to_string());
            let _ = super::bar::show_device(&b.about, h);
        }
        super::bar::show_counters(&b.counters, s);
        let _ = b.armed.set_attribute("data-armed", if s.armed() { "true" } else { "false" });
        b.armed.set_text_content(Some(if s.armed() { "ARMED" } else { "disarmed" }));
        let disable = |e: &Element, off: bool| {
            let _ =
                if off { e.set_attribute("disabled", "") } else { e.remove_attribute("disabled") };
        };
        for c in &b.connect {
            disable(c, linked || c.has_attribute("data-unavailable"));
        }
        disable(&b.arm, !s.ready() || s.armed());
        disable(&b.stop, !s.connected());
        disable(&b.disarm, !s.connected());
        if let Some(baud) = &b.baud {
            disable(baud, linked || baud.has_attribute("data-unavailable"));
        }
        disable(&b.disconnect, self.link.is_none());
        let busy = self.running.is_some();
        for e in &self.experiments {
            disable(&e.run, !s.armed() || busy);
        }
        self.show_firmware(app);
    }
}
