//! The `figure` and `exercise` blocks: TOML body → validated spec → placeholder HTML.

use super::LabError;
use super::html::escape;
use super::markdown::{BlockKind, LabState, Source, render};
use crate::{ExerciseSpec, ExperimentSpec, FigureSpec, Param, Scalar};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Characters that a TOML basic string (`"…"`, `"""…"""`) makes out of `\t`, `\b`, `\f`, `\r`:
/// finding one in prose means a LaTeX command (`\tau`, `\beta`, `\frac`, `\rho`) was eaten.
const ESCAPE_ACCIDENTS: [(char, &str); 4] = [
    ('\t', "\\t (as in \\tau, \\theta)"),
    ('\u{8}', "\\b (as in \\beta)"),
    ('\u{c}', "\\f (as in \\frac)"),
    ('\r', "\\r (as in \\rho)"),
];

fn parse_toml<T: DeserializeOwned>(
    body: &str,
    body_line: usize,
    file: &Path,
    what: &str,
) -> Result<T, LabError> {
    toml::from_str(body).map_err(|e| {
        let line = e.span().map(|s| body_line + super::markdown::line_of(body, s.start) - 1);
        let mut message = format!("{what} block: {}", e.message().trim());
        if message.contains("escape") {
            message.push_str(
                ". A backslash inside \"…\" or \"\"\"…\"\"\" starts a TOML escape: write text \
                 containing LaTeX as a literal string between ''' quotes",
            );
        }
        LabError { file: file.to_path_buf(), line: line.or(Some(body_line)), message }
    })
}

/// 1-based file line of the line in `body` that assigns `key` (falls back to the body start).
fn key_line(body: &str, key: &str, body_line: usize) -> usize {
    body.lines()
        .position(|l| {
            l.trim_start().strip_prefix(key).is_some_and(|r| r.trim_start().starts_with('='))
        })
        .map_or(body_line, |i| body_line + i)
}

fn check_escapes(
    text: &str,
    field: &str,
    block: &str,
    line: usize,
    file: &Path,
) -> Result<(), LabError> {
    for (c, seq) in ESCAPE_ACCIDENTS {
        if text.contains(c) {
            return Err(LabError {
                file: file.to_path_buf(),
                line: Some(line),
                message: format!(
                    "{block}: `{field}` contains the control character made by the TOML escape \
                     {seq}: a LaTeX command was read as an escape. Write the text as a literal \
                     string between ''' quotes"
                ),
            });
        }
    }
    Ok(())
}

/// The block being rendered, for messages and nested Markdown.
struct Ctx<'a> {
    body: &'a str,
    body_line: usize,
    file: &'a Path,
    params: &'a [Param],
    /// "figure `id`" or "exercise `id`".
    block: String,
}

/// Renders a piece of Markdown that lives in a block field (caption, prompt, hint, solution).
fn field_html(
    ctx: &Ctx<'_>,
    text: &str,
    field: &str,
    state: &mut LabState,
) -> Result<String, LabError> {
    let line = key_line(ctx.body, field, ctx.body_line);
    check_escapes(text, field, &ctx.block, line, ctx.file)?;
    let src = Source {
        file: ctx.file,
        first_line: line,
        blocks: false,
        what: format!("the `{field}` of {}", ctx.block),
    };
    render(text, &src, ctx.params, state).map(|(html, _)| html)
}

/// Checks a figure against the lab's parameters: sliders without a default need a parameter
/// of the same name, and a slider must cover that parameter's whole variant range.
fn check_sliders(f: &FigureSpec, params: &[Param]) -> Result<(), String> {
    for s in &f.sliders {
        let p = params.iter().find(|p| p.name == s.name);
        match (p, &s.default) {
            (None, None) => {
                return Err(format!(
                    "slider `{}` has no `default` and the lab has no parameter `{}` to start from",
                    s.name, s.name
                ));
            }
            (Some(p), None) => {
                let (lo, hi) = p.variant.map_or((p.default, p.default), |[lo, hi]| (lo, hi));
                if lo < s.min || hi > s.max {
                    return Err(format!(
                        "slider `{}` spans [{}, {}] but parameter `{}` can be anywhere in \
                         [{lo}, {hi}] for some student: widen the slider",
                        s.name, s.min, s.max, p.name
                    ));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// A figure block: its `[setup]` table (the nonlinear kinds' settings) becomes the spec's
/// `setup` JSON text, and the rest is read as the spec.
fn parse_figure(body: &str, body_line: usize, file: &Path) -> Result<FigureSpec, LabError> {
    let mut table: toml::Table = parse_toml(body, body_line, file, "figure")?;
    if !table.contains_key("setup") {
        // Read straight from the text, so that a mistake is reported at its own line.
        return parse_toml(body, body_line, file, "figure");
    }
    if let Some(setup) = table.remove("setup") {
        let json = serde_json::to_string(&setup).map_err(|e| LabError {
            file: file.to_path_buf(),
            line: Some(body_line),
            message: format!("figure block: its `[setup]` table cannot be read: {e}"),
        })?;
        table.insert("setup".into(), toml::Value::String(json));
    }
    toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| LabError {
        file: file.to_path_buf(),
        line: Some(body_line),
        message: format!("figure block: {}", e.message().trim()),
    })
}

pub(crate) fn render_block(
    kind: BlockKind,
    body: &str,
    fence_line: usize,
    body_line: usize,
    file: &Path,
    params: &[Param],
    state: &mut LabState,
) -> Result<String, LabError> {
    let at_fence =
        |message: String| LabError { file: file.to_path_buf(), line: Some(fence_line), message };
    if kind == BlockKind::Experiment {
        return render_experiment(body, fence_line, body_line, file, params, state);
    }
    if kind == BlockKind::Figure {
        let spec = parse_figure(body, body_line, file)?;
        spec.validate().map_err(|e| at_fence(e.0))?;
        if !spec.setup.is_empty() {
            crate::setup::Setup::parse(spec.kind, &spec.setup)
                .map_err(|e| at_fence(format!("figure `{}`: {}", spec.id, e.0)))?;
        }
        check_sliders(&spec, params).map_err(|m| at_fence(format!("figure `{}`: {m}", spec.id)))?;
        let id = format!("fig-{}", spec.id);
        if !state.ids.insert(id.clone()) {
            return Err(at_fence(format!("the id `{}` is used twice in this lab", spec.id)));
        }
        let ctx = Ctx { body, body_line, file, params, block: format!("figure `{}`", spec.id) };
        check_escapes(&spec.title, "title", &ctx.block, key_line(body, "title", body_line), file)?;
        let caption = if spec.caption.trim().is_empty() {
            String::new()
        } else {
            field_html(&ctx, &spec.caption, "caption", state)?
        };
        let html = format!(
            "<figure class=\"lb-figure\" id=\"{}\" data-kind=\"{}\" data-spec=\"{}\">\
             <figcaption><span class=\"lb-figure-title\">{}</span>{}</figcaption></figure>\n",
            escape(&id),
            spec.kind,
            escape(&spec.page_json()),
            escape(&spec.title),
            caption
        );
        state.figures.push(spec);
        Ok(html)
    } else {
        let spec: ExerciseSpec = parse_toml(body, body_line, file, "exercise")?;
        spec.validate().map_err(|e| at_fence(e.0))?;
        let id = format!("ex-{}", spec.id);
        if !state.ids.insert(id.clone()) {
            return Err(at_fence(format!("the id `{}` is used twice in this lab", spec.id)));
        }
        let ctx = Ctx { body, body_line, file, params, block: format!("exercise `{}`", spec.id) };
        let block = &ctx.block;
        for c in &spec.checks {
            check_escapes(&c.label, "checks.label", block, fence_line, file)?;
            for b in [&c.min, &c.max].into_iter().flatten() {
                if let Scalar::Number(x) = b
                    && !x.is_finite()
                {
                    return Err(at_fence(format!("{block}: check bounds must be finite")));
                }
            }
        }
        let prompt = field_html(&ctx, &spec.prompt, "prompt", state)?;
        let hint = if spec.hint.trim().is_empty() {
            String::new()
        } else {
            let h = field_html(&ctx, &spec.hint, "hint", state)?;
            format!("<div class=\"lb-exercise-hint\" hidden>{h}</div>")
        };
        let solution = field_html(&ctx, &spec.solution, "solution", state)?;
        let html = format!(
            "<section class=\"lb-exercise\" id=\"{}\" data-spec=\"{}\">\
             <div class=\"lb-exercise-prompt\">{prompt}</div>{hint}\
             <div class=\"lb-exercise-solution\" hidden>{solution}</div></section>\n",
            escape(&id),
            escape(&spec.page_json()),
        );
        state.exercises.push(spec);
        Ok(html)
    }
}

/// An `experiment` block: the section the bench brings to life, with what the run does and
/// what it measures written out, so the page says it before any module loads.
fn render_experiment(
    body: &str,
    fence_line: usize,
    body_line: usize,
    file: &Path,
    params: &[Param],
    state: &mut LabState,
) -> Result<String, LabError> {
    let at_fence =
        |message: String| LabError { file: file.to_path_buf(), line: Some(fence_line), message };
    let spec: ExperimentSpec = parse_toml(body, body_line, file, "experiment")?;
    spec.validate().map_err(|e| at_fence(e.0))?;
    let id = format!("exp-{}", spec.id);
    if !state.ids.insert(id.clone()) {
        return Err(at_fence(format!("the id `{}` is used twice in this lab", spec.id)));
    }
    // A measurement name may not shadow a parameter, nor be given by two experiments.
    for m in &spec.measurements {
        if params.iter().any(|p| p.name == m.name) {
            return Err(at_fence(format!(
                "experiment `{}`: measurement `{}` has the name of a lab parameter",
                spec.id, m.name
            )));
        }
        if state.experiments.iter().flat_map(|e| &e.measurements).any(|o| o.name == m.name) {
            return Err(at_fence(format!(
                "experiment `{}`: measurement `{}` is already made by an earlier experiment",
                spec.id, m.name
            )));
        }
    }
    let ctx = Ctx { body, body_line, file, params, block: format!("experiment `{}`", spec.id) };
    check_escapes(&spec.title, "title", &ctx.block, key_line(body, "title", body_line), file)?;
    let caption = if spec.caption.trim().is_empty() {
        String::new()
    } else {
        field_html(&ctx, &spec.caption, "caption", state)?
    };
    let mut measures = String::new();
    for m in &spec.measurements {
        let label = if m.label.is_empty() { &m.name } else { &m.label };
        measures.push_str(&format!(
            "<tr data-measurement=\"{}\"><th scope=\"row\">{}</th><td class=\"lb-measured\">not measured yet</td><td>{}</td></tr>",
            escape(&m.name),
            escape(label),
            escape(&m.unit)
        ));
    }
    let table = if measures.is_empty() {
        String::new()
    } else {
        format!(
            "<table class=\"lb-measurements\"><thead><tr><th scope=\"col\">Measurement</th>\
             <th scope=\"col\">Value</th><th scope=\"col\">Unit</th></tr></thead><tbody>{measures}</tbody></table>"
        )
    };
    let (plan, form) = if spec.free_form {
        let p = format!(
            "{} Change anything below before you press Run.",
            plan(&spec)
                .replacen("Open loop", "It starts as open loop", 1)
                .replacen("Velocity loop", "It starts as a velocity loop", 1)
                .replacen("Position loop", "It starts as a position loop", 1)
        );
        (p, super::form::html(&spec))
    } else {
        (plan(&spec), String::new())
    };
    let free = if spec.free_form { " data-free-form=\"true\"" } else { "" };
    let html = format!(
        "<section class=\"lb-experiment\" id=\"{}\" data-spec=\"{}\"{free}>\
         <h3 class=\"lb-experiment-title\">{}</h3>\
         <p class=\"lb-experiment-plan\">{}</p>{form}{caption}{table}\
         <p class=\"lb-experiment-import\"><label>Load a recording file (CSV, JSON or MAT-file): \
         <input type=\"file\" accept=\".csv,.json,.mat\" data-recording-import></label></p></section>\n",
        escape(&id),
        escape(&spec.page_json()),
        escape(&spec.title),
        escape(&plan),
    );
    state.experiments.push(spec);
    Ok(html)
}

/// The run in one sentence: loop, signal and length.
fn plan(spec: &ExperimentSpec) -> String {
    let unit = spec.loop_kind.unit();
    let v = |s: &Option<Scalar>| s.as_ref().map_or_else(|| "0".to_string(), Scalar::to_string);
    let signal = match spec.signal {
        crate::SignalShape::Constant => {
            format!("a constant {} {unit} you can change while it runs", v(&spec.level))
        }
        crate::SignalShape::Step => format!(
            "a step from {} to {} {unit} at t = {} s",
            v(&spec.initial),
            v(&spec.final_value),
            v(&spec.at)
        ),
        crate::SignalShape::Sine => {
            format!("a sine of amplitude {} {unit} at {} rad/s", v(&spec.amplitude), v(&spec.omega))
        }
        crate::SignalShape::Square => format!(
            "pulses of {} {unit}, {} s wide every {} s from t = {} s",
            v(&spec.amplitude),
            v(&spec.width),
            v(&spec.period),
            v(&spec.delay)
        ),
        crate::SignalShape::Ramp => format!(
            "a ramp from {} to {} {unit} at {} {unit}/s",
            v(&spec.start),
            v(&spec.end),
            v(&spec.rate)
        ),
        crate::SignalShape::Sweep => {
            let ws: Vec<String> =
                spec.frequencies.iter().map(|w| crate::scalar::format_number(*w)).collect();
            format!(
                "sines of amplitude {} {unit} at {} rad/s, {} s each",
                v(&spec.amplitude),
                ws.join(", "),
                v(&spec.per_frequency)
            )
        }
        crate::SignalShape::Chirp => format!(
            "a chirp of amplitude {} {unit}, its frequency rising from {} to {} rad/s over {} s",
            v(&spec.amplitude),
            v(&spec.omega),
            v(&spec.omega_end),
            v(&spec.chirp_time)
        ),
    };
    let lp = match spec.loop_kind {
        crate::LoopKind::Open => "Open loop".to_string(),
        crate::LoopKind::Velocity => {
            let live = if spec.live_gains { " (both changeable while it runs)" } else { "" };
            format!("Velocity loop with Kp = {}, Ki = {}{live}", v(&spec.kp), v(&spec.ki))
        }
        crate::LoopKind::Position => format!(
            "Position loop with Kp = {}, Ki = {}, Kd = {}",
            v(&spec.kp),
            v(&spec.ki),
            v(&spec.kd)
        ),
    };
    match &spec.duration {
        Some(d) => format!("{lp}: {signal}, recorded for {d} s."),
        None => format!("{lp}: {signal}."),
    }
}
