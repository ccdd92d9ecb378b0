//! The plot layer in a real browser (headless Chromium through wasm-bindgen-test): a chart
//! drawn on a canvas is not blank, carries the series colour, and a log-x chart and the overlay
//! draw too. Run by `cargo xtask test`.
#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use loopbook_web::plot::backend::CanvasMeasure;
use loopbook_web::plot::overlay::{Overlay, Tip};
use loopbook_web::plot::{self, Annotation, Axis, Chart, Colour, Series, ToRgb, View};
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn canvas(w: u32, h: u32) -> web_sys::HtmlCanvasElement {
    let doc = web_sys::window().unwrap().document().unwrap();
    let c: web_sys::HtmlCanvasElement = doc.create_element("canvas").unwrap().dyn_into().unwrap();
    c.set_width(w);
    c.set_height(h);
    doc.body().unwrap().append_child(&c).unwrap();
    c
}

fn pixels(c: &web_sys::HtmlCanvasElement) -> Vec<u8> {
    let ctx: web_sys::CanvasRenderingContext2d =
        c.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    ctx.get_image_data(0, 0, c.width() as i32, c.height() as i32).unwrap().data().0
}

fn ctx(c: &web_sys::HtmlCanvasElement) -> web_sys::CanvasRenderingContext2d {
    c.get_context("2d").unwrap().unwrap().dyn_into().unwrap()
}

/// Draws `chart` on `c` the way the chart widget does: record, then replay on the canvas.
fn draw_on(c: &web_sys::HtmlCanvasElement, chart: &Chart, scale: f64) -> plot::Frame {
    let size = (c.width(), c.height());
    let d =
        plot::draw(chart, &View::fit(chart), scale, size, Box::new(CanvasMeasure(ctx(c)))).unwrap();
    plot::paint(c, &d.ops).unwrap();
    d.frame
}

/// Count of pixels close to `rgb`.
fn count_colour(px: &[u8], rgb: (u8, u8, u8)) -> usize {
    px.chunks_exact(4)
        .filter(|p| {
            (i32::from(p[0]) - i32::from(rgb.0)).abs() < 40
                && (i32::from(p[1]) - i32::from(rgb.1)).abs() < 40
                && (i32::from(p[2]) - i32::from(rgb.2)).abs() < 40
                && p[3] > 200
        })
        .count()
}

fn step_chart() -> Chart {
    let mut c =
        Chart::new("First-order step", Axis::linear("time", "s"), Axis::linear("ω", "rad/s"));
    let pts = (0..2000).map(|k| k as f64 * 0.0005).map(|t| (t, 2.42 * (1.0 - (-t / 0.0705).exp())));
    c.series.push(Series::line("ω(t)", Colour::Blue, pts.collect()));
    c.annotations.push(Annotation::HLine { y: 2.42, colour: Colour::Grey, label: "K".into() });
    c
}

#[wasm_bindgen_test]
fn a_chart_draws_and_is_not_blank() {
    let c = canvas(600, 340);
    let chart = step_chart();
    let frame = draw_on(&c, &chart, 1.0);
    assert!(frame.right > frame.left + 300.0 && frame.bottom > frame.top + 150.0, "{frame:?}");
    let px = pixels(&c);
    let non_white = px.chunks_exact(4).filter(|p| p[0] < 240 || p[1] < 240 || p[2] < 240).count();
    assert!(non_white > 2_000, "only {non_white} non-white pixels");
    // The series is drawn in Okabe–Ito blue (#0072B2).
    assert!(count_colour(&px, (0x00, 0x72, 0xB2)) > 300);
}

#[wasm_bindgen_test]
fn high_dpi_scale_draws_thicker_lines() {
    let chart = step_chart();
    let c1 = canvas(600, 340);
    draw_on(&c1, &chart, 1.0);
    let c2 = canvas(1200, 680);
    draw_on(&c2, &chart, 2.0);
    let blue1 = count_colour(&pixels(&c1), (0x00, 0x72, 0xB2));
    let blue2 = count_colour(&pixels(&c2), (0x00, 0x72, 0xB2));
    // Twice the length and twice the width: about four times the pixels.
    assert!(blue2 > 3 * blue1, "{blue1} → {blue2}");
}

#[wasm_bindgen_test]
fn a_log_axis_chart_draws() {
    let c = canvas(600, 300);
    let mut chart =
        Chart::new("Bode magnitude", Axis::log("ω", "rad/s"), Axis::linear("|G|", "dB"));
    let w = (0..2000).map(|k| 10f64.powf(-1.0 + 4.0 * k as f64 / 1999.0));
    let pts = w.map(|w| (w, -10.0 * (1.0 + (w * 0.0705).powi(2)).log10() + 7.68)).collect();
    chart.series.push(Series::line("model", Colour::Vermillion, pts));
    draw_on(&c, &chart, 1.0);
    assert!(count_colour(&pixels(&c), (0xD5, 0x5E, 0x00)) > 300);
}

#[wasm_bindgen_test]
fn a_log_log_chart_draws() {
    // |G(jω)| of 1/(0.0705 s + 1) as a ratio: a log-log plot, both axes logarithmic.
    let c = canvas(600, 300);
    let mut chart = Chart::new("Gain", Axis::log("ω", "rad/s"), Axis::log("|G|", ""));
    let w = (0..2000).map(|k| 10f64.powf(-1.0 + 4.0 * k as f64 / 1999.0));
    let pts = w.map(|w| (w, 1.0 / (1.0 + (w * 0.0705).powi(2)).sqrt())).collect();
    chart.series.push(Series::line("model", Colour::Vermillion, pts));
    let f = draw_on(&c, &chart, 1.0);
    assert_eq!(f.y_scale, plot::Scale::Log);
    assert!(count_colour(&pixels(&c), (0xD5, 0x5E, 0x00)) > 300);
}

#[wasm_bindgen_test]
fn the_overlay_draws_a_tip_on_a_transparent_layer() {
    let base = canvas(600, 340);
    let chart = step_chart();
    let frame = draw_on(&base, &chart, 1.0);
    let top = canvas(600, 340);
    let tip = Tip {
        at: frame.to_px(0.0705, 1.53),
        colour: Colour::Blue.to_rgb(),
        lines: vec!["t = 0.0705 s".into(), "ω = 1.53 rad/s".into()],
    };
    let overlay = Overlay { hover: Some(tip), ..Overlay::default() };
    let ops =
        plot::overlay::draw((600, 340), Box::new(CanvasMeasure(ctx(&top))), &frame, &overlay, 1.0)
            .unwrap();
    plot::paint(&top, &ops).unwrap();
    let px = pixels(&top);
    let opaque = px.chunks_exact(4).filter(|p| p[3] > 0).count();
    assert!(opaque > 500, "{opaque}");
    assert!(opaque < 600 * 340 / 4, "the overlay must stay mostly transparent: {opaque}");
}

#[wasm_bindgen_test]
fn the_ball_and_beam_scene_draws() {
    use loopbook_web::plot::beam::{self, Scene};
    let c = canvas(600, 200);
    let scene = Scene {
        angle: 0.1,
        position: 0.1,
        beam_length: 0.4,
        ball_radius: 0.015,
        target: Some(0.05),
        time: 1.0,
    };
    let ops = beam::draw((600, 200), Box::new(CanvasMeasure(ctx(&c))), &scene, 1.0).unwrap();
    plot::paint(&c, &ops).unwrap();
    let px = pixels(&c);
    assert!(count_colour(&px, (0xD5, 0x5E, 0x00)) > 200, "the ball");
    assert!(count_colour(&px, (0x00, 0x72, 0xB2)) > 1000, "the beam");
}

#[wasm_bindgen_test]
fn text_is_measured_without_touching_the_dom() {
    let c = canvas(10, 10);
    let m = CanvasMeasure(ctx(&c));
    use loopbook_web::plot::backend::TextMeasure;
    let (w1, h) = m.measure("τ", "sans-serif", "normal", 12.0);
    let (w2, _) = m.measure("settling time 0.28 s", "sans-serif", "normal", 12.0);
    assert!(w1 > 0 && w2 > 5 * w1 && h == 12, "{w1} {w2} {h}");
}
