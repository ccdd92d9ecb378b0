//! Markdown to HTML: fenced `figure` / `exercise` blocks, `$math$`, `{{param}}` references.

use super::LabError;
use super::html::escape;
use super::math::latex_to_mathml;
use crate::scalar::format_number;
use crate::{ExerciseSpec, ExperimentSpec, FigureSpec, Param};
use pulldown_cmark::{CodeBlockKind, CowStr, Event, Options, Parser, Tag, TagEnd, html};
use std::collections::BTreeSet;
use std::path::Path;

/// What a section contributes besides its HTML, shared across the sections of one lab.
#[derive(Debug, Default)]
pub(crate) struct LabState {
    pub figures: Vec<FigureSpec>,
    pub exercises: Vec<ExerciseSpec>,
    pub experiments: Vec<ExperimentSpec>,
    /// Every HTML id handed out so far in the lab page.
    pub ids: BTreeSet<String>,
}

/// Where a piece of Markdown comes from, for error messages and for what it may contain.
pub(crate) struct Source<'a> {
    pub file: &'a Path,
    /// 1-based line of the Markdown's first line in `file`.
    pub first_line: usize,
    /// Whether `figure` / `exercise` blocks are allowed (not inside an exercise's prompt).
    pub blocks: bool,
    /// What the Markdown is, for messages (`"section"`, "the `solution` of exercise `x`"...).
    pub what: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BlockKind {
    Figure,
    Exercise,
    Experiment,
}

fn block_kind(info: &str) -> Option<BlockKind> {
    match info.trim() {
        "figure" => Some(BlockKind::Figure),
        "exercise" => Some(BlockKind::Exercise),
        "experiment" => Some(BlockKind::Experiment),
        _ => None,
    }
}

fn options() -> Options {
    Options::ENABLE_MATH
        | Options::ENABLE_TABLES
        | Options::ENABLE_STRIKETHROUGH
        | Options::ENABLE_SMART_PUNCTUATION
        | Options::ENABLE_FOOTNOTES
}

/// 1-based line of byte `offset` in `text`.
pub(crate) fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes().iter().take(offset).filter(|&&b| b == b'\n').count() + 1
}

/// Renders Markdown to HTML. Returns the HTML and the text of the first heading.
pub(crate) fn render(
    markdown: &str,
    src: &Source<'_>,
    params: &[Param],
    state: &mut LabState,
) -> Result<(String, Option<String>), LabError> {
    let err = |offset: usize, message: String| LabError {
        file: src.file.to_path_buf(),
        line: Some(src.first_line + line_of(markdown, offset) - 1),
        message,
    };

    let mut out: Vec<Event<'_>> = Vec::new();
    // A fenced figure/exercise block being collected: kind, fence offset, body, body offset.
    let mut fence: Option<(BlockKind, usize, String, Option<usize>)> = None;
    let mut in_code = false;
    // Consecutive text events are merged so that `{{name}}` is seen whole.
    let mut text: Option<(usize, String)> = None;
    // Open heading: index of its Start event in `out` and its text so far.
    let mut heading: Option<(usize, String)> = None;
    let mut first_heading: Option<String> = None;

    for (event, range) in Parser::new_ext(markdown, options()).into_offset_iter() {
        if let Some((kind, fence_at, body, body_at)) = &mut fence {
            match event {
                Event::Text(t) => {
                    body_at.get_or_insert(range.start);
                    body.push_str(&t);
                }
                Event::End(TagEnd::CodeBlock) => {
                    let fence_line = src.first_line + line_of(markdown, *fence_at) - 1;
                    let body_line = match body_at {
                        Some(at) => src.first_line + line_of(markdown, *at) - 1,
                        None => fence_line + 1,
                    };
                    let html = super::blocks::render_block(
                        *kind, body, fence_line, body_line, src.file, params, state,
                    )?;
                    out.push(Event::Html(CowStr::from(html)));
                    fence = None;
                }
                _ => {}
            }
            continue;
        }

        if (!matches!(event, Event::Text(_)) || in_code)
            && let Some((at, t)) = text.take()
        {
            push_text(&mut out, at, &t, params, &err)?;
        }

        match event {
            Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info)))
                if block_kind(&info).is_some() =>
            {
                if !src.blocks {
                    return Err(err(
                        range.start,
                        format!("a `{}` block cannot appear inside {}", info.trim(), src.what),
                    ));
                }
                if let Some(kind) = block_kind(&info) {
                    fence = Some((kind, range.start, String::new(), None));
                }
            }
            Event::Start(Tag::CodeBlock(kind)) => {
                in_code = true;
                out.push(Event::Start(Tag::CodeBlock(kind)));
            }
            Event::End(TagEnd::CodeBlock) => {
                in_code = false;
                out.push(Event::End(TagEnd::CodeBlock));
            }
            Event::Text(t) if !in_code => {
                if let Some((_, h)) = &mut heading {
                    h.push_str(&t);
                }
                match &mut text {
                    Some((_, buf)) => buf.push_str(&t),
                    None => text = Some((range.start, t.to_string())),
                }
            }
            Event::Code(c) => {
                if let Some((_, h)) = &mut heading {
                    h.push_str(&c);
                }
                out.push(Event::Code(c));
            }
            // Raw HTML from an author is shown as text: the page allows no inline scripts or
            // styles, and the figures and exercises have their own blocks.
            Event::Html(h) | Event::InlineHtml(h) => out.push(Event::Text(h)),
            Event::InlineMath(m) => {
                let mathml = latex_to_mathml(&m, false).map_err(|e| err(range.start, e))?;
                if let Some((_, h)) = &mut heading {
                    h.push_str(&m);
                }
                out.push(Event::InlineHtml(CowStr::from(mathml)));
            }
            Event::DisplayMath(m) => {
                let mathml = latex_to_mathml(&m, true).map_err(|e| err(range.start, e))?;
                out.push(Event::InlineHtml(CowStr::from(mathml)));
            }
            Event::Start(Tag::Image { .. }) => {
                return Err(err(
                    range.start,
                    "images are not supported: draw with a `figure` block (the page loads \
                     nothing from elsewhere)"
                        .into(),
                ));
            }
            Event::Start(Tag::Link { link_type, dest_url, title, id }) => {
                let scheme = dest_url.split(':').next().unwrap_or("").to_ascii_lowercase();
                if dest_url.contains(':') && !matches!(scheme.as_str(), "http" | "https" | "mailto")
                {
                    return Err(err(
                        range.start,
                        format!("link `{dest_url}` uses a scheme the page does not allow"),
                    ));
                }
                out.push(Event::Start(Tag::Link { link_type, dest_url, title, id }));
            }
            Event::Start(Tag::Heading { level, id, classes, attrs }) => {
                heading = Some((out.len(), String::new()));
                out.push(Event::Start(Tag::Heading { level, id, classes, attrs }));
            }
            Event::End(TagEnd::Heading(level)) => {
                if let Some((at, title)) = heading.take() {
                    let id = unique_id(&mut state.ids, &format!("h-{}", slugify(&title)));
                    if let Some(Event::Start(Tag::Heading { id: slot, .. })) = out.get_mut(at) {
                        *slot = Some(CowStr::from(id));
                    }
                    first_heading.get_or_insert(title.trim().to_string());
                }
                out.push(Event::End(TagEnd::Heading(level)));
            }
            // A table scrolls inside its own box on a narrow screen (the page never scrolls
            // sideways); the box takes the keyboard focus so that it can be scrolled without a
            // pointer, and its header row stays in view.
            Event::Start(Tag::Table(align)) => {
                out.push(Event::Html(CowStr::from(
                    "<div class=\"lb-table-scroll\" role=\"region\" aria-label=\"Table\" tabindex=\"0\">",
                )));
                out.push(Event::Start(Tag::Table(align)));
            }
            Event::End(TagEnd::Table) => {
                out.push(Event::End(TagEnd::Table));
                out.push(Event::Html(CowStr::from("</div>")));
            }
            other => out.push(other),
        }
    }
    if let Some((_, at, _, _)) = fence {
        return Err(err(at, "this block is never closed: end it with a line of ```".into()));
    }
    if let Some((at, t)) = text.take() {
        push_text(&mut out, at, &t, params, &err)?;
    }

    let mut html_out = String::with_capacity(markdown.len() * 3 / 2);
    html::push_html(&mut html_out, out.into_iter());
    Ok((html_out, first_heading))
}

/// Pushes text, turning `{{name}}` into a span that the page fills with the student's value.
fn push_text<'a>(
    out: &mut Vec<Event<'a>>,
    at: usize,
    text: &str,
    params: &[Param],
    err: &dyn Fn(usize, String) -> LabError,
) -> Result<(), LabError> {
    let mut rest = text;
    while let Some(start) = rest.find("{{") {
        let (before, tail) = rest.split_at(start);
        let Some(end) = tail.find("}}") else { break };
        let name = tail.get(2..end).unwrap_or("").trim();
        let Some(p) = params.iter().find(|p| p.name == name) else {
            let known: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
            return Err(err(
                at,
                format!(
                    "`{{{{{name}}}}}` names no parameter of this lab (parameters: {})",
                    if known.is_empty() { "none".to_string() } else { known.join(", ") }
                ),
            ));
        };
        if !before.is_empty() {
            out.push(Event::Text(CowStr::from(before.to_string())));
        }
        out.push(Event::InlineHtml(CowStr::from(format!(
            "<span class=\"lb-param\" data-param=\"{}\">{}</span>",
            escape(&p.name),
            escape(&format_number(p.default))
        ))));
        rest = tail.get(end + 2..).unwrap_or("");
    }
    if !rest.is_empty() {
        out.push(Event::Text(CowStr::from(rest.to_string())));
    }
    Ok(())
}

/// Lowercase ASCII words joined by `-`, for HTML ids.
pub(crate) fn slugify(text: &str) -> String {
    let mut s = String::new();
    for c in text.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('-') && !s.is_empty() {
            s.push('-');
        }
    }
    let s = s.trim_end_matches('-').to_string();
    if s.is_empty() { "section".to_string() } else { s }
}

/// `base`, or `base-2`, `base-3`... whichever is still free; records it.
pub(crate) fn unique_id(ids: &mut BTreeSet<String>, base: &str) -> String {
    let mut id = base.to_string();
    let mut n = 2;
    while ids.contains(&id) {
        id = format!("{base}-{n}");
        n += 1;
    }
    ids.insert(id.clone());
    id
}
