//! Fewer points than pixels: a polyline keeps, in each pixel column, its first, lowest, highest
//! and last point, so the drawn shape is the same as with every sample. plotters-canvas issues
//! one JavaScript call per segment, so this is what keeps a 2 000-point slider drag smooth.

/// Reduces `points` (x ascending) to at most about four per column of a `columns`-wide view of
/// `[x0, x1]`. Points outside the view are dropped except the neighbours that let the line
/// enter and leave the view. Non-finite points are kept as line breaks.
pub fn min_max(points: &[(f64, f64)], x0: f64, x1: f64, columns: usize) -> Vec<(f64, f64)> {
    let columns = columns.max(1);
    if points.len() <= 4 * columns || x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater) {
        return points.to_vec();
    }
    let width = (x1 - x0) / columns as f64;
    let mut out = Vec::with_capacity(4 * columns + 4);
    let mut bucket: Option<(i64, usize, usize, usize, usize)> = None; // column, first, min, max, last
    let flush = |b: Option<(i64, usize, usize, usize, usize)>, out: &mut Vec<(f64, f64)>| {
        if let Some((_, first, lo, hi, last)) = b {
            let mut idx = [first, lo, hi, last];
            idx.sort_unstable();
            let mut prev = usize::MAX;
            for i in idx {
                if i != prev
                    && let Some(p) = points.get(i)
                {
                    out.push(*p);
                }
                prev = i;
            }
        }
    };
    let mut last_outside_left: Option<usize> = None;
    let mut pushed_right = false;
    for (i, &(x, y)) in points.iter().enumerate() {
        if !(x.is_finite() && y.is_finite()) {
            flush(bucket.take(), &mut out);
            out.push((f64::NAN, f64::NAN));
            continue;
        }
        if x < x0 {
            last_outside_left = Some(i);
            continue;
        }
        if let Some(l) = last_outside_left.take()
            && let Some(p) = points.get(l)
        {
            out.push(*p);
        }
        if x > x1 {
            if !pushed_right {
                flush(bucket.take(), &mut out);
                out.push((x, y));
                pushed_right = true;
            }
            continue;
        }
        let col = ((x - x0) / width).floor() as i64;
        match &mut bucket {
            Some((c, _, lo, hi, last)) if *c == col => {
                if points.get(*lo).is_some_and(|p| y < p.1) {
                    *lo = i;
                }
                if points.get(*hi).is_some_and(|p| y > p.1) {
                    *hi = i;
                }
                *last = i;
            }
            _ => {
                flush(bucket.take(), &mut out);
                bucket = Some((col, i, i, i, i));
            }
        }
    }
    flush(bucket, &mut out);
    out
}

/// Whether the x values never decrease (ignoring non-finite points), which `min_max` needs.
pub fn is_sorted_by_x(points: &[(f64, f64)]) -> bool {
    let mut prev = f64::NEG_INFINITY;
    for &(x, _) in points {
        if x.is_finite() {
            if x < prev {
                return false;
            }
            prev = x;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    #![allow(clippy::indexing_slicing, clippy::float_cmp, clippy::unwrap_used)]
    use super::*;

    fn sine(n: usize) -> Vec<(f64, f64)> {
        (0..n).map(|k| (k as f64 / n as f64, (40.0 * k as f64 / n as f64).sin())).collect()
    }

    #[test]
    fn keeps_extremes_of_every_column() {
        let pts = sine(20_000);
        let out = min_max(&pts, 0.0, 1.0, 100);
        assert!(out.len() <= 400, "{}", out.len());
        assert!(out.len() >= 200, "{}", out.len());
        let max_in = pts.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let max_out = out.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert_eq!(max_in, max_out);
        assert_eq!(out.first(), pts.first());
        assert_eq!(out.last(), pts.last());
        assert!(is_sorted_by_x(&out));
    }

    #[test]
    fn small_inputs_pass_through() {
        let pts = sine(50);
        assert_eq!(min_max(&pts, 0.0, 1.0, 100), pts);
    }

    #[test]
    fn view_clips_with_neighbours_and_keeps_breaks() {
        let mut pts = sine(10_000);
        pts[5_000] = (0.5, f64::NAN);
        let out = min_max(&pts, 0.25, 0.75, 50);
        assert!(out.iter().any(|p| p.1.is_nan()));
        let finite: Vec<_> = out.iter().filter(|p| p.0.is_finite()).collect();
        assert!(finite.first().unwrap().0 < 0.25);
        assert!(finite.last().unwrap().0 > 0.75);
        assert!(out.len() < 300);
    }

    #[test]
    fn sortedness() {
        assert!(is_sorted_by_x(&[(0.0, 1.0), (f64::NAN, 0.0), (1.0, 0.0)]));
        assert!(!is_sorted_by_x(&[(1.0, 1.0), (0.0, 0.0)]));
    }
}
