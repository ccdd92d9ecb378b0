//! A bench recording as a `loopbook-recording` file: the page's samples and what ran (the
//! device, the loop, the signal, the controller) in the columns and metadata that CSV, JSON and
//! the MAT-file (`ScopeData`, for MATLAB and Octave) share, losing nothing between them.

use loopbook_protocol::{DeviceHello, LoopKind as WireLoop};
use loopbook_recording::{Column, Controller, Format, LoopKind, Meta, Recording, Signal, Source};

use super::experiment::{Experiment, Shape};
use super::recording::Recording as Samples;
use super::session::board_name;

/// The extra column: the device's own filtered speed, rad/s (what the scope and the analyses
/// read).
pub const FILTERED: &str = "velocity_filtered_rad_s";

/// Who and what a recording is, beyond its samples.
#[derive(Debug, Clone, Default)]
pub struct About {
    pub label: String,
    pub lab: String,
    pub experiment: String,
    /// ISO-8601, from the page's clock.
    pub date: String,
    pub virtual_bench: bool,
    /// The velocity filter's time constant, s.
    pub vel_filter_s: f64,
    pub notes: String,
}

/// An `f32` from the wire as the decimal it was written as (its shortest digits), so that
/// 979.62 counts per revolution stays 979.62 and not 979.6199951171875 (the page's CSV writes
/// the same digits).
fn wide(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(f64::from(x))
}

fn signal(shape: Shape) -> Signal {
    let f = wide;
    match shape {
        Shape::Constant { level } => Signal::Constant { level: f(level) },
        Shape::Step { initial, final_value, t_step_s } => {
            Signal::Step { initial: f(initial), r#final: f(final_value), t_step_s: f(t_step_s) }
        }
        Shape::Sine { amplitude, w_rad_s, offset } => {
            Signal::Sine { amplitude: f(amplitude), w_rad_s: f(w_rad_s), offset: f(offset) }
        }
        Shape::Square { amplitude, period_s, width_s, delay_s } => Signal::Square {
            amplitude: f(amplitude),
            period_s: f(period_s),
            width_s: f(width_s),
            delay_s: f(delay_s),
        },
        Shape::Ramp { start, rate_per_s, t_start_s, end } => Signal::Ramp {
            start: f(start),
            rate_per_s: f(rate_per_s),
            t_start_s: f(t_start_s),
            end: f(end),
        },
    }
}

/// The recording of `samples`, run as `what` on `device`.
///
/// # Errors
/// A recording the file model refuses (no samples, times that do not increase), in words for
/// the student.
pub fn recording(
    samples: &Samples,
    what: Option<&Experiment>,
    device: Option<&DeviceHello>,
    about: &About,
) -> Result<Recording, String> {
    let pts = &samples.points;
    let t0 = pts.first().map_or(0.0, |p| p.t_s);
    // The count unwrapped: the wrapping differences summed from the first sample's count.
    let mut count = Vec::with_capacity(pts.len());
    let mut total: i64 = pts.first().map_or(0, |p| i64::from(p.count));
    let mut prev = pts.first().map_or(0, |p| p.count);
    for p in pts {
        total += i64::from(p.count.wrapping_sub(prev));
        prev = p.count;
        count.push(total);
    }
    let text = |s: &str| (!s.is_empty()).then(|| s.to_string());
    let meta = Meta {
        label: text(&about.label),
        lab: text(&about.lab),
        experiment: text(&about.experiment),
        date: text(&about.date),
        source: Some(if about.virtual_bench { Source::Virtual } else { Source::Board }),
        board: device.map(|h| board_name(h.board).to_string()),
        firmware: device
            .map(|h| format!("{}.{}.{}", h.firmware.major, h.firmware.minor, h.firmware.patch)),
        protocol: device.map(|h| u32::from(h.protocol)),
        rate_hz: device.map(|h| f64::from(h.rate_hz)),
        loop_kind: what.map(|e| match e.loop_kind {
            WireLoop::OpenLoop => LoopKind::OpenLoop,
            WireLoop::Velocity => LoopKind::Velocity,
            WireLoop::Position => LoopKind::Position,
        }),
        signal: what.map(|e| signal(e.shape)),
        controller: what.map(|e| Controller {
            kp: wide(e.kp),
            ki: wide(e.ki),
            kd: 0.0,
            tf_s: 0.0,
            ff_pos_v: wide(e.ff_pos_v),
            ff_neg_v: wide(e.ff_neg_v),
            v_limit: device.map_or(12.0, |h| wide(h.v_max)),
        }),
        vel_filter_s: (about.vel_filter_s > 0.0).then_some(about.vel_filter_s),
        counts_per_rev: device.map(|h| wide(h.counts_per_rev)),
        notes: text(&about.notes),
        extra: Vec::new(),
    };
    let real = |f: &dyn Fn(&super::recording::Point) -> f64| pts.iter().map(f).collect::<Vec<_>>();
    let columns = vec![
        Column::real("t_s", real(&|p| p.t_s - t0)),
        Column::real("u_V", real(&|p| wide(p.u_v))),
        Column::count(count),
        Column::real("velocity_rad_s", real(&|p| p.velocity_rad_s.unwrap_or(f64::NAN))),
        Column::real("setpoint", real(&|p| wide(p.setpoint))),
        Column::real(FILTERED, real(&|p| wide(p.device_velocity_rad_s))),
    ];
    Recording::new(meta, columns).map_err(|e| e.to_string())
}

/// The file's bytes in `format`.
///
/// # Errors
/// What the writer refuses, in words for the student.
pub fn bytes(rec: &Recording, format: Format) -> Result<Vec<u8>, String> {
    format.write(rec).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;
    use crate::bench::session::tests::Rig;
    use loopbook_recording::Values;

    #[test]
    fn a_recorded_step_goes_through_every_format_unchanged() {
        let mut r = Rig::connect();
        r.page.arm(11);
        r.flush();
        r.run_ms(50.0);
        r.page.start_recording();
        r.page.run(&Experiment::STEP_0_7);
        r.flush();
        r.run_ms(1500.0);
        r.page.stop_recording();
        let samples = r.page.recording().unwrap();
        let about = About {
            label: "Step 0 → 7 V".into(),
            lab: "hexamotor-velocity".into(),
            experiment: "step-0-7".into(),
            date: "2026-12-17T12:00:00Z".into(),
            virtual_bench: true,
            vel_filter_s: 0.05,
            notes: String::new(),
        };
        let rec = recording(samples, Some(&Experiment::STEP_0_7), r.page.hello(), &about).unwrap();
        assert_eq!(rec.meta().firmware.as_deref(), Some("0.2.0"));
        assert_eq!(rec.meta().counts_per_rev, Some(979.62));
        assert_eq!(
            rec.meta().signal,
            Some(Signal::Step { initial: 0.0, r#final: 7.0, t_step_s: 1.0 })
        );
        let n = samples.points.len();
        assert!(n > 280, "{n}");
        for format in Format::ALL {
            let back = format.read(&bytes(&rec, format).unwrap()).unwrap();
            assert_eq!(back, rec, "{format:?}");
        }
        // The MAT-file holds ScopeData for MATLAB's `plot(ScopeData.time, ...)`.
        let mat = bytes(&rec, Format::Mat).unwrap();
        assert!(mat.starts_with(b"MATLAB 5.0 MAT-file"));
        assert!(mat.windows(9).any(|w| w == b"ScopeData"));
        // The count keeps turning past the wire's 32 bits (a sum of wrapping differences).
        let Values::Count(c) = &rec.column("count").unwrap().values else { panic!() };
        assert!(c.windows(2).all(|w| w[1] >= w[0]), "the motor only turns forwards");
    }
}
