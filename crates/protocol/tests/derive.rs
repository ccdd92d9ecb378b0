//! Section 8 of the spec: velocity and position across the u32 time wrap and the i32 count wrap.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use loopbook_protocol::{CountTracker, Sample};

fn s(t_us: u32, count: i32) -> Sample {
    Sample { t_us, count, ..Sample::default() }
}

#[test]
fn constant_speed_across_both_wraps() {
    // 979.62 counts/rev (HexaMotor), 200 Hz, +49 counts per tick; start 3 ticks before both the
    // µs clock and the i32 count wrap.
    let cpr = 979.62_f32;
    let mut tr = CountTracker::new(cpr);
    let t0 = u32::MAX - 3 * 5_000 + 1;
    let c0 = i32::MAX - 3 * 49 + 1;
    let expected_w = 49.0 * core::f64::consts::TAU / f64::from(cpr) / 0.005;
    let first = tr.push(&s(t0, c0)).unwrap();
    assert_eq!(first.velocity_rad_s, None);
    for k in 1..=10_u32 {
        let d = tr.push(&s(t0.wrapping_add(5_000 * k), c0.wrapping_add(49 * k as i32))).unwrap();
        let w = d.velocity_rad_s.unwrap();
        assert!((w - expected_w).abs() < 1e-9 * expected_w, "tick {k}: {w}");
        assert!((d.t_s - 0.005 * f64::from(k)).abs() < 1e-12);
        assert_eq!(tr.total_counts(), 49 * i64::from(k));
    }
}

#[test]
fn negative_motion_repeated_timestamps_and_reset() {
    let mut tr = CountTracker::new(48.0);
    tr.push(&s(100, i32::MIN + 2)).unwrap();
    // Backwards across the i32 wrap: -4 counts in 1 ms = -4/48 rev per ms.
    let d = tr.push(&s(1_100, i32::MAX - 1)).unwrap();
    let w = d.velocity_rad_s.unwrap();
    assert!((w - (-4.0 / 48.0 * core::f64::consts::TAU / 1e-3)).abs() < 1e-9);
    assert_eq!(tr.total_counts(), -4);
    assert_eq!(tr.push(&s(1_100, 0)), None, "same timestamp is skipped");
    tr.reset();
    assert_eq!(tr.push(&s(5, 5)).unwrap().velocity_rad_s, None);
    assert_eq!(tr.total_counts(), 0);
    // A meaningless counts_per_rev yields nothing rather than NaN.
    assert_eq!(CountTracker::new(0.0).push(&s(0, 0)), None);
    assert_eq!(CountTracker::new(f32::NAN).push(&s(0, 0)), None);
}
