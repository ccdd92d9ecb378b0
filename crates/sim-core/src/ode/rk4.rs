//! The classical Runge–Kutta method of order 4 with a fixed step, for speed comparisons with
//! the adaptive pair. Outputs and events inside a step use the cubic Hermite interpolant of the
//! states and derivatives at both ends (order 3, so events are located to about h⁴).

use super::{
    Events, Integrator, OdeError, Reached, Result, Rhs, Stats, StepEnd, Tracker, check_state, eval,
};

/// The fixed-step RK4 integrator.
#[derive(Debug, Clone)]
pub struct Rk4 {
    h: f64,
    t: f64,
    x: Vec<f64>,
    /// `f(t, x)` when `have_f`.
    f0: Vec<f64>,
    have_f: bool,
    k: [Vec<f64>; 4],
    work: Vec<f64>,
    x_new: Vec<f64>,
    f1: Vec<f64>,
    events: Tracker,
    stats: Stats,
}

impl Rk4 {
    /// An integrator with step `h` at `x0` at time `t0`.
    ///
    /// # Errors
    /// A step that is not a positive finite number, a non-finite `t0` or initial value.
    pub fn new(t0: f64, x0: &[f64], h: f64) -> Result<Rk4> {
        if !(h.is_finite() && h > 0.0) {
            return Err(OdeError::BadArgument {
                what: "the step",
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
        let z = || vec![0.0; n];
        Ok(Rk4 {
            h,
            t: t0,
            x: x0.to_vec(),
            f0: z(),
            have_f: false,
            k: std::array::from_fn(|_| z()),
            work: z(),
            x_new: z(),
            f1: z(),
            events: Tracker::new(n),
            stats: Stats::default(),
        })
    }

    /// The cubic Hermite interpolant at `t + θh` between `(x0, f0)` and `(x1, f1)`.
    fn hermite(x0: &[f64], f0: &[f64], x1: &[f64], f1: &[f64], h: f64, th: f64, out: &mut [f64]) {
        let (h00, h10, h01, h11) = (
            (1.0 + 2.0 * th) * (1.0 - th) * (1.0 - th),
            th * (1.0 - th) * (1.0 - th),
            th * th * (3.0 - 2.0 * th),
            th * th * (th - 1.0),
        );
        for (i, o) in out.iter_mut().enumerate() {
            let g = |v: &[f64]| v.get(i).copied().unwrap_or(0.0);
            *o = h00 * g(x0) + h * h10 * g(f0) + h01 * g(x1) + h * h11 * g(f1);
        }
    }

    fn step(&mut self, f: &mut dyn Rhs, h: f64) -> Result<()> {
        let n = self.x.len();
        if let Some(k0) = self.k.first_mut() {
            k0.copy_from_slice(&self.f0);
        }
        for (s, c) in [0.5, 0.5, 1.0].into_iter().enumerate() {
            for i in 0..n {
                let ki = self.k.get(s).and_then(|k| k.get(i)).copied().unwrap_or(0.0);
                if let (Some(w), Some(x)) = (self.work.get_mut(i), self.x.get(i)) {
                    *w = x + c * h * ki;
                }
            }
            if let Some(ks) = self.k.get_mut(s + 1) {
                eval(f, self.t + c * h, &self.work, ks, &mut self.stats)?;
            }
        }
        for i in 0..n {
            let k = |s: usize| self.k.get(s).and_then(|k| k.get(i)).copied().unwrap_or(0.0);
            if let (Some(y), Some(x)) = (self.x_new.get_mut(i), self.x.get(i)) {
                *y = x + h / 6.0 * (k(0) + 2.0 * k(1) + 2.0 * k(2) + k(3));
            }
        }
        eval(f, self.t + h, &self.x_new, &mut self.f1, &mut self.stats)
    }
}

impl Integrator for Rk4 {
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
        while self.t < t_end {
            if !self.have_f {
                let (t, x) = (self.t, self.x.clone());
                eval(f, t, &x, &mut self.f0, &mut self.stats)?;
                self.have_f = true;
            }
            let remaining = t_end - self.t;
            let lands = self.h >= remaining * (1.0 - 1e-9);
            let h = if lands { remaining } else { self.h };
            self.step(f, h)?;
            self.stats.steps += 1;
            let t_new = if lands { t_end } else { self.t + h };
            let end = {
                let (x0, f0, x1, f1) = (&self.x, &self.f0, &self.x_new, &self.f1);
                let mut at = |th: f64, buf: &mut [f64]| Rk4::hermite(x0, f0, x1, f1, h, th, buf);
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
            std::mem::swap(&mut self.f0, &mut self.f1);
            self.t = t_new;
        }
        Ok(Reached::Time)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::super::NoEvents;
    use super::*;

    #[test]
    fn the_global_error_falls_as_h_to_the_fourth() {
        // Analytic: x = e^(−t) at t = 1; halving h divides the error by about 16.
        let err = |h: f64| {
            let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = -x[0];
            let mut it = Rk4::new(0.0, &[1.0], h).unwrap();
            it.advance_to(&mut f, 1.0, &mut NoEvents, &[], &mut |_, _| {}).unwrap();
            assert_eq!(it.t(), 1.0);
            (it.x()[0] - (-1.0f64).exp()).abs()
        };
        let (e1, e2) = (err(0.1), err(0.05));
        assert!((e1 / e2 - 16.0).abs() < 1.0, "{e1} / {e2}");
        assert!(Rk4::new(0.0, &[1.0], 0.0).is_err());
    }
}
