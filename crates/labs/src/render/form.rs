//! The form of a free-form `experiment` block: the loop, the signal and its numbers, the gains,
//! the feed-forward, the duration, the sample rate and the analysis, each starting at the
//! block's value. The page shows the fields of the chosen loop and signal (the bench module
//! hides the others once it loads) and reads them with `free_form::apply` on Run.

use super::html::escape;
use crate::free_form::{self, FieldUnit};
use crate::{Analysis, ExperimentSpec, LoopKind, SAMPLE_RATES, SignalShape};

fn shape_title(shape: SignalShape) -> &'static str {
    match shape {
        SignalShape::Constant => "Constant",
        SignalShape::Step => "Step",
        SignalShape::Sine => "Sine: offset + amplitude·sin(ω t)",
        SignalShape::Square => "Pulses (square)",
        SignalShape::Ramp => "Ramp, held at its end",
        SignalShape::Sweep => "Sine sweep",
        SignalShape::Chirp => "Chirp: amplitude·sin, its frequency rising linearly, then 0",
    }
}

fn loop_name(l: LoopKind) -> &'static str {
    match l {
        LoopKind::Open => "open",
        LoopKind::Velocity => "velocity",
        LoopKind::Position => "position",
    }
}

fn option(value: &str, text: &str, selected: bool) -> String {
    format!(
        "<option value=\"{}\"{}>{}</option>",
        escape(value),
        if selected { " selected" } else { "" },
        escape(text)
    )
}

fn field(spec: &ExperimentSpec, name: &str) -> String {
    let (label, unit) = free_form::field_label(name);
    let signal_unit = spec.loop_kind.unit();
    let unit = match unit {
        FieldUnit::Signal => {
            format!("<span class=\"lb-form-unit\" data-unit=\"signal\">{signal_unit}</span>")
        }
        FieldUnit::SignalPerSecond => format!(
            "<span class=\"lb-form-unit\"><span data-unit=\"signal\">{signal_unit}</span>/s</span>"
        ),
        FieldUnit::Seconds => "<span class=\"lb-form-unit\">s</span>".to_string(),
        FieldUnit::Gain => format!(
            "<span class=\"lb-form-unit\" data-gain=\"{}\">{}</span>",
            escape(name),
            free_form::gain_unit(name, spec.loop_kind)
        ),
        FieldUnit::Text(t) => format!("<span class=\"lb-form-unit\">{}</span>", escape(t)),
    };
    let wide = if name == "frequencies" { " lb-form-wide" } else { "" };
    format!(
        "<label class=\"lb-form-field{wide}\"><span>{}</span> <input type=\"text\" \
         inputmode=\"decimal\" autocomplete=\"off\" name=\"{}\" value=\"{}\"> {unit}</label>",
        escape(label),
        escape(name),
        escape(&free_form::start_value(spec, name)),
    )
}

/// The form's HTML for `spec` (a free-form block), whose section is `exp-<id>`.
pub(super) fn html(spec: &ExperimentSpec) -> String {
    let id = escape(&spec.id);
    let mut s = format!(
        "<form class=\"lb-experiment-form\" data-experiment=\"{id}\" \
         aria-label=\"Set up the run: {}\">",
        escape(&spec.title)
    );
    s.push_str("<div class=\"lb-form-row\"><label class=\"lb-form-field\"><span>Loop</span> <select name=\"loop\">");
    s.push_str(&option(
        "open",
        "open loop: the signal is the voltage (V)",
        spec.loop_kind == LoopKind::Open,
    ));
    s.push_str(&option(
        "velocity",
        "velocity P/PI loop: the signal is the speed reference (rad/s)",
        spec.loop_kind == LoopKind::Velocity,
    ));
    s.push_str(&option(
        "position",
        "position PID loop: the signal is the angle reference (rad)",
        spec.loop_kind == LoopKind::Position,
    ));
    s.push_str("</select></label><label class=\"lb-form-field\"><span>Signal</span> <select name=\"signal\">");
    for shape in SignalShape::ALL {
        s.push_str(&option(shape.name(), shape.name(), shape == spec.signal));
    }
    s.push_str("</select></label></div>");
    for shape in SignalShape::ALL {
        let hidden = if shape == spec.signal { "" } else { " hidden" };
        s.push_str(&format!(
            "<fieldset class=\"lb-form-group\" data-signal=\"{}\"{hidden}><legend>{}</legend>",
            shape.name(),
            escape(shape_title(shape))
        ));
        for f in free_form::shape_fields(shape) {
            s.push_str(&field(spec, f));
        }
        s.push_str("</fieldset>");
    }
    // Kp and Ki in both closed loops, Kd in the position loop; the page shows the group of the
    // chosen loop, and `data-loops` names the loops a group belongs to.
    let groups: [(&str, &str, &[&str]); 2] = [
        ("velocity position", "Controller", &free_form::GAIN_FIELDS),
        ("position", "Derivative action", &free_form::POSITION_FIELDS),
    ];
    for (loops, legend, fields) in groups {
        let shown = loops.split(' ').any(|l| l == loop_name(spec.loop_kind));
        let hidden = if shown { "" } else { " hidden" };
        s.push_str(&format!(
            "<fieldset class=\"lb-form-group\" data-loops=\"{loops}\"{hidden}><legend>{legend}</legend>"
        ));
        for f in fields {
            s.push_str(&field(spec, f));
        }
        s.push_str("</fieldset>");
    }
    s.push_str("<fieldset class=\"lb-form-group\" data-common=\"\"><legend>Run</legend>");
    for f in free_form::COMMON_FIELDS {
        s.push_str(&field(spec, f));
    }
    s.push_str(
        "<label class=\"lb-form-field\"><span>sample rate</span> <select name=\"sample-rate\">",
    );
    s.push_str(&option("", "as the bench is set", spec.sample_rate.is_none()));
    for r in SAMPLE_RATES {
        s.push_str(&option(&r.to_string(), &format!("{r} Hz"), spec.sample_rate == Some(r)));
    }
    s.push_str("</select></label><label class=\"lb-form-field\"><span>analysis</span> <select name=\"analysis\">");
    for a in Analysis::ALL {
        s.push_str(&option(a.name(), a.describe(), a == spec.analysis));
    }
    s.push_str("</select></label></fieldset></form>");
    s
}
