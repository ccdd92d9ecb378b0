//! The ball-and-beam scene for the animation: a beam tilted by the simulated angle on its pivot,
//! the ball at the simulated position, the reference mark, and the time.

use super::backend::{Op, Recorder, TextMeasure};
use super::{FONT, PlotError, err};
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, Pos, VPos};

/// One frame of the animation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scene {
    /// Beam angle, rad (positive tilts the +position end down).
    pub angle: f64,
    /// Ball position along the beam from the pivot, m.
    pub position: f64,
    pub beam_length: f64,
    pub ball_radius: f64,
    /// Where the loop is told to hold the ball, m.
    pub target: Option<f64>,
    pub time: f64,
}

/// Draws `scene` on a `size` pixel surface, every size multiplied by `scale`.
pub fn draw(
    size: (u32, u32),
    measure: Box<dyn TextMeasure>,
    scene: &Scene,
    scale: f64,
) -> Result<Vec<Op>, PlotError> {
    let (w, h) = size;
    let (rec, ops) = Recorder::new(size, measure);
    let root = rec.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (w, h) = (f64::from(w), f64::from(h));
    let cx = w / 2.0;
    let cy = h * 0.55;
    let length = if scene.beam_length > 0.0 { scene.beam_length } else { 1.0 };
    let s = 0.8 * w / length; // pixels per metre
    let angle = if scene.angle.is_finite() { scene.angle.clamp(-0.8, 0.8) } else { 0.0 };
    let (c, sn) = (angle.cos(), angle.sin());
    let along = |d: f64, up: f64| (cx + s * d * c + up * sn, cy + s * d * sn - up * c);
    let ip = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    let thick = 6.0 * scale;
    // Pivot.
    let base = cy + h * 0.35;
    root.draw(&Polygon::new(
        vec![
            ip((cx, cy + thick / 2.0)),
            ip((cx - 18.0 * scale, base)),
            ip((cx + 18.0 * scale, base)),
        ],
        RGBColor(0x99, 0x99, 0x99).filled(),
    ))
    .map_err(err)?;
    root.draw(&PathElement::new(
        vec![ip((cx - 60.0 * scale, base)), ip((cx + 60.0 * scale, base))],
        RGBColor(0x66, 0x66, 0x66).stroke_width((2.0 * scale) as u32),
    ))
    .map_err(err)?;
    // Beam.
    let half = length / 2.0;
    let corners = vec![
        ip(along(-half, thick / 2.0)),
        ip(along(half, thick / 2.0)),
        ip(along(half, -thick / 2.0)),
        ip(along(-half, -thick / 2.0)),
    ];
    root.draw(&Polygon::new(corners, RGBColor(0x00, 0x72, 0xB2).filled())).map_err(err)?;
    // Reference mark.
    if let Some(r) = scene.target.filter(|r| r.is_finite() && r.abs() <= half) {
        let a = along(r, thick / 2.0);
        let b = along(r - 0.015 * length, thick / 2.0 + 12.0 * scale);
        let d = along(r + 0.015 * length, thick / 2.0 + 12.0 * scale);
        root.draw(&Polygon::new(vec![ip(a), ip(b), ip(d)], RGBColor(0xE6, 0x9F, 0x00).filled()))
            .map_err(err)?;
    }
    // Ball.
    let r_px = (scene.ball_radius * s).max(7.0 * scale);
    let pos = if scene.position.is_finite() { scene.position } else { half * 2.0 };
    let off = pos.abs() > half;
    let centre = if off {
        let end = along(half * pos.signum(), 0.0);
        (end.0 + pos.signum() * r_px, end.1 + 3.0 * r_px)
    } else {
        along(pos, thick / 2.0 + r_px)
    };
    root.draw(&Circle::new(ip(centre), r_px.round() as i32, RGBColor(0xD5, 0x5E, 0x00).filled()))
        .map_err(err)?;
    let label = if off {
        format!("t = {:.2} s · the ball has left the beam", scene.time)
    } else {
        format!("t = {:.2} s · ball at {:+.3} m · beam at {:+.3} rad", scene.time, pos, angle)
    };
    let style = TextStyle {
        font: (FONT, 13.0 * scale).into_font(),
        color: BLACK.to_backend_color(),
        pos: Pos::new(HPos::Left, VPos::Top),
    };
    root.draw(&Text::new(label, ((10.0 * scale) as i32, (8.0 * scale) as i32), style))
        .map_err(err)?;
    root.present().map_err(err)?;
    drop(root);
    Ok(ops.take())
}
