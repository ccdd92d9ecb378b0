//! The figure kinds beyond LTI responses, each from its `[setup]` (`loopbook_labs::setup`):
//! a block model over time next to its linearisation (`nonlinear`), two of its signals against
//! each other (`phase-portrait`), friction against speed (`friction`), the Kalman and the
//! complementary filter of a tilt angle (`estimator`), the (Kp, Ki) plane of the sampled PI
//! loop (`pi-map`) and a model identified from noisy data over the data (`identify`).
//!
//! Every number comes from sim-core: `model::simulate`, `nonlinear::Friction`,
//! `estimate::tilt_run`, `control::{iso_overshoot, sampled_step}`, `ident::arx`, `lsim`.

use loopbook_labs::setup::{Setup, Trace};
use sim_core::expr::Env;
use sim_core::model::{ModelSpec, Simulation};

use super::{Model, Output, sim};
use crate::chart::{Annotation, Axis, Chart, Series, Shape, Style};
use crate::format::num;
use crate::model::Num;
use crate::palette::Colour;

fn setup(m: &Model) -> Result<&Setup, String> {
    m.setup.as_ref().ok_or_else(|| "the figure's `[setup]` has not been read".to_string())
}

fn value(s: &loopbook_labs::Scalar, env: &Env, what: &str) -> Result<f64, String> {
    let v = Num::new(s)?.get(env).map_err(|e| format!("`{what}`: {e}"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("`{what}` is not a finite number ({v})")) }
}

/// The model with the lab's values: a model parameter named like a lab parameter or a slider
/// takes its value.
fn with_values(model: &ModelSpec, env: &Env) -> ModelSpec {
    let mut m = model.clone();
    for (name, v) in m.params.iter_mut() {
        if let Some(x) = env.get(name) {
            *v = *x;
        }
    }
    m
}

fn signal<'a>(run: &'a Simulation, name: &str) -> Result<&'a [f64], String> {
    run.signals.get(name).map(Vec::as_slice).ok_or_else(|| {
        let known: Vec<&str> = run.signals.keys().map(String::as_str).collect();
        format!("the model has no signal `{name}` (it has {})", known.join(", "))
    })
}

fn pairs(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter()
        .copied()
        .zip(y.iter().copied())
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect()
}

fn axis(t: &Trace, fallback: &crate::Signal) -> Axis {
    if t.label.is_empty() && t.unit.is_empty() {
        Axis::linear(&fallback.name, &fallback.unit)
    } else {
        Axis::linear(t.name(), &t.unit)
    }
}

const COLOURS: [Colour; 6] = [
    Colour::Blue,
    Colour::Vermillion,
    Colour::BluishGreen,
    Colour::ReddishPurple,
    Colour::Orange,
    Colour::SkyBlue,
];

fn colour(k: usize) -> Colour {
    COLOURS.get(k % COLOURS.len()).copied().unwrap_or(Colour::Blue)
}

fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).filter(|d| d.is_finite()).fold(0.0, f64::max)
}

/// The `nonlinear` figure.
pub fn nonlinear_figure(m: &Model, env: &Env) -> Result<Output, String> {
    let Setup::Nonlinear(s) = setup(m)? else { return Err("not a nonlinear setup".into()) };
    let run = sim(sim_core::model::simulate(&with_values(&s.model, env)))?;
    let mut out = Output::default();
    let first = s.traces.first().ok_or("no traces")?;
    let mut chart = Chart::new(&m.spec.title, crate::time::time_axis(), axis(first, &m.y));
    for (k, tr) in s.traces.iter().enumerate() {
        let y = signal(&run, &tr.signal)?;
        chart.series.push(Series::line(tr.name(), colour(k), pairs(&run.t, y)));
        if let Some(v) = y.last().filter(|v| v.is_finite()) {
            out.put(&format!("final_{}", tr.signal), *v);
        }
    }
    if let Some(input) = &s.linear_input {
        if m.spec.plant.trim().is_empty() {
            return Err("`linear_input` needs the figure's `plant` (the linear model)".into());
        }
        let g = m.plant.system(env)?;
        let u = signal(&run, input)?;
        let lin = sim(sim_core::response::lsim(&g, &run.t, u, sim_core::response::Hold::Foh))?;
        let label = if s.linear_label.is_empty() { "linear model" } else { &s.linear_label };
        let mut series = Series::line(label, Colour::Black, pairs(&lin.t, &lin.y));
        series.style = Style::Dashed;
        chart.series.push(series);
        let worst = largest_difference(signal(&run, &first.signal)?, &lin.y);
        out.put("max_difference", worst);
        out.notes.push(format!(
            "largest difference between {} and the linear model: {}",
            first.name(),
            num(worst, 3)
        ));
    } else if let Some(second) = s.traces.get(1) {
        let worst = largest_difference(signal(&run, &first.signal)?, signal(&run, &second.signal)?);
        out.put("max_difference", worst);
        out.notes.push(format!(
            "largest difference between {} and {}: {}",
            first.name(),
            second.name(),
            num(worst, 3)
        ));
    }
    out.charts.push(chart);
    if let Some(first_in) = s.inputs.first() {
        let mut c = Chart::new("input", crate::time::time_axis(), axis(first_in, &m.u));
        for (k, tr) in s.inputs.iter().enumerate() {
            let y = signal(&run, &tr.signal)?;
            c.series.push(Series::line(tr.name(), colour(k + 3), pairs(&run.t, y)));
        }
        out.charts.push(c);
    }
    Ok(out)
}

/// The `phase-portrait` figure.
pub fn portrait_figure(m: &Model, env: &Env) -> Result<Output, String> {
    let Setup::Portrait(s) = setup(m)? else { return Err("not a phase-portrait setup".into()) };
    let base = with_values(&s.model, env);
    let mut chart = Chart::new(&m.spec.title, axis(&s.x, &m.u), axis(&s.y, &m.y));
    let runs: Vec<(String, ModelSpec)> = match &s.family {
        None => vec![(String::new(), base)],
        Some(f) => {
            if !base.params.contains_key(&f.param) {
                return Err(format!("the family's `{}` is not a parameter of the model", f.param));
            }
            f.values
                .iter()
                .map(|v| {
                    let mut spec = base.clone();
                    spec.params.insert(f.param.clone(), *v);
                    let unit =
                        if f.unit.is_empty() { String::new() } else { format!(" {}", f.unit) };
                    (format!("{} = {}{unit}", f.param, num(*v, 3)), spec)
                })
                .collect()
        }
    };
    let mut out = Output::default();
    for (k, (name, spec)) in runs.iter().enumerate() {
        let run = sim(sim_core::model::simulate(spec))?;
        let pts = pairs(signal(&run, &s.x.signal)?, signal(&run, &s.y.signal)?);
        let label = if name.is_empty() { "trajectory".to_string() } else { name.clone() };
        if let Some(&(x, y)) = pts.first() {
            let mut start =
                Series::points(&format!("start, {label}"), colour(k), Shape::Circle, vec![(x, y)]);
            start.legend = false;
            chart.series.push(start);
        }
        if let Some(&(x, y)) = pts.last() {
            out.put(&format!("end_x_{k}"), x);
            out.put(&format!("end_y_{k}"), y);
        }
        chart.series.push(Series::line(&label, colour(k), pts));
    }
    out.notes.push("each trajectory starts at its circle".into());
    out.charts.push(chart);
    Ok(out)
}

/// The `friction` figure.
pub fn friction_figure(m: &Model, env: &Env) -> Result<Output, String> {
    let Setup::Friction(s) = setup(m)? else { return Err("not a friction setup".into()) };
    let f = sim_core::nonlinear::Friction {
        coulomb: value(&s.coulomb, env, "coulomb")?,
        stiction: value(&s.stiction, env, "stiction")?,
        viscous: s.viscous.as_ref().map(|v| value(v, env, "viscous")).transpose()?.unwrap_or(0.0),
        stribeck_speed: s
            .stribeck_speed
            .as_ref()
            .map(|v| value(v, env, "stribeck_speed"))
            .transpose()?,
    };
    f.validate()?;
    let w_max = value(&s.speed_max, env, "speed_max")?;
    if w_max <= 0.0 {
        return Err("`speed_max` must be positive".into());
    }
    let unit = if s.unit.is_empty() { "V" } else { &s.unit };
    let speed_unit = if s.speed_unit.is_empty() { "rad/s" } else { &s.speed_unit };
    let mut chart = Chart::new(
        &m.spec.title,
        Axis::linear("speed", speed_unit),
        Axis::linear("friction", unit),
    );
    let n = 400;
    let side = |sign: f64| -> Vec<(f64, f64)> {
        (1..=n)
            .map(|k| {
                let v = sign * w_max * k as f64 / n as f64;
                (v, f.force(v))
            })
            .collect()
    };
    let mut neg = side(-1.0);
    neg.reverse();
    chart.series.push(Series::line("sliding, backwards", Colour::Blue, neg));
    let mut fwd = Series::line("sliding, forwards", Colour::Blue, side(1.0));
    fwd.legend = false;
    chart.series.push(fwd);
    // At rest the friction balances the drive, anywhere up to the breakaway value.
    let mut stuck = Series::line(
        "at rest: up to the breakaway value",
        Colour::Vermillion,
        vec![(0.0, -f.stiction), (0.0, f.stiction)],
    );
    stuck.style = Style::Line;
    chart.series.push(stuck);
    chart.annotations.push(Annotation::HLine {
        y: f.coulomb,
        colour: Colour::Grey,
        label: format!("Coulomb {} {unit}", num(f.coulomb, 3)),
    });
    chart.annotations.push(Annotation::Point {
        x: 0.0,
        y: f.stiction,
        colour: Colour::Vermillion,
        label: format!("breakaway {} {unit}", num(f.stiction, 3)),
    });
    let mut out = Output::default();
    out.put("coulomb", f.coulomb);
    out.put("breakaway", f.stiction);
    out.put("friction_at_speed_max", f.force(w_max));
    out.charts.push(chart);
    Ok(out)
}

/// The `estimator` figure.
pub fn estimator_figure(m: &Model, env: &Env) -> Result<Output, String> {
    let Setup::Estimator(s) = setup(m)? else { return Err("not an estimator setup".into()) };
    let v = |x: &loopbook_labs::Scalar, w: &str| value(x, env, w);
    let case = sim_core::estimate::TiltCase {
        dt: v(&s.dt, "dt")?,
        q_angle: v(&s.q_angle, "q_angle")?,
        q_bias: v(&s.q_bias, "q_bias")?,
        r: v(&s.r, "r")?,
        tau: v(&s.tau, "tau")?,
        duration: v(&s.duration, "duration")?,
        bias: v(&s.bias, "bias")?,
        rate_amplitude: v(&s.rate_amplitude, "rate_amplitude")?,
        rate_omega: v(&s.rate_omega, "rate_omega")?,
        seed: s.seed,
    };
    let run = sim(sim_core::estimate::tilt_run(&case))?;
    // Draw at most about 1000 samples of each trace: every k-th.
    let every = (run.t.len() / 1000).max(1);
    let thin = |y: &[f64]| -> Vec<(f64, f64)> {
        run.t.iter().copied().zip(y.iter().copied()).step_by(every).collect()
    };
    let deg = |y: &[f64]| -> Vec<f64> { y.iter().map(|v| v.to_degrees()).collect() };
    let mut angles =
        Chart::new(&m.spec.title, crate::time::time_axis(), Axis::linear("tilt angle", "°"));
    // The accelerometer's scatter as about 400 dots: enough to show its noise, and a marker
    // costs far more to draw than a line segment.
    let sparse = (run.t.len() / 400).max(1);
    let dots = run.t.iter().copied().zip(deg(&run.accel)).step_by(sparse).collect();
    let mut acc = Series::points("accelerometer", Colour::Grey, Shape::Dot, dots);
    acc.legend = true;
    angles.series.push(acc);
    angles.series.push(Series::line("true angle", Colour::Black, thin(&deg(&run.angle))));
    angles.series.push(Series::line("Kalman filter", Colour::Blue, thin(&deg(&run.kalman))));
    let mut comp =
        Series::line("complementary filter", Colour::Vermillion, thin(&deg(&run.complementary)));
    comp.style = Style::Dashed;
    angles.series.push(comp);
    let err = |est: &[f64]| -> Vec<f64> {
        est.iter().zip(&run.angle).map(|(e, a)| (e - a).to_degrees()).collect()
    };
    let mut errors =
        Chart::new("estimation error", crate::time::time_axis(), Axis::linear("error", "°"));
    errors.series.push(Series::line("Kalman filter", Colour::Blue, thin(&err(&run.kalman))));
    errors.series.push(Series::line(
        "complementary filter",
        Colour::Vermillion,
        thin(&err(&run.complementary)),
    ));
    let mut out = Output::default();
    out.put("kalman_var", run.kalman_var);
    out.put("kalman_predicted_var", run.kalman_predicted_var);
    out.put("complementary_var", run.complementary_var);
    let sd = |v: f64| num(v.sqrt().to_degrees(), 3);
    out.notes.push(format!(
        "error over the second half: Kalman {}° rms (it predicts {}°), complementary {}° rms",
        sd(run.kalman_var),
        sd(run.kalman_predicted_var),
        sd(run.complementary_var)
    ));
    out.charts.push(angles);
    out.charts.push(errors);
    Ok(out)
}

/// The `pi-map` figure.
pub fn design_figure(m: &Model, env: &Env) -> Result<Output, String> {
    let Setup::Design(s) = setup(m)? else { return Err("not a pi-map setup".into()) };
    let v = |x: &loopbook_labs::Scalar, w: &str| value(x, env, w);
    let plant = sim_core::control::SampledPlant {
        k: v(&s.k, "k")?,
        tau_s: v(&s.tau, "tau")?,
        filter_s: v(&s.filter, "filter")?,
        ts: v(&s.ts, "ts")?,
        u_max: v(&s.u_max, "u_max")?,
    };
    let r = v(&s.r, "r")?;
    let (kp, ki) = (v(&s.kp, "kp")?, v(&s.ki, "ki")?);
    let [lo, hi] = s.kp_range;
    let mut map =
        Chart::new(&m.spec.title, Axis::linear("Kp", "V·s/rad"), Axis::linear("Ki", "V/rad"));
    // The curves depend on the loop, not on the student's gains: while only the gains move (a
    // slider drag), the curves of the last computation are drawn again.
    let key = [plant.k, plant.tau_s, plant.filter_s, plant.ts, plant.u_max, r];
    let cached = m.curves.borrow().as_ref().filter(|(k, _)| *k == key).map(|(_, c)| c.clone());
    let curves = match cached {
        Some(c) => c,
        None => {
            let grid: Vec<f64> = (0..24).map(|k| lo * (hi / lo).powf(k as f64 / 23.0)).collect();
            let mut curves = Vec::with_capacity(s.overshoots.len());
            for target in &s.overshoots {
                let family =
                    sim(sim_core::control::iso_overshoot(&plant, *target, r, &grid, s.ki_max))?;
                curves.push(family.iter().filter_map(|p| p.ki.map(|ki| (p.kp, ki))).collect());
            }
            *m.curves.borrow_mut() = Some((key, curves.clone()));
            curves
        }
    };
    for (k, (target, pts)) in s.overshoots.iter().zip(curves).enumerate() {
        map.series.push(Series::line(&format!("{} % overshoot", num(*target, 3)), colour(k), pts));
    }
    let over = sim(sim_core::control::sampled_overshoot(&plant, kp, ki, r))?;
    map.annotations.push(Annotation::Point {
        x: kp,
        y: ki,
        colour: Colour::Black,
        label: format!("your gains: {} % overshoot", num(over, 3)),
    });
    let n = ((40.0 * (plant.tau_s + plant.filter_s) / plant.ts).ceil() as usize).clamp(200, 20_000);
    let y = sim(sim_core::control::sampled_step(&plant, kp, ki, r, n))?;
    let t: Vec<f64> = (0..y.len()).map(|k| k as f64 * plant.ts).collect();
    let mut step = Chart::new(
        "the measured speed with your gains",
        crate::time::time_axis(),
        Axis::linear("speed", "rad/s"),
    );
    step.series.push(Series::line("measured speed (filtered)", Colour::Blue, pairs(&t, &y)));
    step.annotations.push(Annotation::HLine {
        y: r,
        colour: Colour::Grey,
        label: format!("reference {} rad/s", num(r, 3)),
    });
    let mut out = Output::default();
    out.put("overshoot_pct", over);
    out.notes.push(format!(
        "Kp = {}, Ki = {}: {} % overshoot",
        num(kp, 3),
        num(ki, 3),
        num(over, 3)
    ));
    out.charts.push(map);
    out.charts.push(step);
    Ok(out)
}

/// The `identify` figure.
pub fn identify_figure(m: &Model, env: &Env) -> Result<Output, String> {
    let Setup::Identify(s) = setup(m)? else { return Err("not an identify setup".into()) };
    let v = |x: &loopbook_labs::Scalar, w: &str| value(x, env, w);
    let (ts, t_final, sd) = (v(&s.ts, "ts")?, v(&s.t_final, "t_final")?, v(&s.noise, "noise")?);
    let (amplitude, period) = (v(&s.amplitude, "amplitude")?, v(&s.period, "period")?);
    if !(ts > 0.0 && t_final > ts && period > 0.0 && sd >= 0.0) {
        return Err(
            "`ts`, `t_final` and `period` must be positive (t_final > ts), `noise` ≥ 0".into()
        );
    }
    let n = (t_final / ts).round() as usize + 1;
    if n > 200_000 {
        return Err("more than 200 000 samples: raise `ts` or shorten `t_final`".into());
    }
    let t: Vec<f64> = (0..n).map(|k| k as f64 * ts).collect();
    let u: Vec<f64> =
        t.iter().map(|&t| if (t / period).fract() < 0.5 { amplitude } else { 0.0 }).collect();
    let g = m.plant.system(env)?;
    let clean = sim(sim_core::response::lsim(&g, &t, &u, sim_core::response::Hold::Zoh))?.y;
    let mut noise = sim_core::noise::Noise::new(s.seed);
    let y: Vec<f64> = clean.iter().map(|v| v + noise.gaussian(sd)).collect();
    let [na, nb, nk] = s.orders;
    let fit = sim_core::ident::arx(&u, &y, (na, nb, nk), ts).map_err(|e| e.to_string())?;
    let model_y =
        sim(sim_core::response::lsim(&fit.model, &t, &u, sim_core::response::Hold::Zoh))?.y;
    // The fit as MATLAB's `compare` reports it: 100·(1 − ‖y − ŷ‖/‖y − ȳ‖).
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let resid: f64 = y.iter().zip(&model_y).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    let spread: f64 = y.iter().map(|a| (a - mean).powi(2)).sum::<f64>().sqrt();
    let fit_pct = if spread > 0.0 { 100.0 * (1.0 - resid / spread) } else { f64::NAN };
    let mut chart =
        Chart::new(&m.spec.title, crate::time::time_axis(), Axis::linear(&m.y.name, &m.y.unit));
    chart.series.push(Series::points(
        "measured (with noise)",
        Colour::Grey,
        Shape::Dot,
        pairs(&t, &y),
    ));
    chart.series.push(Series::line(
        &format!("ARX({na}, {nb}, {nk}) simulated"),
        Colour::Blue,
        pairs(&t, &model_y),
    ));
    let mut truth = Series::line("the true system", Colour::Black, pairs(&t, &clean));
    truth.style = Style::Dashed;
    chart.series.push(truth);
    let mut out = Output::default();
    out.put("fit_pct", fit_pct);
    for (k, a) in fit.a.iter().enumerate() {
        out.put(&format!("a{}", k + 1), *a);
    }
    for (k, b) in fit.b.iter().enumerate() {
        out.put(&format!("b{}", k + 1), *b);
    }
    if let Some(dc) = sim_core::analysis::dcgain(&fit.model).ok().filter(|d| d.is_finite()) {
        out.put("dc_gain", dc);
    }
    let coef = |name: &str, vals: &[f64], offset: usize| -> Vec<String> {
        vals.iter()
            .enumerate()
            .map(|(k, v)| {
                let se = fit.fit.std_err.get(offset + k).copied().unwrap_or(f64::NAN);
                format!("{name}{} = {} ± {}", k + 1, num(*v, 4), num(se, 2))
            })
            .collect()
    };
    let mut lines = coef("a", &fit.a, 0);
    lines.extend(coef("b", &fit.b, fit.a.len()));
    out.notes.push(format!("identified: {} (± one standard error)", lines.join(", ")));
    out.notes.push(format!("fit to the data: {} %", num(fit_pct, 3)));
    out.charts.push(chart);
    Ok(out)
}
