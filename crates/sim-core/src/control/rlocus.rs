//! The root locus: the closed-loop poles of `1 + k·L(s) = 0` (the roots of `den + k·num`) as
//! the gain `k` varies, with the branches kept apart so that each can be drawn as one curve.
//!
//! Without given gains, [`rlocus`] chooses them as a plot needs: from 0 up to a gain at which
//! every branch has travelled past the open-loop poles and zeros (onto its asymptote, or close
//! to the zero it ends at), including the exact gains of the breakaway and break-in points, and
//! refined wherever a branch turns or jumps, so that branches near breakaway points are smooth
//! curves through those points rather than jagged polylines that cut the corner.

use num_complex::Complex64;
use serde::Serialize;

use crate::error::{Result, SimError};
use crate::lti::TransferFunction;
use crate::poly;

/// Closed-loop poles along a sweep of the gain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RootLocus {
    /// The gains, in the order given (increasing when chosen automatically).
    pub k: Vec<f64>,
    /// The closed-loop poles at each gain; `poles[i][j]` continues branch `j` of `poles[i − 1]`.
    pub poles: Vec<Vec<Complex64>>,
    /// Whether the closed loop is stable at each gain (every pole strictly inside the stability
    /// region, beyond rounding: see [`stability_of`](crate::analysis::stability_of)).
    pub stable: Vec<bool>,
}

impl RootLocus {
    /// Branch `j` as a sequence of points, one per gain.
    pub fn branch(&self, j: usize) -> Vec<Complex64> {
        self.poles.iter().filter_map(|p| p.get(j).copied()).collect()
    }

    /// The number of branches.
    pub fn branches(&self) -> usize {
        self.poles.first().map_or(0, Vec::len)
    }
}

/// The closed-loop poles of `1 + k·L`: the roots of `den + k·num`.
pub fn rlocus_poles(l: &TransferFunction, k: f64) -> Result<Vec<Complex64>> {
    crate::error::finite("the gain", k)?;
    poly::roots(&closed_loop(l, k))
}

fn closed_loop(l: &TransferFunction, k: f64) -> Vec<f64> {
    let (num, den) = (l.num(), l.den());
    let n = num.len().max(den.len());
    let mut out = vec![0.0; n];
    for (o, d) in out.iter_mut().skip(n - den.len()).zip(den) {
        *o += d;
    }
    for (o, c) in out.iter_mut().skip(n - num.len()).zip(num) {
        *o += k * c;
    }
    out
}

/// Most gains an automatic sweep uses.
const MAX_GAINS: usize = 2000;

/// The root locus of the loop `L` at the given gains, or at gains chosen for a plot
/// ([`default_gains`]) when `gains` is `None`.
///
/// ```
/// use sim_core::{control::rlocus, lti::tf};
/// // L = 1/(s(s+2)): poles −1 ± √(1 − k); they meet at s = −1 for k = 1 (breakaway).
/// let l = tf(&[1.0], &[1.0, 2.0, 0.0]).unwrap();
/// let r = rlocus(&l, Some(&[0.0, 1.0, 5.0])).unwrap();
/// assert!(r.poles[1].iter().all(|p| (p.re + 1.0).abs() < 1e-7 && p.im.abs() < 1e-7));
/// assert!((r.poles[2][0].im.abs() - 2.0).abs() < 1e-12);
/// ```
pub fn rlocus(l: &TransferFunction, gains: Option<&[f64]>) -> Result<RootLocus> {
    if poly::is_zero(l.num()) {
        return Err(SimError::InvalidArgument(
            "the loop transfer function is zero, so its closed-loop poles do not move with the gain"
                .into(),
        ));
    }
    let k: Vec<f64> = match gains {
        Some(g) => {
            if g.is_empty() {
                return Err(SimError::InvalidArgument(
                    "give at least one gain, e.g. --k 0,1,10".into(),
                ));
            }
            if g.len() > 100_000 {
                return Err(SimError::InvalidArgument(format!(
                    "{} gains are too many; give at most 100000",
                    g.len()
                )));
            }
            for &v in g {
                crate::error::finite("every gain", v)?;
            }
            g.to_vec()
        }
        None => {
            let (p, z) = (l.pole_roots()?.roots, l.zero_roots()?.roots);
            let top = k_max(l, &p, &z, feature_scale(&p, &z));
            return sweep(l, 0.0, top);
        }
    };
    let mut poles: Vec<Vec<Complex64>> = Vec::with_capacity(k.len());
    for &kk in &k {
        let next = poly::roots(&closed_loop(l, kk))?;
        let matched = match poles.last() {
            Some(prev) => match_branches(prev, next),
            None => next,
        };
        poles.push(matched);
    }
    let stable = stability_flags(l, &k, &poles);
    Ok(RootLocus { k, poles, stable })
}

/// Stability of the closed loop at each gain, with each pole's tolerance from the closed-loop
/// polynomial.
fn stability_flags(l: &TransferFunction, k: &[f64], poles: &[Vec<Complex64>]) -> Vec<bool> {
    let domain = l.domain();
    k.iter()
        .zip(poles)
        .map(|(&kk, p)| {
            let cl = closed_loop(l, kk);
            let set = crate::lti::RootSet {
                roots: p.clone(),
                tolerances: crate::analysis::root_tolerances(&cl, p, domain),
            };
            crate::analysis::stability_of(&set, domain) == crate::analysis::Stability::Stable
        })
        .collect()
}

/// The gains [`rlocus`] chooses for a plot of `L` (see the module docs).
pub fn default_gains(l: &TransferFunction) -> Result<Vec<f64>> {
    Ok(rlocus(l, None)?.k)
}

/// The root locus over the gains from `k_lo` to `k_hi`, chosen as for a plot: the breakaway
/// gains in the range exactly, and more gains where a branch turns or jumps.
pub fn rlocus_between(l: &TransferFunction, k_lo: f64, k_hi: f64) -> Result<RootLocus> {
    crate::error::finite("the lowest gain", k_lo)?;
    crate::error::finite("the highest gain", k_hi)?;
    if k_lo >= k_hi {
        return Err(SimError::InvalidArgument(format!(
            "the gain range needs its low end below its high end, not {} to {}",
            crate::fmt::num(k_lo),
            crate::fmt::num(k_hi)
        )));
    }
    if poly::is_zero(l.num()) {
        return Err(SimError::InvalidArgument(
            "the loop transfer function is zero, so its closed-loop poles do not move with the gain"
                .into(),
        ));
    }
    sweep(l, k_lo, k_hi)
}

/// The scale of the loop's features: the largest magnitude among its poles, zeros and the
/// asymptotes' centroid (at least a tiny positive number).
fn feature_scale(p: &[Complex64], z: &[Complex64]) -> f64 {
    let mut s = p.iter().chain(z).map(|r| r.norm()).fold(0.0_f64, f64::max);
    let excess = p.len() as f64 - z.len() as f64;
    if excess > 0.0 {
        let centroid =
            (p.iter().map(|r| r.re).sum::<f64>() - z.iter().map(|r| r.re).sum::<f64>()) / excess;
        s = s.max(centroid.abs());
    }
    if s > 0.0 { s } else { 1.0 }
}

/// The largest gain of an automatic sweep: where every branch that goes to infinity has gone
/// out to three times the features' scale along its asymptote (or, with no asymptotes, where
/// the poles have come within a thousandth of the zeros' scale).
fn k_max(l: &TransferFunction, p: &[Complex64], z: &[Complex64], scale: f64) -> f64 {
    let excess = p.len() as i64 - z.len() as i64;
    let lead = |v: &[f64]| v.iter().find(|c| **c != 0.0).copied().unwrap_or(1.0);
    if excess <= 0 {
        // 1 + k·L → 0 at the zeros as k·|L(∞)| grows: 10³ of its inverse is close enough.
        let at_inf = lead(l.num()) / lead(l.den());
        return 1e3 / at_inf.abs().max(f64::MIN_POSITIVE);
    }
    let centroid =
        (p.iter().map(|r| r.re).sum::<f64>() - z.iter().map(|r| r.re).sum::<f64>()) / excess as f64;
    let radius = 3.0 * scale;
    let mut k: f64 = 0.0;
    for q in 0..excess {
        let angle = std::f64::consts::PI * (2 * q + 1) as f64 / excess as f64;
        let s = Complex64::new(centroid, 0.0) + Complex64::from_polar(radius, angle);
        let h = l.eval(s).norm();
        if h.is_finite() && h > 0.0 {
            k = k.max(1.0 / h);
        }
    }
    if k > 0.0 && k.is_finite() { k } else { 1.0 }
}

/// Gains of the breakaway and break-in points: where `dk/ds = 0` on the locus, i.e. the roots of
/// `N′D − ND′`, at which `k = −D/N` is real and positive.
fn breakaway_gains(l: &TransferFunction, k_top: f64) -> Result<Vec<f64>> {
    let (num, den) = (l.num(), l.den());
    let cross =
        poly::sub(&poly::mul(&poly::derivative(num), den), &poly::mul(num, &poly::derivative(den)));
    if poly::degree(&cross) == 0 {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for s in poly::roots(&cross)? {
        let k = -(poly::eval(den, s) / poly::eval(num, s));
        if k.re > 0.0 && k.re <= k_top && k.im.abs() <= 1e-6 * k.re.max(1e-300) {
            out.push(k.re);
        }
    }
    Ok(out)
}

fn sweep(l: &TransferFunction, lo: f64, top: f64) -> Result<RootLocus> {
    let p = l.pole_roots()?.roots;
    let z = l.zero_roots()?.roots;
    let scale = feature_scale(&p, &z);
    // A coarse start, denser at small gains (poles leave coincident points like √k), with the
    // breakaway gains exactly.
    const START: usize = 48;
    let span = top - lo;
    let mut k: Vec<f64> =
        (0..=START).map(|i| lo + span * (i as f64 / START as f64).powi(2)).collect();
    k.extend(breakaway_gains(l, top)?.into_iter().filter(|&b| b >= lo));
    k.sort_unstable_by(f64::total_cmp);
    k.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * top.abs().max(span));
    let mut roots: Vec<Vec<Complex64>> = Vec::with_capacity(k.len());
    for &kk in &k {
        roots.push(poly::roots(&closed_loop(l, kk))?);
    }
    // The locus's own extent sets what counts as a long step.
    let extent = roots.iter().flatten().map(|r| r.norm()).fold(scale, f64::max);
    let long = 0.02 * extent;
    let mut matched: Vec<Vec<Complex64>> = Vec::with_capacity(k.len());
    // Walk the gains in order; between consecutive gains insert midpoints while a branch jumps
    // or turns sharply, matching each new set of roots to the branches so far.
    let mut pending: Vec<(f64, Vec<Complex64>)> = k.iter().copied().zip(roots).rev().collect();
    let mut out_k: Vec<f64> = Vec::with_capacity(k.len());
    while let Some((kk, r)) = pending.pop() {
        let r = match matched.last() {
            Some(prev) => match_branches(prev, r),
            None => r,
        };
        if let (Some(prev), Some(&k_prev)) = (matched.last(), out_k.last())
            && out_k.len() + pending.len() < MAX_GAINS
            && kk - k_prev > 1e-12 * top.abs().max(span)
        {
            let before = matched.len().checked_sub(2).and_then(|j| matched.get(j));
            if needs_refinement(before, prev, &r, long) {
                let mid = 0.5 * (k_prev + kk);
                let mid_roots = poly::roots(&closed_loop(l, mid))?;
                pending.push((kk, r));
                pending.push((mid, mid_roots));
                continue;
            }
        }
        out_k.push(kk);
        matched.push(r);
    }
    let stable = stability_flags(l, &out_k, &matched);
    Ok(RootLocus { k: out_k, poles: matched, stable })
}

/// Whether the segment from `prev` to `next` is too long, or bends too sharply from the segment
/// before it, on any branch.
fn needs_refinement(
    before: Option<&Vec<Complex64>>,
    prev: &[Complex64],
    next: &[Complex64],
    long: f64,
) -> bool {
    prev.iter().zip(next).enumerate().any(|(j, (a, b))| {
        let step = b - a;
        if step.norm() > long {
            return true;
        }
        // Where two branches meet (a breakaway or break-in point) the locus has a true corner.
        let meeting = prev.iter().enumerate().any(|(i, q)| i != j && (q - a).norm() <= 1e-4 * long);
        match before.and_then(|v| v.get(j)) {
            Some(_) if meeting => false,
            Some(o) => {
                let last = a - o;
                let (n1, n2) = (last.norm(), step.norm());
                // Turning by more than 10° over a step that is not negligible.
                n1 > 1e-3 * long
                    && n2 > 1e-3 * long
                    && (last * step.conj()).arg().abs() > 10f64.to_radians()
            }
            None => false,
        }
    })
}

/// Orders `next` so that each root continues the nearest branch of `prev`.
fn match_branches(prev: &[Complex64], next: Vec<Complex64>) -> Vec<Complex64> {
    if prev.len() != next.len() {
        return next;
    }
    let mut left = next;
    let mut out = Vec::with_capacity(prev.len());
    for p in prev {
        let Some((i, _)) =
            left.iter().enumerate().min_by(|a, b| (a.1 - p).norm().total_cmp(&(b.1 - p).norm()))
        else {
            break;
        };
        out.push(left.swap_remove(i));
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::lti::tf;

    #[test]
    fn second_order_locus_is_analytic_and_passes_through_the_breakaway_point() {
        // 1 + k/(s(s+2)) = 0: s = −1 ± √(1 − k); breakaway at s = −1, k = 1 (analytic).
        let l = tf(&[1.0], &[1.0, 2.0, 0.0]).unwrap();
        let r = rlocus(&l, None).unwrap();
        assert_eq!(r.branches(), 2);
        assert!(r.k.windows(2).all(|w| w[1] > w[0]));
        let at = r.k.iter().position(|&k| (k - 1.0).abs() < 1e-9).expect("the breakaway gain");
        for p in &r.poles[at] {
            assert!((p - Complex64::new(-1.0, 0.0)).norm() < 1e-6, "{p}");
        }
        for (k, poles) in r.k.iter().zip(&r.poles) {
            let d = Complex64::new(1.0 - k, 0.0).sqrt();
            for p in poles {
                let ok = (p - (-1.0 + d)).norm().min((p - (-1.0 - d)).norm());
                assert!(ok < 1e-6 * (1.0 + k.abs()), "k = {k}: {p}");
            }
        }
    }

    #[test]
    fn branches_are_smooth_continuous_curves() {
        // Three poles, breakaway between 0 and −2, asymptotes at ±60° and 180°.
        let l = tf(&[1.0], &[1.0, 6.0, 8.0, 0.0]).unwrap();
        let r = rlocus(&l, None).unwrap();
        let extent = r.poles.iter().flatten().map(|p| p.norm()).fold(0.0, f64::max);
        for j in 0..r.branches() {
            let b = r.branch(j);
            for w in b.windows(2) {
                assert!((w[1] - w[0]).norm() <= 0.021 * extent, "jump {}", (w[1] - w[0]).norm());
            }
        }
        // The gain where the locus reaches 3× the features' scale is the last one.
        assert!(r.k.last().unwrap() > &48.0, "k max {}", r.k.last().unwrap());
    }

    #[test]
    fn given_gains_keep_their_order_and_bad_ones_are_refused() {
        let l = tf(&[1.0], &[1.0, 2.0, 0.0]).unwrap();
        let r = rlocus(&l, Some(&[5.0, 0.0])).unwrap();
        assert_eq!(r.k, vec![5.0, 0.0]);
        assert!(rlocus(&l, Some(&[])).is_err());
        assert!(rlocus(&l, Some(&[f64::NAN])).is_err());
        assert!(rlocus(&tf(&[0.0], &[1.0, 1.0]).unwrap(), None).is_err());
    }
}
