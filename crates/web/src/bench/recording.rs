//! A recording of the sample stream: what the student exports and fits.
//!
//! Conventions: `t_s` is seconds since the recording started, from the device's µs timestamps
//! (unwrapped across the 2³² µs wrap); `u_v` the applied voltage; `count` the raw encoder
//! count; `velocity_rad_s` the host's velocity over the sample interval that **ends** at `t_s`
//! (section 8 of `docs/protocol.md`), `None` where the derivation restarts; `setpoint` the
//! device's `r(t)`.

use sim_core::ident::{FirstOrderFit, StepData, StepFitOptions, find_steps, fit_first_order};

use loopbook_protocol::DeviceHello;

/// One sample as the page keeps it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Device time since the link opened, s.
    pub t_s: f64,
    /// Applied voltage, V.
    pub u_v: f32,
    /// Raw encoder count.
    pub count: i32,
    /// Host velocity over the interval ending here, rad/s.
    pub velocity_rad_s: Option<f64>,
    /// Length of that interval, s (0 when there is no velocity).
    pub interval_s: f64,
    /// The device's own filtered estimate, rad/s.
    pub device_velocity_rad_s: f32,
    /// The reference `r(t)`.
    pub setpoint: f32,
}

/// Whether the recording is still growing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RecState {
    Running,
    Stopped,
    /// The link was lost while recording; the text says how.
    Interrupted(String),
}

/// A recording: every sample received between start and stop.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub points: Vec<Point>,
    pub state: RecState,
    /// What was running (the experiment's description, or "—").
    pub label: String,
    /// Device time of the first sample (the recording's t = 0), s.
    t0_s: Option<f64>,
    pub device: Option<DeviceHello>,
    /// Host-side counters at the end (or now).
    pub counters: Counters,
    /// When each run of an experiment began, s from the recording's start (a sweep's
    /// frequencies; empty for a single run).
    pub run_starts_s: Vec<f64>,
}

/// What the link counted during the recording (from the host decoder and the device status).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    pub crc_errors: u32,
    pub framing_errors: u32,
    pub seq_gaps: u32,
    pub lost_frames: u32,
    pub lost_batches: u32,
    pub watchdog_trips: u32,
    pub overruns: u32,
}

crate::json::json_object!(Counters {
    crc_errors,
    framing_errors,
    seq_gaps,
    lost_frames,
    lost_batches,
    watchdog_trips,
    overruns,
});

/// The fit of a recorded step, ready to show.
#[derive(Debug, Clone, PartialEq)]
pub struct StepFit {
    pub fit: FirstOrderFit,
    /// The measured points that were fitted, (t, ω), t from the recording's start.
    pub measured: Vec<(f64, f64)>,
    /// The model's step response on the same times.
    pub model: Vec<(f64, f64)>,
}

impl Recording {
    /// A new, running recording.
    pub fn start(label: &str, device: Option<DeviceHello>) -> Self {
        Recording {
            points: Vec::new(),
            state: RecState::Running,
            label: label.to_string(),
            t0_s: None,
            device,
            counters: Counters::default(),
            run_starts_s: Vec::new(),
        }
    }

    /// Whether samples are still being added.
    pub fn running(&self) -> bool {
        self.state == RecState::Running
    }

    /// Adds a sample (ignored unless running).
    pub fn push(&mut self, p: Point) {
        if self.running() {
            self.t0_s.get_or_insert(p.t_s);
            self.points.push(p);
        }
    }

    /// Seconds from the start to the last sample.
    pub fn duration_s(&self) -> f64 {
        match (self.t0_s, self.points.last()) {
            (Some(t0), Some(p)) => p.t_s - t0,
            _ => 0.0,
        }
    }

    fn rel(&self, t: f64) -> f64 {
        t - self.t0_s.unwrap_or(0.0)
    }

    /// Fits `K/(τs + 1)` to the largest step of the setpoint (the first, if several are as
    /// large), from the level before it to the next change. The input is the setpoint (the step
    /// the student asked for: 7 V in a 0 → 7 V step) and the output the host velocity, each
    /// value placed at the midpoint of its interval.
    pub fn fit_step(&self) -> Result<StepFit, String> {
        let pts: Vec<&Point> = self
            .points
            .iter()
            .filter(|p| p.velocity_rad_s.is_some_and(f64::is_finite) && p.setpoint.is_finite())
            .collect();
        if pts.len() < 10 {
            return Err("record a step first: this recording has too few samples".into());
        }
        let t: Vec<f64> = pts.iter().map(|p| self.rel(p.t_s) - 0.5 * p.interval_s).collect();
        let w: Vec<f64> = pts.iter().map(|p| p.velocity_rad_s.unwrap_or(0.0)).collect();
        let u: Vec<f64> = pts.iter().map(|p| f64::from(p.setpoint)).collect();
        let edges = find_steps(&t, &u).map_err(|e| e.to_string())?;
        let edge = edges
            .iter()
            .fold(None, |best: Option<&sim_core::ident::StepEdge>, e| match best {
                Some(b) if (b.u_final - b.u_initial).abs() >= (e.u_final - e.u_initial).abs() => {
                    Some(b)
                }
                _ => Some(e),
            })
            .ok_or("the setpoint never changes in this recording, so there is no step to fit")?;
        let range = edge.start..edge.end;
        let (ts, ws) = match (t.get(range.clone()), w.get(range)) {
            (Some(a), Some(b)) => (a, b),
            _ => return Err("the step lies outside the recording".into()),
        };
        // The new level acts from the tick of the first sample at it (`edge.index`); that
        // sample's own velocity, over the interval before the tick, still belongs to the old
        // level. In midpoint times the step is therefore half an interval after `t[index]`.
        let half = 0.5 * pts.get(edge.index).map_or(0.0, |p| p.interval_s);
        let data = StepData {
            t_s: ts,
            y: ws,
            t_step_s: edge.t_step_s + half,
            u_initial: edge.u_initial,
            u_final: edge.u_final,
        };
        let fit = fit_first_order(&data, &StepFitOptions::default()).map_err(|e| e.to_string())?;
        let measured: Vec<(f64, f64)> = ts.iter().copied().zip(ws.iter().copied()).collect();
        let model = ts.iter().map(|&t| (t, fit.predict(t))).collect();
        Ok(StepFit { fit, measured, model })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    fn synthetic(step_at: f64, u0: f32, u1: f32) -> Recording {
        let mut r = Recording::start("test", None);
        for k in 0..800 {
            let t = 10.0 + k as f64 * 0.005;
            let s = t - 10.0;
            let sp = if s >= step_at { u1 } else { u0 };
            let mid = s - 0.0025;
            let w = |m: f64| {
                if m < step_at {
                    2.42 * f64::from(u0)
                } else {
                    2.42 * (f64::from(u0)
                        + f64::from(u1 - u0) * (1.0 - (-(m - step_at) / 0.0705).exp()))
                }
            };
            r.push(Point {
                t_s: t,
                u_v: sp,
                count: k,
                velocity_rad_s: (k > 0).then(|| w(mid)),
                interval_s: if k > 0 { 0.005 } else { 0.0 },
                device_velocity_rad_s: 0.0,
                setpoint: sp,
            });
        }
        r
    }

    #[test]
    fn a_recorded_step_is_fitted_from_its_setpoint() {
        // Analytic data placed at interval midpoints, as the page records them.
        let r = synthetic(1.0, 0.0, 7.0);
        let f = r.fit_step().unwrap();
        assert!(
            (f.fit.k - 2.42).abs() < 1e-6 && (f.fit.tau_s - 0.0705).abs() < 1e-6,
            "{:?}",
            f.fit
        );
        assert_eq!(f.model.len(), f.measured.len());
    }

    #[test]
    fn the_largest_edge_is_fitted() {
        // Idle at 0, the mode starts at 2 V at t = 0.2 s, then steps to 9 V at 1 s.
        let mut r = synthetic(1.0, 2.0, 9.0);
        for p in r.points.iter_mut().take(40) {
            p.setpoint = 0.0;
        }
        let f = r.fit_step().unwrap();
        assert_eq!((f.fit.u_initial, f.fit.u_final), (2.0, 9.0));
        assert!((f.fit.k - 2.42).abs() < 1e-6, "{:?}", f.fit);
    }

    #[test]
    fn nothing_to_fit_is_explained() {
        let r = Recording::start("empty", None);
        assert!(r.fit_step().unwrap_err().contains("too few samples"));
        let mut flat = synthetic(10.0, 3.0, 3.0);
        flat.points.truncate(100);
        assert!(flat.fit_step().unwrap_err().contains("never changes"));
    }

    #[test]
    fn a_stopped_recording_takes_no_more_samples() {
        let mut r = synthetic(1.0, 0.0, 7.0);
        r.state = RecState::Stopped;
        let n = r.points.len();
        r.push(r.points[0]);
        assert_eq!(r.points.len(), n);
        assert!((r.duration_s() - 3.995).abs() < 1e-9);
    }
}
