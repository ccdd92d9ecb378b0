//! Host-side position and velocity from raw counts and µs timestamps (`docs/protocol.md`,
//! section 8), correct across the `u32` time wrap and the `i32` count wrap.

use crate::event::Sample;

/// One derived point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// Time since the origin (the first sample after [`CountTracker::reset`]), s.
    pub t_s: f64,
    /// Position since the origin, rad.
    pub position_rad: f64,
    /// Raw difference quotient over the last sample interval, rad/s (`None` at the origin).
    pub velocity_rad_s: Option<f64>,
}

/// Unwraps the sample stream: accumulates counts in an `i64` and time in µs as a `u64`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CountTracker {
    counts_per_rev: f64,
    last: Option<(u32, i32)>,
    total_counts: i64,
    total_us: u64,
}

impl CountTracker {
    /// A tracker for an encoder with `counts_per_rev` counts per output revolution
    /// (`DeviceHello.counts_per_rev`).
    pub fn new(counts_per_rev: f32) -> Self {
        Self { counts_per_rev: f64::from(counts_per_rev), last: None, total_counts: 0, total_us: 0 }
    }

    /// Takes the next sample as a new origin: call it when a batch was lost, after a device
    /// reboot and after `ZeroEncoder`.
    pub fn reset(&mut self) {
        self.last = None;
        self.total_counts = 0;
        self.total_us = 0;
    }

    /// Unwrapped count since the origin.
    pub const fn total_counts(&self) -> i64 {
        self.total_counts
    }

    /// Adds the next sample. A sample with the same timestamp as the previous one is skipped
    /// (`None`), as is everything when `counts_per_rev` is not a positive finite number.
    pub fn push(&mut self, sample: &Sample) -> Option<Derived> {
        let rad_per_count = core::f64::consts::TAU / self.counts_per_rev;
        if !(rad_per_count.is_finite() && rad_per_count > 0.0) {
            return None;
        }
        let velocity_rad_s = match self.last {
            None => None,
            Some((t_prev, c_prev)) => {
                let dt_us = sample.t_us.wrapping_sub(t_prev);
                if dt_us == 0 {
                    return None;
                }
                let dc = sample.count.wrapping_sub(c_prev);
                self.total_counts = self.total_counts.wrapping_add(i64::from(dc));
                self.total_us = self.total_us.wrapping_add(u64::from(dt_us));
                Some(f64::from(dc) * rad_per_count / (f64::from(dt_us) * 1e-6))
            }
        };
        self.last = Some((sample.t_us, sample.count));
        Some(Derived {
            t_s: self.total_us as f64 * 1e-6,
            position_rad: self.total_counts as f64 * rad_per_count,
            velocity_rad_s,
        })
    }
}
