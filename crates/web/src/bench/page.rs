//! The bench page's DOM, links and timers (the pure logic is in `session`, `experiment` and
//! `recording`).
//!
//! Every callback (a click, a worker tick, bytes from a link) takes the page state with
//! `try_borrow_mut` and never holds it across an `await`, so no event can find it borrowed;
//! link events are queued first and drained, so even then none is lost.

use std::cell::RefCell;
use std::collections::{BTreeMap, VecDeque};
use std::rc::Rc;

use loopbook_protocol::LoopKind;
use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlSelectElement};

use super::experiment;
use super::link::{Link, apply_events, describe, random_nonce, start_clocks as start_link_clocks};
use super::recording::{RecState, StepFit};
use super::session::{Level, Notice, Session, board_name};
use crate::dom::{self, Fail, Res};
use crate::plot::format::num;
use crate::plot::{Annotation, Axis, Chart, Colour, Series, Shape, Style};
use crate::serial::{self, LinkEvent};
use crate::view::{ChartView, ViewRef};

/// Messages kept in the list.
const MESSAGES_MAX: u32 = 30;

struct Charts {
    velocity: ViewRef,
    voltage: ViewRef,
    fit: ViewRef,
}

struct Bench {
    session: Session,
    link: Option<Link>,
    /// Identifies the current link; events of an earlier one are ignored.
    link_id: u32,
    /// A port is being chosen or opened.
    connecting: bool,
    charts: Charts,
    charts_pending: bool,
    fit: Option<StepFit>,
    shown_hello: bool,
}

struct App {
    bench: RefCell<Bench>,
    inbox: RefCell<VecDeque<(u32, LinkEvent)>>,
}

type AppRef = Rc<App>;

fn by_id(id: &str) -> Res<Element> {
    dom::document()?.get_element_by_id(id).ok_or_else(|| Fail(format!("the page has no #{id}")))
}

/// Every element under the page's `<main>` matching `selector`.
fn all(selector: &str) -> Res<Vec<Element>> {
    dom::query_all(&by_id("lb-main")?, selector)
}

fn set_disabled(id: &str, disabled: bool) {
    if let Ok(e) = by_id(id) {
        let _ =
            if disabled { e.set_attribute("disabled", "") } else { e.remove_attribute("disabled") };
    }
}

fn set_text(id: &str, text: &str) {
    if let Ok(e) = by_id(id) {
        e.set_text_content(Some(text));
    }
}

fn set_attr(id: &str, name: &str, value: &str) {
    if let Ok(e) = by_id(id) {
        let _ = e.set_attribute(name, value);
    }
}

fn select(id: &str) -> Res<HtmlSelectElement> {
    by_id(id)?.dyn_into::<HtmlSelectElement>().map_err(|_| Fail(format!("#{id} is not a <select>")))
}

/// Runs `f` on the page state, unless it is in use (then the call is dropped with a warning;
/// link events are never dropped, see [`drain`]).
fn with(app: &AppRef, f: impl FnOnce(&mut Bench, &AppRef)) {
    match app.bench.try_borrow_mut() {
        Ok(mut b) => f(&mut b, app),
        Err(_) => web_sys::console::warn_1(&"bench: page state busy, event skipped".into()),
    }
}

/// Brings `bench.html` to life.
pub fn mount() -> Res<()> {
    let main = by_id("lb-main")?;
    set_text("lb-version", &format!("v{}", env!("CARGO_PKG_VERSION")));
    let baud = select("bench-baud")?;
    for b in serial::BAUD_RATES {
        let o = dom::text_el("option", "", &format!("{b}"))?;
        o.set_attribute("value", &b.to_string())?;
        baud.append_child(&o)?;
    }
    if !serial::available() {
        dom::set_hidden(&by_id("bench-serial-missing")?, false)?;
    }
    let charts = Charts {
        velocity: ChartView::new(&by_id("bench-scope-velocity")?, "bench-velocity", 0.42)?,
        voltage: ChartView::new(&by_id("bench-scope-voltage")?, "bench-voltage", 0.32)?,
        fit: ChartView::new(&by_id("bench-fit-chart")?, "bench-fit", 0.45)?,
    };
    for (v, text) in [
        (&charts.velocity, "The measured velocity appears here while a bench streams."),
        (&charts.voltage, "The applied voltage appears here while a bench streams."),
        (&charts.fit, "The recorded step and the fitted model appear here after a fit."),
    ] {
        v.borrow().set_placeholder(text);
    }
    let app: AppRef = Rc::new(App {
        bench: RefCell::new(Bench {
            session: Session::new(),
            link: None,
            link_id: 0,
            connecting: false,
            charts,
            charts_pending: false,
            fit: None,
            shown_hello: false,
        }),
        inbox: RefCell::new(VecDeque::new()),
    });
    wire_buttons(&app)?;
    wire_form()?;
    start_clocks(&app)?;
    with(&app, |b, app| b.settle(app));
    main.set_attribute("data-bench", "ready")?;
    if let Some(body) = dom::document()?.body() {
        body.set_attribute("data-ready", "true")?;
    }
    Ok(())
}

fn on_click(app: &AppRef, id: &str, f: fn(&mut Bench, &AppRef)) -> Res<()> {
    let a = app.clone();
    let el = by_id(id)?;
    dom::on(&el, "click", move |_| {
        with(&a, |b, app| {
            f(b, app);
            b.settle(app);
        })
    })
}

fn wire_buttons(app: &AppRef) -> Res<()> {
    // The port chooser must open inside the click, so this one calls requestPort() first.
    let a = app.clone();
    let connect = by_id("bench-connect-serial")?;
    dom::on(&connect, "click", move |_| connect_serial(&a))?;
    on_click(app, "bench-connect-virtual", Bench::connect_virtual)?;
    on_click(app, "bench-disconnect", Bench::disconnect)?;
    on_click(app, "bench-arm", |b, _| b.session.arm(random_nonce()))?;
    on_click(app, "bench-stop", |b, _| b.session.stop())?;
    on_click(app, "bench-disarm", |b, _| b.session.disarm())?;
    on_click(app, "bench-run", |b, _| {
        match read_form().and_then(|f| experiment::parse(&f).map_err(Fail)) {
            Ok(e) => b.session.run(&e),
            Err(e) => b.show(&Notice { level: Level::Warn, text: format!("Not started: {e}.") }),
        }
    })?;
    on_click(app, "bench-rec-start", |b, _| {
        b.session.start_recording();
        b.fit = None;
        set_text("bench-fit-result", "");
        set_attr("bench-fit-result", "data-k", "");
        set_attr("bench-fit-result", "data-tau", "");
    })?;
    on_click(app, "bench-rec-stop", |b, _| b.session.stop_recording())?;
    on_click(app, "bench-export-csv", |b, _| {
        if let Some(r) = b.session.recording() {
            let _ = dom::download_bytes("bench-recording.csv", "text/csv", r.to_csv().as_bytes());
        }
    })?;
    on_click(app, "bench-export-json", |b, _| {
        if let Some(r) = b.session.recording() {
            let _ = dom::download_bytes(
                "bench-recording.json",
                "application/json",
                r.to_json().as_bytes(),
            );
        }
    })?;
    on_click(app, "bench-fit", Bench::fit_recording)?;
    for preset in all("[data-preset]")? {
        let name = preset.get_attribute("data-preset").unwrap_or_default();
        dom::on(&preset, "click", move |_| {
            let _ = apply_preset(&name);
        })?;
    }
    Ok(())
}

fn wire_form() -> Res<()> {
    for id in ["bench-loop", "bench-signal"] {
        let el = by_id(id)?;
        dom::on(&el, "change", |_| {
            let _ = update_form();
        })?;
    }
    update_form()
}

/// The heartbeat worker and the virtual bench's pump (see `link::start_clocks`).
fn start_clocks(app: &AppRef) -> Res<()> {
    let a = app.clone();
    let p = app.clone();
    start_link_clocks(
        move || with(&a, |b, app| b.tick(app)),
        move || {
            with(&p, |b, app| {
                if b.pump_virtual() {
                    b.settle(app);
                }
            })
        },
    )
}

fn connect_serial(app: &AppRef) {
    let busy = app.bench.try_borrow().map(|b| b.link.is_some() || b.connecting).unwrap_or(true);
    if busy {
        return;
    }
    let request = serial::request_port();
    with(app, |b, app| {
        let request = match request {
            Ok(r) => r,
            Err(e) => {
                b.show(&Notice {
                    level: Level::Warn,
                    text: format!("Cannot open a serial port: {e}."),
                });
                b.settle(app);
                return;
            }
        };
        let baud = select("bench-baud")
            .ok()
            .and_then(|s| s.value().parse::<u32>().ok())
            .and_then(serial::checked_baud)
            .unwrap_or(serial::BAUD_RATES[0]);
        b.link_id = b.link_id.wrapping_add(1);
        let id = b.link_id;
        b.connecting = true;
        b.show(&Notice {
            level: Level::Info,
            text: format!("Choose the board's port ({baud} baud)…"),
        });
        let opened = app.clone();
        let events = app.clone();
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
                    b.connecting = false;
                    match result {
                        Ok(link) => {
                            b.link = Some(Link::Serial(link));
                            b.shown_hello = false;
                            b.session.link_opened(dom::now_ms());
                        }
                        Err(e) => b.show(&Notice {
                            level: Level::Warn,
                            text: format!("Not connected: {e}."),
                        }),
                    }
                    b.settle(app);
                })
            }),
            Rc::new(move |ev| {
                events.inbox.borrow_mut().push_back((id, ev));
                drain(&events);
            }),
        );
        b.settle(app);
    });
}

/// Hands the queued link events to the session (in order), unless the state is in use; they
/// then wait for the next event or tick.
fn drain(app: &AppRef) {
    let Ok(mut b) = app.bench.try_borrow_mut() else { return };
    let b = &mut *b;
    let changed = apply_events(&app.inbox, b.link_id, &mut b.session, &mut b.link);
    if changed {
        b.settle(app);
    }
}

fn read_form() -> Res<BTreeMap<String, String>> {
    let mut f = BTreeMap::new();
    let loop_kind = select("bench-loop")?.value();
    let signal = select("bench-signal")?.value();
    if !["step", "sine", "square", "constant", "ramp"].contains(&signal.as_str()) {
        return Err(Fail(format!("unknown signal “{signal}”")));
    }
    let mut inputs = all(&format!("#bench-form [data-signal=\"{signal}\"] input"))?;
    if loop_kind == "velocity" {
        inputs.extend(all("#bench-form [data-loop=\"velocity\"] input")?);
    }
    inputs.push(by_id("bench-ff")?);
    for i in inputs {
        let input = dom::input(&i)?;
        f.insert(input.name(), input.value());
    }
    f.insert("loop".into(), loop_kind);
    f.insert("signal".into(), signal);
    Ok(f)
}

fn update_form() -> Res<()> {
    let loop_kind = select("bench-loop")?.value();
    let signal = select("bench-signal")?.value();
    for fs in all("#bench-form [data-signal]")? {
        let mine = fs.get_attribute("data-signal").is_some_and(|s| s == signal);
        dom::set_hidden(&fs, !mine)?;
    }
    for fs in all("#bench-form [data-loop]")? {
        let mine = fs.get_attribute("data-loop").is_some_and(|s| s == loop_kind);
        dom::set_hidden(&fs, !mine)?;
    }
    let unit = if loop_kind == "velocity" { "rad/s" } else { "V" };
    for u in all("#bench-form .bench-unit")? {
        u.set_text_content(Some(unit));
    }
    Ok(())
}

fn apply_preset(name: &str) -> Res<()> {
    let (loop_kind, signal, values): (&str, &str, &[(&str, &str)]) = match name {
        "step07" => ("open", "step", &[("initial", "0"), ("final", "7"), ("t_step", "1")]),
        "step29" => ("open", "step", &[("initial", "2"), ("final", "9"), ("t_step", "1")]),
        "sine" => ("open", "sine", &[("amplitude", "3"), ("w", "10"), ("offset", "6")]),
        "pulse15" => (
            "velocity",
            "square",
            &[
                ("amplitude", "15"),
                ("period", "4"),
                ("width", "2"),
                ("delay", "1"),
                ("kp", "1"),
                ("ki", "0"),
            ],
        ),
        _ => return Ok(()),
    };
    select("bench-loop")?.set_value(loop_kind);
    select("bench-signal")?.set_value(signal);
    for (field, value) in values {
        let scope = if matches!(*field, "kp" | "ki") {
            "[data-loop=\"velocity\"]".to_string()
        } else {
            format!("[data-signal=\"{signal}\"]")
        };
        for i in all(&format!("#bench-form {scope} input[name=\"{field}\"]"))? {
            dom::input(&i)?.set_value(value);
        }
    }
    dom::input(&by_id("bench-ff")?)?.set_value("0");
    update_form()
}

impl Bench {
    fn connect_virtual(&mut self, _app: &AppRef) {
        if self.link.is_some() || self.connecting {
            return;
        }
        self.link_id = self.link_id.wrapping_add(1);
        let now = dom::now_ms();
        self.link = Some(Link::new_virtual());
        self.shown_hello = false;
        self.session.link_opened(now);
    }

    fn disconnect(&mut self, _app: &AppRef) {
        // Leave the motor stopped and the session closed before the link goes.
        if self.session.connected() {
            self.session.disarm();
            self.flush();
        }
        if let Some(link) = self.link.take() {
            link.close();
        }
        self.link_id = self.link_id.wrapping_add(1);
        self.connecting = false;
        self.session.link_closed();
        self.show(&Notice { level: Level::Info, text: "Disconnected.".into() });
    }

    /// Runs the virtual bench up to now and hands its bytes over. Returns whether anything
    /// arrived.
    fn pump_virtual(&mut self) -> bool {
        let Bench { link, session, .. } = self;
        link.as_mut().is_some_and(|l| l.pump(session))
    }

    fn tick(&mut self, app: &AppRef) {
        self.pump_virtual();
        self.session.tick(dom::now_ms());
        self.settle(app);
        self.show_status();
    }

    /// Sends what the session wants sent.
    fn flush(&mut self) {
        let bytes = self.session.take_outbox();
        if bytes.is_empty() {
            return;
        }
        if let Some(link) = &mut self.link {
            link.write(&bytes);
        }
    }

    /// After anything happened: send, show the messages, update the controls and the charts.
    fn settle(&mut self, app: &AppRef) {
        self.flush();
        for n in self.session.take_notices() {
            self.show(&n);
        }
        if !self.shown_hello
            && let Some(h) = self.session.hello().copied()
        {
            self.shown_hello = true;
            let _ = show_device(&h);
        }
        self.show_controls();
        self.show_recording();
        self.request_charts(app);
    }

    fn show(&self, n: &Notice) {
        let Ok(list) = by_id("bench-messages") else { return };
        let class = match n.level {
            Level::Info => "bench-info",
            Level::Warn => "bench-warn",
            Level::Error => "bench-error",
        };
        if let Ok(li) = dom::text_el("li", class, &n.text) {
            let _ = li.set_attribute("data-level", class.trim_start_matches("bench-"));
            let _ = list.prepend_with_node_1(&li);
        }
        while list.child_element_count() > MESSAGES_MAX {
            match list.last_element_child() {
                Some(last) => last.remove(),
                None => break,
            }
        }
    }

    fn show_controls(&self) {
        let s = &self.session;
        let linked = self.link.is_some() || self.connecting;
        set_disabled("bench-connect-serial", linked || !serial::available());
        set_disabled("bench-connect-virtual", linked);
        set_disabled("bench-baud", linked);
        set_disabled("bench-disconnect", self.link.is_none());
        set_disabled("bench-arm", !s.ready() || s.armed());
        set_disabled("bench-stop", !s.connected());
        set_disabled("bench-disarm", !s.connected());
        set_disabled("bench-run", !s.armed());
        let rec = s.recording();
        let recording = rec.is_some_and(|r| r.running());
        let has_data = rec.is_some_and(|r| !r.points.is_empty());
        set_disabled("bench-rec-start", !s.connected() || recording);
        set_disabled("bench-rec-stop", !recording);
        set_disabled("bench-export-csv", !has_data);
        set_disabled("bench-export-json", !has_data);
        set_disabled("bench-fit", !has_data || recording);
        let (state, text) = describe(s, self.connecting);
        set_attr("bench-link", "data-state", state);
        set_text("bench-link", &text);
        set_attr("bench-armed", "data-armed", if s.armed() { "true" } else { "false" });
        set_text("bench-armed", if s.armed() { "ARMED" } else { "disarmed" });
    }

    fn show_recording(&self) {
        let (state, text) = match self.session.recording() {
            None => ("none", "Nothing recorded yet.".to_string()),
            Some(r) => {
                let n = r.points.len();
                let d = num(r.duration_s(), 3);
                match &r.state {
                    RecState::Running => ("running", format!("Recording… {n} samples, {d} s.")),
                    RecState::Stopped => {
                        ("stopped", format!("Recorded {n} samples over {d} s: {}.", r.label))
                    }
                    RecState::Interrupted(why) => (
                        "interrupted",
                        format!(
                            "Interrupted ({why}): the {n} samples received ({d} s) are kept and can be exported."
                        ),
                    ),
                }
            }
        };
        set_attr("bench-rec-status", "data-state", state);
        set_attr(
            "bench-rec-status",
            "data-samples",
            &self.session.recording().map_or(0, |r| r.points.len()).to_string(),
        );
        set_text("bench-rec-status", &text);
    }

    fn show_status(&self) {
        let s = &self.session;
        let c = s.counters();
        let mut parts = vec![format!("{} samples", s.samples_received())];
        if let Some(st) = s.status() {
            parts.push(format!("{} Hz", st.rate_hz));
        }
        parts.push(format!("CRC errors {}", c.crc_errors));
        parts.push(format!("framing errors {}", c.framing_errors));
        parts.push(format!("sequence gaps {} ({} frames lost)", c.seq_gaps, c.lost_frames));
        parts.push(format!("batches lost {}", c.lost_batches));
        parts.push(format!("watchdog trips {}", c.watchdog_trips));
        parts.push(format!("overruns {}", c.overruns));
        if let Some(st) = s.status() {
            parts.push(format!("device saw {} CRC errors", st.rx_crc_errors));
        }
        set_text("bench-status", &parts.join(" · "));
        for (k, v) in [
            ("data-samples", s.samples_received().to_string()),
            ("data-crc", c.crc_errors.to_string()),
            ("data-framing", c.framing_errors.to_string()),
            ("data-gaps", c.seq_gaps.to_string()),
            ("data-lost-frames", c.lost_frames.to_string()),
            ("data-lost-batches", c.lost_batches.to_string()),
            ("data-watchdog", c.watchdog_trips.to_string()),
            ("data-overruns", c.overruns.to_string()),
        ] {
            set_attr("bench-status", k, &v);
        }
    }

    fn fit_recording(&mut self, _app: &AppRef) {
        let Some(rec) = self.session.recording() else { return };
        match rec.fit_step() {
            Ok(f) => {
                let k = f.fit.k;
                let tau = f.fit.tau_s;
                let mut text = format!(
                    "K = {} rad/s per V, τ = {} s  (step {} → {} at t = {} s, starting from {} rad/s; rms residual {} rad/s)",
                    num(k, 4),
                    num(tau, 3),
                    num(f.fit.u_initial, 4),
                    num(f.fit.u_final, 4),
                    num(f.fit.t_step_s, 4),
                    num(f.fit.y0, 3),
                    num(f.fit.rms_residual, 2)
                );
                if f.fit.time_constants_recorded < 4.0 {
                    text.push_str(" — the record ends before the response settled: record longer for a reliable K");
                }
                set_text("bench-fit-result", &text);
                if let Ok(e) = by_id("bench-fit-result") {
                    e.set_class_name("bench-fit-result");
                }
                set_attr("bench-fit-result", "data-k", &format!("{k}"));
                set_attr("bench-fit-result", "data-tau", &format!("{tau}"));
                if let Some(r) = self.session.recording_mut() {
                    r.fit = Some(f.fit);
                }
                ChartView::set_chart(&self.charts.fit, fit_chart(&f));
                self.fit = Some(f);
            }
            Err(e) => {
                set_text("bench-fit-result", &format!("No fit: {e}"));
                if let Ok(el) = by_id("bench-fit-result") {
                    el.set_class_name("bench-fit-result bench-error");
                }
                set_attr("bench-fit-result", "data-k", "");
                set_attr("bench-fit-result", "data-tau", "");
            }
        }
    }

    fn request_charts(&mut self, app: &AppRef) {
        if std::mem::replace(&mut self.charts_pending, true) {
            return;
        }
        let a = app.clone();
        let scheduled = dom::next_frame(move || {
            with(&a, |b, _| {
                b.charts_pending = false;
                b.draw_charts();
            })
        });
        if scheduled.is_err() {
            self.charts_pending = false;
        }
    }

    fn draw_charts(&self) {
        let scope = self.session.scope();
        let loop_kind = self.session.running().map(|e| e.loop_kind);
        let w: Vec<(f64, f64)> =
            scope.iter().map(|p| (p.t_s, p.velocity_rad_s.unwrap_or(f64::NAN))).collect();
        let u: Vec<(f64, f64)> = scope.iter().map(|p| (p.t_s, f64::from(p.u_v))).collect();
        let r: Vec<(f64, f64)> = scope.iter().map(|p| (p.t_s, f64::from(p.setpoint))).collect();
        let mut vel = Chart::new(
            "Velocity (from encoder counts)",
            Axis::linear("time t", "s"),
            Axis { include_zero: true, ..Axis::linear("ω", "rad/s") },
        );
        vel.series.push(Series::line("ω measured", Colour::Blue, w));
        let mut volt = Chart::new(
            "Applied voltage",
            Axis::linear("time t", "s"),
            Axis { include_zero: true, ..Axis::linear("u", "V") },
        );
        volt.series.push(Series::line("u applied", Colour::Orange, u));
        let setpoint = |name: &str, pts| Series {
            name: name.into(),
            colour: Colour::Vermillion,
            style: Style::Dashed,
            points: pts,
            legend: true,
        };
        match loop_kind {
            Some(LoopKind::Velocity) => vel.series.push(setpoint("reference r", r)),
            Some(LoopKind::OpenLoop) => volt.series.push(setpoint("setpoint", r)),
            _ => {}
        }
        ChartView::set_chart(&self.charts.velocity, vel);
        ChartView::set_chart(&self.charts.voltage, volt);
    }
}

fn fit_chart(f: &StepFit) -> Chart {
    let mut c = Chart::new(
        "Recorded step and first-order model",
        Axis::linear("time t", "s"),
        Axis { include_zero: true, ..Axis::linear("ω", "rad/s") },
    );
    c.series.push(Series::points("measured ω", Colour::Blue, Shape::Dot, f.measured.clone()));
    c.series.push(Series::line(
        &format!("model {}/({}s + 1)", num(f.fit.k, 3), num(f.fit.tau_s, 3)),
        Colour::Vermillion,
        f.model.clone(),
    ));
    c.annotations.push(Annotation::HLine {
        y: f.fit.y_final(),
        colour: Colour::Grey,
        label: format!("final value {} rad/s", num(f.fit.y_final(), 4)),
    });
    let t_tau = f.fit.t_step_s + f.fit.tau_s;
    c.annotations.push(Annotation::Point {
        x: t_tau,
        y: f.fit.predict(t_tau),
        colour: Colour::Vermillion,
        label: format!("τ = {} s (63.2 %)", num(f.fit.tau_s, 3)),
    });
    c
}

fn show_device(h: &loopbook_protocol::DeviceHello) -> Res<()> {
    let dl = by_id("bench-device")?;
    dl.set_inner_html("");
    let rates: Vec<String> = h.rates.iter().map(|r| r.to_string()).collect();
    let rows = [
        ("Board", board_name(h.board).to_string()),
        ("Firmware", format!("{}.{}.{}", h.firmware.major, h.firmware.minor, h.firmware.patch)),
        ("Protocol", format!("version {}", h.protocol)),
        ("Encoder", format!("{} counts per revolution", h.counts_per_rev)),
        ("Supply", format!("{} V (limit {} V)", h.supply_v, h.v_max)),
        ("Loop rate", format!("{} Hz (supports {} Hz)", h.rate_hz, rates.join(", "))),
        (
            "Link",
            if h.baud == 0 {
                "native USB / no baud limit".to_string()
            } else {
                format!("{} baud", h.baud)
            },
        ),
        ("Watchdog", format!("{} ms without a heartbeat disarms", h.heartbeat_timeout_ms)),
        (
            "Limits",
            format!(
                "Kp ≤ {}, Ki ≤ {}, |reference| ≤ {} rad/s",
                h.kp_max, h.ki_max, h.vel_ref_max_rad_s
            ),
        ),
    ];
    for (k, v) in rows {
        let dt = dom::text_el("dt", "", k)?;
        let dd = dom::text_el("dd", "", &v)?;
        dl.append_child(&dt)?;
        dl.append_child(&dd)?;
    }
    dl.set_attribute("data-board", &format!("{:?}", h.board))?;
    dl.set_attribute("data-cpr", &format!("{}", h.counts_per_rev))?;
    dom::set_hidden(&dl, false)?;
    Ok(())
}

impl std::fmt::Debug for Bench {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bench").field("link_id", &self.link_id).finish_non_exhaustive()
    }
}
