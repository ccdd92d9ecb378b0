//! Free-form experiment blocks (`free-form = true`): the form the page shows and what a filled
//! form means.
//!
//! The renderer writes one form per free-form block with the fields below, named as in a block
//! (`initial`, `final`, `omega`, `kp`, `ff-pos`…), its starting values taken from the block and,
//! where the block is silent, from [`default_value`]. When the student presses Run, the page
//! collects the fields of the chosen loop and signal into a map and [`apply`] turns the block
//! and that map into the spec of the run, checked like any block, so a free-form run goes
//! through the same runner and analyses as every other experiment.

use std::collections::BTreeMap;

use crate::{
    Analysis, ExperimentSpec, LoopKind, MeasurementSpec, SAMPLE_RATES, Scalar, SignalShape,
};

/// The form's fields common to every signal, in the order shown.
pub const COMMON_FIELDS: [&str; 3] = ["ff-pos", "ff-neg", "duration"];

/// The closed loops' fields (velocity and position).
pub const GAIN_FIELDS: [&str; 2] = ["kp", "ki"];

/// The position loop's own field.
pub const POSITION_FIELDS: [&str; 1] = ["kd"];

/// The controller fields the form shows for `loop_kind`.
pub fn gain_fields(loop_kind: LoopKind) -> &'static [&'static str] {
    match loop_kind {
        LoopKind::Open => &[],
        LoopKind::Velocity => &GAIN_FIELDS,
        LoopKind::Position => &["kp", "ki", "kd"],
    }
}

/// The unit of a gain in `loop_kind` (the controller's output is volts; its input the speed
/// error in rad/s, or the angle error in rad).
pub fn gain_unit(field: &str, loop_kind: LoopKind) -> &'static str {
    match (loop_kind, field) {
        (LoopKind::Position, "kp") => "V/rad",
        (LoopKind::Position, "ki") => "V/(rad·s)",
        (_, "kd" | "kp") => "V·s/rad",
        (_, "ki") => "V/rad",
        _ => "",
    }
}

/// The fields the form shows for `shape`: those it needs and the optional ones.
pub fn shape_fields(shape: SignalShape) -> &'static [&'static str] {
    match shape {
        SignalShape::Constant => &["level"],
        SignalShape::Step => &["initial", "final", "at"],
        SignalShape::Sine => &["amplitude", "omega", "offset"],
        SignalShape::Square => &["amplitude", "period", "width", "delay"],
        SignalShape::Ramp => &["start", "rate", "end", "at"],
        SignalShape::Sweep => &["amplitude", "frequencies", "per-frequency"],
        SignalShape::Chirp => &["amplitude", "omega", "omega-end", "chirp-time"],
    }
}

/// What a field is, for its label; and whether its unit is the loop's (V or rad/s), seconds,
/// or something else written out.
pub fn field_label(field: &str) -> (&'static str, FieldUnit) {
    match field {
        "level" => ("level", FieldUnit::Signal),
        "initial" => ("from", FieldUnit::Signal),
        "final" => ("to", FieldUnit::Signal),
        "at" => ("at t =", FieldUnit::Seconds),
        "amplitude" => ("amplitude", FieldUnit::Signal),
        "omega" => ("ω", FieldUnit::Text("rad/s")),
        "omega-end" => ("rising to ω =", FieldUnit::Text("rad/s")),
        "chirp-time" => ("over", FieldUnit::Seconds),
        "offset" => ("offset", FieldUnit::Signal),
        "period" => ("period", FieldUnit::Seconds),
        "width" => ("pulse width", FieldUnit::Seconds),
        "delay" => ("first pulse at", FieldUnit::Seconds),
        "start" => ("from", FieldUnit::Signal),
        "rate" => ("rate", FieldUnit::SignalPerSecond),
        "end" => ("to", FieldUnit::Signal),
        "frequencies" => ("frequencies", FieldUnit::Text("rad/s, separated by commas")),
        "per-frequency" => ("at each frequency", FieldUnit::Seconds),
        "kp" => ("Kp", FieldUnit::Gain),
        "ki" => ("Ki", FieldUnit::Gain),
        "kd" => ("Kd", FieldUnit::Gain),
        "ff-pos" => ("friction feed-forward, forwards", FieldUnit::Text("V")),
        "ff-neg" => ("friction feed-forward, backwards", FieldUnit::Text("V")),
        "duration" => ("record for", FieldUnit::Seconds),
        _ => ("", FieldUnit::Text("")),
    }
}

/// The unit shown after a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldUnit {
    /// The loop's unit: V open loop, rad/s in the velocity loop.
    Signal,
    /// The loop's unit per second.
    SignalPerSecond,
    /// Seconds.
    Seconds,
    /// A controller gain's, which depends on the loop ([`gain_unit`]).
    Gain,
    /// Written out.
    Text(&'static str),
}

/// The starting value of a field the block does not set: the HexaMotor's usual numbers (a
/// 0 → 7 V step at 1 s, a 6 ± 3 V sine at 10 rad/s, 15 rad/s pulses every 4 s, a slow ramp).
pub fn default_value(field: &str) -> &'static str {
    match field {
        "level" => "5",
        "initial" => "0",
        "final" => "7",
        "at" => "1",
        "amplitude" => "3",
        "omega" => "10",
        "offset" => "6",
        "period" => "4",
        "width" => "2",
        "delay" => "1",
        "start" => "0",
        "rate" => "0.2",
        "end" => "1.5",
        "frequencies" => "2, 4, 7, 10, 15, 20, 30",
        "per-frequency" => "3",
        "omega-end" => "60",
        "chirp-time" => "4",
        "kp" => "1",
        "ki" => "0",
        "duration" => "5",
        _ => "0",
    }
}

/// The block's own value of `field`, as the form shows it (a number or an expression).
pub fn block_value(spec: &ExperimentSpec, field: &str) -> Option<String> {
    if field == "frequencies" {
        if spec.frequencies.is_empty() {
            return None;
        }
        let ws: Vec<String> =
            spec.frequencies.iter().map(|w| crate::scalar::format_number(*w)).collect();
        return Some(ws.join(", "));
    }
    let s = slot(&mut spec.clone(), field).and_then(|s| s.clone());
    s.map(|s| s.source())
}

/// The value the form starts with for `field`.
pub fn start_value(spec: &ExperimentSpec, field: &str) -> String {
    block_value(spec, field).unwrap_or_else(|| default_value(field).to_string())
}

fn slot<'a>(spec: &'a mut ExperimentSpec, field: &str) -> Option<&'a mut Option<Scalar>> {
    Some(match field {
        "level" => &mut spec.level,
        "initial" => &mut spec.initial,
        "final" => &mut spec.final_value,
        "at" => &mut spec.at,
        "amplitude" => &mut spec.amplitude,
        "omega" => &mut spec.omega,
        "omega-end" => &mut spec.omega_end,
        "chirp-time" => &mut spec.chirp_time,
        "offset" => &mut spec.offset,
        "period" => &mut spec.period,
        "width" => &mut spec.width,
        "delay" => &mut spec.delay,
        "start" => &mut spec.start,
        "rate" => &mut spec.rate,
        "end" => &mut spec.end,
        "per-frequency" => &mut spec.per_frequency,
        "kp" => &mut spec.kp,
        "ki" => &mut spec.ki,
        "kd" => &mut spec.kd,
        "ff-pos" => &mut spec.ff_pos,
        "ff-neg" => &mut spec.ff_neg,
        "duration" => &mut spec.duration,
        _ => return None,
    })
}

/// What a student typed in a number field: a number (a decimal comma is read as a point) or an
/// expression over the lab's values (`V_dead_pos`), which the runner evaluates.
fn scalar(field: &str, text: &str) -> Result<Scalar, String> {
    let t = text.trim();
    let (label, _) = field_label(field);
    if t.is_empty() {
        return Err(format!("“{label}” is empty: type a number"));
    }
    let dotted = if t.matches(',').count() == 1 && !t.contains('.') {
        t.replace(',', ".")
    } else {
        t.to_string()
    };
    match dotted.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(Scalar::Number(x)),
        Ok(_) => Err(format!("“{label}” must be a finite number, not {t}")),
        Err(_) => Ok(Scalar::Expr(t.to_string())),
    }
}

fn frequencies(text: &str) -> Result<Vec<f64>, String> {
    let mut ws = Vec::new();
    for part in text.split([',', ';', ' ']).filter(|p| !p.trim().is_empty()) {
        match part.trim().parse::<f64>() {
            Ok(w) if w.is_finite() && w > 0.0 => ws.push(w),
            _ => {
                return Err(format!(
                    "the frequencies must be positive numbers of rad/s separated by commas \
                     (“{}” is not one)",
                    part.trim()
                ));
            }
        }
    }
    if ws.is_empty() {
        return Err("a sweep needs at least one frequency".into());
    }
    Ok(ws)
}

/// The run a filled form asks for: `base` (the block) with the form's loop, signal, numbers,
/// sample rate and analysis. `form` holds `loop`, `signal`, `analysis`, `sample-rate` (empty:
/// the device's rate) and the fields of the chosen signal, of the chosen loop's controller
/// ([`gain_fields`]), and [`COMMON_FIELDS`]. The block's measurements stay where the chosen analysis makes them;
/// every other output of that analysis is reported under its own name.
///
/// # Errors
/// A field missing or not a number, an analysis that does not fit the signal, or any other
/// check of the block, in words for the student.
pub fn apply(
    base: &ExperimentSpec,
    form: &BTreeMap<String, String>,
) -> Result<ExperimentSpec, String> {
    let get = |k: &str| form.get(k).map(String::as_str).unwrap_or("").trim().to_string();
    let loop_kind = match get("loop").as_str() {
        "open" => LoopKind::Open,
        "velocity" => LoopKind::Velocity,
        "position" => LoopKind::Position,
        other => return Err(format!("choose a loop (not “{other}”)")),
    };
    let signal = SignalShape::from_name(&get("signal"))
        .ok_or_else(|| format!("choose a signal (not “{}”)", get("signal")))?;
    let analysis = Analysis::from_name(&get("analysis"))
        .ok_or_else(|| format!("choose an analysis (not “{}”)", get("analysis")))?;
    if !analysis.shapes().contains(&signal) {
        let fits: Vec<&str> = analysis.shapes().iter().map(|s| s.name()).collect();
        return Err(format!(
            "the analysis “{}” needs a {} signal: choose one of those, or another analysis",
            analysis.describe(),
            fits.join(" or ")
        ));
    }
    let mut spec = ExperimentSpec {
        loop_kind,
        signal,
        analysis,
        level: None,
        initial: None,
        final_value: None,
        at: None,
        amplitude: None,
        offset: None,
        omega: None,
        omega_end: None,
        chirp_time: None,
        period: None,
        width: None,
        delay: None,
        start: None,
        rate: None,
        end: None,
        frequencies: Vec::new(),
        per_frequency: None,
        kp: None,
        ki: None,
        kd: None,
        live_gains: base.live_gains && loop_kind == LoopKind::Velocity,
        ff_pos: None,
        ff_neg: None,
        duration: None,
        sample_rate: None,
        free_form: false,
        ..base.clone()
    };
    let mut fields: Vec<&str> = shape_fields(signal).to_vec();
    fields.extend(gain_fields(loop_kind));
    fields.extend(COMMON_FIELDS);
    for f in fields {
        if f == "duration" && signal == SignalShape::Sweep {
            continue;
        }
        let text = form.get(f).ok_or_else(|| format!("the form has no field “{f}”"))?;
        if f == "frequencies" {
            spec.frequencies = frequencies(text)?;
        } else if let Some(s) = slot(&mut spec, f) {
            *s = Some(scalar(f, text)?);
        }
    }
    let rate = get("sample-rate");
    if !rate.is_empty() {
        let hz = rate.parse::<u16>().ok().filter(|r| SAMPLE_RATES.contains(r));
        spec.sample_rate =
            Some(hz.ok_or_else(|| format!("the bench cannot sample at “{rate}” Hz"))?);
    }
    let outputs = analysis.outputs();
    let mut measurements: Vec<MeasurementSpec> = base
        .measurements
        .iter()
        .filter(|m| outputs.contains(&m.output.as_str()))
        .cloned()
        .collect();
    for o in outputs {
        if !measurements.iter().any(|m| m.output == *o) {
            measurements.push(MeasurementSpec {
                output: (*o).to_string(),
                name: (*o).to_string(),
                label: String::new(),
                unit: String::new(),
            });
        }
    }
    spec.measurements = measurements;
    // The block's overlays were written for its own signal.
    if signal != base.signal || loop_kind != base.loop_kind {
        spec.overlays.clear();
    }
    spec.validate().map_err(|e| {
        let prefix = format!("experiment `{}`: ", base.id);
        e.0.strip_prefix(&prefix).unwrap_or(&e.0).to_string()
    })?;
    Ok(spec)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::panic)]
    use super::*;

    fn block() -> ExperimentSpec {
        serde_json::from_str(
            r#"{"id":"free","title":"Your own run","loop":"open","signal":"step","initial":0,
                "final":7,"at":1,"duration":4,"analysis":"step-fit","free-form":true,
                "measurements":[{"output":"K","name":"K_bench","unit":"rad/s/V"}]}"#,
        )
        .unwrap()
    }

    fn form(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }

    #[test]
    fn a_free_block_validates_with_defaults_for_other_shapes() {
        let mut b = block();
        b.validate().unwrap();
        // Other shapes' starting values and the velocity gains are allowed on a free block...
        b.omega = Some(Scalar::Number(12.0));
        b.kp = Some(Scalar::Number(1.0));
        b.validate().unwrap();
        // ...but not on an ordinary one.
        b.free_form = false;
        assert!(b.validate().unwrap_err().0.contains("`omega` is not used"));
        assert_eq!(start_value(&block(), "final"), "7");
        assert_eq!(start_value(&block(), "omega"), default_value("omega"));
    }

    #[test]
    fn a_filled_form_becomes_a_checked_run() {
        let f = form(&[
            ("loop", "velocity"),
            ("signal", "square"),
            ("analysis", "steady-error"),
            ("sample-rate", "1000"),
            ("amplitude", "15"),
            ("period", "4"),
            ("width", "2"),
            ("delay", "1"),
            ("kp", "1"),
            ("ki", "0,5"),
            ("ff-pos", "V_dead_pos"),
            ("ff-neg", "0"),
            ("duration", "7"),
            // A field of another shape is not read.
            ("initial", "nonsense"),
        ]);
        let s = apply(&block(), &f).unwrap();
        assert_eq!(s.loop_kind, LoopKind::Velocity);
        assert_eq!(s.signal, SignalShape::Square);
        assert_eq!(s.ki, Some(Scalar::Number(0.5)));
        assert_eq!(s.ff_pos, Some(Scalar::Expr("V_dead_pos".into())));
        assert_eq!(s.initial, None);
        assert_eq!(s.sample_rate, Some(1000));
        assert!(!s.free_form);
        // The block's K_bench belongs to the step fit; this analysis reports its own output.
        let names: Vec<&str> = s.measurements.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["e_ss"]);
    }

    #[test]
    fn a_step_fit_keeps_the_blocks_measurement_names() {
        let f = form(&[
            ("loop", "open"),
            ("signal", "step"),
            ("analysis", "step-fit"),
            ("sample-rate", ""),
            ("initial", "2"),
            ("final", "9"),
            ("at", "1"),
            ("ff-pos", "0"),
            ("ff-neg", "0"),
            ("duration", "5"),
        ]);
        let s = apply(&block(), &f).unwrap();
        let names: Vec<&str> = s.measurements.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["K_bench", "tau", "y0"]);
        assert_eq!(s.sample_rate, None);
    }

    #[test]
    fn every_loop_and_every_shape_can_be_chosen() {
        let mut f = form(&[("sample-rate", ""), ("ff-pos", "0"), ("ff-neg", "0")]);
        for shape in SignalShape::ALL {
            for field in shape_fields(shape) {
                f.insert((*field).to_string(), default_value(field).to_string());
            }
        }
        for field in ["kp", "ki", "kd", "duration"] {
            f.insert(field.to_string(), default_value(field).to_string());
        }
        for (lp, kind) in [
            ("open", LoopKind::Open),
            ("velocity", LoopKind::Velocity),
            ("position", LoopKind::Position),
        ] {
            for shape in SignalShape::ALL {
                f.insert("loop".into(), lp.into());
                f.insert("signal".into(), shape.name().into());
                f.insert("analysis".into(), "none".into());
                // The form's starting values make a run of every shape in every loop.
                let s =
                    apply(&block(), &f).unwrap_or_else(|e| panic!("{lp} {}: {e}", shape.name()));
                assert_eq!((s.loop_kind, s.signal), (kind, shape));
                assert_eq!(s.kd.is_some(), kind == LoopKind::Position);
            }
        }
        f.insert("loop".into(), "position".into());
        f.insert("signal".into(), "step".into());
        f.insert("kd".into(), "0,05".into());
        assert_eq!(apply(&block(), &f).unwrap().kd, Some(Scalar::Number(0.05)));
        f.insert("signal".into(), "chirp".into());
        f.insert("analysis".into(), "chirp".into());
        f.insert("chirp-time".into(), "9".into());
        let msg = apply(&block(), &f).unwrap_err();
        assert!(msg.contains("cannot be longer than the run"), "{msg}");
        f.insert("omega-end".into(), "1".into());
        f.insert("chirp-time".into(), "4".into());
        assert!(apply(&block(), &f).unwrap_err().contains("must be above its `omega`"));
    }

    #[test]
    fn mistakes_are_explained() {
        let base = [
            ("loop", "open"),
            ("signal", "sine"),
            ("analysis", "step-fit"),
            ("amplitude", "3"),
            ("omega", "10"),
            ("offset", "6"),
            ("ff-pos", "0"),
            ("ff-neg", "0"),
            ("duration", "5"),
        ];
        let msg = apply(&block(), &form(&base)).unwrap_err();
        assert!(msg.contains("needs a step signal"), "{msg}");
        let mut f = form(&base);
        f.insert("analysis".into(), "sine".into());
        f.insert("duration".into(), " ".into());
        let msg = apply(&block(), &f).unwrap_err();
        assert!(msg.contains("“record for” is empty"), "{msg}");
        f.insert("duration".into(), "-2".into());
        let msg = apply(&block(), &f).unwrap_err();
        assert!(msg.contains("positive number of seconds"), "{msg}");
        f.insert("duration".into(), "5".into());
        f.insert("sample-rate".into(), "1200".into());
        assert!(apply(&block(), &f).unwrap_err().contains("cannot sample at “1200” Hz"));
        let mut f = form(&base);
        f.insert("signal".into(), "sweep".into());
        f.insert("analysis".into(), "sweep".into());
        f.insert("frequencies".into(), "2, four".into());
        f.insert("per-frequency".into(), "3".into());
        assert!(apply(&block(), &f).unwrap_err().contains("“four” is not one"));
        f.insert("frequencies".into(), "2, 4 7".into());
        assert_eq!(apply(&block(), &f).unwrap().frequencies, [2.0, 4.0, 7.0]);
    }
}
