//! A lab's `experiment` blocks on the bench: from a block and the values in use (the lab's
//! parameters and the measurements of earlier experiments) to the runs the session starts, and
//! from the recording to the block's measurements.
//!
//! [`Runner`] is the whole of one experiment as a state machine over a [`Session`]: it starts a
//! recording and the first run, moves a sweep on to its next frequency, ends the run when its
//! time is up and analyses the recording. It holds no clock and touches no page: the page (or a
//! test, with the virtual bench) calls [`Runner::poll`] whenever samples arrive. Every number of
//! an analysis comes from sim-core.
//! The lab page's bench (`lab`) runs it in the browser; its native test runs the whole
//! HexaMotor procedure on the virtual bench.

use loopbook_figures::model::Num;
use loopbook_figures::recording::{Mark, SweepFit};
use loopbook_labs::{Analysis, ExperimentSpec, LoopKind as SpecLoop, Scalar, SignalShape};
use loopbook_protocol::LoopKind;
use sim_core::expr::Env;
use sim_core::ident::{
    BreakawayOptions, FrfFitOptions, SineOptions, find_breakaway, fit_first_order_frf, measure_sine,
};
use sim_core::lti::tf;

use super::experiment::{Experiment, Shape};
use super::recording::Recording;
use super::session::Session;

/// One run of the device: an experiment held for `duration_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    pub experiment: Experiment,
    pub duration_s: f64,
    /// The sine's frequency, rad/s, for a sine or a sweep's run.
    pub omega: Option<f64>,
}

impl Run {
    /// The band a chirp sweeps, rad/s.
    pub fn band(&self) -> Option<(f64, f64)> {
        match self.experiment.shape {
            Shape::Chirp { w0_rad_s, w1_rad_s, .. } => {
                Some((f64::from(w0_rad_s), f64::from(w1_rad_s)))
            }
            _ => None,
        }
    }
}

/// What an analysis found: the block's measurements and, for a sweep, the table's rows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outcome {
    pub measured: Vec<Measured>,
    /// One row per frequency of a sweep (the handout's table), in the order run.
    pub rows: Vec<sim_core::ident::FreqPoint>,
    /// A chirp's estimated frequency response, one point per analysed frequency.
    pub chirp_points: Vec<sim_core::ident::FrfPoint>,
    /// Every output of the analysis by its name, measured or not (the result table).
    pub outputs: Vec<(&'static str, f64)>,
    /// A sweep's fitted first-order model, for its Bode figure.
    pub sweep_fit: Option<SweepFit>,
    /// What the analysis marks on the recording (the peak, the settling instant).
    pub marks: Vec<Mark>,
}

impl Outcome {
    /// The measured frequency response as Bode charts draw it: a sweep's rows, or a chirp's
    /// points.
    pub fn bode_rows(&self) -> Vec<loopbook_figures::recording::FrfRow> {
        if self.rows.is_empty() {
            self.chirp_points.iter().map(Into::into).collect()
        } else {
            self.rows.iter().map(Into::into).collect()
        }
    }

    /// The frequency-response table: its column headings and its rows of numbers (the phase
    /// unwrapped across the rows), a sweep's as the handout tables them, a chirp's estimate
    /// with what it gives (frequency, gain, phase, delay). Empty without either.
    pub fn freq_table(&self) -> (&'static [&'static str], Vec<Vec<f64>>) {
        let unwrapped = |mut ph: Vec<f64>| {
            sim_core::ident::unwrap_phase_deg(&mut ph);
            ph
        };
        if self.rows.is_empty() {
            let head: &[&str] =
                &["ω (rad/s)", "gain (rad/s per V)", "gain (dB)", "phase (°)", "delay (s)"];
            let ph = unwrapped(self.chirp_points.iter().map(|p| p.phase_deg).collect());
            let rows = self
                .chirp_points
                .iter()
                .zip(ph)
                .map(|(p, ph)| vec![p.w_rad_s, p.gain, p.gain_db, ph, p.delay_s])
                .collect();
            (head, rows)
        } else {
            let head: &[&str] = &[
                "ω (rad/s)",
                "input amplitude (V)",
                "largest speed (rad/s)",
                "delay (s)",
                "gain (rad/s per V)",
                "gain (dB)",
                "phase (°)",
            ];
            let ph = unwrapped(self.rows.iter().map(|p| p.phase_deg).collect());
            let rows = self
                .rows
                .iter()
                .zip(ph)
                .map(|(p, ph)| {
                    vec![p.w_rad_s, p.amp_in, p.max_out, p.delay_s, p.gain, p.gain_db, ph]
                })
                .collect();
            (head, rows)
        }
    }
}

/// A measurement made: the block's name for it and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub name: String,
    pub output: &'static str,
    pub value: f64,
}

/// The number a spec field gives with `values` (0 when the field is absent).
pub(super) fn value(s: &Option<Scalar>, field: &str, values: &Env) -> Result<f32, String> {
    match s {
        None => Ok(0.0),
        Some(s) => {
            let v =
                Num::new(s).and_then(|n| n.get(values)).map_err(|e| format!("`{field}`: {e}"))?;
            if v.is_finite() {
                Ok(v as f32)
            } else {
                Err(format!("`{field}` is not a finite number ({v})"))
            }
        }
    }
}

/// The runs of an experiment block with the values in use.
///
/// # Errors
/// An expression that does not evaluate (a measurement not made yet reads as an unknown name),
/// or a signal the bench would refuse, in words for the student.
pub fn plan(spec: &ExperimentSpec, values: &Env) -> Result<Vec<Run>, String> {
    let v = |s: &Option<Scalar>, f: &str| value(s, f, values);
    let loop_kind = match spec.loop_kind {
        SpecLoop::Open => LoopKind::OpenLoop,
        SpecLoop::Velocity => LoopKind::Velocity,
        SpecLoop::Position => LoopKind::Position,
    };
    let base = Experiment {
        loop_kind,
        shape: Shape::Constant { level: 0.0 },
        kp: v(&spec.kp, "kp")?,
        ki: v(&spec.ki, "ki")?,
        kd: v(&spec.kd, "kd")?,
        ff_pos_v: v(&spec.ff_pos, "ff-pos")?,
        ff_neg_v: v(&spec.ff_neg, "ff-neg")?.abs(),
    };
    let duration = |d: &Option<Scalar>| -> Result<f64, String> {
        let d = f64::from(v(d, "duration")?);
        if d > 0.0 {
            Ok(d)
        } else {
            Err(format!("the run must last longer than 0 s (it is {d} s)"))
        }
    };
    let one = |shape: Shape, omega: Option<f64>| -> Result<Vec<Run>, String> {
        Ok(vec![Run {
            experiment: Experiment { shape, ..base },
            duration_s: duration(&spec.duration)?,
            omega,
        }])
    };
    match spec.signal {
        SignalShape::Constant => one(Shape::Constant { level: v(&spec.level, "level")? }, None),
        SignalShape::Step => one(
            Shape::Step {
                initial: v(&spec.initial, "initial")?,
                final_value: v(&spec.final_value, "final")?,
                t_step_s: v(&spec.at, "at")?,
            },
            None,
        ),
        SignalShape::Sine => {
            let w = v(&spec.omega, "omega")?;
            one(
                Shape::Sine {
                    amplitude: v(&spec.amplitude, "amplitude")?,
                    w_rad_s: w,
                    offset: v(&spec.offset, "offset")?,
                },
                Some(f64::from(w)),
            )
        }
        SignalShape::Square => one(
            Shape::Square {
                amplitude: v(&spec.amplitude, "amplitude")?,
                period_s: v(&spec.period, "period")?,
                width_s: v(&spec.width, "width")?,
                delay_s: v(&spec.delay, "delay")?,
            },
            None,
        ),
        SignalShape::Ramp => one(
            Shape::Ramp {
                start: v(&spec.start, "start")?,
                rate_per_s: v(&spec.rate, "rate")?,
                t_start_s: v(&spec.at, "at")?,
                end: v(&spec.end, "end")?,
            },
            None,
        ),
        SignalShape::Chirp => one(
            Shape::Chirp {
                amplitude: v(&spec.amplitude, "amplitude")?,
                w0_rad_s: v(&spec.omega, "omega")?,
                w1_rad_s: v(&spec.omega_end, "omega-end")?,
                chirp_s: v(&spec.chirp_time, "chirp-time")?,
            },
            None,
        ),
        SignalShape::Sweep => {
            let amplitude = v(&spec.amplitude, "amplitude")?;
            let each = duration(&spec.per_frequency)?;
            Ok(spec
                .frequencies
                .iter()
                .map(|&w| Run {
                    experiment: Experiment {
                        shape: Shape::Sine { amplitude, w_rad_s: w as f32, offset: 0.0 },
                        ..base
                    },
                    // The phasor is read from the second half of each frequency's time, which
                    // must hold a whole period: at least 2.2 periods, longer than `per-frequency`
                    // at low frequencies.
                    duration_s: each.max(2.2 * std::f64::consts::TAU / w),
                    omega: Some(w),
                })
                .collect())
        }
    }
}

/// Where the runner is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// Recording; the fraction of the whole experiment's time done.
    Running(f64),
    /// Every run has had its time; call [`Runner::finish`].
    Done,
}

/// One run's part of the recording, s from the recording's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub t0_s: f64,
    pub t1_s: f64,
    pub omega: Option<f64>,
    /// A chirp's band, rad/s.
    pub band: Option<(f64, f64)>,
}

/// One experiment block on its way through the bench.
#[derive(Debug, Clone)]
pub struct Runner {
    spec: ExperimentSpec,
    runs: Vec<Run>,
    current: usize,
    /// Recording time at which each run started, s.
    starts: Vec<f64>,
    /// What the first run started with (kept when the gains change later).
    first: Option<Experiment>,
    /// Live gain changes: recording time (s), Kp, Ki.
    retunes: Vec<(f64, f32, f32)>,
}

impl Runner {
    /// Starts the experiment: a new recording and the first run. The session must be armed.
    ///
    /// # Errors
    /// What [`plan`] refuses, or a session that cannot run (not connected, not armed).
    pub fn start(
        spec: &ExperimentSpec,
        values: &Env,
        session: &mut Session,
    ) -> Result<Runner, String> {
        let runs = plan(spec, values)?;
        let Some(first) = runs.first() else {
            return Err("this experiment has nothing to run".into());
        };
        if !session.armed() {
            return Err("arm the motor first: it moves only while armed".into());
        }
        session.start_recording();
        session.run(&first.experiment);
        if session.running().is_none() {
            return Err("the bench did not start the run (see the messages)".into());
        }
        let first = Some(first.experiment);
        Ok(Runner {
            spec: spec.clone(),
            runs,
            current: 0,
            starts: vec![0.0],
            first,
            retunes: vec![],
        })
    }

    /// Changes the level of a running constant signal (the motor test's voltage, moved while
    /// the motor turns): the device takes the new mode at once. Returns whether it applied
    /// (not for other signals).
    pub fn set_level(&mut self, level: f32, session: &mut Session) -> bool {
        let Some(run) = self.runs.get_mut(self.current) else { return false };
        if !matches!(run.experiment.shape, Shape::Constant { .. }) {
            return false;
        }
        run.experiment.shape = Shape::Constant { level };
        session.run(&run.experiment);
        true
    }

    /// New Kp and Ki for the running velocity loop (the PI tuning experiment): sent at once,
    /// without restarting the signal or the controller. Returns whether it applied (not in open
    /// loop); later runs of a sweep keep the new gains.
    pub fn set_gains(&mut self, kp: f32, ki: f32, session: &mut Session) -> bool {
        let Some(run) = self.runs.get(self.current) else { return false };
        if run.experiment.loop_kind != LoopKind::Velocity {
            return false;
        }
        for r in self.runs.iter_mut().skip(self.current) {
            r.experiment.kp = kp;
            r.experiment.ki = ki;
        }
        if let Some(run) = self.runs.get(self.current) {
            session.retune(&run.experiment);
        }
        let t = session.recording().map_or(0.0, Recording::duration_s);
        self.retunes.push((t, kp, ki));
        true
    }

    /// The live gain changes so far: recording time (s), Kp, Ki.
    pub fn retunes(&self) -> &[(f64, f32, f32)] {
        &self.retunes
    }

    /// What the first run started with (the recording's signal and controller).
    pub fn first(&self) -> Option<Experiment> {
        self.first
    }

    /// When each run so far began, s from the recording's start.
    pub fn starts_s(&self) -> &[f64] {
        &self.starts
    }

    /// The whole experiment's length, s.
    pub fn total_s(&self) -> f64 {
        self.runs.iter().map(|r| r.duration_s).sum()
    }

    /// Moves on when the current run's time is up. Call it whenever samples arrive.
    pub fn poll(&mut self, session: &mut Session) -> Progress {
        let t = session.recording().map_or(0.0, Recording::duration_s);
        let (Some(run), Some(&start)) = (self.runs.get(self.current), self.starts.last()) else {
            return Progress::Done;
        };
        if t - start < run.duration_s {
            let total = self.total_s().max(f64::MIN_POSITIVE);
            return Progress::Running((t / total).clamp(0.0, 1.0));
        }
        self.current += 1;
        match self.runs.get(self.current) {
            Some(next) => {
                session.run(&next.experiment);
                self.starts.push(t);
                Progress::Running((t / self.total_s().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0))
            }
            None => Progress::Done,
        }
    }

    /// The parts of the recording each run had.
    pub fn segments(&self, recorded_s: f64) -> Vec<Segment> {
        self.runs
            .iter()
            .zip(&self.starts)
            .enumerate()
            .map(|(i, (run, &t0))| Segment {
                t0_s: t0,
                t1_s: self.starts.get(i + 1).copied().unwrap_or(recorded_s),
                omega: run.omega,
                band: run.band(),
            })
            .collect()
    }

    /// Stops the motor and the recording and analyses it.
    ///
    /// # Errors
    /// The analysis's refusal, in words for the student (a ramp that never broke the shaft
    /// loose, a step that did not move it).
    pub fn finish(self, session: &mut Session) -> Result<Outcome, String> {
        session.stop();
        session.stop_recording();
        let filter_s = f64::from(
            loopbook_protocol::Params::boot_defaults(session.hello().map_or(12.0, |h| h.v_max))
                .vel_filter_s,
        );
        let Some(rec) = session.recording() else {
            return Err("nothing was recorded".into());
        };
        let segments = self.segments(rec.duration_s());
        analyse(&self.spec, rec, &segments, filter_s)
    }
}

/// One overlay: its expression, and its points or why it has none.
pub type Overlay = (String, Result<Vec<(f64, f64)>, String>);

/// The block's model overlays, each simulated with the recorded reference as its input
/// (`lsim`, first-order hold, from rest at the recording's first sample): (the expression,
/// the points over the recording's time). An overlay that does not evaluate or simulate is
/// left out with its reason.
pub fn overlays(spec: &ExperimentSpec, values: &Env, rec: &Recording) -> Vec<Overlay> {
    let (t, r, _) = columns(rec, spec.loop_kind);
    spec.overlays
        .iter()
        .map(|src| {
            let pts = loopbook_figures::model::Expr::parse(src)
                .and_then(|e| e.system(values))
                .and_then(|g| {
                    sim_core::response::lsim(&g, &t, &r, sim_core::response::Hold::Foh)
                        .map_err(|e| e.to_string())
                })
                .map(|resp| resp.t.iter().copied().zip(resp.y.iter().copied()).collect());
            (src.clone(), pts)
        })
        .collect()
}

/// The recording's columns, s from its start: time, reference, and what the loop controls:
/// the device's filtered speed, or for a position loop the encoder angle (rad, from the first
/// sample's count).
fn columns(rec: &Recording, loop_kind: SpecLoop) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t0 = rec.points.first().map_or(0.0, |p| p.t_s);
    let t = rec.points.iter().map(|p| p.t_s - t0).collect();
    let r = rec.points.iter().map(|p| f64::from(p.setpoint)).collect();
    let y = match loop_kind {
        SpecLoop::Position => {
            let cpr = rec.device.map_or(0.0, |h| f64::from(h.counts_per_rev));
            let c0 = rec.points.first().map_or(0, |p| p.count);
            let per_count = if cpr > 0.0 { std::f64::consts::TAU / cpr } else { 0.0 };
            rec.points.iter().map(|p| f64::from(p.count.wrapping_sub(c0)) * per_count).collect()
        }
        _ => rec.points.iter().map(|p| f64::from(p.device_velocity_rad_s)).collect(),
    };
    (t, r, y)
}

fn window(t: &[f64], cols: [&[f64]; 2], t0: f64, t1: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let idx: Vec<usize> =
        (0..t.len()).filter(|&i| t.get(i).is_some_and(|&x| x >= t0 && x < t1)).collect();
    let pick = |c: &[f64]| idx.iter().filter_map(|&i| c.get(i).copied()).collect::<Vec<f64>>();
    (pick(t), pick(cols[0]), pick(cols[1]))
}

/// The block's analysis of a recording; `filter_s` is the device's velocity filter.
///
/// # Errors
/// The analysis's refusal, in words for the student.
pub fn analyse(
    spec: &ExperimentSpec,
    rec: &Recording,
    segments: &[Segment],
    filter_s: f64,
) -> Result<Outcome, String> {
    let (t, r, w) = columns(rec, spec.loop_kind);
    let mut rows = Vec::new();
    let mut chirp_points = Vec::new();
    let mut sweep_fit = None;
    let mut marks = Vec::new();
    if t.len() < 10 {
        return Err("the recording has too few samples to analyse".into());
    }
    let outputs: Vec<(&'static str, f64)> = match spec.analysis {
        Analysis::None => Vec::new(),
        Analysis::Extremes => {
            let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let min = w.iter().copied().fold(f64::INFINITY, f64::min);
            vec![("w_max", max), ("w_min", min)]
        }
        Analysis::Breakaway => {
            let b = find_breakaway(&t, &r, &w, &BreakawayOptions::default())
                .map_err(|e| e.to_string())?;
            vec![("u_breakaway", b.u)]
        }
        Analysis::StepFit => {
            let f = rec.fit_step()?.fit;
            vec![("K", f.k), ("tau", f.tau_s), ("y0", f.y0)]
        }
        Analysis::Sine => {
            let omega =
                segments.first().and_then(|s| s.omega).ok_or("the sine has no frequency")?;
            let p = measure_sine(&t, &r, &w, omega, &SineOptions::default())
                .map_err(|e| e.to_string())?;
            vec![("gain", p.gain), ("phase_deg", p.phase_deg)]
        }
        Analysis::Sweep => {
            let mut ws = Vec::new();
            let mut hs = Vec::new();
            for s in segments {
                let Some(omega) = s.omega else { continue };
                let (ts, rs, ys) = window(&t, [&r, &w], s.t0_s, s.t1_s);
                let p = measure_sine(&ts, &rs, &ys, omega, &SineOptions::default())
                    .map_err(|e| format!("at {omega} rad/s: {e}"))?;
                ws.push(omega);
                hs.push(sim_core::Complex64::from_polar(p.gain, p.phase_deg.to_radians()));
                rows.push(p);
            }
            let filter = tf(&[1.0], &[filter_s, 1.0]).map_err(|e| e.to_string())?;
            let opts = FrfFitOptions { known_factor: Some(filter), ..FrfFitOptions::default() };
            let f = fit_first_order_frf(&ws, &hs, &opts).map_err(|e| e.to_string())?;
            sweep_fit = Some(SweepFit { k: f.k, tau_s: f.tau_s, filter_s });
            vec![("K", f.k), ("tau", f.tau_s), ("w_cutoff", f.w_cutoff_rad_s)]
        }
        Analysis::Chirp => {
            let (w0, w1) =
                segments.first().and_then(|s| s.band).ok_or("the chirp has no frequency band")?;
            let pts = chirp_response(&t, &r, &w, w0, w1)?;
            let ws: Vec<f64> = pts.iter().map(|p| p.w_rad_s).collect();
            let hs: Vec<sim_core::Complex64> = pts.iter().map(|p| p.response).collect();
            let filter = tf(&[1.0], &[filter_s, 1.0]).map_err(|e| e.to_string())?;
            let opts = FrfFitOptions { known_factor: Some(filter), ..FrfFitOptions::default() };
            let f = fit_first_order_frf(&ws, &hs, &opts).map_err(|e| e.to_string())?;
            sweep_fit = Some(SweepFit { k: f.k, tau_s: f.tau_s, filter_s });
            chirp_points = pts;
            vec![("K", f.k), ("tau", f.tau_s), ("w_cutoff", f.w_cutoff_rad_s)]
        }
        Analysis::SteadyError => vec![("e_ss", steady_error(&t, &r, &w)?)],
        Analysis::StepInfo => {
            let (i, t0) = first_rise(&t, &r, &w)?;
            if let Some(tp) = i.peak_time {
                let at = t.iter().position(|&x| x >= t0 + tp);
                let y = at.and_then(|k| w.get(k).copied());
                let label = format!("peak at {} s", crate::plot::format::num(tp, 3));
                marks.push(Mark { label, t_s: t0 + tp, y });
            }
            if let Some(ts) = i.settling_time {
                let label = format!("settled (2 %) at {} s", crate::plot::format::num(ts, 3));
                marks.push(Mark { label, t_s: t0 + ts, y: None });
            }
            vec![
                ("t_peak", i.peak_time.ok_or("the response has no peak inside the first pulse")?),
                (
                    "t_settle",
                    i.settling_time.ok_or(
                        "the response does not settle within 2 % inside the first pulse: lengthen the pulse, or tune the loop",
                    )?,
                ),
                ("overshoot_pct", i.overshoot_pct.unwrap_or(0.0)),
            ]
        }
    };
    let measured = spec
        .measurements
        .iter()
        .filter_map(|m| {
            outputs.iter().find(|(o, _)| *o == m.output).map(|(o, v)| Measured {
                name: m.name.clone(),
                output: o,
                value: *v,
            })
        })
        .collect();
    Ok(Outcome { measured, rows, chirp_points, outputs, sweep_fit, marks })
}

/// Points of the frequency response a chirp from `w0` to `w1` rad/s measured: sim-core's
/// estimate at 12 frequencies spread on a log scale over the inner part of the band (its ends
/// carry half the input of its middle), on the recording's frequency grid.
fn chirp_response(
    t: &[f64],
    r: &[f64],
    y: &[f64],
    w0: f64,
    w1: f64,
) -> Result<Vec<sim_core::ident::FrfPoint>, String> {
    let len = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
    // At least three grid steps above 0: the lowest frequencies need several periods.
    let lo = (w0 * 1.2).max(3.0 * std::f64::consts::TAU / len.max(f64::MIN_POSITIVE));
    let hi = w1 * 0.9;
    if hi <= lo {
        return Err(format!(
            "the chirp's band ({} to {} rad/s) is too narrow for a {} s recording: widen it or record for longer",
            crate::plot::format::num(w0, 3),
            crate::plot::format::num(w1, 3),
            crate::plot::format::num(len, 3)
        ));
    }
    let ws = sim_core::ident::chirp_frequencies(t, lo, hi, 12).map_err(|e| e.to_string())?;
    sim_core::ident::etfe(t, r, y, &ws).map_err(|e| e.to_string())
}

/// sim-core's step metrics of the response to the first rise of the reference to its largest
/// level, up to where the reference leaves it (a pulse train's first pulse, or a step), with
/// time from the rise and the speed at the rise as the initial value.
fn first_rise(
    t: &[f64],
    r: &[f64],
    w: &[f64],
) -> Result<(sim_core::response::StepInfo, f64), String> {
    let top = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let start = (1..r.len())
        .find(|&k| r.get(k) == Some(&top) && r.get(k - 1).is_some_and(|&p| p < top))
        .ok_or("the reference never rises in this recording")?;
    let end = (start..r.len()).find(|&k| r.get(k) != Some(&top)).unwrap_or(r.len());
    let (Some(ts), Some(ws)) = (t.get(start..end), w.get(start..end)) else {
        return Err("the rise lies outside the recording".into());
    };
    let t0 = ts.first().copied().unwrap_or(0.0);
    let tt: Vec<f64> = ts.iter().map(|x| x - t0).collect();
    let opts = sim_core::response::StepInfoOptions {
        y_init: ws.first().copied(),
        ..sim_core::response::StepInfoOptions::default()
    };
    sim_core::response::stepinfo_data(&tt, ws, &opts).map(|i| (i, t0)).map_err(|e| e.to_string())
}

/// The mean error `r − ω` over the last quarter of each plateau of the reference at its
/// largest level (each pulse of a pulse train, or what follows a step), averaged over the
/// plateaus that last at least 0.2 s.
fn steady_error(t: &[f64], r: &[f64], w: &[f64]) -> Result<f64, String> {
    let top = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if top.is_nan() || top <= 0.0 {
        return Err("the reference never rises above 0, so there is no plateau to read".into());
    }
    let mut errors = Vec::new();
    let mut k = 0;
    while k < r.len() {
        if r.get(k).is_some_and(|&v| v == top) {
            let start = k;
            while r.get(k).is_some_and(|&v| v == top) {
                k += 1;
            }
            let (Some(&t0), Some(&t1)) = (t.get(start), t.get(k.saturating_sub(1))) else { break };
            if t1 - t0 >= 0.2 {
                let from = t1 - 0.25 * (t1 - t0);
                let (sum, n) = (start..k)
                    .filter(|&i| t.get(i).is_some_and(|&x| x >= from))
                    .filter_map(|i| Some(r.get(i)? - w.get(i)?))
                    .fold((0.0, 0usize), |(s, n), e| (s + e, n + 1));
                if n > 0 {
                    errors.push(sum / n as f64);
                }
            }
        } else {
            k += 1;
        }
    }
    if errors.is_empty() {
        return Err("no plateau of the reference lasts 0.2 s: record for longer".into());
    }
    Ok(errors.iter().sum::<f64>() / errors.len() as f64)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::*;
    use crate::bench::session::tests::Rig;

    fn spec(toml_json: &str) -> ExperimentSpec {
        let s: ExperimentSpec = serde_json::from_str(toml_json).unwrap();
        s.validate().unwrap();
        s
    }

    /// Runs `spec` on the virtual bench to its end; the measurements by name.
    fn run(rig: &mut Rig, spec: &ExperimentSpec, values: &Env) -> Outcome {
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
        let m = runner.finish(&mut rig.page).unwrap();
        rig.flush();
        rig.run_ms(200.0);
        m
    }

    fn get(m: &[Measured], name: &str) -> f64 {
        m.iter().find(|x| x.name == name).map(|x| x.value).unwrap()
    }

    fn armed() -> Rig {
        let mut r = Rig::connect();
        r.page.arm(0x5eed);
        r.flush();
        r.run_ms(50.0);
        assert!(r.page.armed());
        r
    }

    /// The HexaMotor's model numbers (the virtual bench's motor).
    use loopbook_virtual_bench::hexamotor as hm;

    #[test]
    fn the_hexamotor_procedure_on_the_virtual_bench() {
        let mut rig = armed();
        let mut values = Env::new();

        // 1. Motor test: the largest speed at +12 V and at −12 V.
        for (id, level, name) in [("max-pos", 12.0_f64, "w_max12"), ("max-neg", -12.0, "w_min12")] {
            let s = spec(&format!(
                r#"{{"id":"{id}","title":"t","loop":"open","signal":"constant","level":{level},
                    "duration":1.5,"analysis":"extremes",
                    "measurements":[{{"output":"{}","name":"{name}"}}]}}"#,
                if level > 0.0 { "w_max" } else { "w_min" }
            ));
            let m = run(&mut rig, &s, &values).measured;
            let w = get(&m, name);
            // Analytic: K·(12 − Coulomb) at steady state, either way.
            let expect = hm::K_RAD_S_PER_V * (12.0 - hm::COULOMB_V) * level.signum();
            assert!((w - expect).abs() < 0.05 * expect.abs(), "{name} = {w}, model {expect}");
            values.insert(name.into(), w);
        }

        // 2. The dead zone, each way: within 50 mV of the model's stiction (± its ripple).
        for (id, rate, end, name) in
            [("dead-pos", 0.1_f64, 1.5, "V_dead_pos"), ("dead-neg", -0.1, -1.5, "V_dead_neg")]
        {
            let s = spec(&format!(
                r#"{{"id":"{id}","title":"t","loop":"open","signal":"ramp","start":0,
                    "rate":{rate},"end":{end},"duration":12,"analysis":"breakaway",
                    "measurements":[{{"output":"u_breakaway","name":"{name}"}}]}}"#
            ));
            // Start from rest.
            rig.page.stop();
            rig.flush();
            rig.run_ms(1500.0);
            let m = run(&mut rig, &s, &values).measured;
            let u = get(&m, name);
            let margin = hm::FRICTION_RIPPLE_V + 0.05;
            assert!(
                (u.abs() - hm::STICTION_V).abs() <= margin,
                "{name} = {u} V, stiction {} ± {}",
                hm::STICTION_V,
                hm::FRICTION_RIPPLE_V
            );
            assert_eq!(u.signum(), rate.signum());
            values.insert(name.into(), u.abs());
        }

        // 3. Steps 0 → 7 V and 2 → 9 V with the measured dead zone fed forward: K and τ within
        //    5 % of the model's, and within 10 % of each other.
        let mut ks = Vec::new();
        for (id, initial, fin, k_name, tau_name) in
            [("step-07", 0, 7, "K_07", "tau_07"), ("step-29", 2, 9, "K_29", "tau_29")]
        {
            let s = spec(&format!(
                r#"{{"id":"{id}","title":"t","loop":"open","signal":"step","initial":{initial},
                    "final":{fin},"at":1,"duration":5,"ff-pos":"V_dead_pos","ff-neg":"V_dead_neg",
                    "analysis":"step-fit",
                    "measurements":[{{"output":"K","name":"{k_name}"}},{{"output":"tau","name":"{tau_name}"}}]}}"#
            ));
            let m = run(&mut rig, &s, &values).measured;
            let (k, tau) = (get(&m, k_name), get(&m, tau_name));
            assert!((k - hm::K_RAD_S_PER_V).abs() < 0.05 * hm::K_RAD_S_PER_V, "{id}: K = {k}");
            assert!((tau - hm::TAU_S).abs() < 0.05 * hm::TAU_S, "{id}: τ = {tau}");
            ks.push(k);
            values.insert(k_name.into(), k);
            values.insert(tau_name.into(), tau);
        }
        assert!((ks[0] - ks[1]).abs() < 0.1 * ks[1], "{ks:?}");

        // 4. The sweep: K and τ of the first-order fit through the filter within 5 %.
        let s = spec(
            r#"{"id":"sweep","title":"t","loop":"open","signal":"sweep","amplitude":7,
                "frequencies":[2,4,7,10,15,20,30],"per-frequency":4,"ff-pos":"V_dead_pos",
                "ff-neg":"V_dead_neg","analysis":"sweep",
                "measurements":[{"output":"K","name":"K_frf"},{"output":"tau","name":"tau_frf"},
                                {"output":"w_cutoff","name":"wc_frf"}]}"#,
        );
        let out = run(&mut rig, &s, &values);
        // Every row within 0.5 dB and 5° of the model through the velocity filter.
        assert_eq!(out.rows.len(), 7);
        for p in &out.rows {
            let sj = sim_core::Complex64::new(0.0, p.w_rad_s);
            let model = hm::K_RAD_S_PER_V / (hm::TAU_S * sj + 1.0) / (0.05 * sj + 1.0);
            let db = 20.0 * (p.gain / model.norm()).log10();
            let dphase = p.phase_deg - model.arg().to_degrees();
            assert!(db.abs() < 0.5, "{} rad/s: {db} dB off", p.w_rad_s);
            assert!(dphase.abs() < 5.0, "{} rad/s: {dphase}° off", p.w_rad_s);
        }
        // The Bode figure is drawn from the same fit: K and τ as measured, the board's filter.
        let fit = out.sweep_fit.unwrap();
        assert_eq!(
            (fit.k, fit.tau_s, fit.filter_s),
            (get(&out.measured, "K_frf"), get(&out.measured, "tau_frf"), f64::from(0.05_f32))
        );
        assert_eq!(out.outputs.iter().map(|o| o.0).collect::<Vec<_>>(), ["K", "tau", "w_cutoff"]);
        assert!(loopbook_figures::recording::sweep_charts(&out.bode_rows(), out.sweep_fit).is_ok());
        let m = out.measured;
        let (k, tau) = (get(&m, "K_frf"), get(&m, "tau_frf"));
        assert!((k - hm::K_RAD_S_PER_V).abs() < 0.05 * hm::K_RAD_S_PER_V, "sweep: K = {k}");
        assert!((tau - hm::TAU_S).abs() < 0.05 * hm::TAU_S, "sweep: τ = {tau}");
        assert!((get(&m, "wc_frf") - 1.0 / tau).abs() < 1e-9);

        // 4b. The same model from one chirp, 1 → 60 rad/s over 20 s, a second of rest after it:
        //     every estimated point within 0.5 dB and 5° of the model through the filter, and K
        //     and τ within 5 %.
        let s = spec(
            r#"{"id":"chirp","title":"t","loop":"open","signal":"chirp","amplitude":7,
                "omega":1,"omega-end":60,"chirp-time":20,"duration":21,"ff-pos":"V_dead_pos",
                "ff-neg":"V_dead_neg","analysis":"chirp",
                "measurements":[{"output":"K","name":"K_chirp"},{"output":"tau","name":"tau_chirp"}]}"#,
        );
        let out = run(&mut rig, &s, &values);
        assert!(out.rows.is_empty() && out.chirp_points.len() >= 10, "{:?}", out.chirp_points);
        for p in &out.chirp_points {
            assert!((1.2..=54.0).contains(&p.w_rad_s), "{} rad/s lies outside the band", p.w_rad_s);
            let sj = sim_core::Complex64::new(0.0, p.w_rad_s);
            let model = hm::K_RAD_S_PER_V / (hm::TAU_S * sj + 1.0) / (0.05 * sj + 1.0);
            let db = 20.0 * (p.gain / model.norm()).log10();
            let dphase = (p.response / model).arg().to_degrees();
            assert!(db.abs() < 0.5, "chirp, {} rad/s: {db} dB off", p.w_rad_s);
            assert!(dphase.abs() < 5.0, "chirp, {} rad/s: {dphase}° off", p.w_rad_s);
        }
        let (head, rows) = out.freq_table();
        assert_eq!((head.len(), rows.len()), (5, out.chirp_points.len()));
        assert_eq!(out.bode_rows().len(), out.chirp_points.len());
        let m = out.measured;
        let (k, tau) = (get(&m, "K_chirp"), get(&m, "tau_chirp"));
        assert!((k - hm::K_RAD_S_PER_V).abs() < 0.05 * hm::K_RAD_S_PER_V, "chirp: K = {k}");
        assert!((tau - hm::TAU_S).abs() < 0.05 * hm::TAU_S, "chirp: τ = {tau}");

        // 5. Unity feedback, Kp = 1, pulses of 15 rad/s: e_ss against r/(1 + K·Kp) with the
        //    measured K, friction fed forward.
        let s = spec(
            r#"{"id":"unity","title":"t","loop":"velocity","signal":"square","amplitude":15,
                "period":4,"width":2,"delay":1,"duration":7,"kp":1,"ki":0,
                "ff-pos":"V_dead_pos","ff-neg":"V_dead_neg","analysis":"steady-error",
                "measurements":[{"output":"e_ss","name":"ess_kp1"}]}"#,
        );
        let m = run(&mut rig, &s, &values).measured;
        let e = get(&m, "ess_kp1");
        let theory = 15.0 / (1.0 + values["K_07"]);
        assert!((e - theory).abs() < 0.05 * theory, "e_ss = {e}, theory {theory}");
    }

    #[test]
    fn the_motor_tests_voltage_moves_while_it_runs() {
        let mut rig = armed();
        let s = spec(
            r#"{"id":"motor","title":"t","loop":"open","signal":"constant","level":12,
                "duration":2,"analysis":"extremes",
                "measurements":[{"output":"w_max","name":"w_top"}]}"#,
        );
        let mut runner = Runner::start(&s, &Env::new(), &mut rig.page).unwrap();
        rig.flush();
        rig.run_ms(1000.0);
        assert!(runner.set_level(6.0, &mut rig.page));
        rig.flush();
        while runner.poll(&mut rig.page) != Progress::Done {
            rig.flush();
            rig.run_ms(20.0);
        }
        let rec = rig.page.recording().unwrap();
        let levels: Vec<f32> = rec.points.iter().map(|p| p.setpoint).collect();
        assert!(levels.contains(&12.0) && levels.contains(&6.0), "both levels ran");
        // At the end the motor has slowed to the 6 V speed, K·(6 − Coulomb).
        let last = f64::from(rec.points.last().unwrap().device_velocity_rad_s);
        let expect = hm::K_RAD_S_PER_V * (6.0 - hm::COULOMB_V);
        assert!((last - expect).abs() < 0.1 * expect, "{last} rad/s, model {expect}");
        let out = runner.finish(&mut rig.page).unwrap();
        let top = out.measured[0].value;
        assert!(top > 1.5 * expect, "the largest speed was the 12 V one: {top}");
    }

    #[test]
    fn pi_gains_retune_the_running_loop_without_a_bump() {
        // The PI tuning experiment: Kp and Ki moved while the loop holds 15 rad/s. The device
        // keeps its integral, so the applied voltage moves by about Δkp·e, not by the integral.
        let mut rig = armed();
        let s = spec(
            r#"{"id":"pi","title":"t","loop":"velocity","signal":"square","amplitude":15,
                "period":4,"width":2,"delay":1,"duration":4,"kp":0.5,"ki":12,"live-gains":true,
                "ff-pos":0.3,"ff-neg":0.3,"analysis":"step-info",
                "measurements":[{"output":"t_peak","name":"tp"}]}"#,
        );
        let mut runner = Runner::start(&s, &Env::new(), &mut rig.page).unwrap();
        rig.flush();
        rig.run_ms(2500.0);
        runner.poll(&mut rig.page);
        let before = rig.page.recording().unwrap().points.len();
        assert!(runner.set_gains(0.8, 20.0, &mut rig.page));
        rig.flush();
        assert_eq!(rig.page.running().map(|e| (e.kp, e.ki)), Some((0.8, 20.0)));
        while runner.poll(&mut rig.page) != Progress::Done {
            rig.flush();
            rig.run_ms(20.0);
        }
        let rec = rig.page.recording().unwrap();
        let around = &rec.points[before - 20..before + 40];
        assert!(around[0].u_v > 5.0, "the integral holds the voltage: {} V", around[0].u_v);
        let jump = around.windows(2).map(|w| (w[1].u_v - w[0].u_v).abs()).fold(0.0, f32::max);
        assert!(jump < 0.8, "largest voltage step around the retune: {jump} V");
        // The plateau is still held, the pulse still ends on time, and the first run's gains
        // stay what the recording started with.
        let near: Vec<f32> = rec
            .points
            .iter()
            .filter(|p| (2.8..3.0).contains(&p.t_s))
            .map(|p| p.device_velocity_rad_s)
            .collect();
        assert!(near.iter().all(|w| (w - 15.0).abs() < 1.0), "{near:?}");
        assert_eq!(runner.first().map(|e| (e.kp, e.ki)), Some((0.5, 12.0)));
        assert_eq!(runner.retunes().len(), 1);
        assert!(runner.finish(&mut rig.page).is_ok());
    }

    #[test]
    fn a_position_loop_turns_the_shaft_to_the_reference() {
        // The firmware's position PD on the encoder angle: a 0 → 3 rad step at 0.5 s. The
        // analysis reads the angle (counts × 2π/979.62), not the speed.
        let mut rig = armed();
        let s = spec(
            r#"{"id":"pos","title":"t","loop":"position","signal":"step","initial":0,"final":3,
                "at":0.5,"duration":3,"kp":3,"kd":0.1,"ff-pos":0.3,"ff-neg":0.3,
                "analysis":"step-info",
                "measurements":[{"output":"t_peak","name":"tp"},{"output":"t_settle","name":"ts"}]}"#,
        );
        let out = run(&mut rig, &s, &Env::new());
        let rec = rig.page.recording().unwrap();
        assert!(rec.label.contains("position loop, Kp = 3"), "{}", rec.label);
        let (_, r, theta) = columns(rec, SpecLoop::Position);
        assert_eq!(r.last().copied(), Some(3.0));
        let last = *theta.last().unwrap();
        // P control of an integrating plant: no steady error but the friction's band,
        // ff-corrected; the 979.62-count encoder resolves 6.4 mrad.
        assert!((last - 3.0).abs() < 0.05, "θ = {last} rad");
        let tp = get(&out.measured, "tp");
        assert!(tp > 0.05 && tp < 1.5, "t_peak {tp} s");
        assert!(out.marks.len() == 2, "{:?}", out.marks);
    }

    #[test]
    fn the_pi_loops_step_metrics_match_the_model() {
        // The bonus section's PI gains on the virtual bench, friction fed forward with the
        // model's Coulomb value.
        let mut rig = armed();
        let s = spec(
            r#"{"id":"pi","title":"t","loop":"velocity","signal":"square","amplitude":15,
                "period":4,"width":2,"delay":1,"duration":3.5,"kp":0.5,"ki":12,
                "ff-pos":0.3,"ff-neg":0.3,"analysis":"step-info",
                "measurements":[{"output":"t_peak","name":"tp"},{"output":"t_settle","name":"ts"},
                                {"output":"overshoot_pct","name":"os"}]}"#,
        );
        let out = run(&mut rig, &s, &Env::new());
        // The peak and the settling instant are marked on the recording, after the pulse's
        // start at 1 s, in that order, the peak at the largest speed of the first pulse.
        let marks = &out.marks;
        assert_eq!(marks.len(), 2, "{marks:?}");
        assert!(marks[0].y.is_some_and(|y| y > 15.0) && marks[1].y.is_none());
        assert!(1.0 < marks[0].t_s && marks[0].t_s < marks[1].t_s && marks[1].t_s < 3.0);
        let m = out.measured;
        assert!((marks[0].t_s - 1.0 - get(&m, "tp")).abs() < 0.01);
        // The model: PI around K/(τs + 1), the 0.05 s filter in the feedback path (sim-core).
        // The virtual motor adds friction, PWM steps and the 200 Hz loop, hence the margins.
        use sim_core::lti::tf;
        let g = tf(&[hm::K_RAD_S_PER_V], &[hm::TAU_S, 1.0]).unwrap();
        let c = tf(&[0.5, 12.0], &[1.0, 0.0]).unwrap();
        let h = tf(&[1.0], &[0.05, 1.0]).unwrap();
        let open = sim_core::lti::series(&c, &g).unwrap();
        let closed = sim_core::lti::feedback(&open, &h, -1.0).unwrap();
        // The recording is the filtered speed: the model's output through the filter too.
        let seen = sim_core::lti::series(&closed, &h).unwrap();
        let model =
            sim_core::response::stepinfo(&seen, &sim_core::response::StepInfoOptions::default())
                .unwrap();
        let (tp, os) = (get(&m, "tp"), get(&m, "os"));
        let tp_model = model.peak_time.unwrap();
        let os_model = model.overshoot_pct.unwrap();
        assert!((tp - tp_model).abs() < 0.2 * tp_model, "t_peak {tp} s, model {tp_model} s");
        assert!((os - os_model).abs() < 5.0, "overshoot {os} %, model {os_model} %");
        assert!(get(&m, "ts") > tp, "it settles after its peak");
    }

    #[test]
    fn an_overlay_is_the_model_driven_by_the_recorded_input() {
        let mut rig = armed();
        let s = spec(
            r#"{"id":"s","title":"t","loop":"open","signal":"step","initial":2,"final":9,
                "at":1,"duration":3,"ff-pos":0.3,"analysis":"step-fit",
                "measurements":[{"output":"K","name":"Km"},{"output":"tau","name":"taum"}],
                "overlays":["Km/(taum*s + 1)/(0.05*s + 1)", "nonsense("]}"#,
        );
        let m = run(&mut rig, &s, &Env::new()).measured;
        let values: Env = m.iter().map(|x| (x.name.clone(), x.value)).collect();
        let rec = rig.page.recording().unwrap();
        let o = overlays(&s, &values, rec);
        assert_eq!(o.len(), 2);
        assert!(o[1].1.is_err(), "a bad overlay is reported, not drawn");
        let pts = o[0].1.as_ref().unwrap();
        assert_eq!(pts.len(), rec.points.len());
        // The fitted model, fed the recorded 2 → 9 V reference, follows the recorded speed
        // after its start-up from rest (the model starts at 0, the motor at its 2 V speed).
        let w: Vec<f64> = rec.points.iter().map(|p| f64::from(p.device_velocity_rad_s)).collect();
        let tail = pts.len() - 100..pts.len();
        for i in tail {
            assert!(
                (pts[i].1 - w[i]).abs() < 0.05 * w[i].abs(),
                "{i}: model {} recorded {}",
                pts[i].1,
                w[i]
            );
        }
    }

    #[test]
    fn unmade_measurements_and_a_disarmed_motor_are_explained() {
        let s = spec(
            r#"{"id":"s","title":"t","loop":"open","signal":"step","initial":0,"final":7,
                "at":1,"duration":5,"ff-pos":"V_dead_pos","analysis":"step-fit"}"#,
        );
        let e = plan(&s, &Env::new()).unwrap_err();
        assert!(e.contains("`ff-pos`") && e.contains("V_dead_pos"), "{e}");
        let mut rig = Rig::connect();
        let values: Env = [("V_dead_pos".to_string(), 0.3)].into_iter().collect();
        let e = Runner::start(&s, &values, &mut rig.page).unwrap_err();
        assert!(e.contains("arm the motor first"), "{e}");
    }
}

#[cfg(test)]
mod free_form_tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::bench::session::tests::Rig;
    use loopbook_virtual_bench::hexamotor as hm;
    use std::collections::BTreeMap;

    /// The bench page's free-form block (`labs/bench/01-bench.md`).
    fn block() -> ExperimentSpec {
        serde_json::from_str(
            r#"{"id":"free","title":"Free-form run","free-form":true,"loop":"open",
                "signal":"step","initial":0,"final":7,"at":1,"duration":4,"analysis":"step-fit",
                "measurements":[{"output":"K","name":"K_bench"},{"output":"tau","name":"tau_bench"}]}"#,
        )
        .unwrap()
    }

    #[test]
    fn a_filled_form_runs_at_1_khz_through_the_same_runner() {
        let mut rig = Rig::connect();
        assert_eq!(rig.page.rate_hz(), 200);
        // The form as the student left it: the 0 → 7 V step, 2.5 s, at 1000 Hz.
        let form: BTreeMap<String, String> = [
            ("loop", "open"),
            ("signal", "step"),
            ("analysis", "step-fit"),
            ("sample-rate", "1000"),
            ("initial", "0"),
            ("final", "7"),
            ("at", "1"),
            ("ff-pos", "0"),
            ("ff-neg", "0"),
            ("duration", "2.5"),
        ]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
        let spec = loopbook_labs::free_form::apply(&block(), &form).unwrap();
        assert_eq!(spec.sample_rate, Some(1000));
        // The rate changes while disarmed, before arming.
        rig.page.set_rate(1000).unwrap();
        rig.flush();
        rig.run_ms(100.0);
        assert_eq!(rig.page.rate_hz(), 1000);
        rig.page.arm(7);
        rig.flush();
        rig.run_ms(50.0);
        assert!(rig.page.armed());
        // Armed, the rate stays, and the student is told why.
        let refused = rig.page.set_rate(200).unwrap_err();
        assert!(refused.contains("only while disarmed"), "{refused}");
        let mut runner = Runner::start(&spec, &Env::new(), &mut rig.page).unwrap();
        rig.flush();
        while runner.poll(&mut rig.page) != Progress::Done {
            rig.run_ms(20.0);
            rig.flush();
        }
        let n = rig.page.recording().unwrap().points.len();
        let out = runner.finish(&mut rig.page).unwrap();
        // 2.5 s at 1 kHz, give or take the last batch.
        assert!((2480..=2520).contains(&n), "{n} samples");
        let get = |name: &str| out.measured.iter().find(|m| m.name == name).unwrap().value;
        let (k, tau) = (get("K_bench"), get("tau_bench"));
        // Against the virtual motor's own numbers; without feed-forward, the Coulomb friction
        // lowers the apparent gain, as the browser test's 10 % allows.
        assert!((k - hm::K_RAD_S_PER_V).abs() < 0.1 * hm::K_RAD_S_PER_V, "K = {k}");
        assert!((tau - hm::TAU_S).abs() < 0.1 * hm::TAU_S, "τ = {tau}");
        // The fit's third output is reported under its own name.
        assert!(out.measured.iter().any(|m| m.name == "y0"));
        // A board that does not run at a rate says so.
        let mut other = Rig::connect();
        assert!(other.page.set_rate(300).unwrap_err().contains("does not run its loop at 300 Hz"));
    }
}
