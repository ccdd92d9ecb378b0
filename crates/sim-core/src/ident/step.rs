//! Finding the step in a recorded input.

use super::IdentError;

/// The first step of an input record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepEdge {
    /// Index of the first sample of the level before the step (0 for the first step).
    pub start: usize,
    /// Index of the first sample at the new level.
    pub index: usize,
    /// Time of that sample, s.
    pub t_step_s: f64,
    /// The level before the step (the first sample's).
    pub u_initial: f64,
    /// The level after the step.
    pub u_final: f64,
    /// One past the last sample of the new level: the input changes again at `end`, or `end`
    /// is the length of the record. Fit `..end`.
    pub end: usize,
}

/// The first change of level in `u` (sampled at `t_s`), and how long the new level lasts.
///
/// A change is any difference larger than `1e-6 · max(1, max |u|)`, so that the quantisation of
/// a float on the wire is not mistaken for a step.
///
/// # Errors
/// [`IdentError::LengthMismatch`], [`IdentError::NonFinite`] for a NaN or infinite sample, and
/// [`IdentError::NoStep`] when `u` never changes.
///
/// ```
/// use sim_core::ident::find_step;
/// let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
/// let u = [2.0, 2.0, 9.0, 9.0, 9.0, 0.0];
/// let e = find_step(&t, &u).unwrap();
/// assert_eq!((e.start, e.index, e.t_step_s, e.u_initial, e.u_final, e.end), (0, 2, 0.2, 2.0, 9.0, 5));
/// ```
pub fn find_step(t_s: &[f64], u: &[f64]) -> Result<StepEdge, IdentError> {
    if t_s.len() != u.len() {
        return Err(IdentError::LengthMismatch { t: t_s.len(), y: u.len() });
    }
    if let Some(index) = t_s.iter().position(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite { what: "time", index });
    }
    if let Some(index) = u.iter().position(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite { what: "input", index });
    }
    let scale = u.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    let tol = 1e-6 * scale;
    let Some(&u_initial) = u.first() else { return Err(IdentError::NoStep) };
    let Some(index) = u.iter().position(|v| (v - u_initial).abs() > tol) else {
        return Err(IdentError::NoStep);
    };
    let u_final = u.get(index).copied().ok_or(IdentError::NoStep)?;
    let t_step_s = t_s.get(index).copied().ok_or(IdentError::NoStep)?;
    let end = u
        .iter()
        .enumerate()
        .skip(index)
        .find(|(_, v)| (*v - u_final).abs() > tol)
        .map_or(u.len(), |(j, _)| j);
    Ok(StepEdge { start: 0, index, t_step_s, u_initial, u_final, end })
}

/// Every change of level in `u`, in time order: each edge's `start` is the previous edge's
/// `index` (0 for the first) and its `end` the next edge's `index`. Pick the one to fit, for
/// example the largest, and fit `start..end`: the level before the step is its offset.
///
/// # Errors
/// As [`find_step`], except that an input without a change gives an empty list.
///
/// ```
/// use sim_core::ident::find_steps;
/// // Idle at 0, then a 2 → 9 V step: the second edge is the experiment's.
/// let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
/// let u = [0.0, 2.0, 2.0, 9.0, 9.0, 9.0];
/// let e = find_steps(&t, &u).unwrap();
/// assert_eq!(e.len(), 2);
/// assert_eq!((e[1].start, e[1].index, e[1].end, e[1].u_initial, e[1].u_final), (1, 3, 6, 2.0, 9.0));
/// ```
pub fn find_steps(t_s: &[f64], u: &[f64]) -> Result<Vec<StepEdge>, IdentError> {
    let mut edges = Vec::new();
    let mut from = 0;
    while let (Some(t_rest), Some(u_rest)) = (t_s.get(from..), u.get(from..)) {
        match find_step(t_rest, u_rest) {
            Ok(e) => {
                edges.push(StepEdge { start: from, index: from + e.index, end: from + e.end, ..e });
                from += e.index;
            }
            Err(IdentError::NoStep) => break,
            Err(other) => return Err(other),
        }
    }
    Ok(edges)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_constant_input_has_no_step() {
        assert_eq!(find_step(&[0.0, 1.0], &[3.0, 3.0]), Err(IdentError::NoStep));
        assert_eq!(find_step(&[], &[]), Err(IdentError::NoStep));
    }

    #[test]
    fn float_noise_is_not_a_step() {
        let u = [7.0, 7.0 + 1e-9, 7.0 - 1e-9, 7.0];
        assert_eq!(find_step(&[0.0, 1.0, 2.0, 3.0], &u), Err(IdentError::NoStep));
    }

    #[test]
    fn the_step_runs_to_the_end_of_the_record() {
        let e = find_step(&[0.0, 0.005, 0.010], &[0.0, 7.0, 7.0]).unwrap();
        assert_eq!((e.index, e.end), (1, 3));
        assert_eq!((e.u_initial, e.u_final), (0.0, 7.0));
    }

    #[test]
    fn every_edge_is_listed_with_its_level_before() {
        let t: Vec<f64> = (0..8).map(f64::from).collect();
        let u = [0.0, 15.0, 15.0, 0.0, 0.0, 15.0, 15.0, 15.0];
        let e = find_steps(&t, &u).unwrap();
        let spans: Vec<_> = e.iter().map(|e| (e.start, e.index, e.end)).collect();
        assert_eq!(spans, vec![(0, 1, 3), (1, 3, 5), (3, 5, 8)]);
        assert!(find_steps(&t, &[1.0; 8]).unwrap().is_empty());
        assert!(find_steps(&[], &[]).unwrap().is_empty());
        assert!(find_steps(&[0.0], &[]).is_err());
    }

    #[test]
    fn bad_samples_are_reported() {
        assert_eq!(find_step(&[0.0, 1.0], &[0.0]), Err(IdentError::LengthMismatch { t: 2, y: 1 }));
        assert_eq!(
            find_step(&[0.0, 1.0], &[0.0, f64::NAN]),
            Err(IdentError::NonFinite { what: "input", index: 1 })
        );
        assert_eq!(
            find_step(&[f64::INFINITY, 1.0], &[0.0, 1.0]),
            Err(IdentError::NonFinite { what: "time", index: 0 })
        );
    }
}
