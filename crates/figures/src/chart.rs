//! The chart model: what a chart shows (axes, series, annotations) and where its plotting area
//! lands in pixels. Built by the figure modules, drawn by the browser crate; no drawing here.
//!
//! Conventions: data coordinates in the axes' units; pixel coordinates from the canvas's top
//! left, y downwards; a log axis shows only positive values.

use crate::palette::Colour;

/// How an axis maps values to pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// Base-10 logarithmic; only positive values are drawn.
    Log,
}

/// An axis: what it shows, in which unit, on which scale.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub label: String,
    pub unit: String,
    pub scale: Scale,
    /// A fixed range; `None` fits the data.
    pub range: Option<(f64, f64)>,
    /// When fitting the data, make the range include zero (linear axes only).
    pub include_zero: bool,
}

impl Axis {
    /// A linear axis fitted to the data.
    pub fn linear(label: &str, unit: &str) -> Axis {
        Axis {
            label: label.into(),
            unit: unit.into(),
            scale: Scale::Linear,
            range: None,
            include_zero: false,
        }
    }

    /// A logarithmic axis fitted to the data.
    pub fn log(label: &str, unit: &str) -> Axis {
        Axis { scale: Scale::Log, ..Axis::linear(label, unit) }
    }

    /// The axis title, `label (unit)`.
    pub fn title(&self) -> String {
        if self.unit.is_empty() {
            self.label.clone()
        } else {
            format!("{} ({})", self.label, self.unit)
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Dashed,
    /// Unjoined markers, for poles, measured rows and imported samples.
    Points(Shape),
}

/// A marker shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    Circle,
    Cross,
    Dot,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Name in the legend, the data tip and the CSV header.
    pub name: String,
    pub colour: Colour,
    pub style: Style,
    pub points: Vec<(f64, f64)>,
    /// Whether it appears in the legend.
    pub legend: bool,
}

impl Series {
    /// A solid line.
    pub fn line(name: &str, colour: Colour, points: Vec<(f64, f64)>) -> Series {
        Series { name: name.into(), colour, style: Style::Line, points, legend: true }
    }

    /// Unjoined markers.
    pub fn points(name: &str, colour: Colour, shape: Shape, points: Vec<(f64, f64)>) -> Series {
        Series { name: name.into(), colour, style: Style::Points(shape), points, legend: true }
    }
}

/// Something drawn on top of the data to point at a feature.
#[derive(Debug, Clone, PartialEq)]
pub enum Annotation {
    /// A dashed horizontal line across the plot, labelled at the right.
    HLine { y: f64, colour: Colour, label: String },
    /// A dashed vertical line, labelled at the top.
    VLine { x: f64, colour: Colour, label: String },
    /// A translucent horizontal band (a settling band).
    Band { y0: f64, y1: f64, colour: Colour, label: String },
    /// A marked point with a label beside it.
    Point { x: f64, y: f64, colour: Colour, label: String },
    /// A two-headed measurement segment (a rise time, a delay).
    Span { from: (f64, f64), to: (f64, f64), colour: Colour, label: String },
    /// Lines of text in a box in the top-left corner of the plot.
    Note { lines: Vec<String> },
}

/// A chart: title, axes, data, annotations.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub annotations: Vec<Annotation>,
}

impl Chart {
    /// An empty chart with the given title and axes.
    pub fn new(title: &str, x: Axis, y: Axis) -> Chart {
        Chart { title: title.into(), x, y, series: Vec::new(), annotations: Vec::new() }
    }

    /// A text alternative: the title, the axes, the series and, with `marks`, the labels of
    /// what is marked, as sentences.
    pub fn describe(&self, marks: bool) -> String {
        let mut out = String::new();
        if !self.title.is_empty() {
            out.push_str(&self.title);
            out.push_str(". ");
        }
        out.push_str(&format!("Plot of {} against {}", self.y.title(), self.x.title()));
        let names: Vec<&str> =
            self.series.iter().map(|s| s.name.as_str()).filter(|n| !n.is_empty()).collect();
        if !names.is_empty() {
            out.push_str(": ");
            out.push_str(&names.join(", "));
        }
        out.push('.');
        let mut marked: Vec<&str> = Vec::new();
        for a in &self.annotations {
            match a {
                Annotation::HLine { label, .. }
                | Annotation::VLine { label, .. }
                | Annotation::Band { label, .. }
                | Annotation::Point { label, .. }
                | Annotation::Span { label, .. } => marked.push(label),
                Annotation::Note { lines } => marked.extend(lines.iter().map(String::as_str)),
            }
        }
        marked.retain(|l| !l.is_empty());
        if marks && !marked.is_empty() {
            out.push_str(" Marked: ");
            out.push_str(&marked.join("; "));
            out.push('.');
        }
        out
    }
}

/// The visible ranges of both axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

fn valid(scale: Scale, v: f64) -> bool {
    v.is_finite() && (scale == Scale::Linear || v > 0.0)
}

fn pad(scale: Scale, lo: f64, hi: f64, fraction: f64) -> (f64, f64) {
    match scale {
        Scale::Linear => {
            let span = hi - lo;
            if span <= f64::EPSILON * lo.abs().max(hi.abs()).max(1e-300) {
                let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
                (lo - d, hi + d)
            } else {
                (lo - fraction * span, hi + fraction * span)
            }
        }
        Scale::Log => {
            let (a, b) = (lo.log10(), hi.log10());
            let span = (b - a).max(0.0);
            let d = if span < 1e-9 { 0.5 } else { fraction * span };
            (10f64.powf(a - d), 10f64.powf(b + d))
        }
    }
}

fn fit_axis(axis: &Axis, values: impl Iterator<Item = f64>, fraction: f64) -> (f64, f64) {
    if let Some((lo, hi)) = axis.range
        && valid(axis.scale, lo)
        && valid(axis.scale, hi)
        && lo < hi
    {
        return (lo, hi);
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| valid(axis.scale, *v)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if axis.include_zero && axis.scale == Scale::Linear {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return match axis.scale {
            Scale::Linear => (0.0, 1.0),
            Scale::Log => (0.1, 10.0),
        };
    }
    // Keep the range inside what f64 pixel arithmetic handles (an unstable response grows
    // without bound; the plot shows it leaving the frame).
    let (lo, hi) = (lo.max(-1e12), hi.min(1e12));
    pad(axis.scale, lo.min(hi), hi.max(lo), fraction)
}

impl View {
    /// The ranges that show all the data (and the annotations' positions) with a margin.
    pub fn fit(chart: &Chart) -> View {
        let mut xs: Vec<f64> = Vec::new();
        let mut ys: Vec<f64> = Vec::new();
        for s in &chart.series {
            for &(x, y) in &s.points {
                if x.is_finite() && y.is_finite() {
                    xs.push(x);
                    ys.push(y);
                }
            }
        }
        for a in &chart.annotations {
            match a {
                Annotation::HLine { y, .. } => ys.push(*y),
                Annotation::VLine { x, .. } => xs.push(*x),
                Annotation::Band { y0, y1, .. } => ys.extend([*y0, *y1]),
                Annotation::Point { x, y, .. } => {
                    xs.push(*x);
                    ys.push(*y);
                }
                Annotation::Span { from, to, .. } => {
                    xs.extend([from.0, to.0]);
                    ys.extend([from.1, to.1]);
                }
                Annotation::Note { .. } => {}
            }
        }
        // Time and frequency axes end at the data; values get a margin.
        View {
            x: fit_axis(&chart.x, xs.into_iter(), 0.0),
            y: fit_axis(&chart.y, ys.into_iter(), 0.06),
        }
    }
}

/// Where a chart landed on its canvas: the plotting area in pixels and the ranges it shows.
/// Interaction maps mouse positions with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
    pub view: View,
    pub x_scale: Scale,
    pub y_scale: Scale,
}

fn to_unit(scale: Scale, (a, b): (f64, f64), v: f64) -> f64 {
    match scale {
        Scale::Linear => (v - a) / (b - a),
        Scale::Log => (v.log10() - a.log10()) / (b.log10() - a.log10()),
    }
}

fn from_unit(scale: Scale, (a, b): (f64, f64), u: f64) -> f64 {
    match scale {
        Scale::Linear => a + u * (b - a),
        Scale::Log => 10f64.powf(a.log10() + u * (b.log10() - a.log10())),
    }
}

impl Frame {
    /// Pixel position of a data point (NaN for values a log axis cannot show).
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let ux = to_unit(self.x_scale, self.view.x, x);
        let uy = to_unit(self.y_scale, self.view.y, y);
        (self.left + ux * (self.right - self.left), self.bottom - uy * (self.bottom - self.top))
    }

    /// Data coordinates of a pixel position.
    pub fn from_px(&self, px: f64, py: f64) -> (f64, f64) {
        let ux = (px - self.left) / (self.right - self.left);
        let uy = (self.bottom - py) / (self.bottom - self.top);
        (from_unit(self.x_scale, self.view.x, ux), from_unit(self.y_scale, self.view.y, uy))
    }

    /// Whether a pixel position lies inside the plotting area.
    pub fn contains(&self, px: f64, py: f64) -> bool {
        px >= self.left && px <= self.right && py >= self.top && py <= self.bottom
    }
}
