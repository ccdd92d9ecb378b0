//! A bench recording as a `loopbook-recording` file: the page's samples and what ran (the
//! device, the loop, the signal, the controller) in the columns and metadata that CSV, JSON and
//! the MAT-file (`ScopeData`, for MATLAB and Octave) share, losing nothing between them.

use loopbook_protocol::{DeviceHello, LoopKind as WireLoop};
use loopbook_recording::{Column, Controller, Format, LoopKind, Meta, Recording, Signal, Source};
use serde::{Deserialize, Serialize};

use super::experiment::{Experiment, Shape};
use super::recording::Recording as Samples;
use super::session::board_name;

/// The extra column: the device's own filtered speed, rad/s (what the scope and the analyses
/// read).
pub const FILTERED: &str = "velocity_filtered_rad_s";

/// What a recording says of the device it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Device {
    pub board: String,
    pub firmware: String,
    pub protocol: u32,
    pub rate_hz: f64,
    pub counts_per_rev: f64,
    pub v_max: f64,
}

impl From<&DeviceHello> for Device {
    fn from(h: &DeviceHello) -> Device {
        Device {
            board: board_name(h.board).to_string(),
            firmware: format!("{}.{}.{}", h.firmware.major, h.firmware.minor, h.firmware.patch),
            protocol: u32::from(h.protocol),
            rate_hz: f64::from(h.rate_hz),
            counts_per_rev: wide(h.counts_per_rev),
            v_max: wide(h.v_max),
        }
    }
}

/// Who and what a recording is, beyond its samples.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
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
pub fn wide(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(f64::from(x))
}

pub fn signal(shape: Shape) -> Signal {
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
        // What the device runs: the frequencies in Hz, as the protocol carries them.
        Shape::Chirp { amplitude, w0_rad_s, w1_rad_s, chirp_s } => Signal::Chirp {
            amplitude: f(amplitude),
            f0_hz: f(w0_rad_s / std::f32::consts::TAU),
            f1_hz: f(w1_rad_s / std::f32::consts::TAU),
            duration_s: f(chirp_s),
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
    device: Option<&Device>,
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
        board: device.map(|d| d.board.clone()),
        firmware: device.map(|d| d.firmware.clone()),
        protocol: device.map(|d| d.protocol),
        rate_hz: device.map(|d| d.rate_hz),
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
            v_limit: device.map_or(12.0, |d| d.v_max),
        }),
        vel_filter_s: (about.vel_filter_s > 0.0).then_some(about.vel_filter_s),
        counts_per_rev: device.map(|d| d.counts_per_rev),
        notes: text(&about.notes),
        extra: starts(&samples.run_starts_s).into_iter().collect(),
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

/// The extra metadata field that holds when each run of a sweep began, s, separated by spaces;
/// an analysis of the file cuts the recording there as the live one did.
pub const RUN_STARTS: &str = "run_starts_s";

fn starts(t: &[f64]) -> Option<(String, String)> {
    let text: Vec<String> = t.iter().map(|x| format!("{x}")).collect();
    (t.len() > 1).then(|| (RUN_STARTS.to_string(), text.join(" ")))
}

/// Numbers per sample in the journal: t, u, count, velocity (NaN when none), interval, the
/// device's filtered speed, setpoint.
pub const JOURNAL_STRIDE: usize = 7;

/// Samples as the journal stores them, [`JOURNAL_STRIDE`] numbers each.
pub fn encode_points(points: &[super::recording::Point]) -> Vec<f64> {
    let mut out = Vec::with_capacity(points.len() * JOURNAL_STRIDE);
    for p in points {
        out.extend_from_slice(&[
            p.t_s,
            f64::from(p.u_v),
            f64::from(p.count),
            p.velocity_rad_s.unwrap_or(f64::NAN),
            p.interval_s,
            f64::from(p.device_velocity_rad_s),
            f64::from(p.setpoint),
        ]);
    }
    out
}

/// The samples back from the journal (a trailing partial sample is dropped).
pub fn decode_points(data: &[f64]) -> Vec<super::recording::Point> {
    data.chunks_exact(JOURNAL_STRIDE)
        .map(|c| super::recording::Point {
            t_s: c.first().copied().unwrap_or(0.0),
            u_v: c.get(1).copied().unwrap_or(0.0) as f32,
            count: c.get(2).copied().unwrap_or(0.0) as i32,
            velocity_rad_s: c.get(3).copied().filter(|v| v.is_finite()),
            interval_s: c.get(4).copied().unwrap_or(0.0),
            device_velocity_rad_s: c.get(5).copied().unwrap_or(0.0) as f32,
            setpoint: c.get(6).copied().unwrap_or(0.0) as f32,
        })
        .collect()
}

/// What the journal keeps besides the samples: who and what, the device, and the first run
/// as numbers (`encode_experiment`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JournalMeta {
    pub about: About,
    pub device: Option<Device>,
    pub experiment: Option<Vec<f64>>,
    /// When each run began (`www/recordings.js` adds it when the recording ends).
    #[serde(default)]
    pub run_starts_s: Vec<f64>,
}

/// An experiment as numbers: loop (0 open, 1 velocity, 2 position), shape (0 constant, 1 step,
/// 2 sine, 3 square, 4 ramp, 5 chirp), four shape parameters, kp, ki, the two feed-forwards,
/// kd.
pub fn encode_experiment(e: &Experiment) -> Vec<f64> {
    let (kind, p): (f64, [f32; 4]) = match e.shape {
        Shape::Constant { level } => (0.0, [level, 0.0, 0.0, 0.0]),
        Shape::Step { initial, final_value, t_step_s } => {
            (1.0, [initial, final_value, t_step_s, 0.0])
        }
        Shape::Sine { amplitude, w_rad_s, offset } => (2.0, [amplitude, w_rad_s, offset, 0.0]),
        Shape::Square { amplitude, period_s, width_s, delay_s } => {
            (3.0, [amplitude, period_s, width_s, delay_s])
        }
        Shape::Ramp { start, rate_per_s, t_start_s, end } => {
            (4.0, [start, rate_per_s, t_start_s, end])
        }
        Shape::Chirp { amplitude, w0_rad_s, w1_rad_s, chirp_s } => {
            (5.0, [amplitude, w0_rad_s, w1_rad_s, chirp_s])
        }
    };
    let lp = match e.loop_kind {
        WireLoop::OpenLoop => 0.0,
        WireLoop::Velocity => 1.0,
        WireLoop::Position => 2.0,
    };
    let mut v = vec![lp, kind];
    v.extend(p.iter().map(|x| f64::from(*x)));
    v.extend([e.kp, e.ki, e.ff_pos_v, e.ff_neg_v, e.kd].iter().map(|x| f64::from(*x)));
    v
}

/// The experiment back from [`encode_experiment`]'s numbers (ten of them, from before the
/// position loop's Kd, read with Kd = 0); `None` for anything else.
pub fn decode_experiment(v: &[f64]) -> Option<Experiment> {
    let (v, kd) = match v.len() {
        10 => (v, 0.0),
        11 => (v.get(..10)?, v.get(10).copied()?),
        _ => return None,
    };
    let [lp, kind, a, b, c, d, kp, ki, ffp, ffn] = <[f64; 10]>::try_from(v).ok()?;
    let f = |x: f64| x as f32;
    let loop_kind = match lp as i32 {
        0 => WireLoop::OpenLoop,
        1 => WireLoop::Velocity,
        2 => WireLoop::Position,
        _ => return None,
    };
    let shape = match kind as i32 {
        0 => Shape::Constant { level: f(a) },
        1 => Shape::Step { initial: f(a), final_value: f(b), t_step_s: f(c) },
        2 => Shape::Sine { amplitude: f(a), w_rad_s: f(b), offset: f(c) },
        3 => Shape::Square { amplitude: f(a), period_s: f(b), width_s: f(c), delay_s: f(d) },
        4 => Shape::Ramp { start: f(a), rate_per_s: f(b), t_start_s: f(c), end: f(d) },
        5 => Shape::Chirp { amplitude: f(a), w0_rad_s: f(b), w1_rad_s: f(c), chirp_s: f(d) },
        _ => return None,
    };
    Some(Experiment {
        loop_kind,
        shape,
        kp: f(kp),
        ki: f(ki),
        kd: f(kd),
        ff_pos_v: f(ffp),
        ff_neg_v: f(ffn),
    })
}

/// A recording the journal kept, as a file in `format` (`csv`, `json`, `mat`).
///
/// # Errors
/// Unreadable metadata, or what the file model refuses, in words for the student.
pub fn recovered(meta_json: &str, data: &[f64], format: Format) -> Result<Vec<u8>, String> {
    let meta: JournalMeta = serde_json::from_str(meta_json)
        .map_err(|e| format!("the kept recording's details are unreadable ({e})"))?;
    let mut samples = Samples::start(&meta.about.label, None);
    for p in decode_points(data) {
        samples.push(p);
    }
    samples.run_starts_s = meta.run_starts_s.clone();
    let what = meta.experiment.as_deref().and_then(decode_experiment);
    let mut about = meta.about.clone();
    let note = "recovered from the browser's journal after the page was left mid-run";
    about.notes =
        if about.notes.is_empty() { note.into() } else { format!("{}; {note}", about.notes) };
    bytes(&recording(&samples, what.as_ref(), meta.device.as_ref(), &about)?, format)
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
        let device = r.page.hello().map(Device::from);
        let rec = recording(samples, Some(&Experiment::STEP_0_7), device.as_ref(), &about).unwrap();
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
        // What the journal keeps gives back the same file.
        let meta = JournalMeta {
            about: about.clone(),
            device: device.clone(),
            experiment: Some(encode_experiment(&Experiment::STEP_0_7)),
            run_starts_s: Vec::new(),
        };
        let again = recovered(
            &serde_json::to_string(&meta).unwrap(),
            &encode_points(&samples.points),
            Format::Json,
        )
        .unwrap();
        let back = Format::Json.read(&again).unwrap();
        assert_eq!(back.columns(), rec.columns());
        assert_eq!(back.meta().signal, rec.meta().signal);
        assert!(back.meta().notes.as_deref().unwrap_or("").contains("recovered"));
        for e in [
            Experiment::STEP_0_7,
            Experiment {
                shape: Shape::Ramp { start: 0.0, rate_per_s: -0.1, t_start_s: 0.5, end: -1.0 },
                ..Experiment::STEP_0_7
            },
            Experiment {
                shape: Shape::Chirp {
                    amplitude: 5.0,
                    w0_rad_s: 1.0,
                    w1_rad_s: 60.0,
                    chirp_s: 20.0,
                },
                ..Experiment::STEP_0_7
            },
        ] {
            assert_eq!(decode_experiment(&encode_experiment(&e)), Some(e));
        }
        assert_eq!(decode_experiment(&[1.0, 2.0]), None);
        // The count keeps turning past the wire's 32 bits (a sum of wrapping differences).
        let Values::Count(c) = &rec.column("count").unwrap().values else { panic!() };
        assert!(c.windows(2).all(|w| w[1] >= w[0]), "the motor only turns forwards");
    }
}
