//! The Dormand–Prince 5(4) pair: seven stages, the last one first-same-as-last, the error of
//! the embedded order-4 solution for step control, and a continuous extension of order 4.

use super::{
    Events, Integrator, OdeError, Reached, Result, Rhs, Stats, StepEnd, Tracker, check_state, eval,
};

/// The nodes `c`, the coefficients `a` (row by row), the order-5 weights `b`, and the error
/// weights `e = b − b̂` of Dormand & Prince (1980).
const C: [f64; 6] = [1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 5]; 5] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0],
];
const B: [f64; 6] =
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0];
const E: [f64; 7] = [
    -71.0 / 57600.0,
    0.0,
    71.0 / 16695.0,
    -71.0 / 1920.0,
    17253.0 / 339200.0,
    -22.0 / 525.0,
    1.0 / 40.0,
];
/// The continuous extension: `x(t + θh) = x + h Σ_j θ^(j+1) Σ_i P[i][j] k_i` (the coefficients
/// scipy's `RK45` uses, Shampine's order-4 interpolant).
const P: [[f64; 4]; 7] = [
    [
        1.0,
        -8048581381.0 / 2820520608.0,
        8663915743.0 / 2820520608.0,
        -12715105075.0 / 11282082432.0,
    ],
    [0.0, 0.0, 0.0, 0.0],
    [
        0.0,
        131558114200.0 / 32700410799.0,
        -68118460800.0 / 10900136933.0,
        87487479700.0 / 32700410799.0,
    ],
    [0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0, -10690763975.0 / 1880347072.0],
    [
        0.0,
        127303824393.0 / 49829197408.0,
        -318862633887.0 / 49829197408.0,
        701980252875.0 / 199316789632.0,
    ],
    [0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0, -1453857185.0 / 822651844.0],
    [0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0],
];

/// Settings of [`Dopri5`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance per step.
    pub rtol: f64,
    /// Absolute tolerance per step, in the states' units.
    pub atol: f64,
    /// Largest step, s (`f64::INFINITY` for none).
    pub h_max: f64,
    /// First step, s; `None` chooses one from the derivatives at the start.
    pub h_init: Option<f64>,
    /// The work limit, in accepted and rejected steps.
    pub max_steps: usize,
}

impl Default for Dopri5Options {
    /// scipy's defaults for `solve_ivp`: rtol 1e-3 is loose for figures, so 1e-6 and 1e-9.
    fn default() -> Self {
        Dopri5Options {
            rtol: 1e-6,
            atol: 1e-9,
            h_max: f64::INFINITY,
            h_init: None,
            max_steps: 2_000_000,
        }
    }
}

/// The adaptive Dormand–Prince 5(4) integrator.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    opts: Dopri5Options,
    t: f64,
    x: Vec<f64>,
    /// The stages of the last step; `k[0]` is `f(t, x)` when `have_f` holds.
    k: [Vec<f64>; 7],
    have_f: bool,
    /// The step to try next (0: not chosen yet).
    h: f64,
    stats: Stats,
    work: Vec<f64>,
    x_new: Vec<f64>,
    events: Tracker,
}

impl Dopri5 {
    /// An integrator at `x0` at time `t0`.
    ///
    /// # Errors
    /// Tolerances that are not positive finite numbers, a non-positive `h_max` or `h_init`,
    /// and a non-finite `t0` or initial value.
    pub fn new(t0: f64, x0: &[f64], opts: Dopri5Options) -> Result<Dopri5> {
        for (what, v) in
            [("the relative tolerance", opts.rtol), ("the absolute tolerance", opts.atol)]
        {
            if !(v.is_finite() && v > 0.0) {
                return Err(OdeError::BadArgument {
                    what,
                    value: crate::fmt::num(v),
                    positive: true,
                });
            }
        }
        if opts.h_max.is_nan() || opts.h_max <= 0.0 {
            return Err(OdeError::BadArgument {
                what: "the largest step",
                value: crate::fmt::num(opts.h_max),
                positive: true,
            });
        }
        if let Some(h) = opts.h_init
            && !(h.is_finite() && h > 0.0)
        {
            return Err(OdeError::BadArgument {
                what: "the first step",
                value: crate::fmt::num(h),
                positive: true,
            });
        }
        if !t0.is_finite() {
            return Err(OdeError::BadArgument {
                what: "the start time",
                value: crate::fmt::num(t0),
                positive: false,
            });
        }
        check_state(x0, None)?;
        let n = x0.len();
        Ok(Dopri5 {
            opts,
            t: t0,
            x: x0.to_vec(),
            k: std::array::from_fn(|_| vec![0.0; n]),
            have_f: false,
            h: opts.h_init.unwrap_or(0.0),
            stats: Stats::default(),
            work: vec![0.0; n],
            x_new: vec![0.0; n],
            events: Tracker::new(n),
        })
    }

    /// The error norm of a scaled vector: the RMS of `v_i / (atol + rtol·max(|x_i|, |y_i|))`.
    fn norm(&self, v: &[f64], y: &[f64]) -> f64 {
        let n = v.len().max(1) as f64;
        let sum: f64 = v
            .iter()
            .zip(&self.x)
            .zip(y)
            .map(|((vi, xi), yi)| {
                let s = self.opts.atol + self.opts.rtol * xi.abs().max(yi.abs());
                (vi / s).powi(2)
            })
            .sum();
        (sum / n).sqrt()
    }

    /// A first step from the derivatives at the start (Hairer, Nørsett & Wanner, II.4).
    fn initial_step(&mut self, f: &mut dyn Rhs, span: f64) -> Result<f64> {
        let f0 = self.k[0].clone();
        let d0 = self.norm(&self.x, &self.x);
        let d1 = self.norm(&f0, &self.x);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(span.abs()).min(self.opts.h_max);
        let y1: Vec<f64> = self.x.iter().zip(&f0).map(|(x, d)| x + h0 * d).collect();
        let mut f1 = vec![0.0; self.x.len()];
        eval(f, self.t + h0, &y1, &mut f1, &mut self.stats)?;
        let diff: Vec<f64> = f1.iter().zip(&f0).map(|(a, b)| (a - b) / h0).collect();
        let d2 = self.norm(&diff, &self.x);
        let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / 5.0)
        };
        Ok((100.0 * h0).min(h1).min(self.opts.h_max))
    }

    /// The state at `t + θh` of the step just taken (stages in `self.k`).
    fn dense(x: &[f64], k: &[Vec<f64>; 7], h: f64, theta: f64, out: &mut [f64]) {
        let th = [theta, theta * theta, theta.powi(3), theta.powi(4)];
        for (i, o) in out.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (p, ks) in P.iter().zip(k) {
                let ki = ks.get(i).copied().unwrap_or(0.0);
                acc += ki * (p[0] * th[0] + p[1] * th[1] + p[2] * th[2] + p[3] * th[3]);
            }
            *o = x.get(i).copied().unwrap_or(0.0) + h * acc;
        }
    }

    /// One attempted step of size `h` from `(t, x)`: the stages, `x_new`, and the error norm.
    fn attempt(&mut self, f: &mut dyn Rhs, h: f64) -> Result<f64> {
        let n = self.x.len();
        for (s, (row, c)) in A.iter().zip(C).enumerate() {
            for i in 0..n {
                let mut acc = 0.0;
                for (j, a) in row.iter().enumerate().take(s + 1) {
                    acc += a * self.k.get(j).and_then(|k| k.get(i)).copied().unwrap_or(0.0);
                }
                if let (Some(w), Some(x)) = (self.work.get_mut(i), self.x.get(i)) {
                    *w = x + h * acc;
                }
            }
            if let Some(ks) = self.k.get_mut(s + 1) {
                eval(f, self.t + c * h, &self.work, ks, &mut self.stats)?;
            }
        }
        for i in 0..n {
            let mut acc = 0.0;
            for (j, b) in B.iter().enumerate() {
                acc += b * self.k.get(j).and_then(|k| k.get(i)).copied().unwrap_or(0.0);
            }
            if let (Some(y), Some(x)) = (self.x_new.get_mut(i), self.x.get(i)) {
                *y = x + h * acc;
            }
        }
        let t_new = self.t + h;
        if let Some(k6) = self.k.get_mut(6) {
            eval(f, t_new, &self.x_new, k6, &mut self.stats)?;
        }
        for i in 0..n {
            let mut acc = 0.0;
            for (j, e) in E.iter().enumerate() {
                acc += e * self.k.get(j).and_then(|k| k.get(i)).copied().unwrap_or(0.0);
            }
            if let Some(w) = self.work.get_mut(i) {
                *w = h * acc;
            }
        }
        Ok(self.norm(&self.work, &self.x_new))
    }
}

impl Integrator for Dopri5 {
    fn t(&self) -> f64 {
        self.t
    }

    fn x(&self) -> &[f64] {
        &self.x
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn restart(&mut self, x: &[f64]) -> Result<()> {
        check_state(x, Some(self.x.len()))?;
        self.x.copy_from_slice(x);
        self.have_f = false;
        self.events.have_g = false;
        Ok(())
    }

    fn advance_to(
        &mut self,
        f: &mut dyn Rhs,
        t_end: f64,
        events: &mut dyn Events,
        outputs: &[f64],
        out: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<Reached> {
        let mut next_out = self.events.start(events, (self.t, &self.x), t_end, outputs)?;
        let mut rejected_here = false;
        while self.t < t_end {
            if !self.have_f {
                let (t, x) = (self.t, self.x.clone());
                if let Some(k0) = self.k.first_mut() {
                    eval(f, t, &x, k0, &mut self.stats)?;
                }
                self.have_f = true;
            }
            if self.h <= 0.0 {
                self.h = self.initial_step(f, t_end - self.t)?;
            }
            if self.stats.steps + self.stats.rejected >= self.opts.max_steps {
                return Err(OdeError::TooManySteps { t: self.t, max_steps: self.opts.max_steps });
            }
            // Land exactly on t_end: shorten the last step, or stretch a step that would leave
            // a sliver.
            let h_try = self.h.min(self.opts.h_max);
            let remaining = t_end - self.t;
            let lands = h_try >= remaining * (1.0 - 1e-9);
            let h = if lands { remaining } else { h_try };
            if h <= 16.0 * f64::EPSILON * self.t.abs().max(1.0) && !lands {
                return Err(OdeError::StepTooSmall { t: self.t, h });
            }
            let err = self.attempt(f, h)?;
            if err.is_nan() || err > 1.0 {
                let factor = if err.is_finite() { (0.9 * err.powf(-0.2)).max(0.2) } else { 0.2 };
                self.h = h * factor;
                self.stats.rejected += 1;
                rejected_here = true;
                continue;
            }
            // Accepted.
            self.stats.steps += 1;
            let t_new = if lands { t_end } else { self.t + h };
            let factor = if err == 0.0 { 10.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 10.0) };
            let factor = if rejected_here { factor.min(1.0) } else { factor };
            rejected_here = false;
            if !lands {
                self.h = h * factor;
            } else if factor < 1.0 {
                self.h = self.h.min(h * factor);
            }
            let end = {
                let (x0, k) = (&self.x, &self.k);
                let mut at = |th: f64, buf: &mut [f64]| Dopri5::dense(x0, k, h, th, buf);
                self.events.finish_step(
                    events,
                    (self.t, t_new, h),
                    &self.x_new,
                    &mut at,
                    outputs,
                    &mut next_out,
                    out,
                )
            };
            if let StepEnd::Event { index, t_stop, x } = end {
                self.x = x;
                self.t = t_stop;
                self.have_f = false;
                return Ok(Reached::Event { index, t: t_stop });
            }
            std::mem::swap(&mut self.x, &mut self.x_new);
            self.t = t_new;
            // First same as last: the derivative at the new point is the last stage.
            let (first, rest) = self.k.split_at_mut(1);
            if let (Some(k0), Some(k6)) = (first.first_mut(), rest.last()) {
                k0.copy_from_slice(k6);
            }
        }
        Ok(Reached::Time)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
    use super::super::{Crossing, NoEvents};
    use super::*;

    fn opts(rtol: f64) -> Dopri5Options {
        Dopri5Options { rtol, atol: rtol * 1e-3, ..Dopri5Options::default() }
    }

    #[test]
    fn exponential_decay_to_the_tolerance_and_exactly_on_the_end() {
        // Analytic: x = e^(−t).
        let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = -x[0];
        let mut it = Dopri5::new(0.0, &[1.0], opts(1e-10)).unwrap();
        let outs: Vec<f64> = (1..=30).map(|k| k as f64 * 0.1).collect();
        let mut got = Vec::new();
        let r = it
            .advance_to(&mut f, 3.0, &mut NoEvents, &outs, &mut |t, x| got.push((t, x[0])))
            .unwrap();
        assert_eq!(r, Reached::Time);
        assert_eq!(it.t(), 3.0, "lands exactly on the end");
        assert!((it.x()[0] - (-3.0f64).exp()).abs() < 1e-10);
        assert_eq!(got.len(), 30);
        for (t, x) in got {
            // Dense output is order 4: still well inside 1e-8 here.
            assert!((x - (-t).exp()).abs() < 1e-8, "t = {t}: {x}");
        }
    }

    #[test]
    fn harmonic_oscillator_keeps_its_phase_over_many_periods() {
        // Analytic: x = cos t, v = −sin t; 10 periods at rtol 1e-10.
        let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = -x[0];
        };
        let mut it = Dopri5::new(0.0, &[1.0, 0.0], opts(1e-10)).unwrap();
        let t_end = 20.0 * std::f64::consts::PI;
        it.advance_to(&mut f, t_end, &mut NoEvents, &[], &mut |_, _| {}).unwrap();
        assert!((it.x()[0] - 1.0).abs() < 1e-7 && it.x()[1].abs() < 1e-7, "{:?}", it.x());
        let s = it.stats();
        assert_eq!(
            s.evals,
            6 * (s.steps + s.rejected) + 2,
            "six evaluations per step (FSAL), two to start"
        );
    }

    #[test]
    fn landing_on_sample_instants_matches_one_long_advance() {
        // Stopping at every 1 ms sample (as a sampled-data loop does) changes nothing but
        // the step sequence.
        let mut f = |t: f64, x: &[f64], dx: &mut [f64]| dx[0] = -2.0 * x[0] + t.sin();
        let mut a = Dopri5::new(0.0, &[1.0], opts(1e-10)).unwrap();
        let mut b = a.clone();
        a.advance_to(&mut f, 1.0, &mut NoEvents, &[], &mut |_, _| {}).unwrap();
        for k in 1..=1000 {
            b.advance_to(&mut f, k as f64 * 1e-3, &mut NoEvents, &[], &mut |_, _| {}).unwrap();
            assert_eq!(b.t(), k as f64 * 1e-3);
        }
        assert!((a.x()[0] - b.x()[0]).abs() < 1e-9);
    }

    struct Ground;
    impl Events for Ground {
        fn count(&self) -> usize {
            1
        }
        fn eval(&mut self, _t: f64, x: &[f64], g: &mut [f64]) {
            g[0] = x[0];
        }
        fn crossing(&self, _i: usize) -> Crossing {
            Crossing::Falling
        }
    }

    #[test]
    fn a_falling_ball_stops_where_it_lands() {
        // Analytic: from 10 m at rest, g = 9.81 m/s², it lands at t = sqrt(2·10/9.81).
        let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = -9.81;
        };
        let mut it = Dopri5::new(0.0, &[10.0, 0.0], opts(1e-9)).unwrap();
        let r = it.advance_to(&mut f, 5.0, &mut Ground, &[], &mut |_, _| {}).unwrap();
        let t_hit = (2.0 * 10.0 / 9.81_f64).sqrt();
        match r {
            Reached::Event { index: 0, t } => assert!((t - t_hit).abs() < 1e-12, "{t} vs {t_hit}"),
            other => panic!("{other:?}"),
        }
        assert!(it.x()[0] <= 0.0 && it.x()[0] > -1e-9, "just past the ground: {}", it.x()[0]);
        // Bounce: reverse and damp the speed, and go on; the next landing is found too.
        let v = it.x()[1];
        it.restart(&[0.0, -0.5 * v]).unwrap();
        let r = it.advance_to(&mut f, 5.0, &mut Ground, &[], &mut |_, _| {}).unwrap();
        let t2 = t_hit + 2.0 * 0.5 * (-v) / 9.81;
        assert!(matches!(r, Reached::Event { t, .. } if (t - t2).abs() < 1e-9), "{r:?}");
    }

    #[test]
    fn bad_settings_and_models_are_typed_errors() {
        assert!(matches!(
            Dopri5::new(0.0, &[1.0], Dopri5Options { rtol: 0.0, ..Dopri5Options::default() }),
            Err(OdeError::BadArgument { .. })
        ));
        assert!(matches!(
            Dopri5::new(0.0, &[f64::NAN], Dopri5Options::default()),
            Err(OdeError::BadArgument { .. })
        ));
        let mut it = Dopri5::new(1.0, &[1.0], Dopri5Options::default()).unwrap();
        let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = x[0] * x[0];
        assert!(matches!(
            it.advance_to(&mut f, 0.5, &mut NoEvents, &[], &mut |_, _| {}),
            Err(OdeError::TimeBackwards { .. })
        ));
        // ẋ = x², x(1) = 1 blows up at t = 2.
        let e = it.advance_to(&mut f, 3.0, &mut NoEvents, &[], &mut |_, _| {}).unwrap_err();
        assert!(
            matches!(e, OdeError::StepTooSmall { t, .. } | OdeError::NonFiniteDerivative { t, .. } if (t - 2.0).abs() < 1e-3),
            "{e:?}"
        );
        let mut nan = |_t: f64, _x: &[f64], dx: &mut [f64]| dx[0] = f64::NAN;
        let mut it = Dopri5::new(0.0, &[1.0], Dopri5Options::default()).unwrap();
        assert!(matches!(
            it.advance_to(&mut nan, 1.0, &mut NoEvents, &[], &mut |_, _| {}),
            Err(OdeError::NonFiniteDerivative { index: 0, .. })
        ));
        assert!(matches!(it.restart(&[1.0, 2.0]), Err(OdeError::WrongLength { got: 2, want: 1 })));
    }
}
