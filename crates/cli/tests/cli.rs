//! End-to-end tests of the `loopbook` binary: the JSON shape and values of every subcommand on
//! the lab systems, exit codes and messages for bad input, CSV errors, and `--help`.
//!
//! Lab systems (parameters from the syllabus handouts):
//! - the HexaMotor velocity plant `2.42/(0.0705 s + 1)` and its P loop with Kp = 10;
//! - the ball and beam, `b/s²` with b = 7 m/s² per rad (≈ 5g/7), under PD control designed for
//!   ζ = 0.7, ωn = 2 rad/s (Kp = 4/7, Kd = 0.4);
//! - the lightly damped `16/(s² + 2 s + 16)` (ζ = 0.25, ωn = 4);
//! - the motor discretised with ZOH at the bench's Ts = 5 ms.
//!
//! Every golden number names its source: analytic, or python-control 0.10.2 / scipy 1.17.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use std::path::PathBuf;
use std::process::{Command, Output};

use loopbook_recording::{Column, Format, LoopKind, Meta, Recording, Signal, Source};
use serde_json::Value;

const MOTOR: &str = "2.42/(0.0705*s+1)";
const MOTOR_P: &str = "feedback(10*2.42/(0.0705*s+1), 1)";
const BALL_BEAM_PD: &str = "b = 7; feedback((pd_kp(b, 0.7, 2) + pd_kd(b, 0.7, 2)*s)*b/s^2, 1)";
const LIGHT: &str = "16/(s^2+2*s+16)";
const MOTOR_D: &str = "c2d(2.42/(0.0705*s+1), 0.005)";
const K: f64 = 2.42;
const TAU: f64 = 0.0705;

fn loopbook(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_loopbook"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the loopbook binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// How a run ended, from its exit code and stderr: a panic (exit 101, "internal error") is told
/// apart from bad input (exit 2, one `error:` line).
#[derive(Debug, PartialEq)]
enum Outcome {
    Success,
    BadInput,
    Panic,
    Other(Option<i32>),
}

fn outcome(o: &Output) -> Outcome {
    let err = stderr(o);
    let panicked = err.contains("internal error") || err.contains("panicked");
    match o.status.code() {
        Some(101) => Outcome::Panic,
        _ if panicked => Outcome::Panic,
        Some(0) => Outcome::Success,
        Some(2) => Outcome::BadInput,
        other => Outcome::Other(other),
    }
}

/// Runs a command that must succeed and returns its JSON.
#[track_caller]
fn ok(args: &[&str]) -> Value {
    let o = loopbook(args);
    let err = stderr(&o);
    assert_eq!(outcome(&o), Outcome::Success, "{args:?} failed: {err}");
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.ends_with('\n'));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{args:?}: not JSON ({e}): {text}"))
}

/// Runs a command that must fail as bad input: exit 2, nothing on stdout, exactly one
/// `error:` line on stderr (and nothing else). Returns that line.
#[track_caller]
fn bad(args: &[&str]) -> String {
    let o = loopbook(args);
    let err = stderr(&o);
    assert_eq!(outcome(&o), Outcome::BadInput, "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "{args:?} printed {:?}", String::from_utf8_lossy(&o.stdout));
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one line, got {err:?}");
    assert!(lines[0].starts_with("error: "), "{err}");
    assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err}");
    lines[0].to_owned()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[track_caller]
fn close(a: f64, b: f64, rel: f64) {
    assert!((a - b).abs() <= rel * b.abs().max(1e-12), "{a} vs {b} (rel {rel})");
}

#[track_caller]
fn all_close(a: &[f64], b: &[f64], rel: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        close(*x, *y, rel);
    }
}

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
    k.sort();
    k
}

fn temp_file(name: &str, contents: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-e2e");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

#[test]
fn tf_prints_monic_descending_coefficients() {
    // K/(τs+1) = (K/τ)/(s + 1/τ).
    let v = ok(&["tf", MOTOR]);
    assert_eq!(keys(&v), ["den", "num"]);
    all_close(&floats(&v["num"]), &[K / TAU], 1e-15);
    all_close(&floats(&v["den"]), &[1.0, 1.0 / TAU], 1e-15);
    // python-control 0.10.2: ct.feedback(10*ct.tf(2.42,[0.0705,1]),1) -> 343.26241134751774/(s+357.44680851063833)
    let v = ok(&["tf", MOTOR_P]);
    all_close(&floats(&v["num"]), &[343.26241134751774], 1e-12);
    all_close(&floats(&v["den"]), &[1.0, 357.44680851063833], 1e-12);
    // PD on b/s²: closed loop (b·Kd s + b·Kp)/(s² + b·Kd s + b·Kp) = (2.8 s + 4)/(s² + 2.8 s + 4).
    let v = ok(&["tf", BALL_BEAM_PD]);
    all_close(&floats(&v["num"]), &[2.8, 4.0], 1e-12);
    all_close(&floats(&v["den"]), &[1.0, 2.8, 4.0], 1e-12);
    // python-control 0.10.2: ct.c2d(ct.tf(2.42,[0.0705,1]),0.005,'zoh')
    let v = ok(&["tf", MOTOR_D]);
    assert_eq!(keys(&v), ["den", "num", "ts"]);
    all_close(&floats(&v["num"]), &[0.16568635947112387], 1e-12);
    all_close(&floats(&v["den"]), &[1.0, -0.9315345622020149], 1e-12);
    assert_eq!(v["ts"].as_f64(), Some(0.005));
    // The issue's example; python-control 0.10.2:
    // ct.feedback(ct.tf(2.5,[0.1,1]), ct.tf(1,[0.05,1])) -> (25 s + 500)/(s² + 30 s + 700).
    let v = ok(&["tf", "G = 2.5/(0.1*s+1); feedback(G, 1/(0.05*s+1))"]);
    all_close(&floats(&v["num"]), &[25.0, 500.0], 1e-12);
    all_close(&floats(&v["den"]), &[1.0, 30.0, 700.0], 1e-12);
    // A leading minus is an expression, not an option; a number is a static gain.
    let v = ok(&["tf", "-1/(s+1)"]);
    all_close(&floats(&v["num"]), &[-1.0], 0.0);
    let v = ok(&["tf", "5"]);
    assert_eq!(floats(&v["num"]), [5.0]);
    assert_eq!(floats(&v["den"]), [1.0]);
}

#[test]
fn parameters_come_from_the_command_line() {
    let v = ok(&["tf", "K/(tau*s+1)", "-p", "K=2.42", "--param", "tau=0.0705"]);
    all_close(&floats(&v["num"]), &[K / TAU], 1e-15);
    let e = bad(&["tf", "K/(tau*s+1)", "-p", "K=2.42"]);
    assert!(e.contains("unknown name `tau`"), "{e}");
    assert!(bad(&["tf", "K", "-p", "K"]).contains("NAME=VALUE"));
    assert!(bad(&["tf", "K", "-p", "K=abc"]).contains("finite number"));
    assert!(bad(&["tf", "K", "-p", "2K=1"]).contains("not a valid parameter name"));
}

#[test]
fn step_on_a_uniform_grid_matches_the_analytic_responses() {
    // Motor: y = K(1 − e^(−t/τ)); t = 0, 0.001, …, 0.5 is round(0.5/0.001)+1 = 501 points.
    let v = ok(&["step", MOTOR, "--t-final", "0.5", "--dt", "0.001"]);
    assert_eq!(keys(&v), ["t", "y"]);
    let t = floats(&v["t"]);
    let y = floats(&v["y"]);
    assert_eq!(t.len(), 501);
    assert_eq!(t[0], 0.0);
    close(t[500], 0.5, 1e-12);
    for (tk, yk) in t.iter().zip(&y) {
        let want = K * (1.0 - (-tk / TAU).exp());
        assert!((yk - want).abs() <= 1e-9 * K, "t={tk}: {yk} vs {want}");
    }
    // P loop: first order with gain 24.2/25.2 and time constant τ/25.2.
    let v = ok(&["step", MOTOR_P, "--t-final", "0.02", "--dt", "0.0001"]);
    let (kc, tc) = (24.2 / 25.2, TAU / 25.2);
    for (tk, yk) in floats(&v["t"]).iter().zip(floats(&v["y"])) {
        assert!((yk - kc * (1.0 - (-tk / tc).exp())).abs() <= 1e-9);
    }
    // 16/(s²+2s+16): y = 1 − e^(−t)(cos ωd t + sin(ωd t)/ωd), ωd = √15.
    let v = ok(&["step", LIGHT, "--t-final", "6", "--dt", "0.01"]);
    let wd = 15f64.sqrt();
    let t = floats(&v["t"]);
    assert_eq!(t.len(), 601);
    for (tk, yk) in t.iter().zip(floats(&v["y"])) {
        let want = 1.0 - (-tk).exp() * ((wd * tk).cos() + (wd * tk).sin() / wd);
        assert!((yk - want).abs() <= 1e-9, "t={tk}");
    }
    // Ball and beam under PD; python-control 0.10.2 ct.step_response(cl, T=np.linspace(0,3,3001))
    // at t = 0, 0.5, 1, 2, 3.
    let v = ok(&["step", BALL_BEAM_PD, "--t-final", "3", "--dt", "0.001"]);
    let y = floats(&v["y"]);
    for (k, want) in [
        (0, 0.0),
        (500, 0.9435601132473828),
        (1000, 1.2042391525120444),
        (2000, 1.0751165489179404),
        (3000, 0.9928419470827616),
    ] {
        assert!((y[k] - want).abs() <= 1e-6 * want.abs().max(1.0), "k={k}: {} vs {want}", y[k]);
    }
}

#[test]
fn step_of_a_discrete_model_is_sampled_exactly() {
    // ZOH is exact for a step: y[k] = K(1 − e^(−kTs/τ)).
    let v = ok(&["step", MOTOR_D, "--t-final", "0.1", "--dt", "0.005"]);
    let t = floats(&v["t"]);
    assert_eq!(t.len(), 21);
    for (tk, yk) in t.iter().zip(floats(&v["y"])) {
        assert!((yk - K * (1.0 - (-tk / TAU).exp())).abs() <= 1e-9, "t={tk}");
    }
    let e = bad(&["step", MOTOR_D, "--t-final", "0.1", "--dt", "0.001"]);
    assert!(e.contains("sample time 0.005"), "{e}");
}

#[test]
fn step_chooses_its_own_time_vector() {
    let v = ok(&["step", MOTOR]);
    let t = floats(&v["t"]);
    let y = floats(&v["y"]);
    assert_eq!(t.len(), y.len());
    // Long enough to settle: several time constants, not absurdly many.
    let end = *t.last().unwrap();
    assert!(end > 4.0 * TAU && end < 100.0 * TAU, "{end}");
    close(*y.last().unwrap(), K, 1e-2);
    // Only --t-final: the step is chosen, the end is as asked (to within a step).
    let t = floats(&ok(&["step", MOTOR, "--t-final", "1"])["t"]);
    assert!((t.last().unwrap() - 1.0).abs() <= t[1] - t[0], "{}", t.last().unwrap());
    // Only --dt: the end is chosen, the step is as asked.
    let t = floats(&ok(&["step", MOTOR, "--dt", "0.002"])["t"]);
    close(t[1] - t[0], 0.002, 1e-12);
}

#[test]
fn unstable_responses_warn_on_stderr_and_keep_stdout_clean() {
    let o = loopbook(&["step", "1/(s-1)"]);
    assert!(o.status.success());
    let err = stderr(&o);
    assert!(err.lines().count() >= 1 && err.lines().all(|l| l.starts_with("warning: ")), "{err}");
    assert!(err.contains("unstable"), "{err}");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let end = *floats(&v["t"]).last().unwrap();
    assert!(end.is_finite() && end < 100.0, "bounded window, not 3e15 s: {end}");
    // The double integrator (ball and beam without control) warns as well.
    let o = loopbook(&["step", "7/s^2"]);
    assert!(o.status.success());
    assert!(stderr(&o).starts_with("warning: "));
}

#[test]
fn impulse_matches_the_analytic_response() {
    // Motor: y = (K/τ) e^(−t/τ).
    let v = ok(&["impulse", MOTOR, "--t-final", "0.3", "--dt", "0.001"]);
    assert_eq!(keys(&v), ["t", "y"]);
    let t = floats(&v["t"]);
    assert_eq!(t.len(), 301);
    for (tk, yk) in t.iter().zip(floats(&v["y"])) {
        let want = K / TAU * (-tk / TAU).exp();
        assert!((yk - want).abs() <= 1e-9 * K / TAU, "t={tk}");
    }
}

#[test]
fn lsim_reads_a_csv_and_uses_first_order_hold_by_default() {
    // A ramp u = t is exact under FOH: y = K(t − τ + τ e^(−t/τ)).
    let mut csv = String::from("t,u\n");
    for k in 0..=200 {
        let t = k as f64 * 0.001;
        csv.push_str(&format!("{t},{t}\n"));
    }
    let path = temp_file("ramp.csv", &csv);
    let p = path.to_str().unwrap();
    let v = ok(&["lsim", MOTOR, "--input", p]);
    assert_eq!(keys(&v), ["t", "y"]);
    let t = floats(&v["t"]);
    assert_eq!(t.len(), 201);
    for (tk, yk) in t.iter().zip(floats(&v["y"])) {
        let want = K * (tk - TAU + TAU * (-tk / TAU).exp());
        assert!((yk - want).abs() <= 1e-9, "t={tk}: {yk} vs {want}");
    }
    // Zero-order hold holds each sample: the same ramp is a staircase, one sample behind.
    let z = floats(&ok(&["lsim", MOTOR, "--input", p, "--hold", "zoh"])["y"]);
    let f = floats(&v["y"]);
    assert!(z[100] < f[100]);
    // A constant input under either hold is the step response.
    let path = temp_file("const.csv", "t,u\n0,1\n0.01,1\n0.02,1\n0.03,1\n");
    let y = floats(&ok(&["lsim", MOTOR, "--input", path.to_str().unwrap(), "--hold", "zoh"])["y"]);
    for (k, yk) in y.iter().enumerate() {
        let tk = k as f64 * 0.01;
        assert!((yk - K * (1.0 - (-tk / TAU).exp())).abs() <= 1e-9);
    }
    // A discrete model needs the input at its sample time.
    let path = temp_file("const5ms.csv", "t,u\n0,1\n0.005,1\n0.01,1\n");
    let y = floats(&ok(&["lsim", MOTOR_D, "--input", path.to_str().unwrap()])["y"]);
    assert!((y[2] - K * (1.0 - (-0.01f64 / TAU).exp())).abs() <= 1e-9);
    let e = bad(&[
        "lsim",
        MOTOR_D,
        "--input",
        temp_file("c.csv", "t,u\n0,1\n0.01,1\n").to_str().unwrap(),
    ]);
    assert!(e.contains("sample time 0.005"), "{e}");
}

#[test]
fn broken_csv_files_name_the_row_and_column() {
    let cases = [
        ("empty.csv", "", "is empty"),
        ("noheader.csv", "0,1\n0.1,2\n", "the header is missing: line 1 must be `t,u`"),
        (
            "wrongcols.csv",
            "time,volts\n0,1\n",
            "the header must be `t,u`, but line 1 is `time,volts`",
        ),
        ("threecols.csv", "t,u,v\n0,1,2\n", "the header must be `t,u`"),
        (
            "nonnumeric.csv",
            "t,u\n0,1\n0.1,one\n",
            "row 2 (line 3), column 2 (`u`): `one` is not a number",
        ),
        (
            "ragged.csv",
            "t,u\n0,1\n0.1,2,3\n",
            "row 2 (line 3): it has 3 values, but the header `t,u` has 2 columns",
        ),
        ("short.csv", "t,u\n0,1\n0.1\n", "row 2 (line 3): it has 1 value"),
        ("blank.csv", "t,u\n0,1\n0.1,\n", "row 2 (line 3), column 2 (`u`) is empty"),
        (
            "uneven.csv",
            "t,u\n0,1\n0.1,1\n0.2,1\n0.35,1\n",
            "row 4 (line 5), column 1 (`t`): the time step there is",
        ),
        (
            "backwards.csv",
            "t,u\n0,1\n0.1,1\n0.05,1\n",
            "row 3 (line 4), column 1 (`t`): t = 0.05 does not come after",
        ),
        ("headeronly.csv", "t,u\n", "no rows of numbers"),
        ("nan.csv", "t,u\n0,NaN\n", "`NaN` is not a finite number"),
    ];
    for (name, body, want) in cases {
        let p = temp_file(name, body);
        let e = bad(&["lsim", MOTOR, "--input", p.to_str().unwrap()]);
        assert!(e.contains(want), "{name}: {e}");
        assert!(e.contains(name), "{name}: the message names the file: {e}");
    }
    let e = bad(&["lsim", MOTOR, "--input", "/no/such/file.csv"]);
    assert!(e.starts_with("error: cannot read /no/such/file.csv"), "{e}");
    // stepinfo --data wants t,y.
    let p = temp_file("tu.csv", "t,u\n0,1\n");
    assert!(bad(&["stepinfo", "--data", p.to_str().unwrap()]).contains("the header must be `t,y`"));
}

#[test]
fn bode_on_a_list_and_on_a_log_grid() {
    // Motor: |G| = K/√(1+(ωτ)²), phase = −atan(ωτ).
    let v = ok(&["bode", MOTOR, "--w", "1,10,100"]);
    assert_eq!(keys(&v), ["mag", "mag_db", "phase_deg", "w"]);
    let w = floats(&v["w"]);
    assert_eq!(w, [1.0, 10.0, 100.0]);
    for (k, wk) in w.iter().enumerate() {
        let m = K / (1.0 + (wk * TAU).powi(2)).sqrt();
        close(floats(&v["mag"])[k], m, 1e-12);
        close(floats(&v["mag_db"])[k], 20.0 * m.log10(), 1e-12);
        close(floats(&v["phase_deg"])[k], -(wk * TAU).atan().to_degrees(), 1e-10);
    }
    // Log-spaced and inclusive: 0.1 … 1000 with 5 points is one per decade.
    let v = ok(&["bode", MOTOR, "--w-min", "0.1", "--w-max", "1000", "--points", "5"]);
    let w = floats(&v["w"]);
    assert_eq!(w.len(), 5);
    assert_eq!(w[0], 0.1);
    assert_eq!(w[4], 1000.0);
    all_close(&w, &[0.1, 1.0, 10.0, 100.0, 1000.0], 1e-12);
    // 1/s³ starts at −270°, not +90° (python-control #467).
    let v = ok(&["bode", "1/s^3", "--w-min", "0.01", "--w-max", "100", "--points", "9"]);
    for p in floats(&v["phase_deg"]) {
        close(p, -270.0, 1e-12);
    }
    // The discrete motor; python-control 0.10.2 ct.frequency_response(Gd, [1, 10, 100]).
    let v = ok(&["bode", MOTOR_D, "--w", "1,10,100"]);
    all_close(
        &floats(&v["mag"]),
        &[2.4140108373316282, 1.9780900938745867, 0.3434257801098716],
        1e-9,
    );
    all_close(
        &floats(&v["phase_deg"]),
        &[-4.1776125903065955, -36.63316177200891, -96.42074899387153],
        1e-9,
    );
    // Bad grids.
    assert!(bad(&["bode", MOTOR]).contains("required"));
    assert!(bad(&["bode", MOTOR, "--w", "1,x"]).contains("invalid value 'x'"));
    assert!(bad(&["bode", MOTOR, "--w-min", "1"]).contains("required"));
    assert!(
        bad(&["bode", MOTOR, "--w", "1", "--w-min", "1", "--w-max", "2", "--points", "3"])
            .contains("cannot be used with")
    );
    assert!(
        bad(&["bode", MOTOR, "--w-min", "10", "--w-max", "1", "--points", "3"])
            .contains("w_min < w_max")
    );
    assert!(bad(&["bode", MOTOR, "--w", "-1"]).contains("non-negative"));
    assert!(bad(&["bode", "1/s", "--w", "0,1"]).contains("infinite at w = 0"));
}

#[test]
fn stepinfo_of_models_and_of_data() {
    let v = ok(&["stepinfo", LIGHT]);
    assert_eq!(
        keys(&v),
        [
            "overshoot",
            "peak",
            "peak_time",
            "rise_time",
            "settling_time",
            "steady_state",
            "undershoot"
        ]
    );
    // Analytic for ζ = 0.25, ωn = 4: %OS = 100 e^(−πζ/√(1−ζ²)) = 44.434 %, Tp = π/ωd = 0.8112 s.
    // python-control 0.10.2 ct.step_info(g, T=np.linspace(0,20,200001)): RiseTime 0.3149,
    // SettlingTime 3.5293; with SettlingTimeThreshold=0.05: 2.6974.
    let z: f64 = 0.25;
    let os = 100.0 * (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
    close(v["overshoot"].as_f64().unwrap(), os, 1e-4);
    close(v["peak"].as_f64().unwrap(), 1.0 + os / 100.0, 1e-5);
    close(v["peak_time"].as_f64().unwrap(), std::f64::consts::PI / 15f64.sqrt(), 1e-3);
    close(v["rise_time"].as_f64().unwrap(), 0.3149, 1e-3);
    close(v["settling_time"].as_f64().unwrap(), 3.5293, 1e-3);
    assert_eq!(v["undershoot"].as_f64(), Some(0.0));
    assert_eq!(v["steady_state"].as_f64(), Some(1.0));
    let v = ok(&["stepinfo", LIGHT, "--settling", "0.05"]);
    close(v["settling_time"].as_f64().unwrap(), 2.6974, 1e-3);
    // On a given grid: within a few samples of the fine-grid values.
    let v = ok(&["stepinfo", LIGHT, "--t-final", "10", "--dt", "0.001"]);
    assert!((v["rise_time"].as_f64().unwrap() - 0.3149).abs() < 3e-3);
    // The motor P loop: first order, rise time τc·ln 9 (analytic), no overshoot.
    let v = ok(&["stepinfo", MOTOR_P]);
    close(v["rise_time"].as_f64().unwrap(), TAU / 25.2 * 9f64.ln(), 1e-3);
    assert_eq!(v["overshoot"].as_f64(), Some(0.0));
    close(v["steady_state"].as_f64().unwrap(), 24.2 / 25.2, 1e-12);
    // Unstable or marginal: nothing exists, and the JSON says null (never NaN, never a guess).
    for sys in ["1/(s-1)", "7/s^2", "1/(s^2+4)"] {
        let v = ok(&["stepinfo", sys]);
        for k in keys(&v) {
            assert!(v[&k].is_null(), "{sys}: {k} = {}", v[&k]);
        }
    }
    // Measured data: a sampled first-order response 1 − e^(−t), rise time ln 9 (analytic).
    let mut csv = String::from("t,y\n");
    for k in 0..=1000 {
        let t = k as f64 * 0.01;
        csv.push_str(&format!("{t},{}\n", 1.0 - (-t).exp()));
    }
    let p = temp_file("first_order.csv", &csv);
    let v = ok(&["stepinfo", "--data", p.to_str().unwrap(), "--y-final", "1"]);
    close(v["rise_time"].as_f64().unwrap(), 9f64.ln(), 1e-3);
    close(v["settling_time"].as_f64().unwrap(), 50f64.ln(), 1e-3);
    // The same data as a spreadsheet in a decimal-comma locale saves it: `;`, decimal commas,
    // quoted names, CRLF, a comment line.
    let semi = csv.replace(',', ";").replace('.', ",").replace("t;y\n", "\"t\";\"y\"\n");
    let semi = format!("# bench run 3\n{}", semi.replace('\n', "\r\n"));
    let p2 = temp_file("first_order_semicolon.csv", &semi);
    assert_eq!(ok(&["stepinfo", "--data", p2.to_str().unwrap(), "--y-final", "1"]), v);
    assert!(bad(&["stepinfo"]).contains("required"));
    assert!(
        bad(&["stepinfo", MOTOR, "--data", p.to_str().unwrap()]).contains("cannot be used with")
    );
    assert!(bad(&["stepinfo", MOTOR, "--settling", "2"]).contains("settling threshold"));
}

#[test]
fn poles_zeros_damping_and_dc_gain() {
    let v = ok(&["poles", LIGHT]);
    assert_eq!(keys(&v), ["damping", "dc_gain", "marginal", "poles", "stable", "zeros"]);
    let poles = v["poles"].as_array().unwrap();
    assert_eq!(poles.len(), 2);
    for p in poles {
        assert_eq!(keys(p), ["im", "re"]);
        close(p["re"].as_f64().unwrap(), -1.0, 1e-12);
        close(p["im"].as_f64().unwrap().abs(), 15f64.sqrt(), 1e-12);
    }
    for d in v["damping"].as_array().unwrap() {
        assert_eq!(keys(d), ["wn", "zeta"]);
        close(d["wn"].as_f64().unwrap(), 4.0, 1e-12);
        close(d["zeta"].as_f64().unwrap(), 0.25, 1e-12);
    }
    assert_eq!(v["zeros"].as_array().unwrap().len(), 0);
    assert_eq!(v["dc_gain"].as_f64(), Some(1.0));
    assert_eq!(v["stable"].as_bool(), Some(true));
    // Ball and beam without control: a double integrator, infinite DC gain (null), unstable;
    // MATLAB's damp convention for a pole at the origin is ζ = −1.
    let v = ok(&["poles", "7/s^2"]);
    assert!(v["dc_gain"].is_null());
    assert_eq!(v["stable"].as_bool(), Some(false));
    for d in v["damping"].as_array().unwrap() {
        assert_eq!(d["wn"].as_f64(), Some(0.0));
        assert_eq!(d["zeta"].as_f64(), Some(-1.0));
    }
    // With PD: zero at −Kp/Kd = −10/7, poles at ζ = 0.7, ωn = 2.
    let v = ok(&["poles", BALL_BEAM_PD]);
    close(v["zeros"][0]["re"].as_f64().unwrap(), -4.0 / 2.8, 1e-12);
    for d in v["damping"].as_array().unwrap() {
        close(d["wn"].as_f64().unwrap(), 2.0, 1e-12);
        close(d["zeta"].as_f64().unwrap(), 0.7, 1e-12);
    }
    // Discrete: the pole is e^(−Ts/τ); python-control 0.10.2 ct.damp(ct.c2d(ct.tf(1,[1,1]),0.1))
    // -> wn 1.0000000000000007, zeta 1.
    let v = ok(&["poles", "c2d(1/(s+1), 0.1)"]);
    close(v["poles"][0]["re"].as_f64().unwrap(), (-0.1f64).exp(), 1e-12);
    close(v["damping"][0]["wn"].as_f64().unwrap(), 1.0, 1e-12);
    close(v["damping"][0]["zeta"].as_f64().unwrap(), 1.0, 1e-12);
    close(v["dc_gain"].as_f64().unwrap(), 1.0, 1e-14);
    // A pole-zero cancellation at the origin has the limit as DC gain (python-control #640).
    assert_eq!(ok(&["poles", "s/(s*(s+1))"])["dc_gain"].as_f64(), Some(1.0));
}

#[test]
fn margins_and_bandwidth() {
    // python-control 0.10.2 ct.margin(ct.tf(10,[1,6,5,0])): gm = 3 (9.54242509439325 dB) at
    // 2.23606797749979 rad/s, pm = 25.389823263353776° at 1.2270638838477825 rad/s.
    let v = ok(&["margin", "10/(s*(s+1)*(s+5))"]);
    assert_eq!(
        keys(&v),
        ["gain_margin_db", "phase_margin_deg", "w_gain_crossover", "w_phase_crossover"]
    );
    close(v["gain_margin_db"].as_f64().unwrap(), 9.54242509439325, 1e-9);
    close(v["phase_margin_deg"].as_f64().unwrap(), 25.389823263353776, 1e-9);
    close(v["w_gain_crossover"].as_f64().unwrap(), 1.2270638838477825, 1e-9);
    close(v["w_phase_crossover"].as_f64().unwrap(), 2.23606797749979, 1e-9);
    // The motor P loop L = 24.2/(0.0705 s + 1): infinite gain margin (null); python-control
    // 0.10.2 ct.margin(10*ct.tf(2.42,[0.0705,1])): pm = 92.36826850413837° at 342.96922007846615.
    let v = ok(&["margin", "10*2.42/(0.0705*s+1)"]);
    assert!(v["gain_margin_db"].is_null() && v["w_phase_crossover"].is_null());
    close(v["phase_margin_deg"].as_f64().unwrap(), 92.36826850413837, 1e-9);
    close(v["w_gain_crossover"].as_f64().unwrap(), 342.96922007846615, 1e-9);
    // python-control 0.10.2 ct.bandwidth(ct.feedback(10*ct.tf(2.42,[0.0705,1]),1)) = 356.5990680396699
    let v = ok(&["bandwidth", MOTOR_P]);
    assert_eq!(keys(&v), ["bandwidth"]);
    close(v["bandwidth"].as_f64().unwrap(), 356.5990680396699, 1e-9);
    // ct.bandwidth(ct.tf(2.42,[0.0705,1])) = 14.150756668241131
    close(ok(&["bandwidth", MOTOR])["bandwidth"].as_f64().unwrap(), 14.150756668241131, 1e-9);
    assert!(ok(&["bandwidth", "7/s^2"])["bandwidth"].is_null());
}

#[test]
fn eval_prints_numbers_and_systems() {
    let v = ok(&["eval", "pd_kp(7, 0.7, 2)"]);
    assert_eq!(keys(&v), ["value"]);
    close(v["value"].as_f64().unwrap(), 4.0 / 7.0, 1e-15);
    let v = ok(&["eval", MOTOR]);
    assert_eq!(keys(&v), ["den", "num"]);
    let e = bad(&["eval", "settling_time(1/(s-1))"]);
    assert!(e.contains("unstable"), "{e}");
}

#[test]
fn bad_expressions_exit_2_with_one_line() {
    let e = bad(&["tf", "feedback(G, 1"]);
    assert_eq!(
        e,
        "error: at column 14: expected `,` or `)` to close the `(` of `feedback` at column 9, found the end of the input"
    );
    let e = bad(&["tf", "feedbak(1/(s+1))"]);
    assert_eq!(e, "error: at column 1: unknown function `feedbak`; did you mean `feedback`?");
    let e = bad(&["step", "s^2/(s+1)"]);
    assert!(e.contains("improper") && e.contains("step response"), "{e}");
    assert!(bad(&["impulse", "s/(1)"]).contains("improper"));
    assert!(
        bad(&["lsim", "s", "--input", temp_file("one.csv", "t,u\n0,1\n0.1,1\n").to_str().unwrap()])
            .contains("improper")
    );
    assert!(bad(&["stepinfo", "s^2/(s+1)"]).contains("improper"));
    assert!(bad(&["tf", "tf(1, [0 0])"]).contains("the denominator is zero"));
    assert!(
        bad(&["tf", "1/(s+1) + c2d(1/(s+1), 0.1)"]).contains("discretise the continuous one first")
    );
    assert!(bad(&["tf", ""]).contains("empty"));
    let deep = format!("{}s{}", "(".repeat(4000), ")".repeat(4000));
    assert!(bad(&["tf", &deep]).contains("too deeply"));
    assert!(bad(&["tf", "s^1000"]).contains("too large"));
    assert!(bad(&["step", MOTOR, "--t-final", "1e9", "--dt", "1e-9"]).contains("limit"));
    assert!(bad(&["step", MOTOR, "--t-final", "1", "--dt", "0"]).contains("positive"));
    assert!(bad(&["step", MOTOR, "--t-final", "-1", "--dt", "0.1"]).contains("non-negative"));
}

#[test]
fn usage_errors_exit_2_with_one_line() {
    assert!(bad(&[]).contains("give a command"));
    assert!(bad(&["frobnicate"]).contains("unrecognized subcommand"));
    assert!(bad(&["tf"]).contains("<EXPR>"));
    assert!(bad(&["step", MOTOR, "--t-final", "abc"]).contains("invalid value 'abc'"));
    assert!(bad(&["lsim", MOTOR]).contains("--input"));
    assert!(
        bad(&["lsim", MOTOR, "--input", "x.csv", "--hold", "cubic"])
            .contains("invalid value 'cubic'")
    );
    assert!(bad(&["tf", MOTOR, "extra"]).contains("unexpected argument"));
}

#[test]
fn every_subcommand_has_help_with_examples() {
    for sub in [
        "tf",
        "step",
        "impulse",
        "lsim",
        "bode",
        "stepinfo",
        "poles",
        "margin",
        "bandwidth",
        "rlocus",
        "eval",
        "recording",
        "recording convert",
        "recording info",
    ] {
        let mut args: Vec<&str> = sub.split(' ').collect();
        args.push("--help");
        let o = loopbook(&args);
        assert!(o.status.success(), "{sub}");
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(
            text.contains("Examples:") && text.contains(&format!("loopbook {sub}")),
            "{sub}: {text}"
        );
        assert!(text.contains("Usage: loopbook"), "{sub}");
    }
    let o = loopbook(&["--help"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for sub in [
        "tf",
        "step",
        "impulse",
        "lsim",
        "bode",
        "stepinfo",
        "poles",
        "margin",
        "bandwidth",
        "recording",
    ] {
        assert!(text.contains(sub), "{sub}");
    }
    let o = loopbook(&["help", "bode"]);
    assert!(o.status.success());
    assert!(loopbook(&["--version"]).status.success());
}

#[test]
fn a_panic_is_told_apart_from_bad_input() {
    // The binary panics on purpose when LOOPBOOK_PANIC_FOR_TESTS is set: the checks that `ok`
    // and `bad` make must see it as a panic (exit 101, an "internal error" line), never as bad
    // input or success.
    let o = Command::new(env!("CARGO_BIN_EXE_loopbook"))
        .args(["tf", MOTOR])
        .env("LOOPBOOK_PANIC_FOR_TESTS", "1")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(101), "{}", stderr(&o));
    assert_eq!(outcome(&o), Outcome::Panic);
    let err = stderr(&o);
    assert!(err.starts_with("error: internal error in loopbook"), "{err}");
    assert!(err.contains("not a problem with your input"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(o.stdout.is_empty());
    // And bad input is still bad input.
    assert_eq!(outcome(&loopbook(&["tf", "feedback(G, 1"])), Outcome::BadInput);
}

#[test]
fn every_documented_option_form_is_accepted() {
    let v = ok(&["stepinfo", MOTOR, "--rise-limits", "0.05,0.95"]);
    // 5 → 95 % of a first-order lag: τ ln 19 (analytic).
    close(v["rise_time"].as_f64().unwrap(), TAU * 19f64.ln(), 1e-4);
    let v = ok(&["stepinfo", MOTOR, "--rise-limits=0.2,0.8", "--settling", "0.05"]);
    close(v["rise_time"].as_f64().unwrap(), TAU * 4f64.ln(), 1e-4);
    close(v["settling_time"].as_f64().unwrap(), TAU * 20f64.ln(), 1e-4);
    assert!(bad(&["stepinfo", MOTOR, "--rise-limits", "0.2"]).contains("two fractions"));
    assert!(bad(&["stepinfo", MOTOR, "--rise-limits", "0.9,0.1"]).contains("rise-time limits"));
    let v = ok(&["stepinfo", MOTOR, "--y-final", "2", "--y-init", "0"]);
    close(v["steady_state"].as_f64().unwrap(), 2.0, 1e-12);
    let v = ok(&["step", MOTOR, "--t-final", "0.5", "--dt", "0.001"]);
    assert_eq!(v["t"].as_array().unwrap().len(), 501);
    let v = ok(&["step", MOTOR, "--t-final=0.5"]);
    close(*floats(&v["t"]).last().unwrap(), 0.5, 1e-12);
    let v = ok(&["step", MOTOR, "--dt", "0.01"]);
    close(floats(&v["t"])[1], 0.01, 1e-12);
    let v = ok(&["impulse", MOTOR, "--t-final", "1", "--dt", "0.01"]);
    assert_eq!(v["y"].as_array().unwrap().len(), 101);
    let v = ok(&["bode", MOTOR, "--w", "1,10,100"]);
    assert_eq!(floats(&v["w"]), [1.0, 10.0, 100.0]);
    let v = ok(&["bode", MOTOR, "--w", "1", "--w", "10"]);
    assert_eq!(floats(&v["w"]), [1.0, 10.0]);
    let v = ok(&["bode", MOTOR, "--w-min", "0.1", "--w-max", "100", "--points", "7"]);
    assert_eq!(v["w"].as_array().unwrap().len(), 7);
    let v = ok(&["-p", "K=2", "--param", "tau=0.5", "tf", "K/(tau*s+1)"]);
    assert_eq!(floats(&v["num"]), [4.0]);
    let v = ok(&["tf", "K/(s+1)", "-p", "K=3"]);
    assert_eq!(floats(&v["num"]), [3.0]);
    let input = temp_file("options_input.csv", "t,u\n0,1\n0.1,1\n0.2,1\n");
    for hold in ["foh", "zoh"] {
        let v = ok(&["lsim", MOTOR, "--input", input.to_str().unwrap(), "--hold", hold]);
        assert_eq!(v["y"].as_array().unwrap().len(), 3);
    }
    let rows: String = (0..=200)
        .map(|k| {
            let t = k as f64 * 0.005;
            format!("{t},{}\n", K * (1.0 - (-t / TAU).exp()))
        })
        .collect();
    let data = temp_file("options_data.csv", &format!("t,y\n{rows}"));
    let v = ok(&["stepinfo", "--data", data.to_str().unwrap(), "--y-final", "2.42"]);
    close(v["rise_time"].as_f64().unwrap(), TAU * 9f64.ln(), 1e-3);
}

#[test]
fn numbers_that_are_not_finite_are_refused_where_typed() {
    for (args, option) in [
        (vec!["stepinfo", MOTOR, "--y-final", "nan"], "--y-final"),
        (vec!["stepinfo", MOTOR, "--y-init", "inf"], "--y-init"),
        (vec!["stepinfo", MOTOR, "--settling", "NaN"], "--settling"),
        (vec!["stepinfo", MOTOR, "--rise-limits", "0.1,nan"], "--rise-limits"),
        (vec!["step", MOTOR, "--t-final", "inf"], "--t-final"),
        (vec!["step", MOTOR, "--dt", "1e999"], "--dt"),
        (vec!["bode", MOTOR, "--w", "1,nan"], "--w"),
        (vec!["bode", MOTOR, "--w-min=-inf", "--w-max", "1", "--points", "3"], "--w-min"),
    ] {
        let e = bad(&args);
        assert!(e.contains(option) && e.contains("finite"), "{args:?}: {e}");
    }
    let e = bad(&["-p", "K=nan", "tf", "K/s"]);
    assert!(e.contains("finite"), "{e}");
}

#[test]
fn reserved_names_are_refused_as_parameters() {
    let e = bad(&["-p", "s=1", "tf", "s"]);
    assert!(e.contains("Laplace variable"), "{e}");
    let e = bad(&["-p", "pi=3", "eval", "pi"]);
    assert!(e.contains("3.14159"), "{e}");
    let e = bad(&["-p", "K=1", "-p", "K=2", "tf", "K"]);
    assert!(e.contains("twice"), "{e}");
}

#[test]
fn a_final_time_that_is_not_a_whole_number_of_steps_is_said_so() {
    // 1 s in steps of 0.4 s: the samples are 0, 0.4, 0.8 and the warning says where it ends.
    let o = loopbook(&["step", MOTOR, "--t-final", "1", "--dt", "0.4"]);
    assert_eq!(outcome(&o), Outcome::Success);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(floats(&v["t"]), [0.0, 0.4, 0.8]);
    let err = stderr(&o);
    assert!(err.starts_with("warning: ") && err.contains("ends at 0.8 s"), "{err}");
    // 1 s in steps of 0.1 s is whole (within the rounding of the decimals): no warning.
    let o = loopbook(&["step", MOTOR, "--t-final", "1", "--dt", "0.1"]);
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["t"].as_array().unwrap().len(), 11);
}

#[test]
fn messages_print_short_numbers_and_the_right_advice() {
    // A sample count, not a step count, against the sample limit; no 309-digit numbers.
    let e = bad(&["step", MOTOR, "--t-final", "1e300", "--dt", "1e-3"]);
    assert!(e.contains("1e300 s") && e.contains("samples"), "{e}");
    assert!(!e.contains("000000000"), "{e}");
    let e = bad(&["step", MOTOR, "--t-final", "2", "--dt", "1e-7"]);
    assert!(e.contains("20000001 samples"), "{e}");
    // lsim has no --dt: its advice is about the input's sampling.
    let input = temp_file("coarse_input.csv", "t,u\n0,1\n1e13,1\n2e13,1\n");
    let e = bad(&["lsim", "1/(s+1)", "--input", input.to_str().unwrap()]);
    assert!(e.contains("sample the input more finely") && !e.contains("dt"), "{e}");
    let e = bad(&["tf", "c2d(1/(s+1), 1e13)"]);
    assert!(e.contains("shorter sample time"), "{e}");
}

#[test]
fn edge_cases_of_the_issue_tracker_give_the_true_numbers() {
    // Slow repeated poles are not an integrator: dcgain(1/(1000s+1)^4) = 1 (analytic).
    let v = ok(&["eval", "dcgain(1/(1000*s+1)^4)"]);
    close(v["value"].as_f64().unwrap(), 1.0, 1e-12);
    let v = ok(&["poles", "1/(1000*s+1)^4"]);
    close(v["dc_gain"].as_f64().unwrap(), 1.0, 1e-12);
    assert_eq!(v["stable"].as_bool(), Some(true));
    // python-control 0.10.2 step_info(tf(1,[1,3,3,1])): SettlingTime 7.5167.
    let v = ok(&["stepinfo", "1/(s+1)^3"]);
    close(v["settling_time"].as_f64().unwrap(), 7.5167, 2e-4);
    // Poles on the imaginary axis: marginal, not stable, and no step metrics.
    let v = ok(&["poles", "1/((s^2+4)*(s+2))"]);
    assert_eq!((v["stable"].as_bool(), v["marginal"].as_bool()), (Some(false), Some(true)));
    let o = loopbook(&["stepinfo", "1/((s^2+4)*(s+2))"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["overshoot"].is_null() && v["settling_time"].is_null(), "{v}");
    assert!(stderr(&o).contains("marginally stable"), "{}", stderr(&o));
    let v = ok(&["poles", "c2d(1/(s*(s+1)), 0.1)"]);
    assert_eq!((v["stable"].as_bool(), v["marginal"].as_bool()), (Some(false), Some(true)));
    // python-control 0.10.2 stability_margins(tf(-2,[1,6,11,6])): GM = 3 at w = 0.
    let v = ok(&["margin", "-2/((s+1)*(s+2)*(s+3))"]);
    close(v["gain_margin_db"].as_f64().unwrap(), 20.0 * 3f64.log10(), 1e-12);
    assert_eq!(v["w_phase_crossover"].as_f64(), Some(0.0));
    // |1/(j w + 1)^20| at w = 6.28e7 is (1 + w²)^-10 (analytic), about 1e-157.
    let v = ok(&["bode", "1/(s+1)^20", "--w", "6.28e7"]);
    let w: f64 = 6.28e7;
    close(v["mag_db"][0].as_f64().unwrap(), -200.0 * (1.0 + w * w).log10(), 1e-12);
    close(v["mag"][0].as_f64().unwrap(), (1.0 + w * w).powi(-10), 1e-10);
}

#[test]
fn repeated_queries_are_cached_and_the_work_is_bounded() {
    // 600 copies of one query: computed once.
    let many = vec!["overshoot(G)"; 600].join(", ");
    let v = ok(&["eval", &format!("G = 16/(s^2+2*s+16); max({many})")]);
    // ζ = 0.25: 100·exp(−πζ/√(1−ζ²)) % (analytic).
    let zeta: f64 = 0.25;
    let os = 100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    close(v["value"].as_f64().unwrap(), os, 1e-4);
    // 400 different queries of a 20th-order model: stopped by the work budget, with a message.
    let g: Vec<String> = (0..10).map(|k| format!("(s^2+0.2*s+{})", 1.0 + 0.3 * k as f64)).collect();
    let many: Vec<String> =
        (0..400).map(|k| format!("overshoot({}*G)", 1.0 + k as f64 * 1e-3)).collect();
    let src = format!("G = 1/({}); max({})", g.join("*"), many.join(", "));
    assert!(src.len() < 10_000);
    let e = bad(&["eval", &src]);
    assert!(e.contains("more computation than a page can do"), "{e}");
}

#[test]
fn no_message_prints_a_number_of_hundreds_of_digits() {
    // Every message formats its numbers short: 1e300 stays "1e300", never 301 digits.
    let huge = "1e300";
    let cases: Vec<Vec<String>> = vec![
        vec!["step".into(), MOTOR.into(), "--dt".into(), format!("-{huge}")],
        vec!["step".into(), MOTOR.into(), "--t-final".into(), format!("-{huge}")],
        vec![
            "bode".into(),
            MOTOR.into(),
            "--w-min".into(),
            huge.into(),
            "--w-max".into(),
            "1".into(),
            "--points".into(),
            "3".into(),
        ],
        vec!["tf".into(), format!("tf([1], [1 1], -{huge})")],
        vec!["stepinfo".into(), MOTOR.into(), "--settling".into(), huge.into()],
        vec!["stepinfo".into(), MOTOR.into(), "--rise-limits".into(), format!("0.1,{huge}")],
        vec!["eval".into(), format!("sqrt(-{huge})")],
        vec!["eval".into(), format!("ln(-{huge})")],
        vec!["eval".into(), format!("(-{huge})^0.5")],
        vec!["eval".into(), format!("mag_at(1/(s+1), -{huge})")],
        vec!["eval".into(), format!("zeta_from_os({huge})")],
        vec!["tf".into(), format!("feedback(1/(s+1), 1, {huge})")],
        vec!["tf".into(), format!("c2d(1/(s+1), {huge})")],
        vec!["tf".into(), format!("1/(s+1) + tf([1], [1 1], {huge})")],
    ];
    for args in cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let e = bad(&refs);
        let longest = e.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0);
        assert!(longest <= 17, "{args:?}: {e}");
    }
}

/// Splits a shell command line as the help texts write them: words, and '…'-quoted words.
fn shell_words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in line.chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                any = true;
            }
            ' ' if !quoted => {
                if any {
                    out.push(std::mem::take(&mut word));
                    any = false;
                }
            }
            _ => {
                word.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(word);
    }
    out
}

#[test]
fn every_example_in_the_help_texts_runs() {
    // Every `loopbook …` line under "Examples:" in the top-level and every subcommand's help
    // runs and succeeds, with the files it names made up here (run.csv: t,y; volts.csv and
    // input.csv: t,u at the bench's 5 ms; motor-step.csv and .mat: a recording of the bench).
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-examples");
    std::fs::create_dir_all(&dir).unwrap();
    let rows = |f: &dyn Fn(f64) -> f64| -> String {
        (0..=400).map(|k| format!("{},{}\n", k as f64 * 0.005, f(k as f64 * 0.005))).collect()
    };
    std::fs::write(
        dir.join("run.csv"),
        format!("t,y\n{}", rows(&|t| 24.2 * (1.0 - (-t / 0.0705).exp()))),
    )
    .unwrap();
    std::fs::write(dir.join("volts.csv"), format!("t,u\n{}", rows(&|_| 7.0))).unwrap();
    std::fs::write(dir.join("input.csv"), format!("t,u\n{}", rows(&|t| (3.0 * t).sin()))).unwrap();
    // The model files of `loopbook simulate`, as docs/models has them.
    let models = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/models");
    for m in ["motor-pi.toml", "ball-beam.toml"] {
        std::fs::copy(models.join(m), dir.join(m)).unwrap();
    }
    let rec = motor_step();
    for f in [Format::Csv, Format::Mat] {
        std::fs::write(dir.join(format!("motor-step.{f}")), f.write(&rec).unwrap()).unwrap();
    }
    let subs = [
        "tf",
        "step",
        "impulse",
        "lsim",
        "bode",
        "stepinfo",
        "poles",
        "margin",
        "bandwidth",
        "rlocus",
        "eval",
        "recording",
        "recording convert",
        "recording info",
        "simulate",
    ];
    let mut ran = 0;
    let helps = subs.iter().map(|s| s.split(' ').chain(["--help"]).collect::<Vec<_>>());
    for help in std::iter::once(vec!["--help"]).chain(helps) {
        let o = loopbook(&help);
        let text = String::from_utf8(o.stdout).unwrap();
        let examples = text.split("Examples:").nth(1).unwrap_or("");
        for line in examples.lines().map(str::trim).filter(|l| l.starts_with("loopbook ")) {
            // Drop a trailing "(columns t,y)" comment.
            let line = line.split("  (").next().unwrap();
            let words = shell_words(line);
            let o = Command::new(env!("CARGO_BIN_EXE_loopbook"))
                .args(&words[1..])
                .current_dir(&dir)
                .output()
                .unwrap();
            assert_eq!(outcome(&o), Outcome::Success, "{line}: {}", stderr(&o));
            let _: Value =
                serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{line}: {e}"));
            ran += 1;
        }
    }
    assert!(ran >= 32, "only {ran} examples found");
}

#[test]
fn simulate_prints_every_signal_of_a_model_file() {
    let models = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/models");
    let path = models.join("motor-pi.toml");
    let v = ok(&["simulate", path.to_str().unwrap(), "--t-final", "1", "--dt", "0.01"]);
    assert_eq!(keys(&v), ["signals", "t"]);
    let t = floats(&v["t"]);
    assert_eq!(t.len(), 101);
    let sig = v["signals"].as_object().unwrap();
    for name in ["r", "e", "u", "v", "v_net", "w", "w_meas"] {
        assert_eq!(floats(&sig[name]).len(), 101, "{name}");
    }
    // The PWM output is a multiple of 12/255 V within the supply.
    for u in floats(&sig["v"]) {
        let steps = u / (12.0 / 255.0);
        assert!((steps - steps.round()).abs() < 1e-9 && u.abs() <= 12.0, "{u}");
    }
    // The PI loop follows the first pulse: near 15 rad/s at its end (t = 1.2 s is past 1 s, so
    // look at 0.9 to 1.0 s).
    let w = floats(&sig["w"]);
    assert!(w[90..100].iter().all(|x| (x - 15.0).abs() < 0.5), "{:?}", &w[90..100]);
    // -p overrides a parameter: a gain twice as large makes the open-loop part faster, not the
    // tracked level.
    let v2 =
        ok(&["simulate", path.to_str().unwrap(), "--t-final", "1", "--dt", "0.01", "-p", "K=4.84"]);
    assert_ne!(floats(&v2["signals"]["w"]), w);
    // Bad files and models are errors with exit code 2.
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let bad = dir.join("bad-model.toml");
    std::fs::write(&bad, "[[block]]\nkind = \"gain\"\nname = \"y\"\ninput = \"x\"\nk = 1\n")
        .unwrap();
    let o = loopbook(&["simulate", bad.to_str().unwrap()]);
    assert_eq!(outcome(&o), Outcome::BadInput, "{}", stderr(&o));
    assert!(stderr(&o).contains("reads `x`, but no block gives that signal"), "{}", stderr(&o));
    let o = loopbook(&["simulate", "no-such-model.toml"]);
    assert_eq!(outcome(&o), Outcome::BadInput);
    assert!(stderr(&o).contains("cannot read the model"), "{}", stderr(&o));
}

#[test]
fn rlocus_prints_the_closed_loop_poles_for_each_gain() {
    // 1 + k/(s(s+2)) = 0: s = −1 ± √(1 − k) (analytic).
    let v = ok(&["rlocus", "1/(s*(s+2))", "--k", "0,1,5"]);
    assert_eq!(keys(&v), ["k", "poles"]);
    assert_eq!(floats(&v["k"]), [0.0, 1.0, 5.0]);
    let poles = v["poles"].as_array().unwrap();
    assert_eq!(poles.len(), 3);
    for (k, row) in [0.0f64, 1.0, 5.0].iter().zip(poles) {
        let row = row.as_array().unwrap();
        assert_eq!(row.len(), 2);
        for p in row {
            assert_eq!(keys(p), ["im", "re"]);
            let (re, im) = (p["re"].as_f64().unwrap(), p["im"].as_f64().unwrap());
            let want_im = (k - 1.0).max(0.0).sqrt();
            let want_re_spread = (1.0 - k).max(0.0).sqrt();
            assert!((im.abs() - want_im).abs() < 1e-6, "k = {k}: {re} {im}");
            assert!(((re + 1.0).abs() - want_re_spread).abs() < 1e-6, "k = {k}: {re} {im}");
        }
    }
    // Without --k: the figure's gains, increasing from 0, the breakaway gain 1 among them.
    let v = ok(&["rlocus", "1/(s*(s+2))"]);
    let k = floats(&v["k"]);
    assert_eq!(k[0], 0.0);
    assert!(k.windows(2).all(|w| w[1] > w[0]));
    assert!(k.iter().any(|x| (x - 1.0).abs() < 1e-9), "{k:?}");
    assert_eq!(v["poles"].as_array().unwrap().len(), k.len());
    assert!(bad(&["rlocus", "1/(s+1)", "--k", "1,nan"]).contains("finite"));
    assert!(bad(&["rlocus", "0*s"]).contains("zero"));
}

/// A recording as the bench page saves one: 200 samples of the HexaMotor's open-loop step
/// 0 → 7 V at 200 Hz (K = 2.42 rad/s/V, τ = 0.0705 s, 979.62 counts/rev), the first velocity
/// missing.
fn motor_step() -> Recording {
    let (k, tau, ts, cpr) = (2.42, 0.0705, 0.005, 979.62);
    let n = 200;
    let t: Vec<f64> = (0..n).map(|i| f64::from(i) * ts).collect();
    let theta = |t: f64| k * 7.0 * (t - tau * (1.0 - (-t / tau).exp()));
    let count: Vec<i64> =
        t.iter().map(|&t| (theta(t) * cpr / std::f64::consts::TAU).floor() as i64).collect();
    let mut w = vec![f64::NAN];
    w.extend(count.windows(2).map(|c| std::f64::consts::TAU * (c[1] - c[0]) as f64 / cpr / ts));
    let meta = Meta {
        label: Some("Step 0 → 7 V".into()),
        lab: Some("hexamotor-velocity".into()),
        date: Some("2025-03-12T14:05:00Z".into()),
        source: Some(Source::Virtual),
        rate_hz: Some(200.0),
        loop_kind: Some(LoopKind::OpenLoop),
        signal: Some(Signal::Step { initial: 0.0, r#final: 7.0, t_step_s: 0.0 }),
        counts_per_rev: Some(cpr),
        ..Meta::default()
    };
    Recording::new(
        meta,
        vec![
            Column::real("t_s", t),
            Column::real("u_V", vec![7.0; n as usize]),
            Column::count(count),
            Column::real("velocity_rad_s", w),
            Column::real("setpoint", vec![7.0; n as usize]),
        ],
    )
    .unwrap()
}

#[test]
fn recordings_convert_between_the_formats_and_lose_nothing() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-recording");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("step.csv");
    let original = Format::Csv.write(&motor_step()).unwrap();
    std::fs::write(&csv, &original).unwrap();
    let path = |name: &str| dir.join(name).display().to_string();
    let csv = csv.display().to_string();
    // CSV → MAT → JSON → CSV, the same bytes at the end.
    let v = ok(&["recording", "convert", &csv, &path("step.mat")]);
    assert_eq!(keys(&v), ["columns", "format", "input", "output", "rows"]);
    assert_eq!(v["format"], "mat");
    assert_eq!(v["rows"], 200);
    assert_eq!(
        v["columns"],
        serde_json::json!(["t_s", "u_V", "count", "velocity_rad_s", "setpoint"])
    );
    ok(&["recording", "convert", &path("step.mat"), &path("step.json")]);
    ok(&["recording", "convert", &path("step.json"), &path("again.CSV")]);
    assert_eq!(std::fs::read(dir.join("again.CSV")).unwrap(), original);
    let mat = std::fs::read(dir.join("step.mat")).unwrap();
    assert!(mat.starts_with(b"MATLAB 5.0 MAT-file"));

    // info: the same metadata and columns from every format.
    let info = ok(&["recording", "info", &csv]);
    assert_eq!(keys(&info), ["columns", "file", "format", "meta", "rows", "t_first_s", "t_last_s"]);
    assert_eq!(info["format"], "csv");
    assert_eq!(info["rows"], 200);
    assert_eq!(info["t_last_s"], 0.995);
    assert_eq!(
        info["meta"]["signal"],
        serde_json::json!({"kind": "step", "initial": 0, "final": 7, "t_step_s": 0})
    );
    assert_eq!(info["meta"]["counts_per_rev"], 979.62);
    assert_eq!(info["meta"]["source"], "virtual");
    let w = &info["columns"][3];
    assert_eq!((w["name"].as_str(), w["missing"].as_u64()), (Some("velocity_rad_s"), Some(1)));
    assert_eq!(info["columns"][2]["min"], 0.0);
    for f in ["step.mat", "step.json"] {
        let other = ok(&["recording", "info", &path(f)]);
        assert_eq!(other["meta"], info["meta"], "{f}");
        assert_eq!(other["columns"], info["columns"], "{f}");
    }
}

#[test]
fn recording_errors_exit_2_with_one_line() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-recording-errors");
    std::fs::create_dir_all(&dir).unwrap();
    let path = |name: &str| dir.join(name).display().to_string();
    let good = Format::Mat.write(&motor_step()).unwrap();
    std::fs::write(dir.join("cut.mat"), &good[..good.len() / 3]).unwrap();
    std::fs::write(dir.join("ty.csv"), "t,y\n0,0\n0.005,0.1\n").unwrap();
    std::fs::write(dir.join("good.csv"), Format::Csv.write(&motor_step()).unwrap()).unwrap();
    let missing = path("missing.csv");
    assert_eq!(
        bad(&["recording", "info", &missing]),
        format!("error: cannot read {missing}: No such file or directory (os error 2)")
    );
    assert_eq!(
        bad(&["recording", "convert", &path("good.csv"), "out.xlsx"]),
        "error: `out.xlsx` has the extension .xlsx; a recording is a .csv, .json or .mat file"
    );
    assert_eq!(
        bad(&["recording", "info", "notes.txt"]),
        "error: `notes.txt` has the extension .txt; a recording is a .csv, .json or .mat file"
    );
    assert_eq!(
        bad(&["recording", "info", "run"]),
        "error: `run` has no extension; name the file .csv, .json or .mat for its format"
    );
    let cut = bad(&["recording", "convert", &path("cut.mat"), &path("out.csv")]);
    assert!(cut.starts_with(&format!("error: {}: byte ", path("cut.mat"))), "{cut}");
    assert!(cut.ends_with("the file ends in the middle of a variable; it may have been cut off while copying; save the recording again"), "{cut}");
    assert!(!dir.join("out.csv").exists());
    assert_eq!(
        bad(&["recording", "info", &path("ty.csv")]),
        format!(
            "error: {}: the header `t,y` has no columns t_s, u_V, count, velocity_rad_s, setpoint; a recording's header is `t_s,u_V,count,velocity_rad_s,setpoint` (further columns may follow)",
            path("ty.csv")
        )
    );
    // A CSV file named .mat: said what it is.
    std::fs::copy(dir.join("good.csv"), dir.join("csv.mat")).unwrap();
    assert!(bad(&["recording", "info", &path("csv.mat")]).ends_with(
        "this is not a MAT-file but text; give the file the extension of its format (.csv or .json)"
    ));
    assert_eq!(
        bad(&["recording", "convert", &path("good.csv"), &path("no/such/dir/out.mat")]),
        format!(
            "error: cannot write {}: No such file or directory (os error 2)",
            path("no/such/dir/out.mat")
        )
    );
    assert_eq!(
        bad(&["recording"]),
        "error: give a recording command: convert or info; see `loopbook recording --help`"
    );
    assert!(bad(&["recording", "info"]).contains("<FILE>"));
    assert!(bad(&["recording", "convert", "a.csv"]).contains("<OUT>"));
    assert!(bad(&["recording", "split", "a.csv"]).contains("unrecognized subcommand"));
}
