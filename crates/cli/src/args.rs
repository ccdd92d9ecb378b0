//! The command line: every subcommand, its options and its help text.

use std::path::PathBuf;

use clap::{ArgGroup, Args, Parser, Subcommand, ValueEnum};

const EXPR_HELP: &str = "A system in the expression language, e.g. '2.42/(0.0705*s+1)' or 'G = tf(2.42, [0.0705 1]); feedback(10*G, 1)'. Quote it for the shell.";

const TOP_EXAMPLES: &str = "\
Examples:
  loopbook tf 'feedback(10*2.42/(0.0705*s+1), 1)'
  loopbook step '16/(s^2+2*s+16)' --t-final 6 --dt 0.01
  loopbook bode 'K/(tau*s+1)' -p K=2.42 -p tau=0.0705 --w-min 0.1 --w-max 1000 --points 200
  loopbook stepinfo --data run.csv
  loopbook recording convert motor-step.csv motor-step.mat

Output is JSON on stdout; time is in s and frequency in rad/s. Warnings go to stderr as
`warning: …` lines. Bad input exits with code 2 and one `error: …` line on stderr.
The expression language is described in docs/expression-language.md.";

/// Loopbook's simulation core from the shell: models, responses and metrics as JSON.
#[derive(Debug, Parser)]
#[command(name = "loopbook", version, after_help = TOP_EXAMPLES, propagate_version = true)]
pub struct Cli {
    /// Set a parameter used in EXPR, e.g. -p Kp=10 (repeatable).
    #[arg(short = 'p', long = "param", value_name = "NAME=VALUE", global = true)]
    pub params: Vec<String>,

    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the transfer function: {"num":[…],"den":[…]} (descending powers, den monic; "ts" when discrete).
    #[command(after_help = "\
Examples:
  loopbook tf '2.5/(0.1*s+1)'
  loopbook tf 'G = 2.5/(0.1*s+1); feedback(G, 1/(0.05*s+1))'
  loopbook tf 'c2d(2.42/(0.0705*s+1), 0.005)'
  loopbook tf 'zpk([], [-2+4i -2-4i], 20)'")]
    Tf(ExprArg),

    /// Unit step response: {"t":[…],"y":[…]}.
    #[command(after_help = "\
With both --t-final T and --dt DT the times are 0, DT, 2·DT, … up to T: floor(T/DT)+1 points,
never past T; when T is not a whole number of steps a warning says where the response ends.
With only --t-final the step is chosen from the poles; with neither, the whole window is.

Examples:
  loopbook step '2.42/(0.0705*s+1)' --t-final 0.5 --dt 0.001
  loopbook step 'feedback(10*2.42/(0.0705*s+1), 1)'
  loopbook step 'c2d(1/(s+1), 0.1)' --t-final 5 --dt 0.1")]
    Step(TimeArgs),

    /// Impulse response: {"t":[…],"y":[…]}.
    #[command(after_help = "\
Times as for `loopbook step`. The discrete impulse is a unit-area pulse (u[0] = 1/Ts).

Examples:
  loopbook impulse '1/(s^2+0.4*s+4)' --t-final 20 --dt 0.01")]
    Impulse(TimeArgs),

    /// Response to an input read from a CSV file with columns t,u: {"t":[…],"y":[…]}.
    #[command(after_help = "\
FILE has the header `t,u` and one row per sample; t must be evenly spaced. Columns may be
separated by `,`, `;` or tabs, and numbers may have a decimal comma when the separator is not
`,` (see docs/data-files.md). Between samples the input is linear (--hold foh, the default, as
scipy and MATLAB do) or constant (--hold zoh).

Examples:
  loopbook lsim '2.42/(0.0705*s+1)' --input volts.csv
  loopbook lsim 'c2d(2.42/(0.0705*s+1), 0.005)' --input volts.csv --hold zoh")]
    Lsim(LsimArgs),

    /// Bode data: {"w":[…],"mag":[…],"mag_db":[…],"phase_deg":[…]}.
    #[command(after_help = "\
Give the frequencies (rad/s) as a list with --w, or as a log-spaced grid with --w-min, --w-max
and --points (both ends included). The phase is in degrees, continuous along the grid.

Examples:
  loopbook bode '2.42/(0.0705*s+1)' --w 1,10,100
  loopbook bode '1/s^3' --w-min 0.01 --w-max 100 --points 50")]
    Bode(BodeArgs),

    /// Step-response metrics of a model or of measured data.
    #[command(after_help = "\
Prints {\"rise_time\",\"settling_time\",\"overshoot\",\"undershoot\",\"peak\",\"peak_time\",\"steady_state\"}.
Rise time is 10→90 %, settling is within 2 % (--settling), overshoot and undershoot are in
percent of the final value, peak is the largest |y|. A metric that does not exist (the system
is unstable, or never settles) is null.

Examples:
  loopbook stepinfo '16/(s^2+2*s+16)'
  loopbook stepinfo 'feedback(10*2.42/(0.0705*s+1), 1)' --settling 0.05
  loopbook stepinfo --data run.csv            (columns t,y)
  loopbook stepinfo --data run.csv --y-final 24.2")]
    Stepinfo(StepinfoArgs),

    /// Poles, zeros, DC gain, stability and damping.
    #[command(after_help = "\
Prints {\"poles\":[{\"re\",\"im\"}…],\"zeros\":[…],\"dc_gain\",\"stable\",\"marginal\",\"damping\":[{\"wn\",\"zeta\"}…]}.
dc_gain is null when it is infinite (an integrator); damping has one entry per pole. stable is
true when every pole lies strictly inside the stability region; marginal is true when no pole
lies outside it and the poles on its boundary (integrators, undamped oscillations) are simple.
Poles within rounding of the boundary count as on it.

Examples:
  loopbook poles '16/(s^2+2*s+16)'
  loopbook poles 'feedback(pid(10, 5)*2.42/(0.0705*s+1), 1)'")]
    Poles(ExprArg),

    /// Gain and phase margins of a loop transfer function.
    #[command(after_help = "\
Prints {\"gain_margin_db\",\"phase_margin_deg\",\"w_gain_crossover\",\"w_phase_crossover\"}; null
means infinite or no crossover.

Examples:
  loopbook margin '10/(s*(s+1)*(s+5))'")]
    Margin(ExprArg),

    /// The -3 dB bandwidth: {"bandwidth": x|null}.
    #[command(after_help = "\
Examples:
  loopbook bandwidth 'feedback(10*2.42/(0.0705*s+1), 1)'")]
    Bandwidth(ExprArg),

    /// Root locus of a loop L: the closed-loop poles of 1 + K·L for each gain K.
    #[command(after_help = "\
Prints {\"k\":[…],\"poles\":[[{\"re\",\"im\"}…]…]}: poles[i] are the closed-loop poles at k[i], and
poles[i][j] continues branch j of poles[i-1], so each branch can be drawn as one curve. Without
--k the gains are the ones the book's figure chooses: from 0 until every branch has passed the
open-loop poles and zeros, with the breakaway points exactly and more gains where a branch
turns.

Examples:
  loopbook rlocus '1/(s*(s+2)*(s+4))'
  loopbook rlocus '7/s^2' --k 0,1,2,5
  loopbook rlocus 'c2d(2.42/(0.0705*s+1), 0.005)' --k 0.5,1,2")]
    Rlocus(RlocusArgs),

    /// Evaluate any expression: {"value": x} for a number, or the transfer function as `tf` prints it.
    #[command(after_help = "\
Examples:
  loopbook eval 'overshoot(feedback(10*2.42/(0.0705*s+1), 1))'
  loopbook eval 'pd_kp(7, 0.7, 2)'")]
    Eval(ExprArg),

    /// Recordings of bench runs: convert between CSV, JSON and MAT-file, or describe one.
    #[command(subcommand, after_help = RECORDING_HELP)]
    Recording(RecordingCommand),

    /// Simulate a block model (nonlinear, sampled-data): {"t":[…],"signals":{"name":[…],…}}.
    #[command(after_help = "\
MODEL is a TOML file of [params], [simulation] (t_final, dt, method, rtol, atol) and [[block]]
tables: sources, sums, gains, continuous tf blocks, saturation, dead zones, quantisers, PWM, the
firmware's discrete PID, sampled sensors with seeded noise, the DC motor from R, L, Ke, J with
stick-slip friction, and equations written as text. Every block's output is a signal; the DC
motor adds name.theta and name.i, an ode block name.<state>. -p NAME=VALUE overrides a
parameter. The format is described in docs/models.md.

Examples:
  loopbook simulate motor-pi.toml
  loopbook simulate ball-beam.toml --t-final 5 --dt 0.01 -p m=0.111")]
    Simulate(SimulateArgs),
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The model file (TOML).
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// End time, s (overrides the model's `t_final`).
    #[arg(long, value_name = "T")]
    pub t_final: Option<f64>,
    /// Output sample period, s (overrides the model's `dt`).
    #[arg(long, value_name = "DT")]
    pub dt: Option<f64>,
}

const RECORDING_HELP: &str = "\
A recording is what the bench page saves: metadata (lab, experiment, date, board, firmware, loop
rate, signal, controller, …) and the columns t_s, u_V, count, velocity_rad_s, setpoint and any
further ones. The format follows the extension: .csv (metadata as `# key: value` lines), .json,
or .mat (the struct ScopeData as Simulink's scope saves it, plus LoopbookMeta). Converting loses
nothing. The formats are described in docs/recordings.md.

Examples:
  loopbook recording convert motor-step.csv motor-step.mat
  loopbook recording info motor-step.csv";

#[derive(Debug, Subcommand)]
pub enum RecordingCommand {
    /// Convert a recording, by the files' extensions: {"input","output","format","rows","columns"}.
    #[command(after_help = "\
IN and OUT end in .csv, .json or .mat. OUT is replaced if it exists. Every value and every
metadata field is kept; a MAT-file loads in MATLAB and Octave with
  load('motor-step.mat'); plot(ScopeData.time, ScopeData.signals.values)
and in Python with scipy.io.loadmat('motor-step.mat', simplify_cells=True).

Examples:
  loopbook recording convert motor-step.csv motor-step.mat
  loopbook recording convert motor-step.csv motor-step.json
  loopbook recording convert motor-step.mat motor-step-again.csv")]
    Convert(ConvertArgs),

    /// Print a recording's metadata and its columns in brief: {"file","format","meta","rows","t_first_s","t_last_s","columns"}.
    #[command(after_help = "\
Each column is {\"name\",\"min\",\"max\",\"missing\"}: the range of its values and how many are
missing (an empty cell in CSV, null in JSON, NaN in a MAT-file); min and max are null when every
value is missing.

Examples:
  loopbook recording info motor-step.csv
  loopbook recording info motor-step.mat")]
    Info(InfoArgs),
}

#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The recording to read (.csv, .json or .mat).
    #[arg(value_name = "IN")]
    pub input: PathBuf,
    /// The file to write (.csv, .json or .mat).
    #[arg(value_name = "OUT")]
    pub output: PathBuf,
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The recording (.csv, .json or .mat).
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
}

#[derive(Debug, Args)]
pub struct ExprArg {
    #[arg(value_name = "EXPR", help = EXPR_HELP, allow_hyphen_values = true)]
    pub expr: String,
}

#[derive(Debug, Args)]
pub struct TimeArgs {
    #[arg(value_name = "EXPR", help = EXPR_HELP, allow_hyphen_values = true)]
    pub expr: String,
    #[command(flatten)]
    pub time: TimeOpts,
}

#[derive(Debug, Args)]
pub struct TimeOpts {
    /// Final time in s.
    #[arg(long, value_name = "T", allow_negative_numbers = true, value_parser = finite)]
    pub t_final: Option<f64>,
    /// Time step in s.
    #[arg(long, value_name = "DT", allow_negative_numbers = true, value_parser = finite)]
    pub dt: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HoldArg {
    /// Linear between samples.
    Foh,
    /// Constant between samples.
    Zoh,
}

#[derive(Debug, Args)]
pub struct LsimArgs {
    #[arg(value_name = "EXPR", help = EXPR_HELP, allow_hyphen_values = true)]
    pub expr: String,
    /// CSV file with the header `t,u`.
    #[arg(long, value_name = "FILE.csv")]
    pub input: PathBuf,
    /// How the input behaves between samples.
    #[arg(long, value_enum, default_value = "foh")]
    pub hold: HoldArg,
}

#[derive(Debug, Args)]
pub struct RlocusArgs {
    #[arg(value_name = "EXPR", help = EXPR_HELP, allow_hyphen_values = true)]
    pub expr: String,
    /// Gains, comma-separated (default: chosen for a plot).
    #[arg(long, value_name = "K1,K2,…", value_delimiter = ',', num_args = 1.., allow_negative_numbers = true, value_parser = finite)]
    pub k: Option<Vec<f64>>,
}

#[derive(Debug, Args)]
#[command(group(ArgGroup::new("grid").required(true).args(["w", "w_min"])))]
pub struct BodeArgs {
    #[arg(value_name = "EXPR", help = EXPR_HELP, allow_hyphen_values = true)]
    pub expr: String,
    /// Frequencies in rad/s, comma-separated.
    #[arg(long, value_name = "W1,W2,…", value_delimiter = ',', num_args = 1.., allow_negative_numbers = true, value_parser = finite, conflicts_with_all = ["w_min", "w_max", "points"])]
    pub w: Option<Vec<f64>>,
    /// Lowest frequency of a log-spaced grid, rad/s.
    #[arg(long, value_name = "A", allow_negative_numbers = true, value_parser = finite, requires_all = ["w_max", "points"])]
    pub w_min: Option<f64>,
    /// Highest frequency of a log-spaced grid, rad/s.
    #[arg(long, value_name = "B", allow_negative_numbers = true, value_parser = finite, requires_all = ["w_min", "points"])]
    pub w_max: Option<f64>,
    /// Number of grid points (both ends included).
    #[arg(long, value_name = "N", requires_all = ["w_min", "w_max"])]
    pub points: Option<usize>,
}

#[derive(Debug, Args)]
#[command(group(ArgGroup::new("source").required(true).args(["expr", "data"])))]
pub struct StepinfoArgs {
    #[arg(value_name = "EXPR", help = EXPR_HELP, allow_hyphen_values = true)]
    pub expr: Option<String>,
    /// Measured data instead of a model: a CSV file with the header `t,y`.
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["expr", "t_final", "dt"])]
    pub data: Option<PathBuf>,
    #[command(flatten)]
    pub time: TimeOpts,
    /// Settling band as a fraction of the final value.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.02, allow_negative_numbers = true, value_parser = finite)]
    pub settling: f64,
    /// Rise-time limits as fractions of the final value, e.g. 0.05,0.95.
    // One argument split at the comma: `num_args = 2` would want two separate arguments and
    // reject the documented `LOW,HIGH` form.
    #[arg(long, value_name = "LOW,HIGH", value_delimiter = ',', num_args = 1, allow_negative_numbers = true, value_parser = finite, default_values_t = [0.1, 0.9])]
    pub rise_limits: Vec<f64>,
    /// Final value to measure against (default: the DC gain of a model, the last sample of data).
    #[arg(long, value_name = "Y", allow_negative_numbers = true, value_parser = finite)]
    pub y_final: Option<f64>,
    /// Value before the step (default: 0 for a model, the first sample of data).
    #[arg(long, value_name = "Y", allow_negative_numbers = true, value_parser = finite)]
    pub y_init: Option<f64>,
}

/// A finite number: `nan`, `inf` and `1e999` are refused where they are typed, with the option
/// named by clap.
fn finite(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("`{text}` is not a finite number; give a number such as 0.5")),
        Err(_) => Err(format!("`{text}` is not a number; give a number such as 0.5")),
    }
}
