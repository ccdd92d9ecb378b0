//! Where a chart's labels go: every annotation label, the note box and the legend get a box
//! that overlaps no other label box, stays inside the plotting area and covers as little of the
//! data as the chart allows. Pure: the chart, the [`Frame`] it is drawn in and a function that
//! measures text go in, boxes come out; the browser crate draws exactly these boxes.
//!
//! Conventions:
//! - pixels of the canvas (CSS pixels times `scale`), from its top left, y downwards; the sizes
//!   below are CSS pixels and are multiplied by `scale`;
//! - a box overlaps another when they share area; touching edges do not count;
//! - a label *covers* a trace's sample when the sample's pixel position lies inside the box. A
//!   box may cover at most [`MAX_COVER`] of any trace's samples. Among the places that allow,
//!   the one that covers the least of the drawn lines wins (lines are measured along their
//!   length, so a sparse step signal counts as much as a dense response), then the first in
//!   the label's order of preference.
//!
//! The algorithm, greedy and in a fixed order: the legend first (to the emptiest corner), then
//! the note boxes (corners), then the labels of points and spans, of vertical lines, of
//! horizontal lines and of bands, each trying its candidates around its anchor (right, left,
//! above, below; along the line for lines). A label with no free place goes to the *side list*:
//! rows at the foot of the canvas, under the x axis, for which the plot gives up `reserve`
//! pixels of its height, with a small numbered marker at the label's anchor and the same number
//! before the label in the list. A legend or note box that fits no corner goes to the side list
//! whole.

use crate::chart::{Annotation, Chart, Frame, Style};

/// Text size of annotation labels and note boxes, CSS px.
pub const LABEL_PX: f64 = 11.5;
/// Line height of a note box, in units of its text size.
pub const NOTE_LINE: f64 = 1.3;
/// Text size of the legend, CSS px.
pub const LEGEND_PX: f64 = 12.0;
/// Line height of the legend, in units of its text size.
pub const LEGEND_LINE: f64 = 1.45;
/// Padding inside the legend box, and between its swatch and text, CSS px.
pub const LEGEND_PAD: f64 = 6.0;
/// Length of a legend swatch, CSS px.
pub const SWATCH: f64 = 22.0;
/// Text size of the numbers of side-list markers, CSS px.
pub const MARKER_PX: f64 = 10.0;
/// Radius of an annotated point's circle, CSS px.
pub const POINT_R: f64 = 4.5;
/// Half the length of the ticks at a span's ends, CSS px.
pub const TICK: f64 = 4.0;
/// The largest share of any trace's samples that one label box may cover.
pub const MAX_COVER: f64 = 0.03;

/// Padding of a label's backing box around its text, CSS px (horizontal, vertical).
const PAD: (f64, f64) = (2.0, 1.0);
/// Padding inside a note box, CSS px (horizontal, vertical).
const NOTE_PAD: (f64, f64) = (6.0, 4.0);
/// Distance between a label and its anchor, CSS px.
const GAP: f64 = 4.0;
/// Distance between a corner box and the plot's edge, CSS px.
const INSET: f64 = 6.0;
/// Gap between the entries of the side list, CSS px.
const SIDE_GAP: f64 = 10.0;
/// Space kept free under the side list, CSS px.
const FOOT: f64 = 4.0;

/// An axis-aligned box in canvas pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
}

impl Rect {
    /// The box with its top-left corner at `(left, top)`.
    pub fn at(left: f64, top: f64, width: f64, height: f64) -> Rect {
        Rect { left, top, right: left + width, bottom: top + height }
    }

    pub fn width(&self) -> f64 {
        self.right - self.left
    }

    pub fn height(&self) -> f64 {
        self.bottom - self.top
    }

    /// Whether the boxes share area (touching edges do not count).
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.left < o.right && o.left < self.right && self.top < o.bottom && o.top < self.bottom
    }

    /// Whether this box lies inside `o` (edges included).
    pub fn within(&self, o: &Rect) -> bool {
        self.left >= o.left && self.right <= o.right && self.top >= o.top && self.bottom <= o.bottom
    }

    /// Whether the pixel position lies inside the box (edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.left && x <= self.right && y >= self.top && y <= self.bottom
    }
}

/// What a placed box holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Item {
    /// The label of `chart.annotations[i]` (for a note, its whole box).
    Label(usize),
    /// The legend.
    Legend,
    /// The numbered marker at the anchor of `chart.annotations[i]`, whose label is in the
    /// side list.
    Marker(usize),
}

/// A box the layout placed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    pub item: Item,
    pub rect: Rect,
    /// The number shown in a marker and before its label in the side list.
    pub number: Option<usize>,
    /// Whether the box is in the side list under the plot.
    pub side: bool,
    /// The largest share of any one trace's samples that the box covers.
    pub cover: f64,
}

/// Every label box of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The plotting area: the frame given, with its bottom moved up by `reserve`.
    pub frame: Frame,
    /// Pixels taken from the plot's height for the side list.
    pub reserve: f64,
    pub boxes: Vec<Placed>,
}

impl Layout {
    /// The box of an item, if it was placed.
    pub fn get(&self, item: Item) -> Option<&Placed> {
        self.boxes.iter().find(|p| p.item == item)
    }
}

/// Measures a line of text: its width in pixels at a size in pixels (the height is the size).
pub type Measure<'a> = &'a dyn Fn(&str, f64) -> f64;

/// The legend's entries: the series shown in it.
pub fn legend_entries(chart: &Chart) -> impl Iterator<Item = &crate::chart::Series> {
    chart.series.iter().filter(|s| s.legend && !s.name.is_empty())
}

/// The size of a one-line label's box.
pub fn label_size(text: &str, scale: f64, measure: Measure<'_>) -> (f64, f64) {
    let size = LABEL_PX * scale;
    (measure(text, size) + 2.0 * PAD.0 * scale, size + 2.0 * PAD.1 * scale)
}

/// Where the text of a one-line label starts in its box (left, top).
pub fn label_text_at(r: &Rect, scale: f64) -> (f64, f64) {
    (r.left + PAD.0 * scale, r.top + PAD.1 * scale)
}

/// The size of a note box.
pub fn note_size(lines: &[String], scale: f64, measure: Measure<'_>) -> (f64, f64) {
    let size = LABEL_PX * scale;
    let w = lines.iter().map(|l| measure(l, size)).fold(0.0, f64::max);
    (w + 2.0 * NOTE_PAD.0 * scale, note_line(scale) * lines.len() as f64 + 2.0 * NOTE_PAD.1 * scale)
}

/// The line height of a note box, in pixels.
pub fn note_line(scale: f64) -> f64 {
    (LABEL_PX * scale * NOTE_LINE).round()
}

/// Where line `k` of a note starts in its box (left, top).
pub fn note_text_at(r: &Rect, k: usize, scale: f64) -> (f64, f64) {
    (r.left + NOTE_PAD.0 * scale, r.top + NOTE_PAD.1 * scale + note_line(scale) * k as f64)
}

/// The line height of the legend, in pixels.
pub fn legend_line(scale: f64) -> f64 {
    (LEGEND_PX * scale * LEGEND_LINE).round()
}

/// The size of the legend box (zero entries: no legend).
pub fn legend_size(chart: &Chart, scale: f64, measure: Measure<'_>) -> Option<(f64, f64)> {
    let size = LEGEND_PX * scale;
    let (mut n, mut w) = (0usize, 0.0f64);
    for s in legend_entries(chart) {
        n += 1;
        w = w.max(measure(&s.name, size));
    }
    let pad = LEGEND_PAD * scale;
    (n > 0).then(|| (3.0 * pad + SWATCH * scale + w, 2.0 * pad + legend_line(scale) * n as f64))
}

/// The size of a side-list marker holding `number`.
pub fn marker_size(number: usize, scale: f64, measure: Measure<'_>) -> (f64, f64) {
    let size = MARKER_PX * scale;
    let w = measure(&number.to_string(), size) + 2.0 * 3.0 * scale;
    (w.max(size + 4.0 * scale), size + 4.0 * scale)
}

/// The marker and the label's box within an entry of the side list.
pub fn side_parts(r: &Rect, number: usize, scale: f64, measure: Measure<'_>) -> (Rect, Rect) {
    let (mw, mh) = marker_size(number, scale, measure);
    let h = (LABEL_PX + 2.0 * PAD.1) * scale;
    let marker = Rect::at(r.left, r.top + (r.height() - mh) / 2.0, mw, mh);
    let left = r.left + mw + GAP * scale;
    let text = Rect::at(left, r.top + (r.height() - h) / 2.0, (r.right - left).max(0.0), h);
    (marker, text)
}

/// The samples a label might cover, in pixels, filed by pixel column.
struct Samples {
    /// (x, y, trace, weight, raw), column by column: `trace` indexes `totals`, the
    /// annotations' own lines last; `weight` is what the sample counts towards the covered
    /// length (one step of line for a trace, less for an annotation's line); `raw` marks the
    /// data's own samples, as opposed to those added every few pixels along long segments.
    points: Vec<(f64, f64, usize, f64, bool)>,
    /// Where each column starts in `points` (one more entry than columns).
    starts: Vec<usize>,
    left: f64,
    /// Samples of each trace (finite ones).
    totals: Vec<usize>,
}

/// Steps at which long segments are sampled for the covered length, CSS px.
const STEP: f64 = 3.0;
/// Width of the columns samples are filed in, px.
const COLUMN: f64 = 8.0;

impl Samples {
    fn new(chart: &Chart, f: &Frame, scale: f64) -> Samples {
        let plot = Rect { left: f.left, top: f.top, right: f.right, bottom: f.bottom };
        let step = STEP * scale;
        let mut points = Vec::new();
        let mut totals = Vec::with_capacity(chart.series.len() + 1);
        // Sampled along each segment; `raw` marks the data's own samples.
        let mut add = |a: (f64, f64), b: Option<(f64, f64)>, trace: usize, weight: f64| {
            if plot.contains(a.0, a.1) {
                points.push((a.0, a.1, trace, weight, true));
            }
            let Some(b) = b else { return };
            let len = (b.0 - a.0).hypot(b.1 - a.1);
            if !len.is_finite() || len <= step {
                return;
            }
            // Only the part inside the plot can be covered; long segments of an unstable
            // response leave the frame by far.
            let n = (len / step).min(4096.0) as usize;
            for k in 1..n {
                let u = k as f64 / n as f64;
                let p = (a.0 + u * (b.0 - a.0), a.1 + u * (b.1 - a.1));
                if plot.contains(p.0, p.1) {
                    points.push((p.0, p.1, trace, weight, false));
                }
            }
        };
        for (i, s) in chart.series.iter().enumerate() {
            let joined = matches!(s.style, Style::Line | Style::Dashed);
            let mut total = 0;
            let mut prev: Option<(f64, f64)> = None;
            for &(x, y) in &s.points {
                let p = f.to_px(x, y);
                if !(p.0.is_finite() && p.1.is_finite()) {
                    prev = None;
                    continue;
                }
                total += 1;
                add(p, if joined { prev } else { None }, i, 1.0);
                prev = Some(p);
            }
            totals.push(total);
        }
        // The annotations' lines count, less, towards the covered length.
        let lines = chart.series.len();
        for a in &chart.annotations {
            let seg = match a {
                Annotation::HLine { y, .. } => {
                    let py = f.to_px(f.view.x.0, *y).1;
                    Some(((f.left, py), (f.right, py)))
                }
                Annotation::VLine { x, .. } => {
                    let px = f.to_px(*x, f.view.y.0).0;
                    Some(((px, f.top), (px, f.bottom)))
                }
                _ => None,
            };
            if let Some((a, b)) = seg
                && a.0.is_finite()
                && a.1.is_finite()
                && b.0.is_finite()
                && b.1.is_finite()
            {
                add(a, Some(b), lines, 0.3);
            }
        }
        totals.push(0);
        // File the samples by column (a counting sort).
        let columns = ((f.right - f.left).max(0.0) / COLUMN) as usize + 1;
        let column = |x: f64| (((x - f.left) / COLUMN).max(0.0) as usize).min(columns - 1);
        let mut starts = vec![0usize; columns + 1];
        for p in &points {
            if let Some(c) = starts.get_mut(column(p.0) + 1) {
                *c += 1;
            }
        }
        for k in 1..starts.len() {
            let before = starts.get(k - 1).copied().unwrap_or(0);
            if let Some(c) = starts.get_mut(k) {
                *c += before;
            }
        }
        let mut next = starts.clone();
        let mut filed = vec![(0.0, 0.0, 0, 0.0, false); points.len()];
        for p in points {
            if let Some(k) = next.get_mut(column(p.0))
                && let Some(slot) = filed.get_mut(*k)
            {
                *slot = p;
                *k += 1;
            }
        }
        Samples { points: filed, starts, left: f.left, totals }
    }

    /// The length of line a box covers, and the largest share of one trace's samples in it.
    fn cover(&self, r: &Rect, scale: f64) -> (f64, f64) {
        let last = self.starts.len().saturating_sub(2);
        let column = |x: f64| (((x - self.left) / COLUMN).max(0.0) as usize).min(last);
        let from = self.starts.get(column(r.left)).copied().unwrap_or(0);
        let to = self.starts.get(column(r.right) + 1).copied().unwrap_or(0);
        let mut counts = vec![0usize; self.totals.len()];
        let mut len = 0.0;
        for &(x, y, trace, weight, raw) in self.points.get(from..to).unwrap_or(&[]) {
            if !r.contains(x, y) {
                continue;
            }
            len += weight * STEP * scale;
            if raw && let Some(c) = counts.get_mut(trace) {
                *c += 1;
            }
        }
        let share = counts
            .iter()
            .zip(&self.totals)
            .filter(|(_, t)| **t > 0)
            .map(|(c, t)| *c as f64 / *t as f64)
            .fold(0.0, f64::max);
        (len, share)
    }
}

/// The state of one layout pass.
struct Pass {
    samples: Samples,
    plot: Rect,
    scale: f64,
    /// Boxes nothing may overlap: placed labels and the annotated points' circles.
    taken: Vec<Rect>,
    placed: Vec<Placed>,
}

impl Pass {
    /// The best free candidate: inside the plot, overlapping nothing placed, covering at most
    /// [`MAX_COVER`] of any trace; the least covered length first, then the earliest.
    fn best(&self, candidates: &[Rect]) -> Option<(Rect, f64)> {
        let mut best: Option<(f64, Rect, f64)> = None;
        for (k, r) in candidates.iter().enumerate() {
            // Covered length decides; the order of preference breaks near ties.
            let rank = 2.0 * self.scale * k as f64;
            // No later candidate can cost less than its rank.
            if best.is_some_and(|(c, ..)| c <= rank) {
                break;
            }
            if !r.within(&self.plot) || self.taken.iter().any(|t| t.overlaps(r)) {
                continue;
            }
            let (len, share) = self.samples.cover(r, self.scale);
            if share > MAX_COVER {
                continue;
            }
            let cost = len + rank;
            if best.is_none_or(|(c, ..)| cost < c) {
                best = Some((cost, *r, share));
            }
        }
        best.map(|(_, r, share)| (r, share))
    }

    fn put(&mut self, item: Item, rect: Rect, cover: f64, number: Option<usize>, side: bool) {
        self.taken.push(rect);
        self.placed.push(Placed { item, rect, number, side, cover });
    }

    /// Boxes of size `(w, h)` at the [`SPOTS`] of the plot.
    fn corners(&self, (w, h): (f64, f64)) -> Vec<Rect> {
        let p = &self.plot;
        let m = INSET * self.scale;
        let (l, r) = (p.left + m, p.right - m - w);
        let (t, b) = (p.top + m, p.bottom - m - h);
        let mut out = Vec::with_capacity(SPOTS.len());
        for (u, v) in SPOTS {
            out.push(Rect::at(l + u * (r - l), b + v * (t - b), w, h));
        }
        out
    }
}

/// Where a legend or a note box may go, in order of preference, as fractions of the free
/// travel across the plot (0 at the left, 1 at the right) and up it (0 at the bottom, 1 at
/// the top): the corners, halfway along the edges, along the edges, then inside.
const SPOTS: [(f64, f64); 25] = [
    (1.0, 1.0),
    (0.0, 1.0),
    (1.0, 0.0),
    (0.0, 0.0),
    (0.5, 1.0),
    (0.5, 0.0),
    (0.0, 0.5),
    (1.0, 0.5),
    (0.75, 1.0),
    (0.25, 1.0),
    (0.75, 0.0),
    (0.25, 0.0),
    (0.0, 0.75),
    (0.0, 0.25),
    (1.0, 0.75),
    (1.0, 0.25),
    (0.5, 0.5),
    (0.75, 0.5),
    (0.25, 0.5),
    (0.5, 0.75),
    (0.5, 0.25),
    (0.75, 0.75),
    (0.25, 0.75),
    (0.75, 0.25),
    (0.25, 0.25),
];

/// Where a label may go around its anchor, in order of preference. `fine` tries more places
/// along lines (for the small side-list markers).
fn candidates(a: &Annotation, f: &Frame, (w, h): (f64, f64), scale: f64, fine: bool) -> Vec<Rect> {
    let g = GAP * scale;
    let mut out = Vec::new();
    let mut at = |x: f64, y: f64| {
        if x.is_finite() && y.is_finite() {
            out.push(Rect::at(x, y, w, h));
        }
    };
    // Fractions along a line: its ends, its middle, its quarters (and tenths with `fine`).
    let along: &[f64] = if fine {
        &[1.0, 0.0, 0.5, 0.25, 0.75, 0.1, 0.2, 0.3, 0.4, 0.6, 0.7, 0.8, 0.9]
    } else {
        &[1.0, 0.0, 0.5, 0.25, 0.75]
    };
    let (free_x, free_y) =
        ((f.right - f.left - 2.0 * g - w).max(0.0), (f.bottom - f.top - 2.0 * g - h).max(0.0));
    match a {
        Annotation::Point { .. } | Annotation::Span { .. } => {
            // Around the point (a span's middle), clear of its circle (the span's ticks):
            // above right, right, below right, the same on the left, above, below.
            let ((x, y), d) = match a {
                Annotation::Point { x, y, .. } => (f.to_px(*x, *y), (POINT_R + GAP) * scale),
                Annotation::Span { from, to, .. } => {
                    let (p, q) = (f.to_px(from.0, from.1), f.to_px(to.0, to.1));
                    (((p.0 + q.0) / 2.0, (p.1 + q.1) / 2.0), (TICK + 1.0) * scale)
                }
                _ => return Vec::new(),
            };
            if matches!(a, Annotation::Span { .. }) {
                at(x - w / 2.0, y - d - h);
                at(x - w / 2.0, y + d);
            }
            for (l, t) in [
                (x + d, y - d - h),
                (x + d, y - h / 2.0),
                (x + d, y + d),
                (x - d - w, y - d - h),
                (x - d - w, y - h / 2.0),
                (x - d - w, y + d),
                (x - w / 2.0, y - d - h),
                (x - w / 2.0, y + d),
            ] {
                at(l, t);
            }
        }
        Annotation::HLine { y, .. } | Annotation::Band { y1: y, .. } => {
            // Along the line (above and below), or along a band (above and below it).
            let band = match a {
                Annotation::Band { y0, .. } => Some(f.to_px(f.view.x.0, *y0).1),
                _ => None,
            };
            let py = f.to_px(f.view.x.0, *y).1;
            let (top, bottom) = match band {
                Some(p0) => (py.min(p0), py.max(p0)),
                None => (py, py),
            };
            for u in along {
                // Lines are labelled from the right end, bands from the left.
                let u = if band.is_some() { 1.0 - u } else { *u };
                let x = f.left + g + u * free_x;
                at(x, top - 2.0 * scale - h);
                at(x, bottom + 2.0 * scale);
            }
        }
        Annotation::VLine { x, .. } => {
            let px = f.to_px(*x, f.view.y.0).0;
            for u in along {
                // From the top.
                let t = f.top + g + (1.0 - u) * free_y;
                at(px + g, t);
                at(px - g - w, t);
            }
        }
        Annotation::Note { .. } => {}
    }
    out
}

/// The order annotations are labelled in: points and spans, vertical lines, horizontal lines,
/// bands, then note boxes (which may go anywhere).
fn rank(a: &Annotation) -> u8 {
    match a {
        Annotation::Point { .. } | Annotation::Span { .. } => 0,
        Annotation::VLine { .. } => 1,
        Annotation::HLine { .. } => 2,
        Annotation::Band { .. } => 3,
        Annotation::Note { .. } => 4,
    }
}

fn label_of(a: &Annotation) -> &str {
    match a {
        Annotation::HLine { label, .. }
        | Annotation::VLine { label, .. }
        | Annotation::Band { label, .. }
        | Annotation::Point { label, .. }
        | Annotation::Span { label, .. } => label,
        Annotation::Note { .. } => "",
    }
}

/// What goes to the side list: (item, box size, number).
type Overflow = Vec<(Item, (f64, f64), Option<usize>)>;

/// One pass over a frame: places what fits in the plot and returns what does not.
fn place(chart: &Chart, f: &Frame, scale: f64, measure: Measure<'_>) -> (Pass, Overflow) {
    let plot = Rect { left: f.left, top: f.top, right: f.right, bottom: f.bottom };
    let mut pass = Pass {
        samples: Samples::new(chart, f, scale),
        plot,
        scale,
        taken: Vec::new(),
        placed: Vec::new(),
    };
    // The annotated points' circles and the spans' bars are not to be hidden.
    for a in &chart.annotations {
        let (p, q, r) = match a {
            Annotation::Point { x, y, .. } => {
                (f.to_px(*x, *y), f.to_px(*x, *y), POINT_R * scale + 1.0)
            }
            Annotation::Span { from, to, .. } => {
                (f.to_px(from.0, from.1), f.to_px(to.0, to.1), TICK * scale + 0.5)
            }
            _ => continue,
        };
        let b = Rect {
            left: p.0.min(q.0) - r,
            top: p.1.min(q.1) - r,
            right: p.0.max(q.0) + r,
            bottom: p.1.max(q.1) + r,
        };
        if b.overlaps(&plot) {
            pass.taken.push(b);
        }
    }
    let mut overflow: Overflow = Vec::new();
    if let Some(size) = legend_size(chart, scale, measure) {
        match pass.best(&pass.corners(size)) {
            Some((r, c)) => pass.put(Item::Legend, r, c, None, false),
            None => overflow.push((Item::Legend, size, None)),
        }
    }
    let order = (0..5)
        .flat_map(|k| chart.annotations.iter().enumerate().filter(move |(_, a)| rank(a) == k));
    let mut missing: Vec<usize> = Vec::new();
    for (i, a) in order {
        match a {
            Annotation::Note { lines } => {
                if lines.is_empty() {
                    continue;
                }
                let size = note_size(lines, scale, measure);
                match pass.best(&pass.corners(size)) {
                    Some((r, c)) => pass.put(Item::Label(i), r, c, None, false),
                    None => overflow.push((Item::Label(i), size, None)),
                }
            }
            _ => {
                let text = label_of(a);
                if text.is_empty() || !anchor_visible(a, f) {
                    continue;
                }
                let size = label_size(text, scale, measure);
                match pass.best(&candidates(a, f, size, scale, false)) {
                    Some((r, c)) => pass.put(Item::Label(i), r, c, None, false),
                    None => missing.push(i),
                }
            }
        }
    }
    // Labels with no free place: a numbered marker at the anchor, the label in the side list.
    for (n, i) in missing.into_iter().enumerate() {
        let number = n + 1;
        let Some(a) = chart.annotations.get(i) else { continue };
        let size = marker_size(number, scale, measure);
        if let Some((r, c)) = pass.best(&candidates(a, f, size, scale, true)) {
            pass.put(Item::Marker(i), r, c, Some(number), false);
        }
        let (w, h) = label_size(label_of(a), scale, measure);
        let (mw, _) = marker_size(number, scale, measure);
        overflow.push((Item::Label(i), (mw + GAP * scale + w, h.max(size.1)), Some(number)));
    }
    (pass, overflow)
}

/// Whether an annotation's anchor is in view (a label of something off the plot is not shown).
fn anchor_visible(a: &Annotation, f: &Frame) -> bool {
    let inside = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite() && f.contains(p.0, p.1);
    match a {
        Annotation::HLine { y, .. } | Annotation::Band { y1: y, .. } => {
            inside((f.left, f.to_px(f.view.x.0, *y).1))
        }
        Annotation::VLine { x, .. } => inside((f.to_px(*x, f.view.y.0).0, f.top)),
        Annotation::Point { x, y, .. } => inside(f.to_px(*x, *y)),
        Annotation::Span { from, to, .. } => {
            let (a, b) = (f.to_px(from.0, from.1), f.to_px(to.0, to.1));
            inside(((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0))
        }
        Annotation::Note { .. } => true,
    }
}

/// Rows of the side list, left to right from `left` and wrapping at `right`: the top-left
/// corner of each entry (relative to the list's top) and the list's height.
fn flow(sizes: &[(f64, f64)], left: f64, right: f64, gap: f64) -> (Vec<(f64, f64)>, f64) {
    let (mut x, mut y, mut row_h) = (left, 0.0, 0.0f64);
    let mut at = Vec::with_capacity(sizes.len());
    for &(w, h) in sizes {
        if x > left && x + w > right {
            x = left;
            y += row_h + gap / 2.0;
            row_h = 0.0;
        }
        at.push((x, y));
        x += w + gap;
        row_h = row_h.max(h);
    }
    (at, if sizes.is_empty() { 0.0 } else { y + row_h })
}

/// Lays out every label of `chart` drawn in `frame` on a canvas of `canvas` pixels, measuring
/// text with `measure`. When something must go to the side list, the plot gives up the rows it
/// needs at the foot of the canvas: the layout's frame is `frame` with its bottom moved up by
/// `reserve`, and the drawing moves the x axis up with it.
pub fn layout(
    chart: &Chart,
    frame: &Frame,
    canvas: (f64, f64),
    scale: f64,
    measure: Measure<'_>,
) -> Layout {
    let gap = SIDE_GAP * scale;
    let foot = canvas.1 - FOOT * scale;
    let (left, right) = (frame.left, (canvas.0 - FOOT * scale).max(frame.left));
    // The plot keeps at least half its height.
    let most = ((frame.bottom - frame.top) / 2.0).floor().max(0.0);
    let mut reserve = 0.0f64;
    let mut tries = 0;
    loop {
        tries += 1;
        let mut f = *frame;
        f.bottom -= reserve;
        let (mut pass, overflow) = place(chart, &f, scale, measure);
        let sizes: Vec<(f64, f64)> = overflow.iter().map(|o| o.1).collect();
        let (at, height) = flow(&sizes, left, right, gap);
        let need = if height > 0.0 { (height + gap / 2.0).ceil() } else { 0.0 };
        // The reserve only grows, to at most `most`, so this ends; four passes are plenty.
        if need <= reserve || reserve >= most || tries >= 4 {
            let top = foot - reserve;
            for ((item, (w, h), number), (x, y)) in overflow.into_iter().zip(at) {
                let r = Rect::at(x, top + y + gap / 2.0, w, h);
                // What the rows cannot hold is left out.
                if r.bottom <= foot && r.right <= right {
                    pass.put(item, r, 0.0, number, true);
                }
            }
            return Layout { frame: f, reserve, boxes: pass.placed };
        }
        reserve = need.min(most);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chart::{Axis, Series, View};
    use crate::palette::Colour;

    fn approx(text: &str, size: f64) -> f64 {
        text.chars().count() as f64 * 0.55 * size
    }

    fn frame() -> Frame {
        Frame {
            left: 60.0,
            top: 30.0,
            right: 780.0,
            bottom: 350.0,
            view: View { x: (0.0, 1.0), y: (0.0, 1.0) },
            x_scale: crate::chart::Scale::Linear,
            y_scale: crate::chart::Scale::Linear,
        }
    }

    fn chart() -> Chart {
        let mut c = Chart::new("", Axis::linear("t", "s"), Axis::linear("y", ""));
        let pts: Vec<(f64, f64)> = (0..=1000)
            .map(|k| f64::from(k) / 1000.0)
            .map(|t| (t, 1.0 - (-5.0 * t).exp()))
            .collect();
        c.series.push(Series::line("output y", Colour::Blue, pts));
        c
    }

    fn check(c: &Chart, l: &Layout) {
        let canvas = Rect { left: 0.0, top: 0.0, right: 800.0, bottom: 400.0 };
        for (k, a) in l.boxes.iter().enumerate() {
            assert!(a.rect.within(&canvas), "{a:?}");
            for b in l.boxes.iter().skip(k + 1) {
                assert!(!a.rect.overlaps(&b.rect), "{a:?} and {b:?}");
            }
            for s in &c.series {
                let n = s
                    .points
                    .iter()
                    .filter(|p| {
                        a.rect.contains(l.frame.to_px(p.0, p.1).0, l.frame.to_px(p.0, p.1).1)
                    })
                    .count();
                assert!(n as f64 <= MAX_COVER * s.points.len() as f64, "{a:?} covers {n}");
            }
        }
    }

    #[test]
    fn the_legend_leaves_a_corner_the_trace_runs_through() {
        // A rising response settles along the top right; the top left stays empty.
        let c = chart();
        let mut f = frame();
        f.view.y = (-0.1, 1.1);
        let l = layout(&c, &f, (800.0, 400.0), 1.0, &approx);
        let legend = l.get(Item::Legend).unwrap();
        assert!(legend.rect.left < 100.0 && legend.rect.top < 100.0, "{legend:?}");
        assert!(legend.cover < 1e-12);
        check(&c, &l);
    }

    #[test]
    fn labels_avoid_each_other_and_the_trace() {
        let mut c = chart();
        for (k, label) in ["first label", "second label", "third label"].iter().enumerate() {
            c.annotations.push(Annotation::Point {
                x: 0.2,
                y: 1.0 - (-1.0f64).exp() + 0.001 * k as f64,
                colour: Colour::Vermillion,
                label: (*label).into(),
            });
        }
        c.annotations.push(Annotation::HLine {
            y: 1.0,
            colour: Colour::Grey,
            label: "final value 1".into(),
        });
        c.annotations
            .push(Annotation::Note { lines: vec!["a note".into(), "of two lines".into()] });
        let l = layout(&c, &frame(), (800.0, 400.0), 1.0, &approx);
        check(&c, &l);
        for i in 0..c.annotations.len() {
            assert!(l.get(Item::Label(i)).is_some(), "annotation {i} has no label");
        }
    }

    #[test]
    fn a_label_with_no_room_goes_to_the_side_list_with_a_marker() {
        // Forty labels on one point cannot all sit beside it.
        let mut c = chart();
        for k in 0..40 {
            c.annotations.push(Annotation::Point {
                x: 0.5,
                y: 0.5,
                colour: Colour::Vermillion,
                label: format!("label number {k}"),
            });
        }
        let l = layout(&c, &frame(), (800.0, 400.0), 1.0, &approx);
        check(&c, &l);
        assert!(l.reserve > 0.0 && l.frame.bottom == frame().bottom - l.reserve);
        let side: Vec<&Placed> = l.boxes.iter().filter(|p| p.side).collect();
        assert!(!side.is_empty());
        for p in &side {
            assert!(p.rect.top >= l.frame.bottom, "{p:?}");
            assert!(p.number.is_some());
        }
        let markers = l.boxes.iter().filter(|p| matches!(p.item, Item::Marker(_))).count();
        assert!(markers > 0);
    }

    #[test]
    fn boxes_overlap_only_with_shared_area() {
        let a = Rect::at(0.0, 0.0, 10.0, 10.0);
        assert!(a.overlaps(&Rect::at(9.0, 9.0, 5.0, 5.0)));
        assert!(!a.overlaps(&Rect::at(10.0, 0.0, 5.0, 5.0)), "touching");
        assert!(a.within(&Rect::at(0.0, 0.0, 10.0, 10.0)));
        assert!(!Rect::at(1.0, 0.0, 10.0, 10.0).within(&a));
    }
}
