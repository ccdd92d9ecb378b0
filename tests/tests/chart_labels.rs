//! Charts a student can read: on every chart of every lab, drawn at the widths the page uses,
//! the label boxes (annotation labels, notes, the legend, side-list markers) overlap nothing,
//! stay on the canvas and hide at most 3 % of any trace's samples.
//!
//! The boxes are the ones the drawing placed its labels in (`Drawing::labels`, from the layout
//! in `loopbook_figures::layout`), measured with the native text estimate; the browser suite
//! checks the same properties with real font metrics (`tests/e2e/labels.test.mjs`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use loopbook_figures::chart::{Annotation, Chart, View};
use loopbook_figures::layout::{Item, MAX_COVER, Rect};
use loopbook_figures::{Model, Opts};
use loopbook_labs::Scalar;
use loopbook_labs::render::render_labs;
use loopbook_web::plot::{self, Drawing, backend::ApproxMeasure};
use sim_core::expr::{Env, Value, eval};
use std::path::PathBuf;

/// Canvas widths in CSS px: a narrow and a wide window.
const WIDTHS: [f64; 2] = [800.0, 1280.0];

/// The canvas height the chart widget gives chart `k` of a figure at `width`.
fn height(width: f64, k: usize) -> f64 {
    let aspect = if k == 0 { 0.5 } else { 0.3 };
    (width * aspect).clamp(160.0, 520.0)
}

fn env_of(f: &loopbook_labs::FigureSpec, params: &Env) -> Env {
    let mut env = params.clone();
    for s in &f.sliders {
        let v = match &s.default {
            Some(Scalar::Number(x)) => *x,
            Some(Scalar::Expr(e)) => match eval(e, params) {
                Ok(Value::Number(x)) => x,
                other => panic!("slider {}: {other:?}", s.name),
            },
            None => params[&s.name],
        };
        env.insert(s.name.clone(), v);
    }
    env
}

/// Whether an annotation's anchor is on the plot (a label of something out of view is not
/// drawn).
fn anchored(a: &Annotation, d: &Drawing) -> bool {
    let f = &d.frame;
    let on = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite() && f.contains(p.0, p.1);
    match a {
        Annotation::HLine { y, .. } | Annotation::Band { y1: y, .. } => {
            on((f.left, f.to_px(f.view.x.0, *y).1))
        }
        Annotation::VLine { x, .. } => on((f.to_px(*x, f.view.y.0).0, f.top)),
        Annotation::Point { x, y, .. } => on(f.to_px(*x, *y)),
        Annotation::Span { from, to, .. } => {
            let (a, b) = (f.to_px(from.0, from.1), f.to_px(to.0, to.1));
            on(((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0))
        }
        Annotation::Note { lines } => !lines.is_empty(),
    }
}

fn has_label(a: &Annotation) -> bool {
    match a {
        Annotation::HLine { label, .. }
        | Annotation::VLine { label, .. }
        | Annotation::Band { label, .. }
        | Annotation::Point { label, .. }
        | Annotation::Span { label, .. } => !label.is_empty(),
        Annotation::Note { lines } => !lines.is_empty(),
    }
}

/// Checks one drawn chart; returns how many labels went to the side list.
fn check(what: &str, chart: &Chart, d: &Drawing, size: (f64, f64)) -> usize {
    let canvas = Rect { left: 0.0, top: 0.0, right: size.0, bottom: size.1 };
    let plot =
        Rect { left: d.frame.left, top: d.frame.top, right: d.frame.right, bottom: d.frame.bottom };
    for (k, a) in d.labels.iter().enumerate() {
        assert!(a.rect.within(&canvas), "{what}: {a:?} leaves the {size:?} canvas");
        assert!(a.side || a.rect.within(&plot), "{what}: {a:?} leaves the plot {plot:?}");
        assert!(!a.side || a.rect.top >= plot.bottom, "{what}: side entry {a:?} over the plot");
        for b in d.labels.iter().skip(k + 1) {
            assert!(!a.rect.overlaps(&b.rect), "{what}: {a:?} overlaps {b:?}");
        }
        for s in &chart.series {
            let finite: Vec<(f64, f64)> =
                s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
            let covered = finite
                .iter()
                .map(|p| d.frame.to_px(p.0, p.1))
                .filter(|p| a.rect.contains(p.0, p.1))
                .count();
            assert!(
                covered as f64 <= MAX_COVER * finite.len() as f64,
                "{what}: {a:?} covers {covered} of the {} samples of `{}`",
                finite.len(),
                s.name
            );
        }
    }
    // No label is lost: each one of an annotation in view is drawn, in the plot or in the list.
    for (i, a) in chart.annotations.iter().enumerate() {
        if has_label(a) && anchored(a, d) {
            assert!(
                d.labels.iter().any(|p| p.item == Item::Label(i)),
                "{what}: the label of {a:?} was not drawn"
            );
        }
    }
    if chart.series.iter().any(|s| s.legend && !s.name.is_empty()) {
        assert!(d.labels.iter().any(|p| p.item == Item::Legend), "{what}: no legend");
    }
    d.labels.iter().filter(|p| p.side && matches!(p.item, Item::Label(_))).count()
}

#[test]
fn no_label_hides_another_label_or_the_data() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("labs");
    let labs = render_labs(&root).unwrap_or_else(|e| panic!("{e}"));
    let (mut charts, mut labels, mut listed) = (0, 0, 0);
    for lab in &labs {
        let params = lab.lab.param_values(None);
        for f in &lab.figures {
            let mut model = Model::new(f.clone()).unwrap();
            model.read_setup().unwrap();
            let opts = Opts { sensor_on: true, points: 2000, ..Opts::default() };
            let out = model.compute(&env_of(f, &params), &opts).unwrap();
            for (k, chart) in out.charts.iter().enumerate() {
                for w in WIDTHS {
                    let size = (w, height(w, k));
                    let what = format!("{}/{} chart {k} at {w} px", lab.slug(), f.id);
                    let d = plot::draw(
                        chart,
                        &View::fit(chart),
                        1.0,
                        (size.0 as u32, size.1 as u32),
                        Box::new(ApproxMeasure),
                    )
                    .unwrap();
                    charts += 1;
                    labels += d.labels.len();
                    let n = check(&what, chart, &d, size);
                    if n > 0 {
                        eprintln!("{what}: {n} label(s) in the side list");
                    }
                    listed += n;
                }
            }
        }
    }
    eprintln!("{charts} charts, {labels} label boxes, {listed} in side lists");
    assert!(charts > 30, "only {charts} charts");
}
