//! Charts: a description of what to draw, and its drawing with plotters.
//!
//! This module draws and never computes a model: a [`Chart`] arrives with its data, and
//! [`draw`] turns it into pixels on any plotters backend (the page's canvas, or an SVG string
//! for export). The figure modules build charts; the `view` widget owns the canvas, the data
//! tips and the zoom.
//!
//! Conventions:
//! - every size given to [`draw`] is in CSS pixels times `scale` (the device pixel ratio), so a
//!   chart is crisp on high-DPI screens and the same code exports an SVG at scale 1;
//! - plotters draws the frame: caption, axes, ticks, grid and axis titles. Series, annotations
//!   and the legend are mapped to pixels here, decimated to the pixel width, clipped to the
//!   plotting area and drawn as paths;
//! - non-finite samples break a line rather than end it.

pub mod backend;
pub mod beam;
pub mod decimate;
pub mod overlay;

use plotters::coord::Shift;
use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, Pos, VPos};

// The chart model comes from the figures crate; this module only draws it.
pub use loopbook_figures::chart::*;
pub use loopbook_figures::layout::{self, Item, Layout, Placed, Rect};
pub use loopbook_figures::palette::Colour;
pub use loopbook_figures::{format, palette};

/// A palette colour as plotters takes it.
pub trait ToRgb {
    /// The plotters colour.
    fn to_rgb(self) -> RGBColor;
}

impl ToRgb for Colour {
    fn to_rgb(self) -> RGBColor {
        let (r, g, b) = self.rgb();
        RGBColor(r, g, b)
    }
}

/// A drawing failure, as text (they come from the canvas and are not the student's doing).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "drawing failed: {}", self.0)
    }
}

/// With `Display`, not `Debug`: a `{:?}` here was the module's only `Debug` formatting of text,
/// and linked the escaping of `str` and `char` with their Unicode tables.
fn err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError(format!("{e}"))
}

/// The charts' typeface. Given as the enum rather than the string "sans-serif": plotters turns a
/// family name into its enum with `str::to_lowercase`, which would link Unicode case tables
/// (about 18 KB) into the wasm module for this one word.
pub(crate) const FONT: plotters::style::FontFamily<'static> =
    plotters::style::FontFamily::SansSerif;

/// The drawing area every chart is drawn on.
pub(crate) type Area = DrawingArea<backend::Recorder, Shift>;

/// A chart drawn into a list of operations, where its plotting area landed and the boxes of
/// its labels.
#[derive(Debug, Clone)]
pub struct Drawing {
    pub ops: Vec<backend::Op>,
    pub frame: Frame,
    /// Every label box drawn (annotation labels, notes, the legend, side-list markers), as
    /// the layout placed them.
    pub labels: Vec<Placed>,
}

/// Draws `chart` showing `view` on a `size` pixel surface, with every size multiplied by
/// `scale`. Either axis may be logarithmic. The labels go where [`layout::layout`] puts them.
pub fn draw(
    chart: &Chart,
    view: &View,
    scale: f64,
    size: (u32, u32),
    measure: Box<dyn backend::TextMeasure>,
) -> Result<Drawing, PlotError> {
    let (rec, ops) = backend::Recorder::new(size, measure);
    let root = rec.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    // Where the plot lands with no room made for a side list: plotters lays out the caption
    // and the axes' areas; what it drew meanwhile (the caption) is dropped.
    let mark = ops.borrow().len();
    let base = frame_in(&root, chart, view, scale, 0, false)?;
    ops.borrow_mut().truncate(mark);
    let measure = |t: &str, size: f64| measure_w(&root, t, size);
    let canvas = (f64::from(size.0), f64::from(size.1));
    let lay = layout::layout(chart, &base, canvas, scale, &measure);
    // The reserve is whole pixels, so plotters' plotting area is the layout's frame.
    let frame = frame_in(&root, chart, view, scale, lay.reserve as u32, true)?;
    draw_data(&root, chart, &frame, &lay, scale)?;
    root.present().map_err(err)?;
    drop(root);
    let ops = ops.take();
    Ok(Drawing { ops, frame, labels: lay.boxes })
}

/// Plays a drawing onto a canvas element (its size is the canvas's pixel size).
pub fn paint(canvas: &web_sys::HtmlCanvasElement, ops: &[backend::Op]) -> Result<(), PlotError> {
    let mut b = plotters_canvas::CanvasBackend::with_canvas_object(canvas.clone())
        .ok_or_else(|| PlotError("the canvas has no 2D context".into()))?;
    backend::replay(ops, &mut b).map_err(err)
}

fn px(v: f64, scale: f64) -> u32 {
    (v * scale).round().max(0.0) as u32
}

/// One plotters coordinate type for both scales. plotters gives each scale its own type, and
/// the frame drawing below is generic over both axes' types: with one type it is compiled once
/// instead of once per combination (four, with a log y axis), which keeps the wasm small. The
/// mapping and the tick choice are plotters' own.
enum AxisCoord {
    Linear(RangedCoordf64),
    Log(LogCoord<f64>),
}

impl AxisCoord {
    fn new(scale: Scale, (lo, hi): (f64, f64)) -> AxisCoord {
        match scale {
            Scale::Linear => AxisCoord::Linear((lo..hi).into()),
            Scale::Log => AxisCoord::Log((lo..hi).log_scale().into()),
        }
    }
}

impl Ranged for AxisCoord {
    // The tick labels always come from `format`, through the mesh's label formatters.
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        match self {
            AxisCoord::Linear(c) => c.map(value, limit),
            AxisCoord::Log(c) => c.map(value, limit),
        }
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        match self {
            AxisCoord::Linear(c) => c.key_points(hint),
            AxisCoord::Log(c) => c.key_points(hint),
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        match self {
            AxisCoord::Linear(c) => c.range(),
            AxisCoord::Log(c) => c.range(),
        }
    }
}

/// The axes, grid, ticks, caption and axis titles, by plotters, with `reserve` pixels kept
/// free under the x axis (for the side list of labels). Returns the plotting area; with
/// `mesh` false it only lays the chart out.
fn frame_in(
    root: &Area,
    chart: &Chart,
    view: &View,
    scale: f64,
    reserve: u32,
    mesh: bool,
) -> Result<Frame, PlotError> {
    let mut builder = ChartBuilder::on(root);
    builder
        .margin_top(px(8.0, scale))
        .margin_right(px(16.0, scale))
        .margin_left(px(6.0, scale))
        .margin_bottom(px(4.0, scale) + reserve)
        .x_label_area_size(px(42.0, scale))
        .y_label_area_size(px(62.0, scale));
    if !chart.title.is_empty() {
        builder.caption(&chart.title, (FONT, 15.0 * scale).into_font().color(&BLACK));
    }
    let xr = AxisCoord::new(chart.x.scale, view.x);
    let yr = AxisCoord::new(chart.y.scale, view.y);
    let mut cc = builder.build_cartesian_2d(xr, yr).map_err(err)?;
    let (xs, ys) = cc.plotting_area().get_pixel_range();
    let frame = Frame {
        left: f64::from(xs.start),
        right: f64::from(xs.end - 1),
        top: f64::from(ys.start),
        bottom: f64::from(ys.end - 1),
        view: *view,
        x_scale: chart.x.scale,
        y_scale: chart.y.scale,
    };
    if !mesh {
        return Ok(frame);
    }
    let x_step = (view.x.1 - view.x.0) / 8.0;
    let y_step = (view.y.1 - view.y.0) / 6.0;
    let x_log = chart.x.scale == Scale::Log;
    let y_log = chart.y.scale == Scale::Log;
    let x_fmt = move |v: &f64| if x_log { format::num(*v, 3) } else { format::tick(*v, x_step) };
    let y_fmt = move |v: &f64| if y_log { format::num(*v, 3) } else { format::tick(*v, y_step) };
    let grey = RGBColor(0, 0, 0);
    cc.configure_mesh()
        .x_desc(chart.x.title())
        .y_desc(chart.y.title())
        .x_labels(9)
        .y_labels(7)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, 12.0 * scale).into_font().color(&RGBColor(0x33, 0x33, 0x33)))
        .axis_desc_style((FONT, 13.0 * scale).into_font().color(&BLACK))
        .bold_line_style(grey.mix(0.14).stroke_width(px(1.0, scale).max(1)))
        .light_line_style(grey.mix(0.05).stroke_width(px(1.0, scale).max(1)))
        .axis_style(grey.mix(0.6).stroke_width(px(1.0, scale).max(1)))
        .set_all_tick_mark_size(px(4.0, scale))
        .draw()
        .map_err(err)?;
    Ok(frame)
}

/// Clips the segment `a`–`b` to the rectangle (Liang–Barsky). `None` when it misses.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    r: (f64, f64, f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (l, t, rt, bt) = r;
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut u0, mut u1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - l), (dx, rt - a.0), (-dy, a.1 - t), (dy, bt - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let u = q / p;
            if p < 0.0 {
                u0 = u0.max(u);
            } else {
                u1 = u1.min(u);
            }
            if u0 > u1 {
                return None;
            }
        }
    }
    Some(((a.0 + u0 * dx, a.1 + u0 * dy), (a.0 + u1 * dx, a.1 + u1 * dy)))
}

/// Splits a pixel polyline into the runs that lie inside the rectangle.
pub(crate) fn clip_polyline(
    points: &[(f64, f64)],
    r: (f64, f64, f64, f64),
) -> Vec<Vec<(i32, i32)>> {
    let mut runs: Vec<Vec<(i32, i32)>> = Vec::new();
    let mut current: Vec<(i32, i32)> = Vec::new();
    let ip = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    let mut prev: Option<(f64, f64)> = None;
    for &p in points {
        if !(p.0.is_finite() && p.1.is_finite()) {
            if current.len() > 1 {
                runs.push(std::mem::take(&mut current));
            }
            current.clear();
            prev = None;
            continue;
        }
        if let Some(a) = prev {
            match clip_segment(a, p, r) {
                Some((c0, c1)) => {
                    let c0i = ip(c0);
                    if current.last() != Some(&c0i) {
                        if current.len() > 1 {
                            runs.push(std::mem::take(&mut current));
                        }
                        current.clear();
                        current.push(c0i);
                    }
                    let c1i = ip(c1);
                    if current.last() != Some(&c1i) {
                        current.push(c1i);
                    }
                    // The segment left the rectangle: end the run.
                    if c1 != p {
                        if current.len() > 1 {
                            runs.push(std::mem::take(&mut current));
                        }
                        current.clear();
                    }
                }
                None => {
                    if current.len() > 1 {
                        runs.push(std::mem::take(&mut current));
                    }
                    current.clear();
                }
            }
        }
        prev = Some(p);
    }
    if current.len() > 1 {
        runs.push(current);
    }
    runs
}

fn text_style(size: f64, colour: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle {
        font: (FONT, size).into_font(),
        color: colour.to_backend_color(),
        pos: Pos::new(h, v),
    }
}

/// A dashed straight line (6 px dashes, 4 px gaps).
fn dashed(
    root: &Area,
    a: (f64, f64),
    b: (f64, f64),
    style: ShapeStyle,
    scale: f64,
) -> Result<(), PlotError> {
    let ip = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    for dash in dash_runs(&[ip(a), ip(b)], 6.0 * scale, 4.0 * scale) {
        root.draw(&PathElement::new(dash, style)).map_err(err)?;
    }
    Ok(())
}

/// Cuts a polyline into dashes of length `dash` separated by `gap`, the pattern running on
/// across its vertices.
pub(crate) fn dash_runs(run: &[(i32, i32)], dash: f64, gap: f64) -> Vec<Vec<(i32, i32)>> {
    let mut out = Vec::new();
    let mut current: Vec<(i32, i32)> = Vec::new();
    let period = dash + gap;
    let mut phase = 0.0f64; // distance into the current period
    for w in run.windows(2) {
        let [a, b] = w else { continue };
        let (ax, ay) = (f64::from(a.0), f64::from(a.1));
        let (dx, dy) = (f64::from(b.0) - ax, f64::from(b.1) - ay);
        let len = (dx * dx + dy * dy).sqrt();
        let mut s = 0.0;
        while s < len {
            let on = phase < dash;
            let left = if on { dash - phase } else { period - phase };
            let step = left.min(len - s);
            let p =
                |u: f64| ((ax + dx * u / len).round() as i32, (ay + dy * u / len).round() as i32);
            if on {
                if current.is_empty() {
                    current.push(p(s));
                }
                current.push(p(s + step));
            }
            s += step;
            phase += step;
            if phase >= period - 1e-9 {
                phase = 0.0;
            }
            if phase >= dash - 1e-9 && on && !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
        }
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

/// The series, annotations and labels, mapped to pixels, decimated and clipped.
fn draw_data(
    root: &Area,
    chart: &Chart,
    f: &Frame,
    lay: &Layout,
    scale: f64,
) -> Result<(), PlotError> {
    let rect = (f.left, f.top, f.right, f.bottom);
    let columns = (f.right - f.left).max(1.0) as usize;
    let line_w = px(2.0, scale).max(1);
    // Bands first, under the data.
    for a in &chart.annotations {
        if let Annotation::Band { y0, y1, colour, .. } = a {
            let (_, p0) = f.to_px(f.view.x.0, *y0);
            let (_, p1) = f.to_px(f.view.x.0, *y1);
            let (top, bottom) = (p0.min(p1).max(f.top), p0.max(p1).min(f.bottom));
            if top < bottom {
                root.draw(&Rectangle::new(
                    [(f.left as i32, top as i32), (f.right as i32, bottom as i32)],
                    colour.to_rgb().mix(0.12).filled(),
                ))
                .map_err(err)?;
            }
        }
    }
    for s in &chart.series {
        let mapped: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| f.to_px(x, y)).collect();
        let colour = s.colour.to_rgb();
        match s.style {
            Style::Line | Style::Dashed => {
                let pts = if decimate::is_sorted_by_x(&mapped) {
                    decimate::min_max(&mapped, f.left, f.right, columns)
                } else {
                    mapped
                };
                for run in clip_polyline(&pts, rect) {
                    if s.style == Style::Line {
                        root.draw(&PathElement::new(run, colour.stroke_width(line_w)))
                            .map_err(err)?;
                    } else {
                        for dash in dash_runs(&run, 7.0 * scale, 5.0 * scale) {
                            root.draw(&PathElement::new(dash, colour.stroke_width(line_w)))
                                .map_err(err)?;
                        }
                    }
                }
            }
            Style::Points(shape) => {
                let r = (4.0 * scale).round() as i32;
                for &(x, y) in &mapped {
                    if !(x.is_finite() && y.is_finite() && f.contains(x, y)) {
                        continue;
                    }
                    let (xi, yi) = (x.round() as i32, y.round() as i32);
                    match shape {
                        Shape::Circle => root
                            .draw(&Circle::new((xi, yi), r, colour.stroke_width(line_w)))
                            .map_err(err)?,
                        Shape::Dot => root
                            .draw(&Circle::new((xi, yi), (r / 2).max(1), colour.filled()))
                            .map_err(err)?,
                        Shape::Cross => {
                            let st = colour.stroke_width(line_w);
                            root.draw(&PathElement::new(
                                vec![(xi - r, yi - r), (xi + r, yi + r)],
                                st,
                            ))
                            .map_err(err)?;
                            root.draw(&PathElement::new(
                                vec![(xi - r, yi + r), (xi + r, yi - r)],
                                st,
                            ))
                            .map_err(err)?;
                        }
                    }
                }
            }
        }
    }
    draw_annotations(root, chart, f, scale)?;
    draw_labels(root, chart, lay, scale)
}

/// The annotations' lines, bands' edges, points and spans (their labels are drawn by
/// [`draw_labels`]).
fn draw_annotations(root: &Area, chart: &Chart, f: &Frame, scale: f64) -> Result<(), PlotError> {
    let thin = px(1.5, scale).max(1);
    for a in &chart.annotations {
        match a {
            Annotation::HLine { y, colour, .. } => {
                let (_, py) = f.to_px(f.view.x.0, *y);
                if py.is_finite() && py >= f.top && py <= f.bottom {
                    let st = colour.to_rgb().stroke_width(thin);
                    dashed(root, (f.left, py), (f.right, py), st, scale)?;
                }
            }
            Annotation::VLine { x, colour, .. } => {
                let (pxx, _) = f.to_px(*x, f.view.y.0);
                if pxx.is_finite() && pxx >= f.left && pxx <= f.right {
                    let st = colour.to_rgb().stroke_width(thin);
                    dashed(root, (pxx, f.top), (pxx, f.bottom), st, scale)?;
                }
            }
            Annotation::Point { x, y, colour, .. } => {
                let (a, b) = f.to_px(*x, *y);
                if !(a.is_finite() && b.is_finite() && f.contains(a, b)) {
                    continue;
                }
                let (ai, bi) = (a.round() as i32, b.round() as i32);
                let r = (layout::POINT_R * scale).round() as i32;
                root.draw(&Circle::new((ai, bi), r, WHITE.filled())).map_err(err)?;
                root.draw(&Circle::new((ai, bi), r, colour.to_rgb().stroke_width(thin)))
                    .map_err(err)?;
            }
            Annotation::Span { from, to, colour, .. } => {
                let a = f.to_px(from.0, from.1);
                let b = f.to_px(to.0, to.1);
                let runs = clip_polyline(&[a, b], (f.left, f.top, f.right, f.bottom));
                for run in runs {
                    root.draw(&PathElement::new(run, colour.to_rgb().stroke_width(thin)))
                        .map_err(err)?;
                }
                for p in [a, b] {
                    if p.0.is_finite() && p.1.is_finite() && f.contains(p.0, p.1) {
                        let (pi, qi) = (p.0.round() as i32, p.1.round() as i32);
                        let t = (4.0 * scale) as i32;
                        let tick = if (a.1 - b.1).abs() < (a.0 - b.0).abs() {
                            vec![(pi, qi - t), (pi, qi + t)]
                        } else {
                            vec![(pi - t, qi), (pi + t, qi)]
                        };
                        root.draw(&PathElement::new(tick, colour.to_rgb().stroke_width(thin)))
                            .map_err(err)?;
                    }
                }
            }
            // Drawn under the data, in `draw_data`; notes are labels.
            Annotation::Band { .. } | Annotation::Note { .. } => {}
        }
    }
    Ok(())
}

fn corners(r: &Rect) -> [(i32, i32); 2] {
    [
        (r.left.round() as i32, r.top.round() as i32),
        (r.right.round() as i32, r.bottom.round() as i32),
    ]
}

/// A numbered marker in a box (a label in the side list, and its anchor).
fn marker_box(
    root: &Area,
    r: &Rect,
    number: usize,
    colour: RGBColor,
    scale: f64,
) -> Result<(), PlotError> {
    root.draw(&Rectangle::new(corners(r), WHITE.filled())).map_err(err)?;
    root.draw(&Rectangle::new(corners(r), colour.stroke_width(px(1.0, scale).max(1))))
        .map_err(err)?;
    let st = text_style(layout::MARKER_PX * scale, colour, HPos::Center, VPos::Center);
    let c = (((r.left + r.right) / 2.0) as i32, ((r.top + r.bottom) / 2.0) as i32);
    root.draw(&Text::new(number.to_string(), c, st)).map_err(err)
}

/// Every label, note and the legend, in the boxes the layout placed them in.
fn draw_labels(root: &Area, chart: &Chart, lay: &Layout, scale: f64) -> Result<(), PlotError> {
    for p in &lay.boxes {
        let r = &p.rect;
        let (i, legend) = match p.item {
            Item::Legend => (0, true),
            Item::Label(i) | Item::Marker(i) => (i, false),
        };
        if legend {
            draw_legend(root, chart, r, scale)?;
            continue;
        }
        let Some(a) = chart.annotations.get(i) else { continue };
        let (label, colour) = match a {
            Annotation::HLine { colour, label, .. }
            | Annotation::VLine { colour, label, .. }
            | Annotation::Band { colour, label, .. }
            | Annotation::Point { colour, label, .. }
            | Annotation::Span { colour, label, .. } => (label, colour.to_rgb()),
            Annotation::Note { lines } => {
                root.draw(&Rectangle::new(corners(r), WHITE.mix(0.88).filled())).map_err(err)?;
                let st = text_style(layout::LABEL_PX * scale, BLACK, HPos::Left, VPos::Top);
                for (k, l) in lines.iter().enumerate() {
                    let (x, y) = layout::note_text_at(r, k, scale);
                    root.draw(&Text::new(l.clone(), (x as i32, y as i32), st.clone()))
                        .map_err(err)?;
                }
                continue;
            }
        };
        match (p.item, p.number) {
            (Item::Marker(_), Some(n)) => marker_box(root, r, n, colour, scale)?,
            (_, Some(n)) => {
                // In the side list: the marker, then the label.
                let measure = |t: &str, size: f64| measure_w(root, t, size);
                let (m, t) = layout::side_parts(r, n, scale, &measure);
                marker_box(root, &m, n, colour, scale)?;
                let (x, y) = layout::label_text_at(&t, scale);
                let st = text_style(layout::LABEL_PX * scale, colour, HPos::Left, VPos::Top);
                root.draw(&Text::new(label.clone(), (x as i32, y as i32), st)).map_err(err)?;
            }
            _ => {
                root.draw(&Rectangle::new(corners(r), WHITE.mix(0.8).filled())).map_err(err)?;
                let (x, y) = layout::label_text_at(r, scale);
                let st = text_style(layout::LABEL_PX * scale, colour, HPos::Left, VPos::Top);
                root.draw(&Text::new(label.clone(), (x as i32, y as i32), st)).map_err(err)?;
            }
        }
    }
    Ok(())
}

/// The width of a line of text in the charts' typeface.
fn measure_w(root: &Area, text: &str, size: f64) -> f64 {
    let st = text_style(size, BLACK, HPos::Left, VPos::Top);
    root.estimate_text_size(text, &st).map(|s| f64::from(s.0)).unwrap_or(0.0)
}

fn draw_legend(root: &Area, chart: &Chart, r: &Rect, scale: f64) -> Result<(), PlotError> {
    let size = layout::LEGEND_PX * scale;
    let st = text_style(size, BLACK, HPos::Left, VPos::Center);
    let line_h = layout::legend_line(scale);
    let swatch = layout::SWATCH * scale;
    let pad = layout::LEGEND_PAD * scale;
    let (x0, y0) = (r.left, r.top);
    root.draw(&Rectangle::new(corners(r), WHITE.mix(0.9).filled())).map_err(err)?;
    root.draw(&Rectangle::new(corners(r), RGBColor(0, 0, 0).mix(0.25).stroke_width(1)))
        .map_err(err)?;
    for (i, s) in layout::legend_entries(chart).enumerate() {
        let cy = y0 + pad + line_h * (i as f64 + 0.5);
        let sx = x0 + pad;
        let colour = s.colour.to_rgb();
        let w2 = px(2.0, scale).max(1);
        match s.style {
            Style::Line => root
                .draw(&PathElement::new(
                    vec![(sx as i32, cy as i32), ((sx + swatch) as i32, cy as i32)],
                    colour.stroke_width(w2),
                ))
                .map_err(err)?,
            Style::Dashed => {
                dashed(root, (sx, cy), (sx + swatch, cy), colour.stroke_width(w2), scale)?
            }
            Style::Points(Shape::Cross) => {
                let (c, r) = ((sx + swatch / 2.0) as i32, (4.0 * scale) as i32);
                let cyi = cy as i32;
                root.draw(&PathElement::new(
                    vec![(c - r, cyi - r), (c + r, cyi + r)],
                    colour.stroke_width(w2),
                ))
                .map_err(err)?;
                root.draw(&PathElement::new(
                    vec![(c - r, cyi + r), (c + r, cyi - r)],
                    colour.stroke_width(w2),
                ))
                .map_err(err)?;
            }
            Style::Points(Shape::Circle) => root
                .draw(&Circle::new(
                    ((sx + swatch / 2.0) as i32, cy as i32),
                    (4.0 * scale) as i32,
                    colour.stroke_width(w2),
                ))
                .map_err(err)?,
            Style::Points(Shape::Dot) => root
                .draw(&Circle::new(
                    ((sx + swatch / 2.0) as i32, cy as i32),
                    (2.5 * scale) as i32,
                    colour.filled(),
                ))
                .map_err(err)?,
        }
        root.draw(&Text::new(s.name.clone(), ((sx + swatch + pad) as i32, cy as i32), st.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// The chart as an SVG document (for export), drawn at scale 1 on a `width`×`height` canvas.
pub fn to_svg(chart: &Chart, view: &View, width: u32, height: u32) -> Result<String, PlotError> {
    to_svg_with(chart, view, width, height, Box::new(backend::ApproxMeasure))
}

/// [`to_svg`] with a given way to measure text.
pub fn to_svg_with(
    chart: &Chart,
    view: &View,
    width: u32,
    height: u32,
    measure: Box<dyn backend::TextMeasure>,
) -> Result<String, PlotError> {
    let d = draw(chart, view, 1.0, (width, height), measure)?;
    let mut out = String::new();
    {
        let mut svg = SVGBackend::with_string(&mut out, (width, height));
        backend::replay(&d.ops, &mut svg).map_err(err)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::float_cmp)]
    use super::*;

    fn chart() -> Chart {
        let mut c =
            Chart::new("Step response", Axis::linear("time t", "s"), Axis::linear("ω", "rad/s"));
        let pts: Vec<(f64, f64)> = (0..2000)
            .map(|k| k as f64 * 0.001)
            .map(|t| (t, 2.42 * (1.0 - (-t / 0.0705).exp())))
            .collect();
        c.series.push(Series::line("output y", Colour::Blue, pts));
        c.annotations.push(Annotation::HLine {
            y: 2.42,
            colour: Colour::Grey,
            label: "K = 2.42".into(),
        });
        c.annotations.push(Annotation::Point {
            x: 0.0705,
            y: 0.632 * 2.42,
            colour: Colour::Vermillion,
            label: "τ".into(),
        });
        c
    }

    #[test]
    fn fit_covers_data_and_annotations() {
        let c = chart();
        let v = View::fit(&c);
        assert!(v.x.0 <= 0.0 && v.x.1 >= 1.999);
        assert!(v.y.0 < 0.0 && v.y.1 > 2.42);
    }

    #[test]
    fn log_fit_ignores_non_positive() {
        let mut c = Chart::new("", Axis::log("ω", "rad/s"), Axis::linear("|G|", "dB"));
        c.series.push(Series::line(
            "m",
            Colour::Blue,
            vec![(0.0, 1.0), (0.1, 0.0), (100.0, -40.0)],
        ));
        let v = View::fit(&c);
        assert!(v.x.0 > 0.0 && v.x.0 <= 0.1 && v.x.1 >= 100.0, "{v:?}");
    }

    #[test]
    fn recorded_ops_cover_the_data() {
        let c = chart();
        let d =
            draw(&c, &View::fit(&c), 1.0, (640, 360), Box::new(backend::ApproxMeasure)).unwrap();
        let texts = d.ops.iter().filter(|o| matches!(o, backend::Op::Text(..))).count();
        let paths = d.ops.iter().filter(|o| matches!(o, backend::Op::Path(..))).count();
        assert!(texts > 10 && paths > 3, "{texts} texts, {paths} paths");
        assert!(d.frame.right > d.frame.left);
    }

    #[test]
    fn log_y_axis_draws_decades() {
        // |G(jω)| of 1/(s+1) from 0.01 to 100 rad/s: a log-log plot from 1 down to 0.01.
        let mut c = Chart::new("", Axis::log("ω", "rad/s"), Axis::log("|G|", ""));
        let pts: Vec<(f64, f64)> = (0..=400)
            .map(|k| 10f64.powf(-2.0 + f64::from(k) / 100.0))
            .map(|w| (w, 1.0 / (1.0 + w * w).sqrt()))
            .collect();
        c.series.push(Series::line("model", Colour::Blue, pts));
        let view = View::fit(&c);
        assert!(view.y.0 > 0.0 && view.y.0 < 0.01 && view.y.1 > 1.0, "{view:?}");
        let d = draw(&c, &view, 1.0, (640, 360), Box::new(backend::ApproxMeasure)).unwrap();
        let labels: Vec<&str> = d
            .ops
            .iter()
            .filter_map(|o| match o {
                backend::Op::Text(t, ..) => Some(t.as_str()),
                _ => None,
            })
            .collect();
        for decade in ["0.01", "0.1", "1"] {
            assert!(labels.contains(&decade), "no tick label {decade} in {labels:?}");
        }
        // On a log axis 0.1 sits halfway between 0.01 and 1.
        let f = d.frame;
        let (_, y_01) = f.to_px(1.0, 0.01);
        let (_, y_1) = f.to_px(1.0, 1.0);
        let (_, y_mid) = f.to_px(1.0, 0.1);
        assert!((y_mid - 0.5 * (y_01 + y_1)).abs() < 1e-9);
        assert!(y_1 < y_01, "larger values are higher up");
        // Non-positive values cannot be shown: they map off the plot (the line breaks there).
        assert!(!f.to_px(1.0, 0.0).1.is_finite());
    }

    #[test]
    fn frame_maps_both_ways() {
        let f = Frame {
            left: 60.0,
            top: 20.0,
            right: 560.0,
            bottom: 320.0,
            view: View { x: (0.1, 1000.0), y: (-40.0, 20.0) },
            x_scale: Scale::Log,
            y_scale: Scale::Linear,
        };
        let (a, b) = f.to_px(10.0, 0.0);
        assert!((a - 310.0).abs() < 1e-9 && (b - 120.0).abs() < 1e-9);
        let (x, y) = f.from_px(a, b);
        assert!((x - 10.0).abs() < 1e-9 && y.abs() < 1e-9);
    }

    #[test]
    fn dashes_run_across_vertices() {
        // A 100 px line in 1 px steps: dashes of 7 and gaps of 5 give 9 dashes, not one per
        // segment.
        let run: Vec<(i32, i32)> = (0..=100).map(|x| (x, 0)).collect();
        let d = dash_runs(&run, 7.0, 5.0);
        assert_eq!(d.len(), 9, "{d:?}");
        assert_eq!(d[0].first(), Some(&(0, 0)));
        assert_eq!(d[0].last(), Some(&(7, 0)));
        assert_eq!(d[1].first(), Some(&(12, 0)));
    }

    #[test]
    fn clipping_splits_runs_at_the_frame() {
        let r = (0.0, 0.0, 100.0, 100.0);
        let runs = clip_polyline(&[(10.0, 50.0), (50.0, 150.0), (90.0, 50.0)], r);
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0], vec![(10, 50), (30, 100)]);
        assert_eq!(runs[1], vec![(70, 100), (90, 50)]);
        assert!(clip_polyline(&[(200.0, 0.0), (300.0, 50.0)], r).is_empty());
        let broken = clip_polyline(
            &[(10.0, 10.0), (20.0, 20.0), (f64::NAN, 0.0), (30.0, 30.0), (40.0, 40.0)],
            r,
        );
        assert_eq!(broken.len(), 2);
    }

    #[test]
    fn svg_export_has_title_axes_and_data() {
        let c = chart();
        let svg = to_svg(&c, &View::fit(&c), 640, 360).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..60]);
        assert!(svg.contains("Step response"));
        assert!(svg.contains("time t (s)"));
        assert!(svg.contains("ω (rad/s)"));
        assert!(svg.contains("K = 2.42"));
        assert!(svg.contains("output y"));
        // The 2000-point line is decimated to the plot width.
        let polylines = svg.matches("<polyline").count();
        assert!(polylines >= 1);
        let longest = svg.split("<polyline").skip(1).map(|p| p.split(' ').count()).max().unwrap();
        assert!(longest < 2500, "{longest}");
    }

    #[test]
    fn unstable_data_does_not_break_the_drawing() {
        let mut c = Chart::new("unstable", Axis::linear("t", "s"), Axis::linear("y", ""));
        let pts = (0..500).map(|k| (k as f64, (k as f64).exp())).collect();
        c.series.push(Series::line("y", Colour::Blue, pts));
        c.series.push(Series::line(
            "nan",
            Colour::Orange,
            vec![(0.0, f64::NAN), (1.0, f64::INFINITY)],
        ));
        let svg = to_svg(&c, &View::fit(&c), 300, 200).unwrap();
        assert!(svg.contains("unstable"));
    }
}
