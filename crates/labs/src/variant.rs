//! Per-student variants: the rule that turns a student ID into that student's parameters.
//!
//! For each parameter with a `variant = [lo, hi]` range:
//! 1. normalise the student ID: trim surrounding whitespace, lowercase ASCII letters;
//! 2. hash the bytes `id ‖ 0x1F ‖ param name` with 64-bit FNV-1a
//!    (offset basis 0xcbf29ce484222325, prime 0x100000001b3);
//! 3. take the top 53 bits as a fraction u = (h >> 11) / 2⁵³ in [0, 1);
//! 4. map it to v = lo + u·(hi − lo);
//! 5. round: to the parameter's `step` grid counted from `lo` (staying inside the range), or to
//!    3 significant digits when there is no `step`.
//!
//! An empty ID (after trimming) means "no student": every parameter keeps its default.
//! Parameters without a range always keep their default. The rule is deterministic and
//! platform independent (integer hashing, then IEEE arithmetic), so the browser and the native
//! tests agree on every student's numbers.

use crate::Param;
use std::collections::BTreeMap;

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// 64-bit FNV-1a hash of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(FNV_OFFSET, |h, &b| (h ^ u64::from(b)).wrapping_mul(FNV_PRIME))
}

/// The student ID as it enters the hash: trimmed, ASCII letters lowercased.
pub fn normalise_student_id(id: &str) -> String {
    id.trim().to_ascii_lowercase()
}

/// The fraction in [0, 1) that `student_id` gives parameter `name`.
pub fn variant_fraction(student_id: &str, name: &str) -> f64 {
    let id = normalise_student_id(student_id);
    let mut key = Vec::with_capacity(id.len() + 1 + name.len());
    key.extend_from_slice(id.as_bytes());
    key.push(0x1f);
    key.extend_from_slice(name.as_bytes());
    let h = fnv1a64(&key);
    // 2^53 is exactly representable; the shifted hash has at most 53 significant bits.
    (h >> 11) as f64 / 9_007_199_254_740_992.0
}

/// Number of decimals needed to write `step` exactly (0 to 12), e.g. 2 for 0.25.
fn decimals_of(step: f64) -> i32 {
    (0..=12)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-9 * scaled.max(1.0)
        })
        .unwrap_or(12)
}

fn round_to_decimals(x: f64, d: i32) -> f64 {
    let f = 10f64.powi(d);
    (x * f).round() / f
}

fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let exponent = x.abs().log10().floor() as i32;
    let d = digits - 1 - exponent;
    if d >= 0 {
        round_to_decimals(x, d)
    } else {
        let f = 10f64.powi(-d);
        (x / f).round() * f
    }
}

/// The value of `param` for `student_id` (its default when it has no variant range or the ID
/// is empty).
pub fn variant_value(student_id: &str, param: &Param) -> f64 {
    let Some([lo, hi]) = param.variant else {
        return param.default;
    };
    if normalise_student_id(student_id).is_empty()
        || lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less)
    {
        return param.default;
    }
    let u = variant_fraction(student_id, &param.name);
    let v = lo + u * (hi - lo);
    let rounded = match param.step {
        Some(step) if step > 0.0 && step.is_finite() => {
            let mut n = ((v - lo) / step).round();
            if lo + n * step > hi {
                n -= 1.0;
            }
            round_to_decimals(lo + n * step, decimals_of(step).max(decimals_of(lo)))
        }
        _ => round_significant(v, 3),
    };
    rounded.clamp(lo, hi)
}

/// Every parameter's value for `student_id` (defaults when `None` or empty).
pub fn param_values(params: &[Param], student_id: Option<&str>) -> BTreeMap<String, f64> {
    // `extend` rather than `collect`: collecting into a BTreeMap sorts a vector first, which
    // compiles a stable sort into the page's wasm module for this one call.
    let mut values = BTreeMap::new();
    values.extend(params.iter().map(|p| {
        let v = match student_id {
            Some(id) => variant_value(id, p),
            None => p.default,
        };
        (p.name.clone(), v)
    }));
    values
}

#[cfg(test)]
mod tests {
    // Exact equality is the point: the rule must be bit-for-bit reproducible.
    #![allow(clippy::float_cmp)]
    use super::*;

    fn param(step: Option<f64>) -> Param {
        Param {
            name: "tau".into(),
            default: 0.0705,
            unit: "s".into(),
            label: String::new(),
            variant: Some([0.055, 0.09]),
            step,
        }
    }

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // Test vectors from the FNV reference (Fowler, Noll, Vo: "FNV hash" test suite).
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn variants_stay_on_grid_and_in_range() {
        let p = param(Some(0.0005));
        for i in 0..500 {
            let v = variant_value(&format!("student{i}"), &p);
            assert!((0.055..=0.09).contains(&v), "{v}");
            let n = (v - 0.055) / 0.0005;
            assert!((n - n.round()).abs() < 1e-6, "{v} is off the grid");
        }
        let q = param(None);
        let v = variant_value("20231234", &q);
        assert_eq!(v, round_significant(v, 3));
    }

    #[test]
    fn ids_are_normalised_and_empty_means_default() {
        let p = param(Some(0.0005));
        assert_eq!(variant_value(" AbC12 ", &p), variant_value("abc12", &p));
        assert_eq!(variant_value("   ", &p), 0.0705);
        let values = param_values(std::slice::from_ref(&p), None);
        assert_eq!(values.get("tau"), Some(&0.0705));
    }

    #[test]
    fn different_students_usually_differ() {
        let p = param(Some(0.0005));
        let distinct: std::collections::BTreeSet<u64> =
            (0..50).map(|i| variant_value(&format!("s{i}"), &p).to_bits()).collect();
        assert!(distinct.len() > 30, "only {} distinct values", distinct.len());
    }

    #[test]
    fn rounding_helpers() {
        assert_eq!(decimals_of(0.25), 2);
        assert_eq!(decimals_of(0.0005), 4);
        assert_eq!(decimals_of(1.0), 0);
        assert_eq!(round_significant(2.4567, 3), 2.46);
        assert_eq!(round_significant(1234.0, 3), 1230.0);
    }
}
