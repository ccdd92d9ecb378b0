//! Every built-in function, with what it takes, an example and its implementation (used by the
//! evaluator, error messages, the documentation test, and the pages' help), and the
//! closest-name suggestions.

use super::builtins as eval;
use super::eval::{Call, R, Val};

/// One built-in function: its documentation and its implementation, in one entry, so that a
/// function cannot be listed without being implemented (or the reverse).
#[derive(Debug, Clone, Copy)]
pub struct FunctionDoc {
    /// Its name.
    pub name: &'static str,
    /// Parameter names; the optional ones come last.
    pub params: &'static [&'static str],
    /// How many parameters are required.
    pub required: usize,
    /// Whether the last parameter repeats (`min`, `max`).
    pub variadic: bool,
    /// An example call.
    pub example: &'static str,
    /// What it returns, in a few words.
    pub summary: &'static str,
    /// How it is computed.
    pub imp: Builtin,
    /// What a call costs, for the evaluation's work budget.
    pub cost: Cost,
}

/// The implementation of a built-in (opaque outside the evaluator).
#[derive(Clone, Copy)]
pub struct Builtin(pub(super) fn(&Call) -> R<Val>);

impl std::fmt::Debug for Builtin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Builtin")
    }
}

/// What a call of a built-in costs (see [`WORK_BUDGET`](super::eval::WORK_BUDGET)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cost {
    /// Arithmetic on numbers or coefficients.
    Cheap,
    /// Roots of the model's polynomials.
    Roots,
    /// Roots of the crossing polynomials of a loop (twice the order).
    Margins,
    /// A step response simulated to its settling band.
    StepMetric,
    /// A discretisation (matrix exponentials).
    Discretise,
}

impl FunctionDoc {
    /// `feedback(G[, H[, sign]])`.
    pub fn signature(&self) -> String {
        let mut s = format!("{}(", self.name);
        for (k, p) in self.params.iter().enumerate() {
            let optional = k >= self.required;
            if k > 0 {
                s.push_str(if optional { "[, " } else { ", " });
            } else if optional {
                s.push('[');
            }
            s.push_str(p);
        }
        if self.variadic {
            s.push_str(", …");
        }
        s.push_str(&"]".repeat(self.params.len().saturating_sub(self.required)));
        s.push(')');
        s
    }

    /// The most arguments accepted.
    pub fn max_args(&self) -> usize {
        if self.variadic { usize::MAX } else { self.params.len() }
    }
}

#[allow(clippy::too_many_arguments, reason = "one table row, read as such")]
const fn f(
    name: &'static str,
    params: &'static [&'static str],
    required: usize,
    example: &'static str,
    summary: &'static str,
    imp: fn(&Call) -> R<Val>,
    cost: Cost,
) -> FunctionDoc {
    FunctionDoc {
        name,
        params,
        required,
        variadic: false,
        example,
        summary,
        imp: Builtin(imp),
        cost,
    }
}

/// All built-in functions, in the order of the reference.
pub static FUNCTIONS: &[FunctionDoc] = &[
    // Building systems.
    f(
        "tf",
        &["num", "den", "Ts"],
        1,
        "tf([2.42], [0.0705 1])",
        "a transfer function from coefficients in descending powers; with Ts, discrete; tf('s') is s and tf('z', Ts) is z",
        eval::b_tf,
        Cost::Cheap,
    ),
    f(
        "zpk",
        &["zeros", "poles", "k", "Ts"],
        3,
        "zpk([], [-2+4i -2-4i], 20)",
        "a transfer function from zeros, poles and gain; with Ts, discrete",
        eval::b_zpk,
        Cost::Roots,
    ),
    f(
        "feedback",
        &["G", "H", "sign"],
        1,
        "feedback(G, 1/(0.05*s+1))",
        "the closed loop G/(1 + G·H); H defaults to 1, sign to -1 (negative feedback)",
        eval::b_feedback,
        Cost::Cheap,
    ),
    f(
        "series",
        &["G", "H"],
        2,
        "series(C, G)",
        "G·H, two blocks in cascade",
        eval::b_series,
        Cost::Cheap,
    ),
    f(
        "parallel",
        &["G", "H"],
        2,
        "parallel(G, H)",
        "G + H, two blocks side by side",
        eval::b_series,
        Cost::Cheap,
    ),
    f(
        "pid",
        &["Kp", "Ki", "Kd", "Tf"],
        2,
        "pid(10, 5, 0.1, 0.01)",
        "Kp + Ki/s + Kd·s/(Tf·s + 1)",
        eval::b_pid,
        Cost::Cheap,
    ),
    f(
        "c2d",
        &["G", "Ts", "method"],
        2,
        "c2d(G, 0.005, 'zoh')",
        "G discretised with sample time Ts, method 'zoh' (default) or 'tustin'",
        eval::b_c2d,
        Cost::Discretise,
    ),
    f(
        "minreal",
        &["G", "tol"],
        1,
        "minreal(s/(s*(s+1)))",
        "G with cancelling pole-zero pairs removed",
        eval::b_minreal,
        Cost::Roots,
    ),
    // Numbers.
    f("sqrt", &["x"], 1, "sqrt(2)", "the square root", eval::b_sqrt, Cost::Cheap),
    f("exp", &["x"], 1, "exp(-1)", "e to the power x", eval::b_exp, Cost::Cheap),
    f("ln", &["x"], 1, "ln(2)", "the natural logarithm", eval::b_ln, Cost::Cheap),
    f("log", &["x"], 1, "log(2)", "the natural logarithm (as in MATLAB)", eval::b_ln, Cost::Cheap),
    f("log10", &["x"], 1, "log10(100)", "the base-10 logarithm", eval::b_log10, Cost::Cheap),
    f(
        "abs",
        &["x"],
        1,
        "abs(-2)",
        "the absolute value (the modulus of a complex number)",
        eval::b_abs,
        Cost::Cheap,
    ),
    f("sin", &["x"], 1, "sin(pi/6)", "sine of an angle in radians", eval::b_sin, Cost::Cheap),
    f("cos", &["x"], 1, "cos(pi/3)", "cosine of an angle in radians", eval::b_cos, Cost::Cheap),
    f("tan", &["x"], 1, "tan(pi/4)", "tangent of an angle in radians", eval::b_tan, Cost::Cheap),
    f("asin", &["x"], 1, "asin(0.5)", "arcsine, in radians", eval::b_asin, Cost::Cheap),
    f("acos", &["x"], 1, "acos(0.5)", "arccosine, in radians", eval::b_acos, Cost::Cheap),
    f("atan", &["x"], 1, "atan(1)", "arctangent, in radians", eval::b_atan, Cost::Cheap),
    f(
        "atan2",
        &["y", "x"],
        2,
        "atan2(1, -1)",
        "the angle of the point (x, y), in radians",
        eval::b_atan2,
        Cost::Cheap,
    ),
    FunctionDoc {
        name: "min",
        params: &["a", "b"],
        required: 1,
        variadic: true,
        example: "min(2, 3)",
        imp: Builtin(eval::b_min),
        cost: Cost::Cheap,
        summary: "the smallest of its arguments",
    },
    FunctionDoc {
        name: "max",
        params: &["a", "b"],
        required: 1,
        variadic: true,
        example: "max(2, 3)",
        imp: Builtin(eval::b_min),
        cost: Cost::Cheap,
        summary: "the largest of its arguments",
    },
    // Queries on a system.
    f(
        "dcgain",
        &["G"],
        1,
        "dcgain(2.42/(0.0705*s+1))",
        "the steady-state gain G(0) (G(1) in discrete time)",
        eval::b_dcgain,
        Cost::Roots,
    ),
    f(
        "bandwidth",
        &["G"],
        1,
        "bandwidth(feedback(10*G, 1))",
        "the first frequency (rad/s) where the gain is 3 dB below the DC gain",
        eval::b_bandwidth,
        Cost::Margins,
    ),
    f(
        "rise_time",
        &["G"],
        1,
        "rise_time(feedback(10*G, 1))",
        "the 10→90 % rise time of the step response, s",
        eval::b_rise_time,
        Cost::StepMetric,
    ),
    f(
        "settling_time",
        &["G"],
        1,
        "settling_time(feedback(10*G, 1))",
        "the 2 % settling time of the step response, s",
        eval::b_settling_time,
        Cost::StepMetric,
    ),
    f(
        "overshoot",
        &["G"],
        1,
        "overshoot(16/(s^2+2*s+16))",
        "the step-response overshoot, % of the final value",
        eval::b_overshoot,
        Cost::StepMetric,
    ),
    f(
        "peak_time",
        &["G"],
        1,
        "peak_time(16/(s^2+2*s+16))",
        "the time of the step-response peak, s",
        eval::b_peak_time,
        Cost::StepMetric,
    ),
    f(
        "peak",
        &["G"],
        1,
        "peak(16/(s^2+2*s+16))",
        "the largest |y| of the step response",
        eval::b_peak,
        Cost::StepMetric,
    ),
    f(
        "gain_margin_db",
        &["L"],
        1,
        "gain_margin_db(10/(s*(s+1)*(s+5)))",
        "the gain margin of the loop L, dB",
        eval::b_gain_margin_db,
        Cost::Margins,
    ),
    f(
        "phase_margin_deg",
        &["L"],
        1,
        "phase_margin_deg(10/(s*(s+1)))",
        "the phase margin of the loop L, degrees",
        eval::b_phase_margin_deg,
        Cost::Margins,
    ),
    f(
        "wgc",
        &["L"],
        1,
        "wgc(10/(s*(s+1)))",
        "the gain-crossover frequency (|L| = 1), rad/s",
        eval::b_wgc,
        Cost::Margins,
    ),
    f(
        "wpc",
        &["L"],
        1,
        "wpc(10/(s*(s+1)*(s+5)))",
        "the phase-crossover frequency (phase −180°), rad/s",
        eval::b_wpc,
        Cost::Margins,
    ),
    f("mag_at", &["G", "w"], 2, "mag_at(G, 10)", "|G(jw)| at w rad/s", eval::b_mag_at, Cost::Roots),
    f(
        "mag_db_at",
        &["G", "w"],
        2,
        "mag_db_at(G, 10)",
        "20·log10|G(jw)| at w rad/s",
        eval::b_mag_at,
        Cost::Roots,
    ),
    f(
        "phase_at",
        &["G", "w"],
        2,
        "phase_at(G, 10)",
        "the phase of G(jw) at w rad/s, degrees (continuous from low frequency, as on a Bode plot)",
        eval::b_mag_at,
        Cost::Roots,
    ),
    f(
        "pole_real_max",
        &["G"],
        1,
        "pole_real_max(feedback(G, 1))",
        "the largest real part among the poles (negative means stable in continuous time)",
        eval::b_pole_real_max,
        Cost::Roots,
    ),
    // Design helpers.
    f(
        "zeta_from_os",
        &["os_pct"],
        1,
        "zeta_from_os(10)",
        "the damping ratio that gives os_pct % overshoot",
        eval::b_zeta_from_os,
        Cost::Cheap,
    ),
    f(
        "wn_from_tp",
        &["tp", "zeta"],
        2,
        "wn_from_tp(0.1, 0.6)",
        "the natural frequency that gives peak time tp (s) at damping zeta",
        eval::b_wn_from_tp,
        Cost::Cheap,
    ),
    f(
        "wn_from_ts",
        &["ts", "zeta"],
        2,
        "wn_from_ts(0.5, 0.7)",
        "the natural frequency that gives a 2 % settling time ts (s), ts ≈ 4/(zeta·wn)",
        eval::b_wn_from_ts,
        Cost::Cheap,
    ),
    f(
        "pi_kp",
        &["K", "tau", "zeta", "wn"],
        4,
        "pi_kp(2.42, 0.0705, 0.7, 30)",
        "Kp of the PI controller that places the poles of K/(tau·s+1) at zeta, wn",
        eval::b_pi_kp,
        Cost::Cheap,
    ),
    f(
        "pi_ki",
        &["K", "tau", "zeta", "wn"],
        4,
        "pi_ki(2.42, 0.0705, 0.7, 30)",
        "Ki of the PI controller that places the poles of K/(tau·s+1) at zeta, wn",
        eval::b_pi_kp,
        Cost::Cheap,
    ),
    f(
        "pd_kp",
        &["b", "zeta", "wn"],
        3,
        "pd_kp(7, 0.7, 2)",
        "Kp of the PD controller that places the poles of b/s^2 at zeta, wn",
        eval::b_pd_kp,
        Cost::Cheap,
    ),
    f(
        "pd_kd",
        &["b", "zeta", "wn"],
        3,
        "pd_kd(7, 0.7, 2)",
        "Kd of the PD controller that places the poles of b/s^2 at zeta, wn",
        eval::b_pd_kp,
        Cost::Cheap,
    ),
];

/// The reference entry of a function.
pub(crate) fn lookup(name: &str) -> Option<&'static FunctionDoc> {
    FUNCTIONS.iter().find(|d| d.name == name)
}

/// Names that are not functions but mean something: the Laplace variable and `pi`.
pub(crate) const CONSTANTS: &[&str] = &["s", "pi"];

/// Optimal string alignment distance (Levenshtein with adjacent swaps), on ASCII-lowercased
/// characters.
fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().map(|c| c.to_ascii_lowercase()).collect();
    let b: Vec<char> = b.chars().map(|c| c.to_ascii_lowercase()).collect();
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    let idx = |i: usize, j: usize| i * w + j;
    for i in 0..=a.len() {
        if let Some(v) = d.get_mut(idx(i, 0)) {
            *v = i;
        }
    }
    for j in 0..=b.len() {
        if let Some(v) = d.get_mut(idx(0, j)) {
            *v = j;
        }
    }
    let get =
        |d: &Vec<usize>, i: usize, j: usize| d.get(idx(i, j)).copied().unwrap_or(usize::MAX / 2);
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let (ai, bj) = (a.get(i - 1), b.get(j - 1));
            let cost = usize::from(ai != bj);
            let mut v = (get(&d, i - 1, j) + 1)
                .min(get(&d, i, j - 1) + 1)
                .min(get(&d, i - 1, j - 1) + cost);
            if i > 1 && j > 1 && a.get(i - 1) == b.get(j - 2) && a.get(i - 2) == b.get(j - 1) {
                v = v.min(get(&d, i - 2, j - 2) + 1);
            }
            if let Some(slot) = d.get_mut(idx(i, j)) {
                *slot = v;
            }
        }
    }
    get(&d, a.len(), b.len())
}

/// The closest candidate to `name`, if it is close enough to be a likely typo.
pub(crate) fn closest<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let len = name.chars().count();
    let limit = match len {
        0..=2 => 1,
        3..=5 => 2,
        _ => 3,
    };
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| (distance(name, c), c))
        // A suggestion shares something with the name: `G` is not a typo of `s`.
        .filter(|(d, _)| *d <= limit && *d < len)
        .min_by_key(|(d, c)| (*d, c.len()))
        .map(|(_, c)| c)
}

/// A hint for names students often try that are not defined.
pub(crate) fn known_hint(name: &str) -> Option<&'static str> {
    Some(match name {
        "i" | "j" => "write an imaginary number with its digits first, e.g. 2j or -1+2i",
        "e" => "for Euler's number write exp(1); e is free to be a parameter name",
        "z" => "for discrete time write z = tf('z', Ts); ... or use tf(num, den, Ts) or c2d(G, Ts)",
        "inf" | "Inf" | "nan" | "NaN" => "only finite numbers are allowed",
        "zoh" | "tustin" | "foh" => "put the c2d method in quotes, e.g. c2d(G, 0.01, 'tustin')",
        "step" | "impulse" | "lsim" | "bode" | "margin" | "stepinfo" | "nyquist" | "rlocus"
        | "poles" | "pole" | "zero" | "zeros" | "damp" | "freqresp" | "ss" => {
            "this is a command, not a function of the expression language: type the system itself here, e.g. feedback(G, 1), and choose the plot or command around it"
        }
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signatures_read_like_matlab_help() {
        assert_eq!(
            lookup("feedback").map(FunctionDoc::signature).as_deref(),
            Some("feedback(G[, H[, sign]])")
        );
        assert_eq!(
            lookup("c2d").map(FunctionDoc::signature).as_deref(),
            Some("c2d(G, Ts[, method])")
        );
        assert_eq!(
            lookup("tf").map(FunctionDoc::signature).as_deref(),
            Some("tf(num[, den[, Ts]])")
        );
        assert_eq!(lookup("min").map(FunctionDoc::signature).as_deref(), Some("min(a[, b, …])"));
    }

    #[test]
    fn suggestions() {
        let names = ["feedback", "series", "Kp", "tau", "s", "pi"];
        assert_eq!(closest("feedbak", names), Some("feedback"));
        assert_eq!(closest("Feedback", names), Some("feedback"));
        assert_eq!(closest("kp", names), Some("Kp"));
        assert_eq!(closest("Kpp", names), Some("Kp"));
        assert_eq!(closest("tua", names), Some("tau"));
        assert_eq!(closest("xyzzy", names), None);
        assert_eq!(closest("G", names), None);
        assert_eq!(closest("S", names), Some("s"));
        assert_eq!(distance("abc", "abc"), 0);
        assert_eq!(distance("", "abc"), 3);
    }
}
