//! The lab types (loopbook-labs) read from the JSON that their serde derives write.
//!
//! By hand, one line per field, with the names, defaults and strictness of the serde attributes
//! beside each type's definition (see the module doc of `json` for why not a derive). A field
//! added to a type will not compile here until it is read; `json/tests.rs` checks names and
//! defaults against serde on every lab and on specs written by hand.

use super::{Fields, FromJson, Value};
use loopbook_labs::{
    AxisLabel, CheckSpec, ExerciseSpec, FigureKind, FigureSpec, InputSpec, Marker, Param, Scalar,
    Slider, StepSignal, Tolerance, Workbench,
};

/// The entry of `all` called `v` (a string) by `name`: the unit enums, by their `ALL` tables.
fn named<T: Copy>(all: &[T], name: fn(T) -> &'static str, v: Value) -> Result<T, String> {
    let Value::String(s) = v else { return v.expected("a name") };
    match all.iter().copied().find(|&k| name(k) == s) {
        Some(k) => Ok(k),
        None => Err(format!("unknown name `{s}`")),
    }
}

impl FromJson for FigureKind {
    fn from_json(v: Value) -> Result<Self, String> {
        named(&FigureKind::ALL, FigureKind::name, v)
    }
}

impl FromJson for Marker {
    fn from_json(v: Value) -> Result<Self, String> {
        named(&Marker::ALL, Marker::name, v)
    }
}

/// A number or an expression (serde: untagged).
impl FromJson for Scalar {
    fn from_json(v: Value) -> Result<Self, String> {
        match v {
            Value::Number(x) => Ok(Scalar::Number(x)),
            Value::String(e) => Ok(Scalar::Expr(e)),
            v => v.expected("a number or an expression"),
        }
    }
}

/// `"2% or 0.001"`, or a number for an absolute bound (serde: untagged).
impl FromJson for Tolerance {
    fn from_json(v: Value) -> Result<Self, String> {
        let tol = match v {
            Value::String(s) => s.parse(),
            Value::Number(x) => Tolerance::from_number(x),
            v => return v.expected("a tolerance such as \"2%\""),
        };
        tol.map_err(|e| e.0)
    }
}

impl FromJson for StepSignal {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let d = StepSignal::default();
        let s = StepSignal {
            initial: f.or("initial", d.initial),
            final_value: f.or("final", d.final_value),
            at: f.or("at", d.at),
        };
        f.finish(true)?;
        Ok(s)
    }
}

impl FromJson for AxisLabel {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let a = AxisLabel { name: f.required("name"), unit: f.or_default("unit") };
        f.finish(true)?;
        Ok(a)
    }
}

impl FromJson for Slider {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let s = Slider {
            name: f.required("name"),
            min: f.required("min"),
            max: f.required("max"),
            step: f.required("step"),
            unit: f.or_default("unit"),
            label: f.or_default("label"),
            default: f.or_default("default"),
            log: f.or_default("log"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

impl FromJson for FigureSpec {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let s = FigureSpec {
            id: f.required("id"),
            kind: f.required_or("kind", FigureKind::Step),
            title: f.required("title"),
            caption: f.or_default("caption"),
            plant: f.or_default("plant"),
            controller: f.or_default("controller"),
            sensor: f.or_default("sensor"),
            prefilter: f.or_default("prefilter"),
            input: f.or_default("input"),
            reference: f.or_default("reference"),
            amplitude: f.or_default("amplitude"),
            omega: f.or_default("omega"),
            frequencies: f.or_default("frequencies"),
            w_range: f.or_default("w_range"),
            gain: f.or_default("gain"),
            gain_range: f.or_default("gain_range"),
            ess_theory: f.or_default("ess_theory"),
            markers: f.or_default("markers"),
            sliders: f.or_default("sliders"),
            t_final: f.or_default("t_final"),
            y_axis: f.or_default("y_axis"),
            u_axis: f.or_default("u_axis"),
            beam_length: f.or_default("beam_length"),
            ball_radius: f.or_default("ball_radius"),
            editable: f.or_default("editable"),
            csv_overlay: f.or_default("csv_overlay"),
            setup: f.or_default("setup"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

impl FromJson for ExerciseSpec {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let s = ExerciseSpec {
            id: f.required("id"),
            prompt: f.or_default("prompt"),
            answer: f.or_default("answer"),
            tolerance: f.or_default("tolerance"),
            unit: f.or_default("unit"),
            hint: f.or_default("hint"),
            solution: f.or_default("solution"),
            inputs: f.or_default("inputs"),
            checks: f.or_default("checks"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

impl FromJson for InputSpec {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let s = InputSpec {
            name: f.required("name"),
            label: f.or_default("label"),
            unit: f.or_default("unit"),
            example: f.required("example"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

impl FromJson for CheckSpec {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let s = CheckSpec {
            label: f.required("label"),
            value: f.required("value"),
            min: f.or_default("min"),
            max: f.or_default("max"),
        };
        f.finish(true)?;
        Ok(s)
    }
}

impl FromJson for Param {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let p = Param {
            name: f.required("name"),
            default: f.required("default"),
            unit: f.or_default("unit"),
            label: f.or_default("label"),
            variant: f.or_default("variant"),
            step: f.or_default("step"),
        };
        f.finish(true)?;
        Ok(p)
    }
}

impl FromJson for Workbench {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let w = Workbench { expression: f.required("expression"), label: f.or_default("label") };
        f.finish(true)?;
        Ok(w)
    }
}
