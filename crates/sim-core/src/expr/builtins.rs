//! The implementation of every built-in function, one function each; the table in `names`
//! pairs each with its documentation, so that the two cannot drift apart.

use super::ExprError;
use super::eval::{Arg, Call, R, SysArg, Val, check_order, finite, pair, sim};
use crate::analysis;
use crate::control::{self, design};
use crate::lti::{self, Discretization, Domain, TransferFunction, Zpk};
use crate::response::{self, StepInfo, StepInfoOptions};

/// Why a step-response metric does not exist, in words.
fn step_reason(g: &TransferFunction, what: &str, col: usize) -> ExprError {
    let reduced = g.minreal(1e-9).unwrap_or_else(|_| g.clone());
    let stability = analysis::stability(&reduced).unwrap_or(analysis::Stability::Unstable);
    let dc = analysis::dcgain(&reduced).unwrap_or(f64::NAN);
    let msg = if stability == analysis::Stability::Marginal {
        format!(
            "the {what} does not exist: the system is marginally stable (a pole on the stability boundary), so its step response never settles to a final value"
        )
    } else if stability == analysis::Stability::Unstable {
        format!(
            "the {what} does not exist: the system is unstable, so its step response never settles to a final value"
        )
    } else if dc == 0.0 {
        format!(
            "the {what} is not defined: the DC gain is 0, so the step response returns to where it started"
        )
    } else {
        match what {
            "rise time" => "the rise time does not exist: the step response never reaches 90 % of its final value".to_owned(),
            "settling time" => "the settling time does not exist: the step response does not stay within 2 % of its final value".to_owned(),
            _ => format!("the {what} could not be determined from the step response"),
        }
    };
    ExprError::at(msg, col)
}

fn step_metric(c: &Call, what: &str, pick: fn(&StepInfo) -> Option<f64>) -> R<Val> {
    let g = c.system(0)?;
    let info = sim(response::stepinfo(&g, &StepInfoOptions::default()), c.col)?;
    match pick(&info) {
        Some(v) => finite(v, c.col, &format!("the {what}")),
        None => Err(step_reason(&g, what, c.col)),
    }
}

fn margin_metric(c: &Call, pick: fn(&response::Margins) -> Option<f64>, none: &str) -> R<Val> {
    let g = c.system(0)?;
    let m = sim(response::margin(&g), c.col)?;
    match pick(&m) {
        Some(v) => finite(v, c.col, "the margin"),
        None => Err(ExprError::at(none, c.col)),
    }
}

fn boundary(g: &TransferFunction) -> &'static str {
    if g.domain().is_continuous() { "s = 0" } else { "z = 1" }
}

fn freq_arg(c: &Call, i: usize) -> R<f64> {
    let w = c.num(i)?;
    if w < 0.0 {
        return Err(ExprError::at(
            format!(
                "the frequency must be a non-negative number of rad/s, not {}",
                crate::fmt::num(w)
            ),
            c.arg(i).map_or(c.col, |a| a.col),
        ));
    }
    Ok(w)
}

fn real_fn(c: &Call, f: fn(f64) -> f64, ok: fn(f64) -> bool, domain: &str) -> R<Val> {
    let x = c.num(0)?;
    if !ok(x) {
        return Err(ExprError::at(
            format!(
                "{}({}) is not defined: {} needs {domain}",
                c.doc.name,
                crate::fmt::num(x),
                c.doc.name
            ),
            c.arg(0).map_or(c.col, |a| a.col),
        ));
    }
    finite(f(x), c.col, &format!("{}({})", c.doc.name, crate::fmt::num(x)))
}

/// `tf`.
pub(crate) fn b_tf(c: &Call) -> R<Val> {
    let col = c.col;
    let sys = |r: crate::Result<TransferFunction>| sim(r, c.col).map(Val::Sys);

    if let Some(Arg { val: Val::Str(v), .. }) = c.arg(0) {
        return match (v.as_str(), c.args.len()) {
            ("s", 1) => Ok(Val::Sys(TransferFunction::s())),
            ("z", 2) => sys(TransferFunction::z(c.num(1)?)),
            ("z", _) => {
                Err(ExprError::at("tf('z') needs a sample time, e.g. z = tf('z', 0.01)", col))
            }
            ("s", _) => Err(ExprError::at(
                "tf('s') takes no other argument: write s = tf('s') or just use s",
                col,
            )),
            (other, _) => Err(ExprError::at(
                format!(
                    "tf('{other}') is not defined: tf takes 's', or 'z' with a sample time, or two coefficient lists, e.g. tf([1], [1 2])"
                ),
                col,
            )),
        };
    }
    if c.args.len() == 1 {
        return match c.arg(0).map(|a| &a.val) {
            Some(Val::Num(k)) => sys(TransferFunction::gain(*k, Domain::Continuous)),
            Some(Val::Sys(g)) => Ok(Val::Sys(g.clone())),
            _ => Err(ExprError::at(
                "tf takes a numerator and a denominator list, e.g. tf([2.42], [0.0705 1]), or tf('s')",
                col,
            )),
        };
    }
    let num = c.coefficients(0)?;
    let den = c.coefficients(1)?;
    let domain =
        if c.args.len() > 2 { sim(Domain::discrete(c.num(2)?), col)? } else { Domain::Continuous };
    sys(TransferFunction::new(num, den, domain))
}

/// `zpk`.
pub(crate) fn b_zpk(c: &Call) -> R<Val> {
    let col = c.col;
    let sys = |r: crate::Result<TransferFunction>| sim(r, c.col).map(Val::Sys);

    let z = c.roots(0)?;
    let p = c.roots(1)?;
    let k = c.num(2)?;
    let domain =
        if c.args.len() > 3 { sim(Domain::discrete(c.num(3)?), col)? } else { Domain::Continuous };
    sys(Zpk::new(z, p, k, domain).and_then(|m| m.to_tf()))
}

/// `feedback`.
pub(crate) fn b_feedback(c: &Call) -> R<Val> {
    let col = c.col;
    let sys = |r: crate::Result<TransferFunction>| sim(r, c.col).map(Val::Sys);

    let g = c.sys(0)?;
    let h = if c.args.len() > 1 { c.sys(1)? } else { SysArg::Gain(1.0) };
    let sign = c.opt_num(2, -1.0)?;
    check_order(g.order() + h.order(), col)?;
    let (g, h) = pair(g, h, col)?;
    sys(lti::feedback(&g, &h, sign))
}

/// `series`, `parallel`.
pub(crate) fn b_series(c: &Call) -> R<Val> {
    let col = c.col;
    let sys = |r: crate::Result<TransferFunction>| sim(r, c.col).map(Val::Sys);

    let (g, h) = (c.sys(0)?, c.sys(1)?);
    check_order(g.order() + h.order(), col)?;
    let (g, h) = pair(g, h, col)?;
    sys(if c.doc.name == "series" { lti::series(&g, &h) } else { lti::parallel(&g, &h) })
}

/// `pid`.
pub(crate) fn b_pid(c: &Call) -> R<Val> {
    let sys = |r: crate::Result<TransferFunction>| sim(r, c.col).map(Val::Sys);

    sys(control::pid(c.num(0)?, c.num(1)?, c.opt_num(2, 0.0)?, c.opt_num(3, 0.0)?))
}

/// `c2d`.
pub(crate) fn b_c2d(c: &Call) -> R<Val> {
    let col = c.col;
    let sys = |r: crate::Result<TransferFunction>| sim(r, c.col).map(Val::Sys);

    let g = c.system(0)?;
    let ts = c.num(1)?;
    let method = if c.args.len() > 2 {
        let m = c.text(2)?;
        match m.to_ascii_lowercase().as_str() {
            "zoh" => Discretization::Zoh,
            "tustin" | "bilinear" => Discretization::Tustin,
            _ => {
                return Err(ExprError::at(
                    format!("the c2d method must be 'zoh' or 'tustin', not '{m}'"),
                    c.arg(2).map_or(col, |a| a.col),
                ));
            }
        }
    } else {
        Discretization::Zoh
    };
    sys(lti::c2d(&g, ts, method))
}

/// `minreal`.
pub(crate) fn b_minreal(c: &Call) -> R<Val> {
    let sys = |r: crate::Result<TransferFunction>| sim(r, c.col).map(Val::Sys);

    let g = c.system(0)?;
    let tol = c.opt_num(1, f64::EPSILON.sqrt())?;
    sys(g.minreal(tol))
}

/// `sqrt`.
pub(crate) fn b_sqrt(c: &Call) -> R<Val> {
    real_fn(c, f64::sqrt, |x| x >= 0.0, "a number ≥ 0")
}

/// `exp`.
pub(crate) fn b_exp(c: &Call) -> R<Val> {
    real_fn(c, f64::exp, |_| true, "a number")
}

/// `ln`, `log`.
pub(crate) fn b_ln(c: &Call) -> R<Val> {
    real_fn(c, f64::ln, |x| x > 0.0, "a number > 0")
}

/// `log10`.
pub(crate) fn b_log10(c: &Call) -> R<Val> {
    real_fn(c, f64::log10, |x| x > 0.0, "a number > 0")
}

/// `abs`.
pub(crate) fn b_abs(c: &Call) -> R<Val> {
    let col = c.col;

    match c.arg(0).map(|a| &a.val) {
        Some(Val::Cplx(z)) => finite(z.norm(), col, "abs"),
        _ => real_fn(c, f64::abs, |_| true, "a number"),
    }
}

/// `sin`.
pub(crate) fn b_sin(c: &Call) -> R<Val> {
    real_fn(c, f64::sin, |_| true, "a number")
}

/// `cos`.
pub(crate) fn b_cos(c: &Call) -> R<Val> {
    real_fn(c, f64::cos, |_| true, "a number")
}

/// `tan`.
pub(crate) fn b_tan(c: &Call) -> R<Val> {
    real_fn(c, f64::tan, |_| true, "a number")
}

/// `asin`.
pub(crate) fn b_asin(c: &Call) -> R<Val> {
    real_fn(c, f64::asin, |x| (-1.0..=1.0).contains(&x), "a number between -1 and 1")
}

/// `acos`.
pub(crate) fn b_acos(c: &Call) -> R<Val> {
    real_fn(c, f64::acos, |x| (-1.0..=1.0).contains(&x), "a number between -1 and 1")
}

/// `atan`.
pub(crate) fn b_atan(c: &Call) -> R<Val> {
    real_fn(c, f64::atan, |_| true, "a number")
}

/// `atan2`.
pub(crate) fn b_atan2(c: &Call) -> R<Val> {
    let col = c.col;

    finite(c.num(0)?.atan2(c.num(1)?), col, "atan2")
}

/// `min`, `max`.
pub(crate) fn b_min(c: &Call) -> R<Val> {
    let mut best = c.num(0)?;
    for i in 1..c.args.len() {
        let v = c.num(i)?;
        best = if c.doc.name == "min" { best.min(v) } else { best.max(v) };
    }
    Ok(Val::Num(best))
}

/// `dcgain`.
pub(crate) fn b_dcgain(c: &Call) -> R<Val> {
    let col = c.col;

    let g = c.system(0)?;
    let v = sim(analysis::dcgain(&g), col)?;
    if v.is_finite() {
        Ok(Val::Num(v))
    } else {
        Err(ExprError::at(
            format!(
                "the DC gain is infinite: the system has an integrator (a pole at {}), so its step response grows without bound",
                boundary(&g)
            ),
            col,
        ))
    }
}

/// `bandwidth`.
pub(crate) fn b_bandwidth(c: &Call) -> R<Val> {
    let col = c.col;

    let g = c.system(0)?;
    match sim(response::bandwidth(&g), col)? {
        Some(w) => finite(w, col, "the bandwidth"),
        None => {
            let dc = sim(analysis::dcgain(&g), col)?;
            let why = if !dc.is_finite() {
                format!(
                    "the DC gain is infinite (a pole at {}), so there is no gain to fall 3 dB below",
                    boundary(&g)
                )
            } else if dc == 0.0 {
                "the DC gain is 0, so there is no gain to fall 3 dB below".to_owned()
            } else {
                "the gain never falls 3 dB below its DC gain".to_owned()
            };
            Err(ExprError::at(format!("the bandwidth does not exist: {why}"), col))
        }
    }
}

/// `rise_time`.
pub(crate) fn b_rise_time(c: &Call) -> R<Val> {
    step_metric(c, "rise time", |i| i.rise_time)
}

/// `settling_time`.
pub(crate) fn b_settling_time(c: &Call) -> R<Val> {
    step_metric(c, "settling time", |i| i.settling_time)
}

/// `overshoot`.
pub(crate) fn b_overshoot(c: &Call) -> R<Val> {
    step_metric(c, "overshoot", |i| i.overshoot_pct)
}

/// `peak_time`.
pub(crate) fn b_peak_time(c: &Call) -> R<Val> {
    step_metric(c, "peak time", |i| i.peak_time)
}

/// `peak`.
pub(crate) fn b_peak(c: &Call) -> R<Val> {
    step_metric(c, "peak", |i| i.peak)
}

/// `gain_margin_db`.
pub(crate) fn b_gain_margin_db(c: &Call) -> R<Val> {
    margin_metric(
        c,
        |m| m.gain_margin_db,
        "the gain margin is infinite: the phase of L never crosses -180°, so no increase of the gain makes this loop unstable",
    )
}

/// `wpc`.
pub(crate) fn b_wpc(c: &Call) -> R<Val> {
    margin_metric(
        c,
        |m| m.w_phase_crossover,
        "there is no phase-crossover frequency: the phase of L never crosses -180°",
    )
}

/// `phase_margin_deg`.
pub(crate) fn b_phase_margin_deg(c: &Call) -> R<Val> {
    margin_metric(
        c,
        |m| m.phase_margin_deg,
        "the phase margin does not exist: the gain |L| never crosses 1 (0 dB)",
    )
}

/// `wgc`.
pub(crate) fn b_wgc(c: &Call) -> R<Val> {
    margin_metric(
        c,
        |m| m.w_gain_crossover,
        "there is no gain-crossover frequency: the gain |L| never crosses 1 (0 dB)",
    )
}

/// `mag_at`, `mag_db_at`, `phase_at`.
pub(crate) fn b_mag_at(c: &Call) -> R<Val> {
    let col = c.col;

    let g = c.system(0)?;
    let w = freq_arg(c, 1)?;
    // Scaled, so a tiny but non-zero gain is not taken for a zero on the boundary.
    let h = g.freq_point_scaled(w);
    let zero = h.is_zero();
    let m = h.to_complex().norm();
    if !h.mantissa.is_finite() {
        return Err(ExprError::at(
            format!(
                "the gain is infinite at w = {} rad/s: the system has a pole exactly on the stability boundary there",
                crate::fmt::num(w)
            ),
            col,
        ));
    }
    match c.doc.name {
        "mag_at" => Ok(Val::Num(m)),
        "mag_db_at" => {
            if zero {
                Err(ExprError::at(
                    format!(
                        "the gain is 0 at w = {} rad/s, so its value in dB is minus infinity",
                        crate::fmt::num(w)
                    ),
                    col,
                ))
            } else {
                Ok(Val::Num(20.0 * h.log10_abs()))
            }
        }
        _ => {
            if zero {
                return Err(ExprError::at(
                    format!(
                        "the phase is not defined at w = {} rad/s: the gain is 0 there (a zero on the stability boundary)",
                        crate::fmt::num(w)
                    ),
                    col,
                ));
            }
            let p = sim(response::phase_deg(&g, &[w]), col)?;
            match p.first() {
                Some(v) => finite(*v, col, "the phase"),
                None => Err(ExprError::at("the phase could not be computed", col)),
            }
        }
    }
}

/// `pole_real_max`.
pub(crate) fn b_pole_real_max(c: &Call) -> R<Val> {
    let col = c.col;

    let g = c.system(0)?;
    let p = sim(analysis::poles(&g), col)?;
    match p.iter().map(|z| z.re).reduce(f64::max) {
        Some(v) => Ok(Val::Num(v)),
        None => Err(ExprError::at(
            "the system has no poles (it is a static gain), so pole_real_max is not defined",
            col,
        )),
    }
}

/// `zeta_from_os`.
pub(crate) fn b_zeta_from_os(c: &Call) -> R<Val> {
    let col = c.col;

    sim(design::zeta_from_os(c.num(0)?), col).map(Val::Num)
}

/// `wn_from_tp`.
pub(crate) fn b_wn_from_tp(c: &Call) -> R<Val> {
    let col = c.col;

    sim(design::wn_from_tp(c.num(0)?, c.num(1)?), col).map(Val::Num)
}

/// `wn_from_ts`.
pub(crate) fn b_wn_from_ts(c: &Call) -> R<Val> {
    let col = c.col;

    sim(design::wn_from_ts(c.num(0)?, c.num(1)?), col).map(Val::Num)
}

/// `pi_kp`, `pi_ki`.
pub(crate) fn b_pi_kp(c: &Call) -> R<Val> {
    let col = c.col;

    let (kp, ki) = sim(design::pi_first_order(c.num(0)?, c.num(1)?, c.num(2)?, c.num(3)?), col)?;
    Ok(Val::Num(if c.doc.name == "pi_kp" { kp } else { ki }))
}

/// `pd_kp`, `pd_kd`.
pub(crate) fn b_pd_kp(c: &Call) -> R<Val> {
    let col = c.col;

    let (kp, kd) = sim(design::pd_double_integrator(c.num(0)?, c.num(1)?, c.num(2)?), col)?;
    Ok(Val::Num(if c.doc.name == "pd_kp" { kp } else { kd }))
}
