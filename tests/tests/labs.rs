//! Every lab under `labs/` loads, every block parses, and every figure and exercise evaluates
//! with sim-core at the defaults and for a few student variants.
//!
//! What is checked, per lab and per student seed:
//! - figures: each expression evaluates; the figure is computed through loopbook-figures, the
//!   same code the page runs, and every chart has data, every plotted sample and key number is
//!   finite; a loop's theoretical steady-state error matches the one the figure simulates (and,
//!   exactly, the model's DC gain);
//! - exercises: each answer is a finite number; each design exercise's example inputs pass all
//!   of its checks (so the specification can be met by every variant);
//! - selected answers agree with an independent computation on the model (sim-core's
//!   `rise_time`, `bandwidth`, ... ) and, at the defaults, with hand-computed golden values.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use loopbook_figures::{Model, Opts};
use loopbook_labs::render::{RenderedLab, render_labs};
use loopbook_labs::{CheckSpec, ExerciseSpec, FigureKind, FigureSpec, Scalar};
use sim_core::TransferFunction;
use sim_core::expr::{Env, Value, eval};
use sim_core::lti::{feedback, series};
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

/// Computes the figure through the figure models the page draws (loopbook-figures), and checks
/// what it shows: every expression evaluates, there is a chart with data, every plotted sample
/// and key number is finite, the kind's numbers are there, and a loop's theoretical
/// steady-state error agrees with the one the figure simulates.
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
    let mut model = Model::new(f.clone()).unwrap_or_else(|e| panic!("{what}: {e}"));
    model.read_setup().unwrap_or_else(|e| panic!("{what}: {e}"));
    let out = model.compute(&env, &Opts::default()).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(!out.charts.is_empty(), "{what}: no chart");
    for c in &out.charts {
        let samples: usize = c.series.iter().map(|s| s.points.len()).sum();
        assert!(samples > 0, "{what}: chart `{}` has no data", c.title);
        for s in &c.series {
            if let Some(p) = s.points.iter().find(|p| !(p.0.is_finite() && p.1.is_finite())) {
                panic!("{what}: series `{}` has the non-finite point {p:?}", s.name);
            }
        }
    }
    for (name, v) in &out.key_numbers {
        assert!(v.is_finite(), "{what}: key number {name} = {v}");
    }
    match f.kind {
        FigureKind::FreqTable => {
            assert!(
                f.frequencies.len() >= 5,
                "{what}: the pre-lab asks for at least 5 frequencies"
            );
            assert_eq!(out.rows.len(), f.frequencies.len(), "{what}: a row per frequency");
        }
        FigureKind::Sine => {
            assert_eq!(out.rows.len(), 1, "{what}: the run is measured");
        }
        FigureKind::Bode if f.markers.contains(&loopbook_labs::Marker::Cutoff) => {
            assert!(out.key("cutoff_rad_s").is_some(), "{what}: no cutoff to mark");
        }
        FigureKind::BallBeam => {
            assert!(out.animation.is_some(), "{what}: no animation");
        }
        _ => {}
    }
    if let Some(theory) = &f.ess_theory {
        let expected = number(theory, &env, &format!("{what}.ess_theory"));
        // The figure reads e_ss off the end of its simulation; the formula is the limit.
        if let (Some(th), Some(simulated)) = (out.key("ess_theory"), out.key("ess_simulated")) {
            assert!((th - expected).abs() <= 1e-12 * expected.abs().max(1.0), "{what}");
            let r = f
                .reference
                .as_ref()
                .map_or(1.0, |sig| scalar(&sig.final_value, &env, &what))
                .abs()
                .max(1.0);
            // The figure simulates 1.5 times the window in which the output settles to ±2 %
            // of the reference, so what it reads at the end is within that band.
            assert!(
                (simulated - expected).abs() <= 0.02 * r,
                "{what}: e_ss theory {expected} but the figure simulates {simulated}"
            );
        }
        // And the formula against the model's DC gain, exactly.
        let g = system(&f.plant, &env, &format!("{what}.plant"));
        let c = system(f.controller.as_deref().unwrap(), &env, &format!("{what}.controller"));
        let h = f.sensor.as_deref().map_or(gain(1.0), |s| system(s, &env, &what));
        let pf = f.prefilter.as_deref().map_or(gain(1.0), |s| system(s, &env, &what));
        let t = series(&pf, &feedback(&series(&c, &g).unwrap(), &h, -1.0).unwrap()).unwrap();
        if sim_core::analysis::is_stable(&t).unwrap() {
            let sig = f.reference.clone().unwrap_or_default();
            let r = scalar(&sig.final_value, &env, &what);
            let simulated = r - r * sim_core::analysis::dcgain(&t).unwrap();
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

/// The parameters and a plausible value for every measurement the lab's bench makes (the
/// exercises that compare with the student's own data name them).
fn with_measurements(lab: &RenderedLab, mut params: Env) -> Env {
    for m in lab.experiments.iter().flat_map(|e| &e.measurements) {
        params.insert(m.name.clone(), 0.3);
    }
    params
}

#[test]
fn every_exercise_evaluates_and_every_design_is_feasible() {
    for lab in all_labs() {
        for seed in SEEDS {
            let params = with_measurements(&lab, lab.lab.param_values(seed));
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

/// Every experiment of every lab turns into runs the bench accepts, through the bench's own
/// planner, with the lab's parameters (defaults and variants) and the measurements of the
/// experiments before it: a block that names a measurement made only later, or none at all,
/// fails here, as it would on the page.
#[test]
fn every_experiment_plans_with_the_measurements_before_it() {
    use loopbook_web::bench::procedure::plan;
    for lab in all_labs() {
        for seed in [None, Some("s1234567"), Some("u7654321")] {
            let mut values = lab.lab.param_values(seed);
            for e in &lab.experiments {
                let runs = plan(e, &values)
                    .unwrap_or_else(|err| panic!("{} experiment `{}`: {err}", lab.slug(), e.id));
                assert!(!runs.is_empty(), "{} `{}` runs nothing", lab.slug(), e.id);
                for r in &runs {
                    assert!(r.duration_s > 0.0, "{} `{}`", lab.slug(), e.id);
                }
                // Its overlays are systems once its own measurements are made too.
                let mut after = values.clone();
                for m in &e.measurements {
                    after.insert(m.name.clone(), 0.3);
                }
                for o in &e.overlays {
                    system(o, &after, &format!("{} `{}` overlay", lab.slug(), e.id));
                }
                // A plausible value for each measurement (a dead zone, a gain): what the
                // experiments after it need is a number under that name.
                for m in &e.measurements {
                    values.insert(m.name.clone(), 0.3);
                }
            }
        }
    }
    let hexamotor = all_labs().into_iter().find(|l| l.slug() == "hexamotor-velocity").unwrap();
    assert_eq!(hexamotor.experiments.len(), 9, "the six steps of the in-lab procedure");
}

/// The form of a free-form block at its starting values, for `signal` and `loop` and the
/// analysis `analysis`, as the page reads it.
fn free_form_fields(
    e: &loopbook_labs::ExperimentSpec,
    signal: loopbook_labs::SignalShape,
    velocity: bool,
    analysis: loopbook_labs::Analysis,
) -> std::collections::BTreeMap<String, String> {
    use loopbook_labs::free_form as ff;
    let mut f = std::collections::BTreeMap::new();
    f.insert("loop".to_string(), if velocity { "velocity" } else { "open" }.to_string());
    f.insert("signal".to_string(), signal.name().to_string());
    f.insert("analysis".to_string(), analysis.name().to_string());
    f.insert("sample-rate".to_string(), e.sample_rate.map(|r| r.to_string()).unwrap_or_default());
    let mut fields: Vec<&str> = ff::shape_fields(signal).to_vec();
    fields.extend(ff::GAIN_FIELDS);
    fields.extend(ff::COMMON_FIELDS);
    for name in fields {
        f.insert(name.to_string(), ff::start_value(e, name));
    }
    f
}

#[test]
fn every_free_form_block_runs_as_written_and_every_shape_of_its_form_starts_valid() {
    use loopbook_labs::{Analysis, LoopKind, SignalShape};
    let labs = all_labs();
    let free: Vec<_> = labs.iter().flat_map(|l| &l.experiments).filter(|e| e.free_form).collect();
    assert!(!free.is_empty(), "the bench page has a free-form block");
    for e in free {
        // Untouched, the form runs the block itself.
        let velocity = e.loop_kind == LoopKind::Velocity;
        let as_written = free_form_fields(e, e.signal, velocity, e.analysis);
        let run = loopbook_labs::free_form::apply(e, &as_written)
            .unwrap_or_else(|m| panic!("experiment `{}` as written: {m}", e.id));
        assert_eq!((run.signal, run.loop_kind, run.analysis), (e.signal, e.loop_kind, e.analysis));
        assert_eq!(run.final_value, e.final_value);
        assert_eq!(run.duration, e.duration);
        for m in &e.measurements {
            assert!(run.measurements.contains(m), "`{}` keeps `{}`", e.id, m.name);
        }
        // Every other shape, in either loop, starts at values that pass the checks, with every
        // analysis that applies to it.
        for shape in SignalShape::ALL {
            for velocity in [false, true] {
                for a in Analysis::ALL.into_iter().filter(|a| a.shapes().contains(&shape)) {
                    let f = free_form_fields(e, shape, velocity, a);
                    if let Err(m) = loopbook_labs::free_form::apply(e, &f) {
                        panic!(
                            "experiment `{}`: a {} run with {}: {m}",
                            e.id,
                            shape.name(),
                            a.name()
                        );
                    }
                }
            }
        }
    }
}
