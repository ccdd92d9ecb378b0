//! Drawing once, showing anywhere: plotters draws every chart into a [`Recorder`], a backend
//! that keeps the drawing operations as a list, and [`replay`] plays that list onto the page's
//! canvas (plotters-canvas) or into an SVG document (plotters' SVG backend).
//!
//! Two reasons. plotters' chart code is generic over the backend, so drawing straight onto two
//! backends would ship it twice in the wasm. And plotters measures text on wasm by inserting a
//! `<span style=…>` into the page, which costs a layout per label and is refused by the page's
//! Content-Security-Policy (no inline styles): the recorder answers `estimate_text_size` from a
//! [`TextMeasure`] instead, the canvas's own `measureText` in the browser.

use std::cell::RefCell;
use std::rc::Rc;

use plotters::prelude::DrawingBackend;
use plotters_backend::text_anchor::Pos;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontFamily,
    FontStyle, FontTransform,
};

/// Measures a line of text: `(width, height)` in pixels.
pub trait TextMeasure {
    fn measure(&self, text: &str, family: &str, style: &str, size_px: f64) -> (u32, u32);
}

/// An estimate without a font: 0.55 em per character, one em high.
#[derive(Debug, Clone, Copy, Default)]
pub struct ApproxMeasure;

impl TextMeasure for ApproxMeasure {
    fn measure(&self, text: &str, _family: &str, _style: &str, size_px: f64) -> (u32, u32) {
        let n = text.chars().count() as f64;
        ((n * 0.55 * size_px).ceil() as u32, size_px.ceil() as u32)
    }
}

/// `measureText` on a 2D canvas context.
#[derive(Debug, Clone)]
pub struct CanvasMeasure(pub web_sys::CanvasRenderingContext2d);

impl TextMeasure for CanvasMeasure {
    fn measure(&self, text: &str, family: &str, style: &str, size_px: f64) -> (u32, u32) {
        self.0.set_font(&format!("{style} {size_px}px {family}"));
        let width = self.0.measure_text(text).map(|m| m.width()).unwrap_or(0.0);
        (width.ceil().max(0.0) as u32, size_px.ceil() as u32)
    }
}

/// A stroke or fill: colour and width.
#[derive(Clone, Copy)]
pub struct Stroke {
    pub color: BackendColor,
    pub width: u32,
}

impl BackendStyle for Stroke {
    fn color(&self) -> BackendColor {
        self.color
    }
    fn stroke_width(&self) -> u32 {
        self.width
    }
}

fn stroke(s: &impl BackendStyle) -> Stroke {
    Stroke { color: s.color(), width: s.stroke_width() }
}

/// A recorded text style.
#[derive(Clone)]
pub struct Font {
    pub family: String,
    pub style: FontStyle,
    pub size: f64,
    pub color: BackendColor,
    pub anchor: Pos,
    pub transform: FontTransform,
}

impl BackendTextStyle for Font {
    type FontError = std::fmt::Error;

    fn color(&self) -> BackendColor {
        self.color
    }
    fn size(&self) -> f64 {
        self.size
    }
    fn transform(&self) -> FontTransform {
        self.transform.clone()
    }
    fn style(&self) -> FontStyle {
        self.style
    }
    fn anchor(&self) -> Pos {
        self.anchor
    }
    fn family(&self) -> FontFamily<'_> {
        FontFamily::Name(&self.family)
    }
    fn layout_box(&self, text: &str) -> Result<((i32, i32), (i32, i32)), Self::FontError> {
        let (w, h) = ApproxMeasure.measure(text, &self.family, self.style.as_str(), self.size);
        Ok(((0, 0), (w as i32, h as i32)))
    }
    fn draw<E, F: FnMut(i32, i32, BackendColor) -> Result<(), E>>(
        &self,
        _text: &str,
        _pos: BackendCoord,
        _draw: F,
    ) -> Result<Result<(), E>, Self::FontError> {
        // Both replay targets draw text themselves; there is no rasteriser here.
        Ok(Ok(()))
    }
}

/// One drawing operation.
#[derive(Clone)]
pub enum Op {
    Pixel(BackendCoord, BackendColor),
    Line(BackendCoord, BackendCoord, Stroke),
    Rect(BackendCoord, BackendCoord, Stroke, bool),
    Path(Vec<BackendCoord>, Stroke),
    Circle(BackendCoord, u32, Stroke, bool),
    Polygon(Vec<BackendCoord>, Stroke),
    Text(String, Font, BackendCoord),
}

impl std::fmt::Debug for Stroke {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Stroke({:?}, {}, {})", self.color.rgb, self.color.alpha, self.width)
    }
}

impl std::fmt::Debug for Font {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Font({} {} {})", self.style.as_str(), self.size, self.family)
    }
}

impl std::fmt::Debug for Op {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Op::Pixel(p, _) => write!(f, "Pixel({p:?})"),
            Op::Line(a, b, s) => write!(f, "Line({a:?}, {b:?}, {s:?})"),
            Op::Rect(a, b, s, fill) => write!(f, "Rect({a:?}, {b:?}, {s:?}, {fill})"),
            Op::Path(p, s) => write!(f, "Path({} points, {s:?})", p.len()),
            Op::Circle(c, r, s, fill) => write!(f, "Circle({c:?}, {r}, {s:?}, {fill})"),
            Op::Polygon(p, s) => write!(f, "Polygon({} points, {s:?})", p.len()),
            Op::Text(t, font, p) => write!(f, "Text({t:?}, {font:?}, {p:?})"),
        }
    }
}

/// The operations recorded so far, shared with whoever drew through the recorder.
pub type Ops = Rc<RefCell<Vec<Op>>>;

/// A plotters backend that records.
pub struct Recorder {
    size: (u32, u32),
    ops: Ops,
    measure: Box<dyn TextMeasure>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder").field("size", &self.size).finish()
    }
}

impl Recorder {
    /// A recorder for a `size` pixel surface; returns it and the list it fills.
    pub fn new(size: (u32, u32), measure: Box<dyn TextMeasure>) -> (Recorder, Ops) {
        let ops: Ops = Rc::new(RefCell::new(Vec::new()));
        (Recorder { size, ops: ops.clone(), measure }, ops)
    }

    fn push(&self, op: Op) {
        self.ops.borrow_mut().push(op);
    }
}

type R = Result<(), DrawingErrorKind<std::fmt::Error>>;

impl DrawingBackend for Recorder {
    type ErrorType = std::fmt::Error;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }
    fn ensure_prepared(&mut self) -> R {
        Ok(())
    }
    fn present(&mut self) -> R {
        Ok(())
    }
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> R {
        self.push(Op::Pixel(point, color));
        Ok(())
    }
    fn draw_line<S: BackendStyle>(&mut self, from: BackendCoord, to: BackendCoord, style: &S) -> R {
        self.push(Op::Line(from, to, stroke(style)));
        Ok(())
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        style: &S,
        fill: bool,
    ) -> R {
        self.push(Op::Rect(a, b, stroke(style), fill));
        Ok(())
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> R {
        self.push(Op::Path(path.into_iter().collect(), stroke(style)));
        Ok(())
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        c: BackendCoord,
        r: u32,
        style: &S,
        fill: bool,
    ) -> R {
        self.push(Op::Circle(c, r, stroke(style), fill));
        Ok(())
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> R {
        self.push(Op::Polygon(vert.into_iter().collect(), stroke(style)));
        Ok(())
    }
    fn draw_text<T: BackendTextStyle>(&mut self, text: &str, style: &T, pos: BackendCoord) -> R {
        let font = Font {
            family: style.family().as_str().to_string(),
            style: style.style(),
            size: style.size(),
            color: style.color(),
            anchor: style.anchor(),
            transform: style.transform(),
        };
        self.push(Op::Text(text.to_string(), font, pos));
        Ok(())
    }
    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<std::fmt::Error>> {
        Ok(self.measure.measure(
            text,
            style.family().as_str(),
            style.style().as_str(),
            style.size(),
        ))
    }
}

/// Plays recorded operations onto a backend.
pub fn replay<DB: DrawingBackend>(
    ops: &[Op],
    b: &mut DB,
) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
    b.ensure_prepared()?;
    for op in ops {
        match op {
            Op::Pixel(p, c) => b.draw_pixel(*p, *c)?,
            Op::Line(a, c, s) => b.draw_line(*a, *c, s)?,
            Op::Rect(a, c, s, fill) => b.draw_rect(*a, *c, s, *fill)?,
            Op::Path(pts, s) => b.draw_path(pts.iter().copied(), s)?,
            Op::Circle(c, r, s, fill) => b.draw_circle(*c, *r, s, *fill)?,
            Op::Polygon(pts, s) => b.fill_polygon(pts.iter().copied(), s)?,
            Op::Text(t, f, p) => b.draw_text(t, f, *p)?,
        }
    }
    b.present()
}
