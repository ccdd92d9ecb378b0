//! `loopbook`: sim-core from the shell. Every command prints one JSON object on stdout (time in
//! s, frequency in rad/s); warnings go to stderr as `warning: …` lines; bad input exits with
//! code 2 and exactly one `error: …` line on stderr.

mod args;
mod data;
mod recording;

use std::io::{self, Write};
use std::process::ExitCode;

use clap::Parser;
use clap::error::ErrorKind;
use serde::Serialize;
use sim_core::analysis;
use sim_core::expr::{self, Env, Value};
use sim_core::response::{self, Hold, StepInfo, StepInfoOptions, TimeResponse, TimeSpec};
use sim_core::{SimError, TransferFunction};

use args::{
    BodeArgs, Cli, Command, HoldArg, LsimArgs, RecordingCommand, RlocusArgs, StepinfoArgs,
    TimeArgs, TimeOpts,
};

/// A student-facing failure: one line, exit code 2.
#[derive(Debug)]
struct Failure(String);

impl From<SimError> for Failure {
    fn from(e: SimError) -> Self {
        Failure(e.to_string())
    }
}

impl From<String> for Failure {
    fn from(s: String) -> Self {
        Failure(s)
    }
}

type Res<T> = Result<T, Failure>;

/// Output that could not be written: stdout closed early (`| head`) is not an error.
#[derive(Debug)]
enum Outcome {
    Done,
    Failed(Failure),
    Io(io::Error),
}

/// Exit code of a panic: a bug in loopbook, never bad input (which exits with 2). The same code
/// Rust gives an uncaught panic, so scripts and the test suite can tell the two apart.
const EXIT_INTERNAL_ERROR: u8 = 101;

/// Set to make the command panic on purpose, so that the test suite can check that it tells a
/// panic from bad input. Nothing else reads it.
const PANIC_FOR_TESTS: &str = "LOOPBOOK_PANIC_FOR_TESTS";

fn main() -> ExitCode {
    // The last line of defence: no backtrace ever reaches a student, and the message and exit
    // code say it is loopbook's fault, not theirs.
    std::panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at =
            info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        let _ = writeln!(
            io::stderr(),
            "error: internal error in loopbook (a bug, not a problem with your input; please report it with the command you ran): {}{at}",
            one_line(&what)
        );
        std::process::exit(i32::from(EXIT_INTERNAL_ERROR));
    }));
    if std::env::var_os(PANIC_FOR_TESTS).is_some() {
        #[allow(clippy::panic, reason = "the test suite's check that a panic is reported as one")]
        {
            panic!("{PANIC_FOR_TESTS} is set");
        }
    }
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return clap_error(&e),
    };
    match run(cli) {
        Outcome::Done => ExitCode::SUCCESS,
        Outcome::Failed(Failure(msg)) => {
            let _ = writeln!(io::stderr(), "error: {}", one_line(&msg));
            ExitCode::from(2)
        }
        Outcome::Io(e) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Outcome::Io(e) => {
            let _ = writeln!(io::stderr(), "error: cannot write the output: {e}");
            ExitCode::from(1)
        }
    }
}

/// Help and version go to stdout with code 0; usage errors become one `error:` line, code 2.
fn clap_error(e: &clap::Error) -> ExitCode {
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            if std::env::args().skip(1).find(|a| !a.starts_with('-')).as_deref()
                == Some("recording") =>
        {
            let _ = writeln!(
                io::stderr(),
                "error: give a recording command: convert or info; see `loopbook recording --help`"
            );
            ExitCode::from(2)
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = writeln!(
                io::stderr(),
                "error: give a command: tf, step, impulse, lsim, bode, stepinfo, poles, margin, bandwidth, rlocus, eval or recording; see `loopbook --help`"
            );
            ExitCode::from(2)
        }
        _ => {
            let text = e.render().to_string();
            let parts: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| {
                    !l.is_empty()
                        && !l.starts_with("Usage:")
                        && !l.starts_with("For more information")
                })
                .collect();
            // Clap puts lists on their own lines after a colon: join those with a space.
            let mut msg = String::new();
            for part in parts {
                if !msg.is_empty() {
                    msg.push_str(if msg.ends_with(':') { " " } else { "; " });
                }
                msg.push_str(part);
            }
            let msg = msg.strip_prefix("error: ").unwrap_or(&msg);
            let _ = writeln!(
                io::stderr(),
                "error: {}; see `loopbook --help` or `loopbook <command> --help`",
                one_line(msg)
            );
            ExitCode::from(2)
        }
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn run(cli: Cli) -> Outcome {
    let env = match params(&cli.params) {
        Ok(e) => e,
        Err(f) => return Outcome::Failed(f),
    };
    let mut out = io::BufWriter::with_capacity(1 << 16, io::stdout().lock());
    let written = match command(&cli.command, &env, &mut out) {
        Ok(()) => out.write_all(b"\n").and_then(|()| out.flush()),
        Err(Emit::Failed(f)) => return Outcome::Failed(f),
        Err(Emit::Io(e)) => Err(e),
    };
    match written {
        Ok(()) => Outcome::Done,
        Err(e) => Outcome::Io(e),
    }
}

enum Emit {
    Failed(Failure),
    Io(io::Error),
}

impl From<Failure> for Emit {
    fn from(f: Failure) -> Self {
        Emit::Failed(f)
    }
}

impl From<String> for Emit {
    fn from(s: String) -> Self {
        Emit::Failed(Failure(s))
    }
}

impl From<SimError> for Emit {
    fn from(e: SimError) -> Self {
        Emit::Failed(e.into())
    }
}

fn json<W: Write, T: Serialize>(out: &mut W, value: &T) -> Result<(), Emit> {
    serde_json::to_writer(out, value).map_err(|e| Emit::Io(io::Error::other(e)))
}

/// `-p NAME=VALUE` pairs.
fn params(list: &[String]) -> Res<Env> {
    let mut env = Env::new();
    for p in list {
        let Some((name, value)) = p.split_once('=') else {
            return Err(Failure(format!("a parameter is NAME=VALUE, e.g. -p Kp=10, not `{p}`")));
        };
        let name = name.trim();
        let valid = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !valid {
            return Err(Failure(format!(
                "`{name}` is not a valid parameter name: use letters, digits and _, starting with a letter"
            )));
        }
        if let Some(why) = expr::reserved(name) {
            return Err(Failure(format!("-p {name}=…: {why}")));
        }
        if env.contains_key(name) {
            return Err(Failure(format!(
                "the parameter {name} is given twice; give each -p NAME=VALUE once"
            )));
        }
        let v: f64 = match value.trim().parse() {
            Ok(v) if f64::is_finite(v) => v,
            _ => {
                return Err(Failure(format!(
                    "the parameter {name} needs a finite number, e.g. -p {name}=2.5, not `{value}`"
                )));
            }
        };
        env.insert(name.to_owned(), v);
    }
    Ok(env)
}

/// Parses and evaluates an expression; a number is a static gain.
fn system(src: &str, env: &Env) -> Res<TransferFunction> {
    Ok(expr::eval(src, env)?.to_system()?)
}

#[derive(Serialize)]
struct TfOut {
    num: Vec<f64>,
    den: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ts: Option<f64>,
}

fn tf_out(g: &TransferFunction) -> TfOut {
    // -0.0 (from negating a zero coefficient) prints as 0.0.
    let clean = |v: &[f64]| v.iter().map(|c| if *c == 0.0 { 0.0 } else { *c }).collect();
    TfOut { num: clean(g.num()), den: clean(g.den()), ts: g.domain().ts() }
}

#[derive(Serialize)]
struct TimeOut<'a> {
    t: &'a [f64],
    y: &'a [f64],
}

#[derive(Serialize)]
struct Complex {
    re: f64,
    im: f64,
}

#[derive(Serialize)]
struct DampingOut {
    wn: Option<f64>,
    zeta: Option<f64>,
}

#[derive(Serialize)]
struct PolesOut {
    poles: Vec<Complex>,
    zeros: Vec<Complex>,
    dc_gain: Option<f64>,
    stable: bool,
    marginal: bool,
    damping: Vec<DampingOut>,
}

#[derive(Serialize)]
struct StepInfoOut {
    rise_time: Option<f64>,
    settling_time: Option<f64>,
    overshoot: Option<f64>,
    undershoot: Option<f64>,
    peak: Option<f64>,
    peak_time: Option<f64>,
    steady_state: Option<f64>,
}

#[derive(Serialize)]
struct MarginOut {
    gain_margin_db: Option<f64>,
    phase_margin_deg: Option<f64>,
    w_gain_crossover: Option<f64>,
    w_phase_crossover: Option<f64>,
}

#[derive(Serialize)]
struct BandwidthOut {
    bandwidth: Option<f64>,
}

#[derive(Serialize)]
struct ValueOut {
    value: f64,
}

/// A number that exists and is finite, or `null`.
fn finite(v: Option<f64>) -> Option<f64> {
    v.filter(|x| x.is_finite())
}

fn warn(warnings: &[response::Warning]) {
    let mut err = io::stderr().lock();
    for w in warnings {
        let _ = writeln!(err, "warning: {}", one_line(&w.to_string()));
    }
}

#[derive(Serialize)]
struct SimulateOut<'a> {
    t: &'a [f64],
    signals: &'a std::collections::BTreeMap<String, Vec<f64>>,
}

/// `loopbook simulate`: a model file, the command line's parameters and times over it.
fn simulate<W: Write>(a: &args::SimulateArgs, env: &Env, out: &mut W) -> Result<(), Emit> {
    let name = a.model.display();
    let text = std::fs::read_to_string(&a.model)
        .map_err(|e| Failure(format!("cannot read the model {name}: {e}")))?;
    let mut spec: sim_core::model::ModelSpec = toml::from_str(&text).map_err(|e| {
        Failure(format!("the model {name} is not valid: {}", one_line(&e.to_string())))
    })?;
    spec.params.extend(env.iter().map(|(k, v)| (k.clone(), *v)));
    if let Some(t) = a.t_final {
        spec.simulation.t_final = t;
    }
    if let Some(dt) = a.dt {
        spec.simulation.dt = dt;
    }
    let sim = sim_core::model::simulate(&spec)?;
    json(out, &SimulateOut { t: &sim.t, signals: &sim.signals })
}

fn command<W: Write>(cmd: &Command, env: &Env, out: &mut W) -> Result<(), Emit> {
    match cmd {
        Command::Tf(a) => {
            let g = system(&a.expr, env)?;
            json(out, &tf_out(&g))
        }
        Command::Eval(a) => match expr::eval(&a.expr, env).map_err(Failure::from)? {
            Value::Number(v) => json(out, &ValueOut { value: v }),
            Value::System(g) => json(out, &tf_out(&g)),
        },
        Command::Step(a) => time_response(a, env, out, response::step, "step response"),
        Command::Impulse(a) => time_response(a, env, out, response::impulse, "impulse response"),
        Command::Lsim(a) => lsim(a, env, out),
        Command::Bode(a) => bode(a, env, out),
        Command::Stepinfo(a) => stepinfo(a, env, out),
        Command::Poles(a) => poles(&system(&a.expr, env)?, out),
        Command::Margin(a) => {
            let m = response::margin(&system(&a.expr, env)?)?;
            json(
                out,
                &MarginOut {
                    gain_margin_db: finite(m.gain_margin_db),
                    phase_margin_deg: finite(m.phase_margin_deg),
                    w_gain_crossover: finite(m.w_gain_crossover),
                    w_phase_crossover: finite(m.w_phase_crossover),
                },
            )
        }
        Command::Rlocus(a) => rlocus(a, env, out),
        Command::Recording(RecordingCommand::Convert(a)) => json(out, &recording::convert(a)?),
        Command::Recording(RecordingCommand::Info(a)) => json(out, &recording::info(a)?),
        Command::Simulate(a) => simulate(a, env, out),
        Command::Bandwidth(a) => {
            let b = response::bandwidth(&system(&a.expr, env)?)?;
            json(out, &BandwidthOut { bandwidth: finite(b) })
        }
    }
}

/// The time vector the flags ask for. `--dt` alone keeps the automatic final time.
fn time_spec(
    g: &TransferFunction,
    t: &TimeOpts,
    what: &'static str,
) -> Res<(TimeSpec, Vec<response::Warning>)> {
    Ok(match (t.t_final, t.dt) {
        (Some(t_final), Some(dt)) => (TimeSpec::Uniform { t_final, dt }, Vec::new()),
        (Some(t_final), None) => (TimeSpec::Final(t_final), Vec::new()),
        (None, Some(dt)) => {
            g.require_proper(what)?;
            let (t_final, _, warnings) = response::auto_time(g)?;
            (TimeSpec::Uniform { t_final, dt }, warnings)
        }
        (None, None) => (TimeSpec::Auto, Vec::new()),
    })
}

fn check_finite(r: &TimeResponse) -> Res<()> {
    match r.y.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Failure(format!(
            "the response grows beyond the largest representable number by t = {} s; use a shorter --t-final",
            r.t.get(k).copied().unwrap_or(f64::NAN)
        ))),
    }
}

fn time_response<W: Write>(
    a: &TimeArgs,
    env: &Env,
    out: &mut W,
    f: fn(&TransferFunction, &TimeSpec) -> sim_core::Result<TimeResponse>,
    what: &'static str,
) -> Result<(), Emit> {
    let g = system(&a.expr, env)?;
    let (spec, mut warnings) = time_spec(&g, &a.time, what)?;
    let r = f(&g, &spec)?;
    warnings.extend(r.warnings.iter().cloned());
    warn(&warnings);
    check_finite(&r)?;
    json(out, &TimeOut { t: &r.t, y: &r.y })
}

fn lsim<W: Write>(a: &LsimArgs, env: &Env, out: &mut W) -> Result<(), Emit> {
    let g = system(&a.expr, env)?;
    let shown = a.input.display().to_string();
    let mut cols = data::read(&a.input, ["t", "u"])?;
    data::check_even(&cols, &shown)?;
    let hold = match a.hold {
        HoldArg::Foh => Hold::Foh,
        HoldArg::Zoh => Hold::Zoh,
    };
    if let (Some(ts), [t0, t1, ..]) = (g.domain().ts(), cols.t.as_slice()) {
        let dt = t1 - t0;
        if (dt - ts).abs() > 1e-6 * ts {
            return Err(Failure(format!(
                "this discrete system has sample time {} s, but the time column of {shown} steps by {} s; sample the input every {} s",
                sim_core::fmt::num(ts),
                sim_core::fmt::num(dt),
                sim_core::fmt::num(ts)
            ))
            .into());
        }
    }
    let r = response::lsim_owned(&g, std::mem::take(&mut cols.t), &cols.v, hold)?;
    warn(&r.warnings);
    check_finite(&r)?;
    json(out, &TimeOut { t: &r.t, y: &r.y })
}

fn bode<W: Write>(a: &BodeArgs, env: &Env, out: &mut W) -> Result<(), Emit> {
    let g = system(&a.expr, env)?;
    let w = match (&a.w, a.w_min, a.w_max, a.points) {
        (Some(w), ..) => w.clone(),
        (None, Some(lo), Some(hi), Some(n)) => response::logspace(lo, hi, n)?,
        _ => {
            return Err(Failure(
                "give the frequencies with --w W1,W2,… or with --w-min A --w-max B --points N"
                    .into(),
            )
            .into());
        }
    };
    if let Some(bad) = w.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(Failure(format!(
            "frequencies must be non-negative numbers in rad/s, not {}",
            sim_core::fmt::num(*bad)
        ))
        .into());
    }
    let b = response::bode(&g, &w)?;
    for (k, wk) in b.w.iter().enumerate() {
        // mag_db is exact where |G| itself under- or overflows f64, so it decides.
        let m = b.mag_db.get(k).copied().unwrap_or(f64::NAN);
        let p = b.phase_deg.get(k).copied().unwrap_or(f64::NAN);
        if m == f64::INFINITY || m.is_nan() {
            return Err(Failure(format!(
                "the gain is infinite at w = {} rad/s: the system has a pole on the stability boundary there; leave that frequency out",
                sim_core::fmt::num(*wk)
            ))
            .into());
        }
        if m == f64::NEG_INFINITY || !p.is_finite() {
            return Err(Failure(format!(
                "the gain is 0 at w = {} rad/s (a zero on the stability boundary), so its dB value and phase do not exist; leave that frequency out",
                sim_core::fmt::num(*wk)
            ))
            .into());
        }
    }
    json(out, &b)
}

fn stepinfo_out(i: &StepInfo) -> StepInfoOut {
    StepInfoOut {
        rise_time: finite(i.rise_time),
        settling_time: finite(i.settling_time),
        overshoot: finite(i.overshoot_pct),
        undershoot: finite(i.undershoot_pct),
        peak: finite(i.peak),
        peak_time: finite(i.peak_time),
        steady_state: finite(i.steady_state),
    }
}

fn stepinfo<W: Write>(a: &StepinfoArgs, env: &Env, out: &mut W) -> Result<(), Emit> {
    let (lo, hi) = match a.rise_limits.as_slice() {
        [lo, hi] => (*lo, *hi),
        _ => return Err(Failure("--rise-limits takes two fractions, e.g. 0.1,0.9".into()).into()),
    };
    let mut opts = StepInfoOptions {
        settling_threshold: a.settling,
        rise_limits: (lo, hi),
        y_final: a.y_final,
        y_init: a.y_init,
        ..StepInfoOptions::default()
    };
    let info = match (&a.data, &a.expr) {
        (Some(path), _) => {
            let cols = data::read(path, ["t", "y"])?;
            response::stepinfo_data(&cols.t, &cols.v, &opts)?
        }
        (None, Some(src)) => {
            let g = system(src, env)?;
            let (spec, warnings) = time_spec(&g, &a.time, "step response")?;
            warn(&warnings);
            opts.time = spec;
            response::stepinfo(&g, &opts)?
        }
        (None, None) => {
            return Err(
                Failure("give a system (EXPR) or measured data (--data FILE.csv)".into()).into()
            );
        }
    };
    warn(&info.warnings);
    json(out, &stepinfo_out(&info))
}

#[derive(Serialize)]
struct RlocusOut {
    k: Vec<f64>,
    poles: Vec<Vec<Complex>>,
}

fn rlocus<W: Write>(a: &RlocusArgs, env: &Env, out: &mut W) -> Result<(), Emit> {
    let l = system(&a.expr, env)?;
    let r = sim_core::control::rlocus(&l, a.k.as_deref())?;
    let poles: Vec<Vec<Complex>> = r
        .poles
        .iter()
        .map(|ps| ps.iter().map(|z| Complex { re: z.re, im: z.im }).collect())
        .collect();
    if poles.iter().flatten().any(|c| !(c.re.is_finite() && c.im.is_finite())) {
        return Err(Failure(
            "the closed-loop poles could not be computed as finite numbers".into(),
        )
        .into());
    }
    json(out, &RlocusOut { k: r.k, poles })
}

fn poles<W: Write>(g: &TransferFunction, out: &mut W) -> Result<(), Emit> {
    let to = |v: Vec<sim_core::Complex64>| -> Vec<Complex> {
        v.into_iter().map(|z| Complex { re: z.re, im: z.im }).collect()
    };
    let p = analysis::poles(g)?;
    let z = analysis::zeros(g)?;
    if p.iter().chain(z.iter()).any(|c| !(c.re.is_finite() && c.im.is_finite())) {
        return Err(
            Failure("the poles or zeros could not be computed as finite numbers".into()).into()
        );
    }
    let dc = analysis::dcgain(g)?;
    let damping = analysis::damp(g)?
        .into_iter()
        .map(|d| DampingOut { wn: finite(Some(d.wn)), zeta: finite(Some(d.zeta)) })
        .collect();
    let stability = analysis::stability(g)?;
    json(
        out,
        &PolesOut {
            poles: to(p),
            zeros: to(z),
            dc_gain: finite(Some(dc)),
            stable: stability == analysis::Stability::Stable,
            marginal: stability == analysis::Stability::Marginal,
            damping,
        },
    )
}
