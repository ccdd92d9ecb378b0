//! The chart widget: a canvas with its plot, an overlay canvas for the interaction, and a
//! toolbar. Every figure draws through it.
//!
//! - Hover shows a data tip at the nearest sample; a click pins it; Shift-click a second point
//!   shows Δx and Δy between the two pins; a click on empty space clears the pins.
//! - Dragging a box zooms into it; double-click or "Reset zoom" returns to the full view.
//! - "log x" and "log y" switch an axis between linear and logarithmic, offered only where a
//!   log axis means something: when no value on that axis is negative (zeros are left out).
//! - "PNG", "SVG" and "CSV" export what is shown (the CSV holds every sample, not the
//!   decimated line).
//! - New data is drawn at the next animation frame, once, however many times it was set.
//! - A chart with no data shows a one-line placeholder instead of an empty frame.
//! - The canvas's `aria-label` says what the chart shows (title, axes, series, what is marked,
//!   and the figure's numbers); the widget's `data-labels` attribute lists the label boxes the
//!   drawing placed, in CSS pixels, for the browser tests.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlCanvasElement, MouseEvent};

use crate::dom::{self, Fail, Res};
use crate::plot::backend::CanvasMeasure;
use crate::plot::format;
use crate::plot::overlay::{Overlay, Tip};
use crate::plot::{self, Chart, Frame, Item, Placed, ToRgb, View};

/// A point of a series the pointer is on.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Hit {
    series: usize,
    x: f64,
    y: f64,
}

/// The chart widget.
pub struct ChartView {
    pub root: Element,
    /// The canvases, and the toolbar: hidden while there is no data.
    stack: Element,
    bar: Element,
    /// Shown instead while there is no data.
    empty: Element,
    /// Said after the chart's own description (the figure's numbers).
    summary: String,
    canvas: HtmlCanvasElement,
    overlay: HtmlCanvasElement,
    chart: Chart,
    zoom: Option<View>,
    frame: Option<Frame>,
    scale: f64,
    hover: Option<Hit>,
    pins: Vec<Hit>,
    drag: Option<((f64, f64), (f64, f64))>,
    pending: bool,
    /// Height over width of the plot.
    aspect: f64,
    /// File name stem for exports.
    name: String,
    /// The student's choice of axis scales (`None`: as the figure draws it).
    log: [Option<bool>; 2],
    log_buttons: [Element; 2],
    /// New data waits for [`ChartView::draw_pending`].
    dirty: bool,
    draws: u32,
}

impl std::fmt::Debug for ChartView {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChartView").field("name", &self.name).field("draws", &self.draws).finish()
    }
}

pub type ViewRef = Rc<RefCell<ChartView>>;

fn canvas_el(class: &str) -> Res<HtmlCanvasElement> {
    dom::el("canvas", class)?.dyn_into::<HtmlCanvasElement>().map_err(|_| Fail("no canvas".into()))
}

fn context(c: &HtmlCanvasElement) -> Res<web_sys::CanvasRenderingContext2d> {
    c.get_context("2d")?
        .ok_or("no 2D context")?
        .dyn_into::<web_sys::CanvasRenderingContext2d>()
        .map_err(|_| Fail("no 2D context".into()))
}

impl ChartView {
    /// Creates the widget at the end of `parent`. `name` names exported files.
    pub fn new(parent: &Element, name: &str, aspect: f64) -> Res<ViewRef> {
        let root = dom::el("div", "lb-chart")?;
        let stack = dom::el("div", "lb-chart-stack")?;
        let canvas = canvas_el("lb-plot")?;
        canvas.set_attribute("role", "img")?;
        let overlay = canvas_el("lb-overlay")?;
        overlay.set_attribute("aria-hidden", "true")?;
        stack.append_child(&canvas)?;
        stack.append_child(&overlay)?;
        root.append_child(&stack)?;
        let bar = dom::el("div", "lb-chart-tools")?;
        let reset = dom::button("Reset zoom", "lb-btn lb-btn-reset")?;
        let png = dom::button("PNG", "lb-btn lb-btn-png")?;
        let svg = dom::button("SVG", "lb-btn lb-btn-svg")?;
        let csv = dom::button("CSV", "lb-btn lb-btn-csv")?;
        let log_x = dom::button("log x", "lb-btn lb-btn-logx")?;
        let log_y = dom::button("log y", "lb-btn lb-btn-logy")?;
        for b in [&log_x, &log_y] {
            b.set_attribute("aria-pressed", "false")?;
            dom::set_hidden(b, true)?;
        }
        for b in [&reset, &log_x, &log_y, &png, &svg, &csv] {
            bar.append_child(b)?;
        }
        let help = dom::text_el(
            "span",
            "lb-chart-help",
            "hover: read values · click: pin · shift-click: Δ · drag: zoom",
        )?;
        bar.append_child(&help)?;
        root.append_child(&bar)?;
        let empty =
            dom::text_el("p", "lb-chart-empty", "The chart appears here once there is data.")?;
        root.append_child(&empty)?;
        parent.append_child(&root)?;
        let this = Rc::new(RefCell::new(ChartView {
            root,
            stack,
            bar,
            empty,
            summary: String::new(),
            canvas,
            overlay: overlay.clone(),
            chart: Chart::new("", plot::Axis::linear("", ""), plot::Axis::linear("", "")),
            zoom: None,
            frame: None,
            scale: 1.0,
            hover: None,
            pins: Vec::new(),
            drag: None,
            pending: false,
            aspect,
            name: name.to_string(),
            log: [None, None],
            log_buttons: [log_x.clone(), log_y.clone()],
            dirty: false,
            draws: 0,
        }));
        this.borrow().show_empty(true)?;
        Self::wire(&this, &overlay, &reset, &png, &svg, &csv)?;
        for (axis, b) in [log_x, log_y].into_iter().enumerate() {
            let t = this.clone();
            dom::on(&b, "click", move |_| ChartView::toggle_log(&t, axis))?;
        }
        Ok(this)
    }

    fn wire(
        this: &ViewRef,
        overlay: &HtmlCanvasElement,
        reset: &Element,
        png: &Element,
        svg: &Element,
        csv: &Element,
    ) -> Res<()> {
        let t = this.clone();
        dom::on(overlay, "pointermove", move |e| {
            if let Some(m) = e.dyn_ref::<MouseEvent>() {
                let _ = t.borrow_mut().pointer_move(m);
            }
        })?;
        let t = this.clone();
        dom::on(overlay, "pointerdown", move |e| {
            if let Some(m) = e.dyn_ref::<MouseEvent>() {
                if m.button() != 0 {
                    return;
                }
                let mut v = t.borrow_mut();
                let p = v.device_px(m);
                v.drag = Some((p, p));
            }
        })?;
        let t = this.clone();
        dom::on(overlay, "pointerup", move |e| {
            if let Some(m) = e.dyn_ref::<MouseEvent>() {
                let redraw = t.borrow_mut().pointer_up(m);
                if redraw {
                    ChartView::request_draw(&t);
                }
            }
        })?;
        let t = this.clone();
        dom::on(overlay, "pointerleave", move |_| {
            let mut v = t.borrow_mut();
            v.hover = None;
            v.drag = None;
            let _ = v.draw_overlay();
        })?;
        let t = this.clone();
        dom::on(overlay, "dblclick", move |_| {
            t.borrow_mut().zoom = None;
            ChartView::request_draw(&t);
        })?;
        let t = this.clone();
        dom::on(reset, "click", move |_| {
            t.borrow_mut().zoom = None;
            ChartView::request_draw(&t);
        })?;
        let t = this.clone();
        dom::on(png, "click", move |_| {
            let _ = t.borrow().export_png();
        })?;
        let t = this.clone();
        dom::on(svg, "click", move |_| {
            let _ = t.borrow().export_svg();
        })?;
        let t = this.clone();
        dom::on(csv, "click", move |_| {
            let v = t.borrow();
            let _ = dom::download_bytes(
                &format!("{}.csv", v.name),
                "text/csv",
                csv_of(&v.chart).as_bytes(),
            );
        })?;
        Ok(())
    }

    /// The line shown while the chart has no data: what will appear.
    pub fn set_placeholder(&self, text: &str) {
        self.empty.set_text_content(Some(text));
    }

    /// Text said after the chart's own description: the figure's numbers.
    pub fn set_summary(this: &ViewRef, text: String) {
        this.borrow_mut().summary = text;
    }

    /// Shows the placeholder instead of the canvases and the toolbar, or the other way round.
    fn show_empty(&self, empty: bool) -> Res<()> {
        dom::set_hidden(&self.stack, empty)?;
        dom::set_hidden(&self.bar, empty)?;
        dom::set_hidden(&self.empty, !empty)
    }

    /// Replaces the data and schedules a draw. Zoom and pins stay; pins follow their series.
    pub fn set_chart(this: &ViewRef, chart: Chart) {
        Self::set_data(this, chart);
        this.borrow_mut().pending = false;
        Self::request_draw(this);
    }

    /// Replaces the data without scheduling a draw: the owner draws it with
    /// [`ChartView::draw_pending`] in its own animation frame (a figure draws all its charts
    /// in one frame).
    pub fn set_data(this: &ViewRef, mut chart: Chart) {
        {
            let mut v = this.borrow_mut();
            v.apply_scales(&mut chart);
            let same_axes = v.chart.x == chart.x && v.chart.y.label == chart.y.label;
            if !same_axes {
                v.zoom = None;
                v.pins.clear();
            }
            v.chart = chart;
            let pins: Vec<Hit> = v.pins.iter().filter_map(|p| v.snap(p.series, p.x)).collect();
            v.pins = pins;
            v.hover = None;
            v.dirty = true;
            let _ = v.show_empty(!has_data(&v.chart));
        }
    }

    /// Applies the student's scale choices to a new chart (where the data allow a log axis)
    /// and shows the toggles that apply.
    fn apply_scales(&self, chart: &mut Chart) {
        let axes = [&mut chart.x, &mut chart.y];
        for (k, axis) in axes.into_iter().enumerate() {
            let values = chart.series.iter().flat_map(|s| s.points.iter()).map(|p| match k {
                0 => p.0,
                _ => p.1,
            });
            let can_log = axis.scale == plot::Scale::Log || loggable(values);
            let log = match self.log.get(k).copied().flatten() {
                Some(want) => want && can_log,
                None => axis.scale == plot::Scale::Log,
            };
            if can_log {
                axis.scale = if log { plot::Scale::Log } else { plot::Scale::Linear };
                // A fixed range set for one scale may not suit the other.
                if log && axis.range.is_some_and(|(lo, _)| lo <= 0.0) {
                    axis.range = None;
                }
            }
            if let Some(b) = self.log_buttons.get(k) {
                let _ = dom::set_hidden(b, !can_log);
                let _ = b.set_attribute("aria-pressed", if log { "true" } else { "false" });
            }
        }
    }

    /// Switches axis `k` (0 for x, 1 for y) between linear and log, and redraws.
    fn toggle_log(this: &ViewRef, k: usize) {
        let chart = {
            let mut v = this.borrow_mut();
            let now = if k == 0 { v.chart.x.scale } else { v.chart.y.scale };
            if let Some(choice) = v.log.get_mut(k) {
                *choice = Some(now != plot::Scale::Log);
            }
            v.zoom = None;
            v.chart.clone()
        };
        Self::set_chart(this, chart);
    }

    /// Draws now if new data is waiting.
    pub fn draw_pending(this: &ViewRef) -> Res<()> {
        let mut v = this.borrow_mut();
        if !std::mem::replace(&mut v.dirty, false) {
            return Ok(());
        }
        v.draw_now()
    }

    /// The chart being shown.
    pub fn chart(&self) -> &Chart {
        &self.chart
    }

    /// Draws at the next animation frame (once, however often it is asked).
    pub fn request_draw(this: &ViewRef) {
        if std::mem::replace(&mut this.borrow_mut().pending, true) {
            return;
        }
        let t = this.clone();
        let scheduled = dom::next_frame(move || {
            let mut v = t.borrow_mut();
            v.pending = false;
            v.dirty = false;
            if let Err(e) = v.draw_now() {
                web_sys::console::warn_1(&format!("chart `{}`: {e}", v.name).into());
            }
        });
        if scheduled.is_err() {
            this.borrow_mut().pending = false;
        }
    }

    /// Draws the chart now.
    pub fn draw_now(&mut self) -> Res<()> {
        self.draws = self.draws.wrapping_add(1);
        self.root.set_attribute("data-draws", &self.draws.to_string())?;
        if !has_data(&self.chart) {
            self.frame = None;
            self.root.set_attribute("data-labels", "[]")?;
            return self.show_empty(true);
        }
        self.show_empty(false)?;
        let css_w = f64::from(self.root.client_width()).max(240.0);
        let css_h = (css_w * self.aspect).clamp(160.0, 520.0);
        self.scale = dom::device_pixel_ratio();
        let w = (css_w * self.scale).round() as u32;
        let h = (css_h * self.scale).round() as u32;
        for c in [&self.canvas, &self.overlay] {
            if c.width() != w || c.height() != h {
                c.set_width(w);
                c.set_height(h);
            }
        }
        let view = self.zoom.unwrap_or_else(|| View::fit(&self.chart));
        let ctx = context(&self.canvas)?;
        let d = plot::draw(&self.chart, &view, self.scale, (w, h), Box::new(CanvasMeasure(ctx)))?;
        plot::paint(&self.canvas, &d.ops)?;
        self.frame = Some(d.frame);
        // The figure's numbers say what the labels say, and more.
        let mut label = self.chart.describe(self.summary.is_empty());
        if !self.summary.is_empty() {
            label.push(' ');
            label.push_str(&self.summary);
            label.push('.');
        }
        self.canvas.set_attribute("aria-label", &label)?;
        self.root.set_attribute("data-labels", &labels_json(&d.labels, self.scale))?;
        self.draw_overlay()
    }

    fn device_px(&self, m: &MouseEvent) -> (f64, f64) {
        let cw = f64::from(self.overlay.client_width()).max(1.0);
        let k = f64::from(self.overlay.width()) / cw;
        (float(m.offset_x()) * k, float(m.offset_y()) * k)
    }

    /// The sample of series `i` nearest to `x` (for pins after new data).
    fn snap(&self, i: usize, x: f64) -> Option<Hit> {
        let s = self.chart.series.get(i)?;
        let p = s
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()))?;
        Some(Hit { series: i, x: p.0, y: p.1 })
    }

    /// The sample the pointer is on: for series in time or frequency order, the sample
    /// nearest in x on the series nearest in y (a data cursor that follows the curve); for
    /// scattered points (poles, measured rows), the nearest point within reach.
    fn hit(&self, at: (f64, f64)) -> Option<Hit> {
        let f = self.frame?;
        if !f.contains(at.0, at.1) {
            return None;
        }
        let reach = 40.0 * self.scale;
        let mut best: Option<(f64, Hit)> = None;
        let mut consider = |d: f64, h: Hit| {
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, h));
            }
        };
        for (i, s) in self.chart.series.iter().enumerate() {
            let sorted = matches!(s.style, plot::Style::Line | plot::Style::Dashed)
                && plot::decimate::is_sorted_by_x(&s.points);
            if sorted {
                let (x, _) = f.from_px(at.0, at.1);
                let k = s.points.partition_point(|p| p.0 < x);
                let near = [k.saturating_sub(1), k.min(s.points.len().saturating_sub(1))];
                let Some(&(px, py)) = near
                    .iter()
                    .filter_map(|&j| s.points.get(j))
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()))
                else {
                    continue;
                };
                let (qx, qy) = f.to_px(px, py);
                if qx.is_finite() && qy.is_finite() && f.contains(qx, qy) {
                    consider((qy - at.1).abs(), Hit { series: i, x: px, y: py });
                }
            } else {
                for &(x, y) in &s.points {
                    let (qx, qy) = f.to_px(x, y);
                    if !(qx.is_finite() && qy.is_finite() && f.contains(qx, qy)) {
                        continue;
                    }
                    let d = ((qx - at.0).powi(2) + (qy - at.1).powi(2)).sqrt();
                    if d <= reach {
                        consider(d, Hit { series: i, x, y });
                    }
                }
            }
        }
        best.map(|(_, h)| h)
    }

    fn pointer_move(&mut self, m: &MouseEvent) -> Res<()> {
        let p = self.device_px(m);
        if let Some((a, _)) = self.drag {
            self.drag = Some((a, p));
        }
        self.hover = self.hit(p);
        self.draw_overlay()
    }

    /// Ends a drag: a box zooms, a click pins. Returns whether the plot must be redrawn.
    fn pointer_up(&mut self, m: &MouseEvent) -> bool {
        let p = self.device_px(m);
        let Some((a, _)) = self.drag.take() else { return false };
        let min = 8.0 * self.scale;
        if let Some(f) = self.frame
            && (p.0 - a.0).abs() > min
            && (p.1 - a.1).abs() > min
        {
            let (x0, y0) = f.from_px(a.0.min(p.0).max(f.left), a.1.max(p.1).min(f.bottom));
            let (x1, y1) = f.from_px(a.0.max(p.0).min(f.right), a.1.min(p.1).max(f.top));
            if x1 > x0 && y1 > y0 && x0.is_finite() && y1.is_finite() {
                self.zoom = Some(View { x: (x0, x1), y: (y0, y1) });
                self.hover = None;
                return true;
            }
        }
        match self.hit(p) {
            Some(h) if m.shift_key() && !self.pins.is_empty() => {
                self.pins.truncate(1);
                self.pins.push(h);
            }
            Some(h) => self.pins = vec![h],
            None => self.pins.clear(),
        }
        let _ = self.draw_overlay();
        false
    }

    fn tip_lines(&self, h: &Hit) -> Vec<String> {
        let c = &self.chart;
        let name = c.series.get(h.series).map(|s| s.name.clone()).unwrap_or_default();
        let axis = |a: &plot::Axis, v: f64| {
            let label = if a.label.is_empty() { "value".to_string() } else { a.label.clone() };
            let unit = if a.unit.is_empty() { String::new() } else { format!(" {}", a.unit) };
            format!("{label} = {}{unit}", format::num(v, 4))
        };
        let mut lines = Vec::new();
        if !name.is_empty() {
            lines.push(name);
        }
        lines.push(axis(&c.x, h.x));
        lines.push(axis(&c.y, h.y));
        lines
    }

    fn tip(&self, h: &Hit, f: &Frame) -> Tip {
        let colour = self
            .chart
            .series
            .get(h.series)
            .map(|s| s.colour.to_rgb())
            .unwrap_or(plotters::style::BLACK);
        Tip { at: f.to_px(h.x, h.y), colour, lines: self.tip_lines(h) }
    }

    fn draw_overlay(&self) -> Res<()> {
        let ctx = context(&self.overlay)?;
        ctx.clear_rect(0.0, 0.0, f64::from(self.overlay.width()), f64::from(self.overlay.height()));
        let Some(f) = self.frame else { return Ok(()) };
        let mut o = Overlay {
            hover: self.hover.map(|h| self.tip(&h, &f)),
            pinned: self.pins.iter().map(|h| self.tip(h, &f)).collect(),
            ..Overlay::default()
        };
        if let [a, b] = self.pins.as_slice() {
            let unit = |u: &str| if u.is_empty() { String::new() } else { format!(" {u}") };
            o.delta = Some((
                f.to_px(a.x, a.y),
                f.to_px(b.x, b.y),
                vec![
                    format!(
                        "Δ{} = {}{}",
                        short(&self.chart.x.label),
                        format::num(b.x - a.x, 4),
                        unit(&self.chart.x.unit)
                    ),
                    format!(
                        "Δ{} = {}{}",
                        short(&self.chart.y.label),
                        format::num(b.y - a.y, 4),
                        unit(&self.chart.y.unit)
                    ),
                ],
            ));
        }
        if let Some((a, b)) = self.drag
            && (a.0 - b.0).abs() > 2.0
        {
            o.zoom_box = Some((a, b));
        }
        if o == Overlay::default() {
            return Ok(());
        }
        let size = (self.overlay.width(), self.overlay.height());
        let ops = plot::overlay::draw(size, Box::new(CanvasMeasure(ctx)), &f, &o, self.scale)?;
        plot::paint(&self.overlay, &ops)?;
        Ok(())
    }

    /// The plot as a PNG data URL (for the report page).
    pub fn png_data_url(&self) -> Res<String> {
        Ok(self.canvas.to_data_url_with_type("image/png")?)
    }

    fn export_png(&self) -> Res<()> {
        let url = self.png_data_url()?;
        let a: web_sys::HtmlAnchorElement =
            dom::el("a", "")?.dyn_into().map_err(|_| Fail("no <a>".into()))?;
        a.set_href(&url);
        a.set_download(&format!("{}.png", self.name));
        let body = dom::document()?.body().ok_or("no body")?;
        body.append_child(&a)?;
        a.click();
        a.remove();
        Ok(())
    }

    fn export_svg(&self) -> Res<()> {
        let view = self.zoom.unwrap_or_else(|| View::fit(&self.chart));
        let w = (f64::from(self.canvas.width()) / self.scale).round() as u32;
        let h = (f64::from(self.canvas.height()) / self.scale).round() as u32;
        let measure = Box::new(CanvasMeasure(context(&self.overlay)?));
        let svg = plot::to_svg_with(&self.chart, &view, w.max(200), h.max(120), measure)?;
        let result =
            dom::download_bytes(&format!("{}.svg", self.name), "image/svg+xml", svg.as_bytes());
        // The overlay's context measured the text: repaint it.
        let _ = self.draw_overlay();
        result
    }
}

/// Whether the chart has a finite sample to show.
fn has_data(chart: &Chart) -> bool {
    chart.series.iter().any(|s| s.points.iter().any(|p| p.0.is_finite() && p.1.is_finite()))
}

/// The label boxes as JSON, in CSS pixels: `[{"item":"label","i":2,"x":…,"y":…,"w":…,"h":…,
/// "side":false,"cover":…}, …]`, where `item` is `label` (annotation `i`'s label or note),
/// `legend` or `marker` (the numbered marker of annotation `i`), and `cover` the largest share
/// of one trace's samples under the box.
fn labels_json(labels: &[Placed], scale: f64) -> String {
    let mut out = String::from("[");
    for (k, p) in labels.iter().enumerate() {
        let (item, i) = match p.item {
            Item::Label(i) => ("label", i),
            Item::Legend => ("legend", 0),
            Item::Marker(i) => ("marker", i),
        };
        let r = &p.rect;
        out.push_str(&format!(
            "{}{{\"item\":\"{item}\",\"i\":{i},\"x\":{:.2},\"y\":{:.2},\"w\":{:.2},\"h\":{:.2},\"side\":{},\"cover\":{:.4}}}",
            if k == 0 { "" } else { "," },
            r.left / scale,
            r.top / scale,
            r.width() / scale,
            r.height() / scale,
            p.side,
            p.cover,
        ));
    }
    out.push(']');
    out
}

/// `offsetX` is an `i32` in web-sys's stable API and an `f64` behind its unstable-API gate,
/// which the wasm build enables for Web Serial.
fn float<T: Into<f64>>(v: T) -> f64 {
    v.into()
}

/// Whether values can be shown on a log axis: some are positive and none is negative (zeros,
/// such as a step response's start, are left out of the plot).
fn loggable(values: impl Iterator<Item = f64>) -> bool {
    let mut positive = false;
    for v in values.filter(|v| v.is_finite()) {
        if v < 0.0 {
            return false;
        }
        positive |= v > 0.0;
    }
    positive
}

/// The first word of an axis label's last part, for Δ labels: "time t" → "t".
fn short(label: &str) -> String {
    label.split_whitespace().last().unwrap_or("").to_string()
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The chart's data as CSV: one x column and one column per series when every series has the
/// same x values, else one row per sample with the series name.
pub fn csv_of(chart: &Chart) -> String {
    let x_title = chart.x.title();
    let y_unit = |name: &str| {
        if chart.y.unit.is_empty() {
            name.to_string()
        } else {
            format!("{name} ({})", chart.y.unit)
        }
    };
    let mut out = String::new();
    let first = chart.series.first();
    let shared = first.is_some_and(|f| {
        chart.series.iter().all(|s| {
            s.points.len() == f.points.len()
                && s.points.iter().zip(&f.points).all(|(a, b)| a.0.to_bits() == b.0.to_bits())
        })
    });
    if let (true, Some(f)) = (shared, first) {
        let mut head = vec![csv_field(&x_title)];
        head.extend(chart.series.iter().map(|s| csv_field(&y_unit(&s.name))));
        out.push_str(&head.join(","));
        out.push('\n');
        for (k, p) in f.points.iter().enumerate() {
            let mut row = vec![format::csv(p.0)];
            for s in &chart.series {
                row.push(s.points.get(k).map(|q| format::csv(q.1)).unwrap_or_default());
            }
            out.push_str(&row.join(","));
            out.push('\n');
        }
    } else {
        out.push_str(&format!("series,{},{}\n", csv_field(&x_title), csv_field(&chart.y.title())));
        for s in &chart.series {
            for p in &s.points {
                out.push_str(&format!(
                    "{},{},{}\n",
                    csv_field(&s.name),
                    format::csv(p.0),
                    format::csv(p.1)
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::plot::{Axis, Colour, Series};

    #[test]
    fn csv_is_wide_when_series_share_x() {
        let mut c = Chart::new("t", Axis::linear("time t", "s"), Axis::linear("ω", "rad/s"));
        c.series.push(Series::line("model", Colour::Blue, vec![(0.0, 0.0), (0.1, 1.5)]));
        c.series.push(Series::line("input, V", Colour::Orange, vec![(0.0, 7.0), (0.1, 7.0)]));
        assert_eq!(csv_of(&c), "time t (s),model (rad/s),\"input, V (rad/s)\"\n0,0,7\n0.1,1.5,7\n");
    }

    #[test]
    fn csv_is_long_otherwise() {
        let mut c = Chart::new("t", Axis::log("ω", "rad/s"), Axis::linear("|G|", "dB"));
        c.series.push(Series::line("model", Colour::Blue, vec![(1.0, 0.0), (10.0, -3.0)]));
        c.series.push(Series::line("rows", Colour::Orange, vec![(2.0, f64::NAN)]));
        assert_eq!(csv_of(&c), "series,ω (rad/s),|G| (dB)\nmodel,1,0\nmodel,10,-3\nrows,2,\n");
    }

    #[test]
    fn log_axes_need_non_negative_data() {
        assert!(loggable([0.0, 0.5, 2.42].into_iter()), "a step response from rest");
        assert!(loggable([1.0, f64::NAN, 3.0].into_iter()), "gaps do not count");
        assert!(!loggable([1.0, -0.1].into_iter()), "a sine wave");
        assert!(!loggable([0.0, 0.0].into_iter()), "nothing to show");
        assert!(!loggable(std::iter::empty()));
    }

    #[test]
    fn short_labels() {
        assert_eq!(short("time t"), "t");
        assert_eq!(short(""), "");
    }
}
