//! A figure on the page: its sliders, charts, notes and kind-specific controls (the frequency
//! table, the sensor switch, the CSV import, the ball-and-beam animation).
//!
//! Sliders re-simulate on every `input` event; the charts draw at the next animation frame.
//! After each draw of the first chart the figure element receives a `lb-frame` event whose
//! detail holds `latency` (ms from the input event to the end of the draw), `simulate` and
//! `draw` (ms), which the benchmark reads.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use loopbook_labs::{FigureKind, FigureSpec, Slider};
use sim_core::expr::Env;
use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlCanvasElement, HtmlInputElement};

use crate::dom::{self, Fail, Res};
use crate::plot::backend::CanvasMeasure;
use crate::plot::format::num;
use crate::state::LabState;
use crate::view::{ChartView, ViewRef};
use loopbook_figures::{Animation, Model, Opts, Output};

struct SliderCtl {
    spec: Slider,
    range: HtmlInputElement,
    number: HtmlInputElement,
    value: f64,
}

const LOG_STEPS: f64 = 1000.0;

impl SliderCtl {
    fn to_position(&self, v: f64) -> f64 {
        if self.spec.log {
            LOG_STEPS * (v / self.spec.min).ln() / (self.spec.max / self.spec.min).ln()
        } else {
            v
        }
    }

    fn value_at(&self, p: f64) -> f64 {
        if self.spec.log {
            let v = self.spec.min * (self.spec.max / self.spec.min).powf(p / LOG_STEPS);
            // Three significant digits: a frequency of 14.2 rad/s, not 14.1963.
            let rounded: f64 = num(v, 3).parse().unwrap_or(v);
            rounded.clamp(self.spec.min, self.spec.max)
        } else {
            p
        }
    }

    fn set(&mut self, v: f64) {
        let v = if v.is_finite() { v.clamp(self.spec.min, self.spec.max) } else { self.value };
        self.value = v;
        self.range.set_value(&self.to_position(v).to_string());
        self.number.set_value(&num(v, 4));
    }
}

struct AnimCtl {
    canvas: HtmlCanvasElement,
    data: Option<Animation>,
    target: Option<f64>,
    playing: bool,
    started_ms: f64,
    at: f64,
}

/// A figure widget.
pub struct FigureWidget {
    model: Model,
    state: Rc<LabState>,
    root: Element,
    sliders: Vec<SliderCtl>,
    charts: Element,
    views: Vec<ViewRef>,
    notes: Element,
    error: Element,
    table: Option<Element>,
    opts: Opts,
    anim: Option<Rc<RefCell<AnimCtl>>>,
    input_at: Rc<Cell<f64>>,
    simulate_ms: Rc<Cell<f64>>,
    frame_pending: Rc<Cell<bool>>,
    last: Option<Output>,
}

impl std::fmt::Debug for FigureWidget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FigureWidget").field("id", &self.model.spec.id).finish()
    }
}

pub type FigureRef = Rc<RefCell<FigureWidget>>;

fn labelled(text: &str, class: &str) -> Res<Element> {
    let l = dom::el("label", class)?;
    l.append_child(dom::text_el("span", "lb-label", text)?.as_ref())?;
    Ok(l)
}

/// Whether this module was built with the figure kind `k` (a page's module has only its
/// page's kinds; `cargo xtask build` chooses them).
pub fn compiled(k: FigureKind) -> bool {
    match k {
        FigureKind::Step => cfg!(feature = "step"),
        FigureKind::Sine => cfg!(feature = "sine"),
        FigureKind::FreqTable => cfg!(feature = "freq-table"),
        FigureKind::Bode => cfg!(feature = "bode"),
        FigureKind::ClosedLoop => cfg!(feature = "closed-loop"),
        FigureKind::Pzmap => cfg!(feature = "pzmap"),
        FigureKind::Rlocus => cfg!(feature = "rlocus"),
        FigureKind::BallBeam => cfg!(feature = "ball-beam"),
        FigureKind::Nonlinear => cfg!(feature = "nonlinear"),
        FigureKind::PhasePortrait => cfg!(feature = "phase-portrait"),
        FigureKind::Friction => cfg!(feature = "friction"),
        FigureKind::Estimator => cfg!(feature = "estimator"),
        FigureKind::PiMap => cfg!(feature = "pi-map"),
        FigureKind::Identify => cfg!(feature = "identify"),
    }
}

impl FigureWidget {
    /// Builds the figure inside its `<figure>` placeholder.
    pub fn mount(state: &Rc<LabState>, el: &Element) -> Res<FigureRef> {
        let json = el.get_attribute("data-spec").ok_or("the figure has no data-spec")?;
        let spec: FigureSpec =
            crate::json::from_str(&json).map_err(|e| Fail(format!("figure spec JSON: {e}")))?;
        spec.validate().map_err(|e| Fail(e.0))?;
        #[cfg_attr(not(feature = "setup"), allow(unused_mut))]
        let mut model = Model::new(spec).map_err(Fail)?;
        // The nonlinear kinds' `[setup]`, read by the page's own reader (only the modules built
        // with those kinds carry it).
        #[cfg(feature = "setup")]
        if loopbook_labs::setup::Setup::needed(model.spec.kind) {
            let setup = crate::json::setup::read(model.spec.kind, &model.spec.setup)
                .map_err(|e| Fail(format!("figure `{}`: {e}", model.spec.id)))?;
            model.set_setup(setup).map_err(Fail)?;
        }
        let caption = el.query_selector("figcaption")?;
        let body = dom::el("div", "lb-figure-body")?;
        match &caption {
            Some(c) => c.before_with_node_1(&body)?,
            None => {
                el.append_child(&body)?;
            }
        }
        let controls = dom::el("div", "lb-controls")?;
        body.append_child(&controls)?;
        let id = model.spec.id.clone();
        let saved = state.progress().sliders.get(&id).cloned().unwrap_or_default();
        let mut env: Env = state.values.clone();
        let mut sliders = Vec::new();
        for s in &model.spec.sliders {
            let default = match &s.default {
                Some(d) => {
                    loopbook_figures::model::Num::new(d).and_then(|n| n.get(&env)).map_err(Fail)?
                }
                None => state.values.get(&s.name).copied().unwrap_or(s.min),
            };
            let v = saved.get(&s.name).copied().unwrap_or(default);
            let wrap = labelled(if s.label.is_empty() { &s.name } else { &s.label }, "lb-slider")?;
            wrap.set_attribute("data-name", &s.name)?;
            let range = dom::input(&dom::el("input", "lb-slider-range")?)?;
            range.set_type("range");
            if s.log {
                range.set_min("0");
                range.set_max(&LOG_STEPS.to_string());
                range.set_step("1");
            } else {
                range.set_min(&s.min.to_string());
                range.set_max(&s.max.to_string());
                range.set_step(&s.step.to_string());
            }
            range
                .set_attribute("aria-label", if s.label.is_empty() { &s.name } else { &s.label })?;
            let number = dom::input(&dom::el("input", "lb-slider-value")?)?;
            number.set_type("text");
            number.set_attribute("inputmode", "decimal")?;
            number.set_attribute("aria-label", &format!("{} value", s.name))?;
            wrap.append_child(&range)?;
            wrap.append_child(&number)?;
            if !s.unit.is_empty() {
                wrap.append_child(dom::text_el("span", "lb-unit", &s.unit)?.as_ref())?;
            }
            controls.append_child(&wrap)?;
            let mut ctl = SliderCtl { spec: s.clone(), range, number, value: v };
            ctl.set(v);
            env.insert(s.name.clone(), ctl.value);
            sliders.push(ctl);
        }
        let mut opts = Opts { sensor_on: true, points: 2000, ..Opts::default() };
        let mut sensor_box = None;
        if let Some(sensor) = &model.spec.sensor {
            let l = dom::el("label", "lb-switch")?;
            let cb = dom::input(&dom::el("input", "lb-sensor")?)?;
            cb.set_type("checkbox");
            cb.set_checked(true);
            l.append_child(&cb)?;
            l.append_child(
                dom::text_el("span", "", &format!("measure through the sensor H(s) = {sensor}"))?
                    .as_ref(),
            )?;
            controls.append_child(&l)?;
            sensor_box = Some(cb);
        }
        let mut csv_input = None;
        if model.spec.csv_overlay {
            let l = labelled("Overlay measured data (CSV: t, y or t, u, y)", "lb-csv")?;
            let f = dom::input(&dom::el("input", "lb-csv-file")?)?;
            f.set_type("file");
            f.set_accept(".csv,.txt,text/csv,text/plain");
            l.append_child(&f)?;
            controls.append_child(&l)?;
            csv_input = Some(f);
        }
        let table = if cfg!(feature = "freq-table") && model.spec.kind == FigureKind::FreqTable {
            let saved_rows = state.progress().rows.get(&id).cloned();
            opts.rows = saved_rows.unwrap_or_else(|| model.spec.frequencies.clone());
            let t = dom::el("div", "lb-freq-table")?;
            body.append_child(&t)?;
            Some(t)
        } else {
            None
        };
        let anim = if cfg!(feature = "ball-beam") && model.spec.kind == FigureKind::BallBeam {
            let stage = dom::el("div", "lb-beam")?;
            let canvas = dom::el("canvas", "lb-beam-canvas")?
                .dyn_into::<HtmlCanvasElement>()
                .map_err(|_| Fail("no canvas".into()))?;
            canvas.set_attribute("role", "img")?;
            canvas.set_attribute("aria-label", "animation of the ball on the beam")?;
            stage.append_child(&canvas)?;
            let bar = dom::el("div", "lb-chart-tools")?;
            let play = dom::button("▶ Play", "lb-btn lb-play")?;
            let restart = dom::button("⟲ Restart", "lb-btn lb-restart")?;
            bar.append_child(&play)?;
            bar.append_child(&restart)?;
            stage.append_child(&bar)?;
            body.append_child(&stage)?;
            let a = Rc::new(RefCell::new(AnimCtl {
                canvas,
                data: None,
                target: None,
                playing: false,
                started_ms: 0.0,
                at: 0.0,
            }));
            let a2 = a.clone();
            dom::on(&play, "click", move |_| {
                let mut s = a2.borrow_mut();
                s.playing = !s.playing;
                if s.playing {
                    let end = s.data.as_ref().and_then(|d| d.t.last().copied()).unwrap_or(0.0);
                    if s.at >= end {
                        s.at = 0.0;
                    }
                    s.started_ms = dom::now_ms() - 1000.0 * s.at;
                    drop(s);
                    animate(a2.clone());
                }
            })?;
            let a3 = a.clone();
            dom::on(&restart, "click", move |_| {
                let mut s = a3.borrow_mut();
                s.at = 0.0;
                s.started_ms = dom::now_ms();
                let was = s.playing;
                s.playing = true;
                drop(s);
                if !was {
                    animate(a3.clone());
                }
            })?;
            Some(a)
        } else {
            None
        };
        let charts = dom::el("div", "lb-charts")?;
        body.append_child(&charts)?;
        let notes = dom::el("ul", "lb-notes")?;
        notes.set_attribute("aria-live", "polite")?;
        body.append_child(&notes)?;
        let error = dom::el("pre", "lb-figure-error")?;
        error.set_attribute("role", "alert")?;
        dom::set_hidden(&error, true)?;
        body.append_child(&error)?;
        let this = Rc::new(RefCell::new(FigureWidget {
            model,
            state: state.clone(),
            root: el.clone(),
            sliders,
            charts,
            views: Vec::new(),
            notes,
            error,
            table,
            opts,
            anim,
            input_at: Rc::new(Cell::new(dom::now_ms())),
            simulate_ms: Rc::new(Cell::new(0.0)),
            frame_pending: Rc::new(Cell::new(false)),
            last: None,
        }));
        Self::wire_sliders(&this)?;
        if let Some(cb) = sensor_box {
            let t = this.clone();
            let c2 = cb.clone();
            dom::on(&cb, "change", move |_| {
                t.borrow_mut().opts.sensor_on = c2.checked();
                FigureWidget::refresh(&t);
            })?;
        }
        if let Some(f) = csv_input {
            let t = this.clone();
            let f2 = f.clone();
            dom::on(&f, "change", move |_| {
                let Some(file) = f2.files().and_then(|l| l.get(0)) else { return };
                let t2 = t.clone();
                crate::import::read_file(&file, move |r| match r {
                    Ok(m) => {
                        t2.borrow_mut().opts.measured = Some(m);
                        FigureWidget::refresh(&t2);
                    }
                    Err(e) => {
                        let _ = t2.borrow().show_error(&e);
                    }
                });
            })?;
        }
        Self::refresh(&this);
        Ok(this)
    }

    fn wire_sliders(this: &FigureRef) -> Res<()> {
        let n = this.borrow().sliders.len();
        for i in 0..n {
            let (range, number) = {
                let w = this.borrow();
                let s = w.sliders.get(i).ok_or("slider")?;
                (s.range.clone(), s.number.clone())
            };
            let t = this.clone();
            let r2 = range.clone();
            dom::on(&range, "input", move |_| {
                let now = dom::now_ms();
                {
                    let mut w = t.borrow_mut();
                    w.input_at.set(now);
                    let Some(s) = w.sliders.get_mut(i) else { return };
                    let p: f64 = r2.value().parse().unwrap_or(0.0);
                    let v = s.value_at(p);
                    s.value = v;
                    s.number.set_value(&num(v, 4));
                }
                FigureWidget::refresh(&t);
            })?;
            let t = this.clone();
            let n2 = number.clone();
            dom::on(&number, "change", move |_| {
                {
                    let mut w = t.borrow_mut();
                    w.input_at.set(dom::now_ms());
                    let Some(s) = w.sliders.get_mut(i) else { return };
                    match loopbook_figures::model::parse_answer(&n2.value()) {
                        Ok(v) => s.set(v),
                        Err(_) => s.set(s.value),
                    }
                }
                FigureWidget::refresh(&t);
            })?;
            let t = this.clone();
            dom::on(&range, "change", move |_| {
                t.borrow().save_sliders();
            })?;
        }
        Ok(())
    }

    /// Draws every chart with new data at the next animation frame, then tells the page how
    /// long the update took (`lb-frame`).
    fn schedule_draw(&self) {
        if self.frame_pending.replace(true) {
            return;
        }
        let views = self.views.clone();
        let root = self.root.clone();
        let input_at = self.input_at.clone();
        let sim_ms = self.simulate_ms.clone();
        let pending = self.frame_pending.clone();
        let scheduled = dom::next_frame(move || {
            pending.set(false);
            let started = dom::now_ms();
            for v in &views {
                if let Err(e) = ChartView::draw_pending(v) {
                    web_sys::console::warn_1(&format!("figure: {e}").into());
                }
            }
            let end = dom::now_ms();
            let detail = [
                ("latency", end - input_at.get()),
                ("simulate", sim_ms.get()),
                ("draw", end - started),
            ];
            let _ = dom::emit(&root, "lb-frame", &detail);
        });
        if scheduled.is_err() {
            self.frame_pending.set(false);
        }
    }

    fn save_sliders(&self) {
        let values =
            crate::store::map_of(self.sliders.iter().map(|s| (s.spec.name.clone(), s.value)));
        let id = self.model.spec.id.clone();
        self.state.update(|p| {
            p.sliders.insert(id, values);
        });
    }

    /// The figure's id (without `fig-`).
    pub fn id(&self) -> &str {
        &self.model.spec.id
    }

    /// The title.
    pub fn title(&self) -> &str {
        &self.model.spec.title
    }

    /// Whether the figure follows the workbench box.
    #[cfg_attr(not(feature = "workbench"), allow(dead_code))]
    pub fn editable(&self) -> bool {
        self.model.spec.editable
    }

    /// Slider names and values, for the report.
    pub fn slider_values(&self) -> Vec<(String, f64, String)> {
        self.sliders.iter().map(|s| (s.spec.name.clone(), s.value, s.spec.unit.clone())).collect()
    }

    /// The notes under the charts, for the report.
    pub fn notes(&self) -> Vec<String> {
        self.last.as_ref().map(|o| o.notes.clone()).unwrap_or_default()
    }

    /// Redraws every chart (after the window changed size).
    pub fn redraw(&self) {
        for v in &self.views {
            ChartView::request_draw(v);
        }
        if let Some(a) = &self.anim
            && !a.borrow().playing
        {
            let _ = draw_scene(a);
        }
    }

    /// The charts as PNG data URLs, for the report.
    pub fn images(&self) -> Vec<String> {
        let mut v: Vec<String> =
            self.views.iter().filter_map(|v| v.borrow().png_data_url().ok()).collect();
        if let Some(a) = &self.anim
            && let Ok(u) = a.borrow().canvas.to_data_url()
        {
            v.push(u);
        }
        v
    }

    fn env(&self) -> Env {
        let mut env = self.state.values.clone();
        for s in &self.sliders {
            env.insert(s.spec.name.clone(), s.value);
        }
        env
    }

    fn show_error(&self, msg: &str) -> Res<()> {
        self.error.set_text_content(Some(msg));
        dom::set_hidden(&self.error, false)?;
        self.root.set_attribute("data-error", "true")?;
        Ok(())
    }

    /// Re-simulates with the current values and schedules the charts' draw.
    pub fn refresh(this: &FigureRef) {
        if let Err(e) = Self::try_refresh(this) {
            let _ = this.borrow().show_error(&e.0);
        }
    }

    fn try_refresh(this: &FigureRef) -> Res<()> {
        let started = dom::now_ms();
        let result = {
            let w = this.borrow();
            let mut opts = w.opts.clone();
            if w.model.spec.editable {
                opts.plant = w.state.workbench();
            }
            w.model.compute(&w.env(), &opts)
        };
        let out = match result {
            Ok(o) => o,
            Err(msg) => {
                this.borrow().show_error(&msg)?;
                return Ok(());
            }
        };
        this.borrow().simulate_ms.set(dom::now_ms() - started);
        let mut w = this.borrow_mut();
        dom::set_hidden(&w.error, true)?;
        w.root.remove_attribute("data-error")?;
        while w.views.len() < out.charts.len() {
            let k = w.views.len();
            let aspect = if k == 0 { 0.5 } else { 0.3 };
            let name = format!("{}-{}", w.model.spec.id, k + 1);
            let v = ChartView::new(&w.charts, &name, aspect)?;
            w.views.push(v);
        }
        // The first chart's text alternative carries the figure's numbers.
        if let Some(v) = w.views.first() {
            ChartView::set_summary(v, out.notes.join(". "));
        }
        for (v, c) in w.views.iter().zip(out.charts.iter()) {
            ChartView::set_data(v, c.clone());
        }
        w.schedule_draw();
        w.notes.set_inner_html("");
        for n in &out.notes {
            w.notes.append_child(dom::text_el("li", "", n)?.as_ref())?;
        }
        for n in &out.warnings {
            w.notes.append_child(dom::text_el("li", "lb-warn", n)?.as_ref())?;
        }
        if let Some(t) = w.table.clone() {
            drop(w);
            Self::render_table(this, &t, &out)?;
            w = this.borrow_mut();
        }
        if let Some(a) = &w.anim {
            let mut s = a.borrow_mut();
            // In a closed loop the first series is the reference.
            s.target = if w.model.spec.controller.is_some() {
                out.charts
                    .first()
                    .and_then(|c| c.series.first())
                    .and_then(|r| r.points.last())
                    .map(|p| p.1)
            } else {
                None
            };
            s.data = out.animation.clone();
            let end = s.data.as_ref().and_then(|d| d.t.last().copied()).unwrap_or(0.0);
            if s.at > end {
                s.at = end;
            }
            let playing = s.playing;
            drop(s);
            if !playing {
                let _ = draw_scene(a);
            }
        }
        w.last = Some(out);
        Ok(())
    }

    fn render_table(this: &FigureRef, t: &Element, out: &Output) -> Res<()> {
        t.set_inner_html("");
        let table = dom::el("table", "lb-table")?;
        let head = dom::el("tr", "")?;
        for h in [
            "ω (rad/s)",
            "input amplitude",
            "max output",
            "output amplitude",
            "delay (s)",
            "gain",
            "gain (dB)",
            "phase (°)",
        ] {
            head.append_child(dom::text_el("th", "", h)?.as_ref())?;
        }
        // The column of remove buttons: named for screen readers, blank on screen.
        let th = dom::el("th", "")?;
        th.append_child(dom::text_el("span", "lb-sr-only", "remove a row")?.as_ref())?;
        head.append_child(&th)?;
        let thead = dom::el("thead", "")?;
        thead.append_child(&head)?;
        table.append_child(&thead)?;
        let tbody = dom::el("tbody", "")?;
        for (i, r) in out.rows.iter().enumerate() {
            let tr = dom::el("tr", "")?;
            for v in [
                r.w_rad_s,
                r.amp_in,
                r.max_out,
                r.amp_out,
                r.delay_s,
                r.gain,
                r.gain_db,
                r.phase_deg,
            ] {
                tr.append_child(dom::text_el("td", "", &num(v, 4))?.as_ref())?;
            }
            let td = dom::el("td", "")?;
            let rm = dom::button("remove", "lb-btn lb-row-remove")?;
            td.append_child(&rm)?;
            tr.append_child(&td)?;
            tbody.append_child(&tr)?;
            let t2 = this.clone();
            dom::on(&rm, "click", move |_| {
                {
                    let mut w = t2.borrow_mut();
                    if i < w.opts.rows.len() {
                        w.opts.rows.remove(i);
                    }
                    w.save_rows();
                }
                FigureWidget::refresh(&t2);
            })?;
        }
        table.append_child(&tbody)?;
        t.append_child(&table)?;
        let add = labelled("Add a frequency ω (rad/s)", "lb-row-add")?;
        let inp = dom::input(&dom::el("input", "lb-row-input")?)?;
        inp.set_type("text");
        inp.set_attribute("inputmode", "decimal")?;
        add.append_child(&inp)?;
        let btn = dom::button("Add row", "lb-btn lb-row-add-btn")?;
        add.append_child(&btn)?;
        let msg = dom::text_el("span", "lb-feedback", "")?;
        add.append_child(&msg)?;
        t.append_child(&add)?;
        let t2 = this.clone();
        let inp2 = inp.clone();
        let go = move || match loopbook_figures::model::parse_answer(&inp2.value()) {
            Ok(w) if w > 0.0 && w < 1e6 => {
                {
                    let mut f = t2.borrow_mut();
                    if f.opts.rows.len() >= 30 {
                        msg.set_text_content(Some("at most 30 rows"));
                        return;
                    }
                    f.opts.rows.push(w);
                    f.opts.rows.sort_unstable_by(f64::total_cmp);
                    f.save_rows();
                }
                FigureWidget::refresh(&t2);
            }
            Ok(_) => msg.set_text_content(Some("a frequency must be positive (rad/s)")),
            Err(e) => msg.set_text_content(Some(&e)),
        };
        let go = Rc::new(go);
        let g1 = go.clone();
        dom::on(&btn, "click", move |_| g1())?;
        dom::on(&inp, "keydown", move |e| {
            if e.dyn_ref::<web_sys::KeyboardEvent>().is_some_and(|k| k.key() == "Enter") {
                go();
            }
        })?;
        Ok(())
    }

    fn save_rows(&self) {
        let (id, rows) = (self.model.spec.id.clone(), self.opts.rows.clone());
        self.state.update(|p| {
            p.rows.insert(id, rows);
        });
    }
}

fn scene_at(s: &AnimCtl) -> Option<crate::plot::beam::Scene> {
    let d = s.data.as_ref()?;
    let k = d.t.partition_point(|&t| t < s.at).min(d.t.len().saturating_sub(1));
    Some(crate::plot::beam::Scene {
        angle: d.angle.get(k).copied().unwrap_or(0.0),
        position: d.position.get(k).copied().unwrap_or(0.0),
        beam_length: d.beam_length,
        ball_radius: d.ball_radius,
        target: s.target,
        time: d.t.get(k).copied().unwrap_or(0.0),
    })
}

fn draw_scene(a: &Rc<RefCell<AnimCtl>>) -> Res<()> {
    let s = a.borrow();
    let Some(scene) = scene_at(&s) else { return Ok(()) };
    let scale = dom::device_pixel_ratio();
    let css_w = f64::from(s.canvas.client_width()).max(240.0);
    let (w, h) = ((css_w * scale).round() as u32, (css_w * 0.32 * scale).round() as u32);
    if s.canvas.width() != w || s.canvas.height() != h {
        s.canvas.set_width(w);
        s.canvas.set_height(h);
    }
    let ctx = s
        .canvas
        .get_context("2d")?
        .ok_or("no 2D context")?
        .dyn_into::<web_sys::CanvasRenderingContext2d>()
        .map_err(|_| Fail("no 2D context".into()))?;
    let ops = crate::plot::beam::draw((w, h), Box::new(CanvasMeasure(ctx)), &scene, scale)?;
    crate::plot::paint(&s.canvas, &ops)?;
    Ok(())
}

/// Plays the animation in real time until its end or a pause.
fn animate(a: Rc<RefCell<AnimCtl>>) {
    let a2 = a.clone();
    let _ = dom::next_frame(move || {
        let keep = {
            let mut s = a2.borrow_mut();
            if !s.playing {
                return;
            }
            let end = s.data.as_ref().and_then(|d| d.t.last().copied()).unwrap_or(0.0);
            s.at = ((dom::now_ms() - s.started_ms) / 1000.0).min(end);
            if s.at >= end {
                s.playing = false;
            }
            s.playing
        };
        let _ = draw_scene(&a2);
        if keep {
            animate(a2);
        }
    });
    let _ = a;
}
