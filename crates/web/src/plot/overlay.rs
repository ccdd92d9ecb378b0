//! The interaction layer drawn over a chart: the hover tip, pinned tips, the Δ between two
//! pinned points and the zoom box. The `view` widget decides what to show; this draws it.

use super::backend::{Op, Recorder, TextMeasure};
use super::{Area, FONT, Frame, PlotError, err};
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, Pos, VPos};

/// A marked data point with lines of text.
#[derive(Debug, Clone, PartialEq)]
pub struct Tip {
    /// Pixel position of the point.
    pub at: (f64, f64),
    pub colour: RGBColor,
    pub lines: Vec<String>,
}

/// Two pinned points and the lines of the label between them.
pub type Delta = ((f64, f64), (f64, f64), Vec<String>);

/// Everything drawn over the chart.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overlay {
    pub hover: Option<Tip>,
    pub pinned: Vec<Tip>,
    /// A line between the two pinned points, with its label (Δt, Δy).
    pub delta: Option<Delta>,
    /// The box being dragged, in pixels.
    pub zoom_box: Option<((f64, f64), (f64, f64))>,
}

fn tip_box(
    root: &Area,
    f: &Frame,
    at: (f64, f64),
    lines: &[String],
    scale: f64,
    border: RGBColor,
) -> Result<(), PlotError> {
    if lines.is_empty() {
        return Ok(());
    }
    let size = 12.0 * scale;
    let st = TextStyle::from((FONT, size).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Top));
    let line_h = (size * 1.3).round();
    let w = lines
        .iter()
        .map(|l| root.estimate_text_size(l, &st).map(|s| s.0).unwrap_or(0))
        .max()
        .unwrap_or(0);
    let pad = 5.0 * scale;
    let bw = f64::from(w) + 2.0 * pad;
    let bh = line_h * lines.len() as f64 + 2.0 * pad;
    // Place the box up-right of the point, flipped to stay inside the plot.
    let mut x = at.0 + 10.0 * scale;
    let mut y = at.1 - 10.0 * scale - bh;
    if x + bw > f.right {
        x = at.0 - 10.0 * scale - bw;
    }
    if y < f.top {
        y = at.1 + 10.0 * scale;
    }
    let r = [(x as i32, y as i32), ((x + bw) as i32, (y + bh) as i32)];
    root.draw(&Rectangle::new(r, WHITE.mix(0.94).filled())).map_err(err)?;
    root.draw(&Rectangle::new(r, border.stroke_width(1))).map_err(err)?;
    for (i, l) in lines.iter().enumerate() {
        let pos = ((x + pad) as i32, (y + pad + line_h * i as f64) as i32);
        root.draw(&Text::new(l.clone(), pos, st.clone())).map_err(err)?;
    }
    Ok(())
}

fn marker(
    root: &Area,
    at: (f64, f64),
    colour: RGBColor,
    scale: f64,
    filled: bool,
) -> Result<(), PlotError> {
    let c = (at.0.round() as i32, at.1.round() as i32);
    let r = (5.0 * scale).round() as i32;
    let w = (2.0 * scale).round().max(1.0) as u32;
    root.draw(&Circle::new(c, r, WHITE.filled())).map_err(err)?;
    if filled {
        root.draw(&Circle::new(c, r, colour.filled())).map_err(err)?;
    }
    root.draw(&Circle::new(c, r, colour.stroke_width(w))).map_err(err)
}

/// Draws `overlay` for the chart framed by `f` on a transparent `size` pixel surface.
pub fn draw(
    size: (u32, u32),
    measure: Box<dyn TextMeasure>,
    f: &Frame,
    overlay: &Overlay,
    scale: f64,
) -> Result<Vec<Op>, PlotError> {
    let (rec, ops) = Recorder::new(size, measure);
    let root = rec.into_drawing_area();
    if let Some((a, b)) = overlay.zoom_box {
        let r = [
            (a.0.min(b.0) as i32, a.1.min(b.1) as i32),
            (a.0.max(b.0) as i32, a.1.max(b.1) as i32),
        ];
        root.draw(&Rectangle::new(r, RGBColor(0x00, 0x72, 0xB2).mix(0.12).filled()))
            .map_err(err)?;
        root.draw(&Rectangle::new(r, RGBColor(0x00, 0x72, 0xB2).stroke_width(1))).map_err(err)?;
    }
    if let Some((a, b, lines)) = &overlay.delta {
        let w = (1.5 * scale).round().max(1.0) as u32;
        let st = BLACK.mix(0.7).stroke_width(w);
        root.draw(&PathElement::new(vec![(a.0 as i32, a.1 as i32), (b.0 as i32, a.1 as i32)], st))
            .map_err(err)?;
        root.draw(&PathElement::new(vec![(b.0 as i32, a.1 as i32), (b.0 as i32, b.1 as i32)], st))
            .map_err(err)?;
        let mid = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
        tip_box(&root, f, mid, lines, scale, BLACK)?;
    }
    for t in &overlay.pinned {
        marker(&root, t.at, t.colour, scale, true)?;
    }
    if overlay.delta.is_none() {
        for t in &overlay.pinned {
            tip_box(&root, f, t.at, &t.lines, scale, t.colour)?;
        }
    }
    if let Some(t) = &overlay.hover {
        let w = (1.0 * scale).round().max(1.0) as u32;
        let guide = BLACK.mix(0.25).stroke_width(w);
        root.draw(&PathElement::new(
            vec![(t.at.0 as i32, f.top as i32), (t.at.0 as i32, f.bottom as i32)],
            guide,
        ))
        .map_err(err)?;
        marker(&root, t.at, t.colour, scale, false)?;
        tip_box(&root, f, t.at, &t.lines, scale, t.colour)?;
    }
    root.present().map_err(err)?;
    drop(root);
    Ok(ops.take())
}
