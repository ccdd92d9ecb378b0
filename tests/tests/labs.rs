//! Every lab under `labs/` loads, every block parses, and every figure and exercise evaluates
//! with sim-core at the defaults and for a few student variants.
//!
//! What is checked, per lab and per student seed:
//! - figures: each expression evaluates; the plant is simulated the way its kind draws it (step,
//!   sine run, Bode, poles, root-locus gains, closed loop with its control effort) and every
//!   sample is finite; a loop's theoretical steady-state error matches the simulated one;
//! - exercises: each answer is a finite number; each design exercise's example inputs pass all
//!   of its checks (so the specification can be met by every variant);
//! - selected answers agree with an independent computation on the model (sim-core's
//!   `rise_time`, `bandwidth`, ... ) and, at the defaults, with hand-computed golden values.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use loopbook_labs::render::{RenderedLab, render_labs};
use loopbook_labs::{CheckSpec, ExerciseSpec, FigureKind, FigureSpec, Scalar, StepSignal};
use sim_core::TransferFunction;
use sim_core::expr::{Env, Value, eval};
use sim_core::lti::{feedback, series};
use sim_core::response::{Hold, TimeSpec, bandwidth, bode, logspace, lsim, margin, step};
use std::path::PathBuf;

/// Student IDs the variants are exercised with (`None`: the defaults).
const SEEDS: [Option<&str>; 4] = [None, Some("20231234"), Some("ada.lovelace"), Some("s-0042")];

fn gain(k: f64) -> TransferFunction {
    TransferFunction::gain(k, sim_core::Domain::Continuous).unwrap()
}

fn labs_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("labs")
}

fn all_labs() -> Vec<RenderedLab> {
    render_labs(&labs_root()).unwrap_or_else(|e| panic!("{e}"))
}

fn number(src: &str, env: &Env, what: &str) -> f64 {
    match eval(src, env) {
        Ok(Value::Number(x)) => {
            assert!(x.is_finite(), "{what}: `{src}` gave {x}");
            x
        }
        Ok(Value::System(_)) => panic!("{what}: `{src}` is a system, a number was expected"),
        Err(e) => panic!("{what}: `{src}` failed: {e}"),
    }
}

fn system(src: &str, env: &Env, what: &str) -> TransferFunction {
    match eval(src, env) {
        Ok(v) => v.to_system().unwrap_or_else(|e| panic!("{what}: `{src}`: {e}")),
        Err(e) => panic!("{what}: `{src}` failed: {e}"),
    }
}

fn scalar(s: &Scalar, env: &Env, what: &str) -> f64 {
    match s {
        Scalar::Number(x) => *x,
        Scalar::Expr(e) => number(e, env, what),
    }
}

fn all_finite(v: &[f64], what: &str) {
    assert!(!v.is_empty(), "{what}: no samples");
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        panic!("{what}: non-finite sample {x}");
    }
}

/// The figure's variables: the lab's parameters, then the sliders at their starting values.
fn figure_env(f: &FigureSpec, params: &Env) -> Env {
    let mut env = params.clone();
    for s in &f.sliders {
        let what = format!("figure `{}` slider `{}`", f.id, s.name);
        let v = match &s.default {
            Some(d) => scalar(d, params, &what),
            None => *params.get(&s.name).unwrap_or_else(|| panic!("{what}: no parameter")),
        };
        assert!(s.min <= v && v <= s.max, "{what}: starts at {v}, outside [{}, {}]", s.min, s.max);
        env.insert(s.name.clone(), v);
    }
    env
}

/// Response to `initial` until `at`, then `final`, for a model with DC gain `g0` at rest at
/// the initial value: initial·g0 + (final − initial)·step(t − at).
fn step_signal_response(
    g: &TransferFunction,
    sig: &StepSignal,
    env: &Env,
    t_final: f64,
    what: &str,
) {
    let initial = scalar(&sig.initial, env, what);
    let fin = scalar(&sig.final_value, env, what);
    let at = scalar(&sig.at, env, what);
    assert!(at >= 0.0 && at < t_final, "{what}: step time {at} outside [0, {t_final})");
    let r = step(g, &TimeSpec::Final(t_final - at)).unwrap_or_else(|e| panic!("{what}: {e}"));
    all_finite(&r.y, what);
    let y: Vec<f64> = r.y.iter().map(|y| (fin - initial) * y).collect();
    all_finite(&y, what);
    if initial != 0.0 {
        let g0 = sim_core::analysis::dcgain(g).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(g0.is_finite(), "{what}: a non-zero initial value needs a finite DC gain");
    }
}

fn sine_run(g: &TransferFunction, amplitude: f64, w: f64, what: &str) {
    assert!(w > 0.0 && amplitude.is_finite(), "{what}: ω = {w}, A = {amplitude}");
    let period = 2.0 * std::f64::consts::PI / w;
    let t_final = (10.0 * period).max(2.0);
    let n = ((t_final / (period / 60.0)).ceil() as usize).clamp(200, 20_000);
    let t: Vec<f64> = (0..=n).map(|k| t_final * k as f64 / n as f64).collect();
    let u: Vec<f64> = t.iter().map(|t| amplitude * (w * t).sin()).collect();
    let r = lsim(g, &t, &u, Hold::Foh).unwrap_or_else(|e| panic!("{what}: {e}"));
    all_finite(&r.y, what);
}

fn check_figure(f: &FigureSpec, params: &Env) {
    let env = figure_env(f, params);
    let what = format!("figure `{}`", f.id);
    for (field, src) in f.expressions() {
        if field.ends_with("default") {
            continue; // evaluated against the parameters in figure_env
        }
        match eval(&src, &env) {
            Ok(Value::Number(x)) => assert!(x.is_finite(), "{what}.{field}: `{src}` gave {x}"),
            Ok(Value::System(_)) => {}
            Err(e) => panic!("{what}.{field}: `{src}` failed: {e}"),
        }
    }
    let g = system(&f.plant, &env, &format!("{what}.plant"));
    let t_final = f.t_final.as_ref().map(|t| scalar(t, &env, &what)).unwrap_or(5.0);
    assert!(t_final > 0.0, "{what}: t_final must be positive");
    let w_range = f.w_range.unwrap_or([0.01, 1000.0]);
    let grid = logspace(w_range[0], w_range[1], 200).unwrap();
    match f.kind {
        FigureKind::Step => {
            let sig = f.input.clone().unwrap_or_default();
            step_signal_response(&g, &sig, &env, t_final, &what);
        }
        FigureKind::Sine => {
            let a = f.amplitude.as_ref().map_or(1.0, |a| scalar(a, &env, &what));
            let w = scalar(f.omega.as_ref().unwrap(), &env, &what);
            sine_run(&g, a, w, &what);
        }
        FigureKind::FreqTable => {
            let a = f.amplitude.as_ref().map_or(1.0, |a| scalar(a, &env, &what));
            assert!(
                f.frequencies.len() >= 5,
                "{what}: the pre-lab asks for at least 5 frequencies"
            );
            for &w in &f.frequencies {
                sine_run(&g, a, w, &format!("{what} at {w} rad/s"));
            }
            let b = bode(&g, &grid).unwrap();
            all_finite(&b.mag_db, &what);
            all_finite(&b.phase_deg, &what);
        }
        FigureKind::Bode => {
            let b = bode(&g, &grid).unwrap();
            all_finite(&b.mag_db, &what);
            all_finite(&b.phase_deg, &what);
            if f.markers.contains(&loopbook_labs::Marker::Cutoff) {
                let wc = bandwidth(&g).unwrap();
                assert!(wc.is_some_and(f64::is_finite), "{what}: no cutoff to mark");
            }
            if f.markers.contains(&loopbook_labs::Marker::Margins) {
                margin(&g).unwrap_or_else(|e| panic!("{what}: margins: {e}"));
            }
        }
        FigureKind::Pzmap => {
            for p in sim_core::analysis::poles(&g).unwrap() {
                assert!(p.re.is_finite() && p.im.is_finite(), "{what}: pole {p}");
            }
            for z in sim_core::analysis::zeros(&g).unwrap() {
                assert!(z.re.is_finite() && z.im.is_finite(), "{what}: zero {z}");
            }
        }
        FigureKind::Rlocus => {
            let [lo, hi] = f.gain_range.unwrap();
            for k in 0..=20 {
                let k = lo + (hi - lo) * f64::from(k) / 20.0;
                let kg = series(&gain(k), &g).unwrap();
                let cl = feedback(&kg, &gain(1.0), -1.0).unwrap();
                for p in sim_core::analysis::poles(&cl).unwrap() {
                    assert!(p.re.is_finite() && p.im.is_finite(), "{what}: k = {k}: pole {p}");
                }
            }
        }
        FigureKind::ClosedLoop | FigureKind::BallBeam if f.controller.is_some() => {
            check_loop(f, &g, &env, t_final, &what);
        }
        FigureKind::BallBeam => {
            let sig = f.input.clone().unwrap_or_default();
            step_signal_response(&g, &sig, &env, t_final, &what);
        }
        FigureKind::ClosedLoop => unreachable!("validated: a closed-loop figure has a controller"),
    }
}

/// Simulates y/r and u/r of the loop F·C·G/(1 + C·G·H), and compares the theoretical
/// steady-state error with the simulated one when the loop is stable.
fn check_loop(f: &FigureSpec, g: &TransferFunction, env: &Env, t_final: f64, what: &str) {
    let c = system(f.controller.as_deref().unwrap(), env, &format!("{what}.controller"));
    let h = f.sensor.as_deref().map_or(gain(1.0), |s| system(s, env, what));
    let pf = f.prefilter.as_deref().map_or(gain(1.0), |s| system(s, env, what));
    let cg = series(&c, g).unwrap();
    let t = series(&pf, &feedback(&cg, &h, -1.0).unwrap()).unwrap();
    let u = series(&pf, &feedback(&c, &series(g, &h).unwrap(), -1.0).unwrap()).unwrap();
    let sig = f.reference.clone().unwrap_or_default();
    step_signal_response(&t, &sig, env, t_final, &format!("{what}: output"));
    step_signal_response(&u, &sig, env, t_final, &format!("{what}: control effort"));
    if let Some(theory) = &f.ess_theory {
        let expected = number(theory, env, &format!("{what}.ess_theory"));
        let stable = sim_core::analysis::is_stable(&t).unwrap();
        if stable {
            let r = scalar(&sig.final_value, env, what);
            let y_ss = r * sim_core::analysis::dcgain(&t).unwrap();
            let simulated = r - y_ss;
            assert!(
                (simulated - expected).abs() <= 1e-6 * r.abs().max(1.0),
                "{what}: e_ss theory {expected} but the model gives {simulated}"
            );
        }
    }
}

fn check_exercise(e: &ExerciseSpec, params: &Env) -> Option<f64> {
    let what = format!("exercise `{}`", e.id);
    if let Some(answer) = &e.answer {
        let x = number(answer, params, &format!("{what}.answer"));
        assert!(e.tolerance.accepts(x, x), "{what}: the answer does not accept itself");
        return Some(x);
    }
    let mut env = params.clone();
    for i in &e.inputs {
        let v = number(&i.example, params, &format!("{what}.inputs.{}.example", i.name));
        env.insert(i.name.clone(), v);
    }
    for c in &e.checks {
        let cw = format!("{what} check `{}`", c.label);
        let v = number(&c.value, &env, &cw);
        let min = c.min.as_ref().map(|m| scalar(m, &env, &cw));
        let max = c.max.as_ref().map(|m| scalar(m, &env, &cw));
        assert!(
            CheckSpec::passes(v, min, max),
            "{cw}: the example inputs give {v}, outside [{min:?}, {max:?}]"
        );
    }
    None
}

#[test]
fn every_lab_renders_with_its_blocks() {
    let labs = all_labs();
    let slugs: Vec<&str> = labs.iter().map(|l| l.slug()).collect();
    for expected in ["hexamotor-velocity", "ball-beam", "workbench"] {
        assert!(slugs.contains(&expected), "lab `{expected}` missing: {slugs:?}");
    }
    for lab in &labs {
        let html = lab.article_html();
        assert!(!html.contains(" style="), "{}: inline style in the HTML", lab.slug());
        assert!(!html.contains("<script"), "{}: script in the HTML", lab.slug());
        assert!(!html.contains("<merror"), "{}: a math error was rendered", lab.slug());
        assert_eq!(html.matches("class=\"lb-figure\"").count(), lab.figures.len());
        assert_eq!(html.matches("class=\"lb-exercise\"").count(), lab.exercises.len());
        for f in &lab.figures {
            assert_eq!(FigureSpec::from_json(&f.to_json()).unwrap(), *f);
        }
        for e in &lab.exercises {
            assert_eq!(ExerciseSpec::from_json(&e.to_json()).unwrap(), *e);
        }
    }
    let hexa = labs.iter().find(|l| l.slug() == "hexamotor-velocity").unwrap();
    let kinds: Vec<FigureKind> = hexa.figures.iter().map(|f| f.kind).collect();
    for k in [
        FigureKind::Step,
        FigureKind::Sine,
        FigureKind::FreqTable,
        FigureKind::Bode,
        FigureKind::ClosedLoop,
    ] {
        assert!(kinds.contains(&k), "the HexaMotor pre-lab lacks a `{k}` figure");
    }
    let bb = labs.iter().find(|l| l.slug() == "ball-beam").unwrap();
    let kinds: Vec<FigureKind> = bb.figures.iter().map(|f| f.kind).collect();
    for k in [FigureKind::Pzmap, FigureKind::Rlocus, FigureKind::BallBeam, FigureKind::ClosedLoop] {
        assert!(kinds.contains(&k), "the ball-and-beam lab lacks a `{k}` figure");
    }
}

#[test]
fn every_figure_simulates_at_the_defaults_and_for_variants() {
    for lab in all_labs() {
        for seed in SEEDS {
            let params = lab.lab.param_values(seed);
            for f in &lab.figures {
                check_figure(f, &params);
            }
        }
    }
}

#[test]
fn every_figure_simulates_at_its_slider_ends() {
    // The student can drag any slider to either end; nothing there may break the figure.
    for lab in all_labs() {
        let params = lab.lab.param_values(None);
        for f in &lab.figures {
            for s in &f.sliders {
                for end in [s.min, s.max] {
                    let mut g = f.clone();
                    for t in &mut g.sliders {
                        if t.name == s.name {
                            t.default = Some(Scalar::Number(end));
                        }
                    }
                    // A loop at zero gain is still a valid figure; only simulate it.
                    check_figure(&g, &params);
                }
            }
        }
    }
}

#[test]
fn every_exercise_evaluates_and_every_design_is_feasible() {
    for lab in all_labs() {
        for seed in SEEDS {
            let params = lab.lab.param_values(seed);
            for e in &lab.exercises {
                check_exercise(e, &params);
            }
        }
    }
}

/// Answers at the default parameters, computed by hand from the formulas in the worked
/// solutions (and, for the PI/PD design, from the seed's design equations).
const GOLDEN: &[(&str, &str, f64)] = &[
    // K = Kt/(R·B + Kt·Kb) = 0.4/(0.0025 + 0.16)
    ("hexamotor-velocity", "motor-gain", 2.461_538),
    // τ = R·J/(R·B + Kt·Kb) = 0.0115/0.1625
    ("hexamotor-velocity", "motor-tau", 0.070_769),
    ("hexamotor-velocity", "step-final", 16.94),
    // 7·2.42·(1 − e⁻¹)
    ("hexamotor-velocity", "step-value-at-tau", 10.708_07),
    // 0.0705·ln 9, 0.0705·ln 50
    ("hexamotor-velocity", "step-rise", 0.154_904),
    ("hexamotor-velocity", "step-settling", 0.275_799),
    // 2.42/√(1 + 0.705²)
    ("hexamotor-velocity", "gain-at-probe", 1.977_882),
    ("hexamotor-velocity", "phase-at-probe", -35.185),
    ("hexamotor-velocity", "cutoff", 14.184_40),
    ("hexamotor-velocity", "tau-from-cutoff", 0.068_966),
    // tan(0.9)/20
    ("hexamotor-velocity", "tau-from-phase", 0.063_008),
    // 15/(1 + 24.2)
    ("hexamotor-velocity", "ess-p", 0.595_238),
    ("hexamotor-velocity", "kp-for-ess", 20.247_93),
    // ζ for 15 % overshoot; ωn = 4/(ζ·0.5)
    ("hexamotor-velocity", "zeta-spec", 0.516_931),
    ("hexamotor-velocity", "wn-spec", 15.476_06),
    // Kp = (2·0.8·20·0.0705 − 1)/2.42, Ki = 400·0.0705/2.42
    ("hexamotor-velocity", "pi-kp-design", 0.519_008),
    ("hexamotor-velocity", "pi-ki-design", 11.652_89),
    ("hexamotor-velocity", "inertia-tau", 0.141_538),
    ("hexamotor-velocity", "bench-ess-kp1", 4.385_965),
    ("ball-beam", "rolling-factor", 0.714_286),
    ("ball-beam", "b-from-g", 7.007_143),
    // ωn = π/(1·√(1 − 0.707²)), Kp = ωn²/7, Kd = 2·0.707·ωn/7
    ("ball-beam", "pd-wn", 4.442_212),
    ("ball-beam", "pd-kp", 2.819_036),
    ("ball-beam", "pd-kd", 0.897_327),
    ("ball-beam", "pd-overshoot", 4.325_49),
    ("ball-beam", "time-to-end", 1.690_309),
    ("ball-beam", "p-frequency", 3.741_657),
];

#[test]
fn default_answers_match_hand_computed_values() {
    let labs = all_labs();
    for (slug, id, expected) in GOLDEN {
        let lab = labs.iter().find(|l| l.slug() == *slug).unwrap();
        let e = lab.exercises.iter().find(|e| e.id == *id).unwrap_or_else(|| panic!("{slug}/{id}"));
        let got = check_exercise(e, &lab.lab.param_values(None)).unwrap();
        assert!(
            (got - expected).abs() <= 1e-4 * expected.abs().max(1e-3),
            "{slug}/{id}: {got} but {expected} was computed by hand"
        );
    }
}

/// Answers that a formula gives, checked against sim-core measuring the model itself, for every
/// variant: the content's formulas and the simulation agree.
const CROSS_CHECKS: &[(&str, &str, &str, f64)] = &[
    ("hexamotor-velocity", "step-rise", "rise_time(K/(tau*s + 1))", 0.01),
    ("hexamotor-velocity", "step-settling", "settling_time(K/(tau*s + 1))", 0.01),
    ("hexamotor-velocity", "cutoff", "bandwidth(K/(tau*s + 1))", 0.005),
    ("hexamotor-velocity", "gain-at-probe", "mag_at(K/(tau*s + 1), w_probe)", 1e-6),
    ("hexamotor-velocity", "phase-at-probe", "phase_at(K/(tau*s + 1), w_probe)", 1e-6),
    ("hexamotor-velocity", "ess-p", "r_ref*(1 - dcgain(feedback(Kp*K/(tau*s + 1), 1)))", 1e-6),
    ("hexamotor-velocity", "p-loop-tau", "rise_time(feedback(Kp*K/(tau*s + 1), 1))/ln(9)", 0.01),
    ("hexamotor-velocity", "motor-tau", "rise_time(Kt/(R*J*s + R*B + Kt*Kb))/ln(9)", 0.01),
    (
        "hexamotor-velocity",
        "pi-wn",
        "sqrt(pole_real_max(feedback(pid(Kp_pi, Ki_pi)*K/(tau*s + 1), 1))^2/((1 + K*Kp_pi)/(2*sqrt(tau*K*Ki_pi)))^2)",
        1e-6,
    ),
    (
        "ball-beam",
        "pd-overshoot",
        "Kp = pd_kp(b, zeta, wn_from_tp(tp, zeta)); Kd = pd_kd(b, zeta, wn_from_tp(tp, zeta)); overshoot(series((Kp/Kd)/(s + Kp/Kd), feedback(series(Kp + Kd*s, b/s^2), 1)))",
        0.02,
    ),
    (
        "ball-beam",
        "pd-wn",
        "Kp = pd_kp(b, zeta, wn_from_tp(tp, zeta)); Kd = pd_kd(b, zeta, wn_from_tp(tp, zeta)); pi/(peak_time(b*Kp/(s^2 + b*Kd*s + b*Kp))*sqrt(1 - zeta^2))",
        0.01,
    ),
];

#[test]
fn formula_answers_agree_with_simulation_for_every_variant() {
    let labs = all_labs();
    for (slug, id, model_expr, rel) in CROSS_CHECKS {
        let lab = labs.iter().find(|l| l.slug() == *slug).unwrap();
        let e = lab.exercises.iter().find(|e| e.id == *id).unwrap_or_else(|| panic!("{slug}/{id}"));
        for seed in SEEDS {
            let params = lab.lab.param_values(seed);
            let answer = check_exercise(e, &params).unwrap();
            let model = number(model_expr, &params, &format!("{slug}/{id} cross-check"));
            assert!(
                (answer - model).abs() <= rel * answer.abs().max(1e-9),
                "{slug}/{id} ({seed:?}): the answer is {answer} but the model gives {model}"
            );
        }
    }
}

#[test]
fn variants_differ_between_students_and_stay_in_range() {
    for lab in all_labs() {
        let a = lab.lab.param_values(Some("20231234"));
        let b = lab.lab.param_values(Some("20231235"));
        let varied: Vec<_> = lab.lab.params.iter().filter(|p| p.variant.is_some()).collect();
        if varied.is_empty() {
            continue;
        }
        assert!(
            varied.iter().any(|p| a[&p.name] != b[&p.name]),
            "{}: neighbours share numbers",
            lab.slug()
        );
        for p in varied {
            let [lo, hi] = p.variant.unwrap();
            for v in [a[&p.name], b[&p.name]] {
                assert!(
                    (lo..=hi).contains(&v),
                    "{}: {} = {v} outside [{lo}, {hi}]",
                    lab.slug(),
                    p.name
                );
            }
        }
    }
}

#[test]
fn the_examples_in_the_authoring_guide_are_valid_blocks() {
    // Every ```figure / ```exercise block quoted in docs/lab-format.md must render, so the guide
    // cannot drift from the format.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let guide = std::fs::read_to_string(root.join("docs").join("lab-format.md")).unwrap();
    let mut blocks = Vec::new();
    let mut current: Option<Vec<&str>> = None;
    for line in guide.lines() {
        match &mut current {
            None if line == "```figure" || line == "```exercise" => current = Some(vec![line]),
            Some(b) if line == "```" => {
                b.push(line);
                blocks.push(b.join("\n"));
                current = None;
            }
            Some(b) => b.push(line),
            None => {}
        }
    }
    assert!(blocks.len() >= 2, "the guide should quote a figure and an exercise");
    let dir = std::env::temp_dir().join(format!("loopbook-guide-{}", std::process::id()));
    let lab = dir.join("guide-examples");
    std::fs::create_dir_all(&lab).unwrap();
    let mut manifest = String::from("title = \"Guide examples\"\nsections = [\"a.md\"]\n");
    for (name, value) in [("K", 2.42), ("tau", 0.0705), ("u_step", 7.0), ("wc_meas", 14.5)] {
        manifest.push_str(&format!("[[params]]\nname = \"{name}\"\ndefault = {value}\n"));
    }
    std::fs::write(lab.join("lab.toml"), manifest).unwrap();
    std::fs::write(lab.join("a.md"), blocks.join("\n\n")).unwrap();
    let rendered = loopbook_labs::render::render_lab(&lab);
    let _ = std::fs::remove_dir_all(&dir);
    let rendered = rendered.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rendered.figures.len() + rendered.exercises.len(), blocks.len());
}
