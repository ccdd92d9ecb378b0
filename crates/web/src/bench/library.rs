//! A lab's recordings: the runs the browser kept (the journal's form: the bench's metadata and
//! [`super::export::JOURNAL_STRIDE`] numbers per sample) and recording files loaded back into an
//! experiment (CSV, JSON or MAT-file, as the page or `loopbook recording convert` wrote them),
//! both as one [`Recording`] of `loopbook-recording`.
//!
//! From a recording this module gives what the library lists ([`describe`]), the checks before
//! an experiment's analysis reads a file ([`check`]) and the analysis itself ([`analyse`]),
//! which turns the file's columns back into the page's samples exactly: the exported `f32`
//! values (voltage, setpoint, the device's filtered speed) are read back as the same `f32`, and
//! each velocity's interval is the whole number of µs between two device times. So a recording
//! analysed after a round trip through any of the three formats gives the measurements the live
//! run gave, bit for bit. Pure: no DOM, no clock; tested natively on the virtual bench.

use loopbook_labs::{ExperimentSpec, SignalShape};
use loopbook_recording::{Format, LoopKind, Recording, Signal, Source};
use sim_core::expr::Env;

use super::export::{self, FILTERED, JournalMeta, decode_experiment, decode_points};
use super::procedure::{self, Outcome, Segment};
use super::recording::{Point, Recording as Samples};
use crate::plot::format::num;

/// A recording file's bytes read by the reader its name's extension picks.
///
/// # Errors
/// The reader's message, after the file's name (an unknown extension, a damaged file, a
/// missing column).
pub fn read_file(name: &str, bytes: &[u8]) -> Result<Recording, String> {
    let format = Format::from_name(name).map_err(|e| e.in_file(name))?;
    format.read(bytes).map_err(|e| e.in_file(name))
}

/// A run the journal kept, as a recording.
///
/// # Errors
/// Unreadable metadata, or samples the file model refuses, in words for the student.
pub fn from_journal(meta_json: &str, data: &[f64]) -> Result<Recording, String> {
    let meta: JournalMeta = serde_json::from_str(meta_json)
        .map_err(|e| format!("the kept recording's details are unreadable ({e})"))?;
    let mut samples = Samples::start(&meta.about.label, None);
    for p in decode_points(data) {
        samples.push(p);
    }
    samples.run_starts_s = meta.run_starts_s;
    let what = meta.experiment.as_deref().and_then(decode_experiment);
    export::recording(&samples, what.as_ref(), meta.device.as_ref(), &meta.about)
}

/// The recording a library entry holds: a loaded file's `recording` (JSON), else the journal's
/// `meta` and `data`.
///
/// # Errors
/// What [`from_journal`] or the JSON reader refuses.
pub fn from_entry(meta_json: &str, data: &[f64], recording: &str) -> Result<Recording, String> {
    if recording.is_empty() {
        from_journal(meta_json, data)
    } else {
        Format::Json.read(recording.as_bytes()).map_err(|e| e.to_string())
    }
}

/// A wire `f32` back from the decimal the export wrote for it ([`export::wide`]).
fn narrow(x: f64) -> f32 {
    format!("{x}").parse().unwrap_or(x as f32)
}

/// The page's samples of a recording, and a note when the device's filtered speed is missing
/// (then the host's velocity stands in for it).
///
/// # Errors
/// A recording without a speed to analyse.
pub fn samples(rec: &Recording) -> Result<(Samples, Option<String>), String> {
    let t = rec.t_s();
    let u = rec.real("u_V").unwrap_or_default();
    let w = rec.real("velocity_rad_s").unwrap_or_default();
    let r = rec.real("setpoint").unwrap_or_default();
    let (filtered, note) = match rec.real(FILTERED) {
        Some(f) => (f.to_vec(), None),
        None => {
            // The host's velocity, a missing value holding the one before.
            let mut last = 0.0;
            let f = w
                .iter()
                .map(|&x| {
                    if x.is_finite() {
                        last = x;
                    }
                    last
                })
                .collect();
            (
                f,
                Some(format!(
                    "the file has no column `{FILTERED}` (the device's filtered speed), so `velocity_rad_s` is analysed instead"
                )),
            )
        }
    };
    let count = rec.count();
    let mut out = Samples::start(rec.meta().label.as_deref().unwrap_or("—"), None);
    // The device's time step in whole µs, as the session derived it.
    let step_us = |k: usize| -> f64 {
        match (k.checked_sub(1).and_then(|j| t.get(j)), t.get(k)) {
            (Some(a), Some(b)) => ((b - a) * 1e6).round(),
            _ => 0.0,
        }
    };
    for (k, &t_s) in t.iter().enumerate() {
        let velocity = w.get(k).copied().filter(|v| v.is_finite());
        // The first sample's interval began before the recording: the next one's stands in.
        let dt_us = if k == 0 { step_us(1) } else { step_us(k) };
        out.push(Point {
            t_s,
            u_v: u.get(k).copied().map_or(0.0, narrow),
            // The wire's count wraps at 32 bits, as the unwrapped column's differences do.
            count: count.get(k).copied().unwrap_or(0) as i32,
            velocity_rad_s: velocity,
            interval_s: if velocity.is_some() { dt_us * 1e-6 } else { 0.0 },
            device_velocity_rad_s: filtered.get(k).copied().map_or(0.0, narrow),
            setpoint: r.get(k).copied().map_or(0.0, narrow),
        });
    }
    Ok((out, note))
}

/// The signal that `spec` runs with `values`, as the files write it; `None` when it does not
/// evaluate (a value not known on this machine). The controller's settings do not matter
/// here, so an unmade feed-forward measurement does not stop the check.
fn expected_signal(spec: &ExperimentSpec, values: &Env) -> Option<Signal> {
    let mut s = spec.clone();
    s.kp = None;
    s.ki = None;
    s.ff_pos = None;
    s.ff_neg = None;
    let runs = procedure::plan(&s, values).ok()?;
    runs.first().map(|r| export::signal(r.experiment.shape))
}

/// A signal in words: `step 0 → 7 at 1 s`.
pub fn signal_text(s: &Signal) -> String {
    let n = |x: f64| num(x, 4);
    match *s {
        Signal::Constant { level } => format!("constant {}", n(level)),
        Signal::Step { initial, r#final, t_step_s } => {
            format!("step {} → {} at {} s", n(initial), n(r#final), n(t_step_s))
        }
        Signal::Sine { amplitude, w_rad_s, offset } => {
            format!(
                "sine of amplitude {} at {} rad/s, offset {}",
                n(amplitude),
                n(w_rad_s),
                n(offset)
            )
        }
        Signal::Square { amplitude, period_s, width_s, delay_s } => format!(
            "pulses of {} every {} s, {} s wide, from {} s",
            n(amplitude),
            n(period_s),
            n(width_s),
            n(delay_s)
        ),
        Signal::Chirp { amplitude, f0_hz, f1_hz, duration_s } => format!(
            "chirp of amplitude {} from {} to {} Hz in {} s",
            n(amplitude),
            n(f0_hz),
            n(f1_hz),
            n(duration_s)
        ),
        Signal::Ramp { start, rate_per_s, t_start_s, end } => format!(
            "ramp from {} at {} per s from {} s, to {}",
            n(start),
            n(rate_per_s),
            n(t_start_s),
            n(end)
        ),
    }
}

/// Whether `rec` may be analysed as experiment `spec` of lab `lab`: the notes to show with the
/// result (what the file does not say), or why not.
///
/// # Errors
/// A recording of another lab or another experiment, or of another signal than the one this
/// experiment runs, in words for the student.
pub fn check(
    rec: &Recording,
    lab: &str,
    spec: &ExperimentSpec,
    values: &Env,
) -> Result<Vec<String>, String> {
    let meta = rec.meta();
    let mut notes = Vec::new();
    if let Some(other) = meta.lab.as_deref().filter(|l| !l.is_empty() && *l != lab) {
        return Err(format!(
            "this recording was made in the lab `{other}`, not in this one (`{lab}`): open that lab's page to load it"
        ));
    }
    if let Some(other) = meta.experiment.as_deref().filter(|e| !e.is_empty() && *e != spec.id) {
        return Err(format!(
            "this recording is of the experiment `{other}`, not of “{}” (`{}`): load it into its own experiment, whose analysis fits it",
            spec.title, spec.id
        ));
    }
    let wanted = match spec.signal {
        SignalShape::Constant => "constant",
        SignalShape::Step => "step",
        SignalShape::Sine | SignalShape::Sweep => "sine",
        SignalShape::Square => "square",
        SignalShape::Ramp => "ramp",
        SignalShape::Chirp => "chirp",
    };
    match (&meta.signal, expected_signal(spec, values)) {
        (None, _) => notes.push(format!(
            "the file does not say which signal ran: it is analysed as this experiment's {wanted}"
        )),
        (Some(got), _) if got.parts().0 != wanted => {
            return Err(format!(
                "this recording's signal is a {}, but this experiment runs a {wanted}: its analysis would measure nothing meaningful",
                signal_text(got)
            ));
        }
        // A constant level is the student's to move during the run.
        (Some(got), Some(want)) if *got != want && spec.signal != SignalShape::Constant => {
            return Err(format!(
                "this recording's signal is a {}, but this experiment runs a {}: record it with this experiment's signal",
                signal_text(got),
                signal_text(&want)
            ));
        }
        _ => {}
    }
    if meta.experiment.is_none() {
        notes.push("the file does not name its experiment".into());
    }
    Ok(notes)
}

/// When each run began, as the recording's metadata keeps it ([`export::RUN_STARTS`]).
fn run_starts(rec: &Recording) -> Option<Vec<f64>> {
    let (_, text) = rec.meta().extra.iter().find(|(k, _)| k == export::RUN_STARTS)?;
    text.split_whitespace().map(|x| x.parse::<f64>().ok().filter(|t| t.is_finite())).collect()
}

/// The parts of a recording each of `spec`'s runs had: where the recording says its runs
/// began, else the planned lengths one after the other (a live sweep moves on at the first
/// batch after each length, a few ms later).
fn segments(spec: &ExperimentSpec, values: &Env, rec: &Recording, total_s: f64) -> Vec<Segment> {
    let mut s = spec.clone();
    s.kp = None;
    s.ki = None;
    s.ff_pos = None;
    s.ff_neg = None;
    let runs = procedure::plan(&s, values).unwrap_or_default();
    let kept = run_starts(rec).filter(|t| t.len() == runs.len());
    let mut planned = 0.0;
    let starts: Vec<f64> = match kept {
        Some(t) => t,
        None => runs
            .iter()
            .map(|r| {
                let t0 = planned;
                planned += r.duration_s;
                t0
            })
            .collect(),
    };
    runs.iter()
        .enumerate()
        .map(|(k, run)| Segment {
            t0_s: starts.get(k).copied().unwrap_or(total_s),
            t1_s: starts.get(k + 1).copied().unwrap_or(total_s),
            omega: run.omega,
            band: run.band(),
        })
        .collect()
}

/// The device's velocity filter for a recording, as the live analysis takes it: the boot
/// default of a device with the recording's output limit.
fn filter_s(rec: &Recording) -> f64 {
    let v_max = rec.meta().controller.map_or(12.0, |c| c.v_limit);
    f64::from(loopbook_protocol::Params::boot_defaults(v_max as f32).vel_filter_s)
}

/// What a recording gives as an experiment.
#[derive(Debug, Clone)]
pub struct Analysed {
    /// The page's samples.
    pub samples: Samples,
    /// The analysis's outcome, or why there is none.
    pub outcome: Result<Outcome, String>,
    /// The note of [`samples`].
    pub note: Option<String>,
}

/// What a recording gives as experiment `spec` with `values`.
///
/// # Errors
/// A recording without a speed to analyse.
pub fn analyse(rec: &Recording, spec: &ExperimentSpec, values: &Env) -> Result<Analysed, String> {
    let (samples, note) = samples(rec)?;
    let segs = segments(spec, values, rec, samples.duration_s());
    let outcome = procedure::analyse(spec, &samples, &segs, filter_s(rec));
    Ok(Analysed { samples, outcome, note })
}

/// What the library lists of a recording, in order: (what, value), the missing fields left out.
pub fn describe(rec: &Recording) -> Vec<(&'static str, String)> {
    let m = rec.meta();
    let mut rows = Vec::new();
    let mut put = |k: &'static str, v: Option<String>| {
        if let Some(v) = v.filter(|v| !v.is_empty()) {
            rows.push((k, v));
        }
    };
    put("experiment", m.experiment.clone());
    put("date", m.date.clone());
    put(
        "bench",
        match (m.source, &m.board) {
            (Some(Source::Virtual), _) => Some("virtual bench".into()),
            (_, Some(b)) => Some(format!("board {b}")),
            (Some(Source::Board), None) => Some("board".into()),
            (None, None) => None,
        },
    );
    put(
        "firmware",
        match (&m.firmware, m.protocol) {
            (Some(f), Some(p)) => Some(format!("{f}, protocol {p}")),
            (Some(f), None) => Some(f.clone()),
            (None, Some(p)) => Some(format!("protocol {p}")),
            (None, None) => None,
        },
    );
    put("sample rate", m.rate_hz.map(|r| format!("{} Hz", num(r, 4))));
    put(
        "loop",
        m.loop_kind.map(|l| {
            match l {
                LoopKind::OpenLoop => "open loop",
                LoopKind::Velocity => "velocity loop",
                LoopKind::Position => "position loop",
            }
            .to_string()
        }),
    );
    put(
        "gains",
        m.controller.map(|c| {
            format!(
                "kp = {}, ki = {}, feed-forward +{} / −{} V",
                num(c.kp, 4),
                num(c.ki, 4),
                num(c.ff_pos_v, 4),
                num(c.ff_neg_v, 4)
            )
        }),
    );
    put("signal", m.signal.as_ref().map(signal_text));
    let t = rec.t_s();
    let length = t.last().zip(t.first()).map_or(0.0, |(b, a)| b - a);
    put("length", Some(format!("{} s, {} samples", num(length, 4), rec.rows())));
    put("notes", m.notes.clone());
    rows
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic, clippy::float_cmp)]
    use super::*;
    use crate::bench::export::{About, Device, bytes, encode_experiment, encode_points};
    use crate::bench::procedure::{Progress, Runner};
    use crate::bench::session::tests::Rig;

    /// The HexaMotor chapter's experiment `id`, as the page has it.
    fn spec(id: &str) -> ExperimentSpec {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../labs");
        let lab = loopbook_labs::render::render_lab(&root.join("hexamotor-velocity")).unwrap();
        lab.experiments.into_iter().find(|e| e.id == id).unwrap()
    }

    fn about(id: &str) -> About {
        About {
            label: "a run".into(),
            lab: "hexamotor-velocity".into(),
            experiment: id.into(),
            date: "2026-12-17T12:00:00Z".into(),
            virtual_bench: true,
            vel_filter_s: 0.05,
            notes: String::new(),
        }
    }

    /// Runs `spec` live on the virtual bench: the recording as the page exports it, and the
    /// live analysis's outcome.
    fn live(rig: &mut Rig, spec: &ExperimentSpec, values: &Env) -> (Recording, Outcome, String) {
        let mut runner = Runner::start(spec, values, &mut rig.page).unwrap();
        rig.flush();
        loop {
            rig.run_ms(20.0);
            let p = runner.poll(&mut rig.page);
            rig.flush();
            if p == Progress::Done {
                break;
            }
        }
        let first = runner.first();
        // What the page keeps of the run (`lab` keeps the same).
        let starts = runner.starts_s().to_vec();
        let out = runner.finish(&mut rig.page).unwrap();
        rig.flush();
        rig.run_ms(100.0);
        let mut samples = rig.page.recording().unwrap().clone();
        samples.run_starts_s = starts.clone();
        let device = rig.page.hello().map(Device::from);
        let rec =
            export::recording(&samples, first.as_ref(), device.as_ref(), &about(&spec.id)).unwrap();
        let meta = JournalMeta {
            about: about(&spec.id),
            device,
            experiment: first.as_ref().map(encode_experiment),
            run_starts_s: starts,
        };
        let journal = serde_json::to_string(&meta).unwrap();
        // The journal's own copy gives the same recording.
        assert_eq!(from_journal(&journal, &encode_points(&samples.points)).unwrap(), rec);
        (rec, out, journal)
    }

    fn armed() -> Rig {
        let mut r = Rig::connect();
        r.page.arm(0x5eed);
        r.flush();
        r.run_ms(50.0);
        r
    }

    #[test]
    fn a_step_loaded_back_from_every_format_measures_what_the_live_run_measured() {
        let mut rig = armed();
        let mut values = Env::new();
        values.insert("Tf".into(), 0.05);
        // The dead zone as the earlier experiments would have measured it.
        values.insert("V_dead_pos".into(), 0.33);
        values.insert("V_dead_neg".into(), -0.31);
        let step = spec("step-0-7");
        let (rec, out, _) = live(&mut rig, &step, &values);
        assert_eq!(out.measured.len(), 2);
        assert!((out.measured[0].value - 2.42).abs() < 0.1, "{:?}", out.measured);
        for format in Format::ALL {
            let file = bytes(&rec, format).unwrap();
            let name = format!("hexamotor-velocity-step-0-7.{}", format.extension());
            let back = read_file(&name, &file).unwrap();
            // On another machine, before any dead zone is measured there.
            assert_eq!(
                check(&back, "hexamotor-velocity", &step, &Env::new()).unwrap(),
                Vec::<String>::new()
            );
            let again = analyse(&back, &step, &values).unwrap();
            assert_eq!(again.note, None);
            assert_eq!(again.outcome.unwrap(), out, "{format:?}");
        }
    }

    #[test]
    fn a_sweep_loaded_back_measures_what_the_live_run_measured() {
        let mut rig = armed();
        let mut values = Env::new();
        values.insert("Tf".into(), 0.05);
        values.insert("V_dead_pos".into(), 0.33);
        values.insert("V_dead_neg".into(), -0.31);
        let sweep = spec("sweep");
        let (rec, out, journal) = live(&mut rig, &sweep, &values);
        assert_eq!(out.rows.len(), 7);
        assert!(journal.contains("\"experiment\":\"sweep\""));
        // The file says where each frequency began, so its analysis cuts the recording there.
        for format in Format::ALL {
            let name = format!("sweep.{}", format.extension());
            let back = read_file(&name, &bytes(&rec, format).unwrap()).unwrap();
            assert_eq!(run_starts(&back).map(|t| t.len()), Some(7));
            let again = analyse(&back, &sweep, &values).unwrap().outcome.unwrap();
            assert_eq!(again, out, "{format:?}");
        }
        // Without it (a file from elsewhere), at the planned times: within a batch of them.
        let (meta, columns) = rec.into_parts();
        let bare = Recording::new(loopbook_recording::Meta { extra: Vec::new(), ..meta }, columns)
            .unwrap();
        let again = analyse(&bare, &sweep, &values).unwrap().outcome.unwrap();
        assert_eq!(again.rows.len(), out.rows.len());
        for (a, b) in again.measured.iter().zip(&out.measured) {
            assert_eq!(a.name, b.name);
            assert!((a.value - b.value).abs() <= 1e-2 * b.value.abs(), "{a:?} against {b:?}");
        }
    }

    #[test]
    fn the_library_lists_what_ran_and_where() {
        let mut rig = armed();
        let mut values = Env::new();
        values.insert("Tf".into(), 0.05);
        values.insert("V_dead_pos".into(), 0.33);
        values.insert("V_dead_neg".into(), -0.31);
        let (rec, _, _) = live(&mut rig, &spec("step-0-7"), &values);
        let rows = describe(&rec);
        let get = |k: &str| rows.iter().find(|(n, _)| *n == k).map(|(_, v)| v.as_str()).unwrap();
        assert_eq!(get("experiment"), "step-0-7");
        assert_eq!(get("bench"), "virtual bench");
        assert_eq!(
            get("firmware"),
            format!("{}, protocol {}", "0.2.0", loopbook_protocol::PROTOCOL_VERSION)
        );
        assert_eq!(get("sample rate"), "200 Hz");
        assert_eq!(get("loop"), "open loop");
        assert_eq!(get("gains"), "kp = 0, ki = 0, feed-forward +0.33 / −0.31 V");
        assert_eq!(get("signal"), "step 0 → 7 at 1 s");
        let n = rec.rows();
        let length = rec.t_s().last().unwrap();
        assert_eq!(get("length"), format!("{} s, {n} samples", num(*length, 4)));
        assert!((4.9..5.2).contains(length), "{length}");
        assert!(rows.iter().all(|(k, _)| *k != "notes"));
    }

    #[test]
    fn files_of_another_experiment_or_signal_are_explained_not_analysed() {
        let step = spec("step-0-7");
        let mut values = Env::new();
        values.insert("Tf".into(), 0.05);
        let base = loopbook_recording::Meta {
            lab: Some("hexamotor-velocity".into()),
            experiment: Some("step-0-7".into()),
            signal: Some(Signal::Step { initial: 0.0, r#final: 7.0, t_step_s: 1.0 }),
            ..Default::default()
        };
        let columns = || {
            let t: Vec<f64> = (0..20).map(|k| f64::from(k) * 0.005).collect();
            vec![
                loopbook_recording::Column::real("t_s", t.clone()),
                loopbook_recording::Column::real("u_V", vec![0.0; 20]),
                loopbook_recording::Column::count(vec![0; 20]),
                loopbook_recording::Column::real("velocity_rad_s", vec![0.0; 20]),
                loopbook_recording::Column::real("setpoint", vec![0.0; 20]),
            ]
        };
        let with = |meta: loopbook_recording::Meta| Recording::new(meta, columns()).unwrap();
        let ok = check(&with(base.clone()), "hexamotor-velocity", &step, &values).unwrap();
        assert!(ok.is_empty());
        let e = check(
            &with(loopbook_recording::Meta { experiment: Some("sweep".into()), ..base.clone() }),
            "hexamotor-velocity",
            &step,
            &values,
        )
        .unwrap_err();
        assert!(e.contains("the experiment `sweep`, not of “Step 0 → 7 V at t = 1 s”"), "{e}");
        let e = check(&with(base.clone()), "dc-motor", &step, &values).unwrap_err();
        assert!(
            e.contains("made in the lab `hexamotor-velocity`, not in this one (`dc-motor`)"),
            "{e}"
        );
        let e = check(
            &with(loopbook_recording::Meta {
                signal: Some(Signal::Step { initial: 0.0, r#final: 5.0, t_step_s: 1.0 }),
                ..base.clone()
            }),
            "hexamotor-velocity",
            &step,
            &values,
        )
        .unwrap_err();
        assert_eq!(
            e,
            "this recording's signal is a step 0 → 5 at 1 s, but this experiment runs a step 0 → 7 at 1 s: record it with this experiment's signal"
        );
        let ramp = Signal::Ramp { start: 0.0, rate_per_s: 0.1, t_start_s: 0.5, end: 1.0 };
        let e = check(
            &with(loopbook_recording::Meta { signal: Some(ramp), ..base.clone() }),
            "hexamotor-velocity",
            &step,
            &values,
        )
        .unwrap_err();
        assert!(
            e.contains(
                "a ramp from 0 at 0.1 per s from 0.5 s, to 1, but this experiment runs a step"
            ),
            "{e}"
        );
        // A bare file is analysed, saying what it does not tell.
        let notes =
            check(&with(loopbook_recording::Meta::default()), "hexamotor-velocity", &step, &values)
                .unwrap();
        assert_eq!(notes.len(), 2, "{notes:?}");
        // Without the filtered speed, the host's velocity stands in.
        let (s, note) = samples(&with(base)).unwrap();
        assert!(note.unwrap().contains("velocity_filtered_rad_s"));
        assert_eq!(s.points.len(), 20);
        // A damaged file: the reader's own words after its name.
        let e = read_file("run.csv", b"t,y\n0,1\n").unwrap_err();
        assert!(e.starts_with("run.csv: the header `t,y` has no columns"), "{e}");
        let e = read_file("run.txt", b"").unwrap_err();
        assert!(e.starts_with("run.txt: "), "{e}");
        let e = read_file("run.mat", b"MATLAB 5.0 MAT-file, truncated").unwrap_err();
        assert!(e.starts_with("run.mat: "), "{e}");
    }
}
