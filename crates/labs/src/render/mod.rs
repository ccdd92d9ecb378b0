//! Reading a lab folder from disk and rendering it to HTML (feature `render`, native only).
//!
//! ```no_run
//! # fn main() -> Result<(), loopbook_labs::render::LabError> {
//! let lab = loopbook_labs::render::render_lab(std::path::Path::new("labs/hexamotor-velocity"))?;
//! println!("{}: {} figures, {} exercises", lab.title(), lab.figures.len(), lab.exercises.len());
//! let page_body = lab.article_html();
//! # let _ = page_body; Ok(()) }
//! ```
//!
//! The HTML contains no `<script>` and no `style=` attribute: figures and exercises are
//! placeholders that carry their spec as JSON in `data-spec`, and the web crate brings them to
//! life. Math is MathML.

mod blocks;
mod form;
pub mod html;
mod markdown;
pub mod math;

use crate::scalar::format_number;
use crate::{ExerciseSpec, ExperimentSpec, FigureSpec, Lab, Param, is_block_id};
use html::escape;
use markdown::{LabState, Source};
use std::fmt;
use std::path::{Path, PathBuf};

/// A problem in a lab, located for its author: file, line (when known) and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabError {
    /// The file at fault.
    pub file: PathBuf,
    /// 1-based line in that file.
    pub line: Option<usize>,
    /// What is wrong, and what to write instead.
    pub message: String,
}

impl fmt::Display for LabError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.file.display(), self.message),
            None => write!(f, "{}: {}", self.file.display(), self.message),
        }
    }
}

impl std::error::Error for LabError {}

/// One Markdown section file, rendered.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RenderedSection {
    /// The file name as listed in the manifest.
    pub file: String,
    /// HTML id of the section element (`sec-<file stem>`).
    pub id: String,
    /// Text of the section's first heading (empty if it has none).
    pub title: String,
    /// The section's HTML.
    pub html: String,
}

/// A lab rendered to HTML, with its specs collected.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedLab {
    /// The manifest (with `slug` filled in from the folder name).
    pub lab: Lab,
    /// The sections in reading order.
    pub sections: Vec<RenderedSection>,
    /// Every figure block, in page order.
    pub figures: Vec<FigureSpec>,
    /// Every exercise block, in page order.
    pub exercises: Vec<ExerciseSpec>,
    /// Every experiment block, in page order.
    pub experiments: Vec<ExperimentSpec>,
}

impl RenderedLab {
    /// The lab's title.
    pub fn title(&self) -> &str {
        &self.lab.title
    }

    /// The folder name.
    pub fn slug(&self) -> &str {
        &self.lab.slug
    }

    /// The parameters.
    pub fn params(&self) -> &[Param] {
        &self.lab.params
    }

    /// The parameter table: name, meaning, value (a `lb-param` span the page fills with the
    /// student's variant), unit and variant range. Empty when the lab has no parameters.
    pub fn param_table_html(&self) -> String {
        if self.lab.params.is_empty() {
            return String::new();
        }
        let mut s = String::from(
            "<details class=\"lb-param-table\"><summary>Parameters of this lab</summary>\
             <div class=\"lb-table-scroll\" role=\"region\" aria-label=\"Parameters\" tabindex=\"0\"><table>\
             <thead><tr><th>Name</th><th>Meaning</th><th>Value</th><th>Unit</th>\
             <th>Varies per student</th></tr></thead><tbody>",
        );
        for p in &self.lab.params {
            let range = p.variant.map_or_else(
                || "no".to_string(),
                |[lo, hi]| format!("{} to {}", format_number(lo), format_number(hi)),
            );
            s.push_str(&format!(
                "<tr data-param=\"{n}\"><td><code>{n}</code></td><td>{}</td><td><span \
                 class=\"lb-param\" data-param=\"{n}\">{}</span></td><td>{}</td><td>{}</td></tr>",
                escape(&p.label),
                escape(&format_number(p.default)),
                escape(&p.unit),
                escape(&range),
                n = escape(&p.name),
            ));
        }
        s.push_str("</tbody></table></div></details>\n");
        s
    }

    /// The whole lab as one `<article>`: header, parameter table, sections.
    ///
    /// The article carries `data-lab` (slug), `data-params` (the parameters as JSON, with their
    /// variant ranges, for the page to apply a student ID; their labels and units are in the
    /// parameter table and stay out of it), on the workbench `data-workbench`, and on a lab with
    /// a bench `data-bench` (its name).
    pub fn article_html(&self) -> String {
        let page_params: Vec<Param> = self
            .lab
            .params
            .iter()
            .map(|p| Param { unit: String::new(), label: String::new(), ..p.clone() })
            .collect();
        let params_json = serde_json::to_string(&page_params).unwrap_or_default();
        let mut s = format!(
            "<article class=\"lb-lab\" id=\"lab-{slug}\" data-lab=\"{slug}\" data-params=\"{}\"",
            escape(&params_json),
            slug = escape(&self.lab.slug),
        );
        if let Some(w) = &self.lab.workbench {
            let json = serde_json::to_string(w).unwrap_or_default();
            s.push_str(&format!(" data-workbench=\"{}\"", escape(&json)));
        }
        if let Some(b) = &self.lab.bench {
            s.push_str(&format!(" data-bench=\"{}\"", escape(b)));
        }
        s.push_str(">\n<header class=\"lb-lab-header\"><h1>");
        s.push_str(&escape(&self.lab.title));
        s.push_str("</h1>");
        if !self.lab.summary.trim().is_empty() {
            s.push_str(&format!("<p class=\"lb-summary\">{}</p>", escape(self.lab.summary.trim())));
        }
        s.push_str("</header>\n");
        if self.lab.bench.is_some() {
            s.push_str(BENCH_BAR);
        }
        s.push_str(&self.param_table_html());
        for sec in &self.sections {
            s.push_str(&format!(
                "<section class=\"lb-section\" id=\"{}\" data-file=\"{}\">\n{}</section>\n",
                escape(&sec.id),
                escape(&sec.file),
                sec.html
            ));
        }
        s.push_str("</article>\n");
        s
    }
}

fn read(path: &Path) -> Result<String, LabError> {
    std::fs::read_to_string(path).map_err(|e| LabError {
        file: path.to_path_buf(),
        line: None,
        message: format!("cannot read the file: {e}"),
    })
}

/// Reads and checks `dir/lab.toml`.
pub fn load_manifest(dir: &Path) -> Result<Lab, LabError> {
    let path = dir.join("lab.toml");
    let text = read(&path)?;
    let at = |line: Option<usize>, message: String| LabError { file: path.clone(), line, message };
    let mut lab: Lab = toml::from_str(&text).map_err(|e| {
        let line = e.span().map(|s| markdown::line_of(&text, s.start));
        at(line, format!("manifest: {}", e.message().trim()))
    })?;
    let folder = dir.file_name().and_then(|n| n.to_str()).unwrap_or("").to_string();
    if !is_block_id(&folder) {
        return Err(at(
            None,
            format!("the lab folder name `{folder}` must be lowercase letters, digits and `-`"),
        ));
    }
    if !lab.slug.is_empty() && lab.slug != folder {
        return Err(at(
            None,
            format!("`slug = \"{}\"` differs from the folder name `{folder}`", lab.slug),
        ));
    }
    lab.slug = folder;
    lab.validate().map_err(|e| at(None, format!("manifest: {}", e.0)))?;
    Ok(lab)
}

/// Renders one lab folder: `dir/lab.toml` and the Markdown files it lists.
pub fn render_lab(dir: &Path) -> Result<RenderedLab, LabError> {
    let lab = load_manifest(dir)?;
    let mut state = LabState::default();
    let mut sections = Vec::new();
    for file in &lab.sections {
        let path = dir.join(file);
        let text = read(&path)?;
        let stem = file.trim_end_matches(".md");
        let id = markdown::unique_id(&mut state.ids, &format!("sec-{}", markdown::slugify(stem)));
        let src = Source { file: &path, first_line: 1, blocks: true, what: "a section".into() };
        let (html, title) = markdown::render(&text, &src, &lab.params, &mut state)?;
        sections.push(RenderedSection {
            file: file.clone(),
            id,
            title: title.unwrap_or_default(),
            html,
        });
    }
    let editable = state.figures.iter().any(|f| f.editable);
    if editable && lab.workbench.is_none() {
        return Err(LabError {
            file: dir.join("lab.toml"),
            line: None,
            message: "a figure is `editable` but the manifest has no `[workbench]` table with \
                      the starting `expression`"
                .into(),
        });
    }
    if !state.experiments.is_empty() && lab.bench.is_none() {
        return Err(LabError {
            file: dir.join("lab.toml"),
            line: None,
            message: "the lab has `experiment` blocks but the manifest names no `bench` \
                      (e.g. `bench = \"hexamotor\"`) for them to run on"
                .into(),
        });
    }
    Ok(RenderedLab {
        lab,
        sections,
        figures: state.figures,
        exercises: state.exercises,
        experiments: state.experiments,
    })
}

/// The bench bar of a lab with experiments, as the page has it before the bench module loads:
/// the ways to connect (`main.js` loads the module on a click and hands it the choice; when
/// the browser already allows this site a port, it offers that one without the chooser and
/// shows the "another port" button), the Arduino's baud rate (1200 is never offered: it
/// reboots SAMD boards into their bootloader), why the Arduino cannot be used in a browser
/// without Web Serial, and the recordings kept in this browser (`www/recordings.js` opens the
/// list).
const BENCH_BAR: &str = "<section class=\"lb-bench-bar\" aria-label=\"Lab bench\">\
<span class=\"lb-bench-title\">Lab bench</span>\
<button type=\"button\" class=\"lb-btn\" data-bench-connect=\"virtual\">Use the virtual bench</button>\
<button type=\"button\" class=\"lb-btn\" data-bench-connect=\"serial\">Connect the Arduino</button>\
<button type=\"button\" class=\"lb-btn\" data-bench-connect=\"serial\" data-choose=\"true\" hidden>Another port…</button>\
<label class=\"lb-bench-baud\">baud <select data-bench-baud=\"\">\
<option value=\"115200\" selected>115200</option><option value=\"250000\">250000</option>\
<option value=\"500000\">500000</option><option value=\"1000000\">1000000</option></select></label>\
<button type=\"button\" class=\"lb-btn\" data-bench-library aria-expanded=\"false\" aria-controls=\"lb-recordings\">Recordings</button>\
<span class=\"lb-bench-state\" data-state=\"idle\">not connected: the experiments below run on a connected bench</span>\
<p class=\"lb-bench-noserial\" hidden>This browser has no Web Serial: to use the Arduino, \
open this page in a Chromium-based browser (Chrome, Edge). The virtual bench works everywhere.</p>\
</section>\n";

/// The lab folders under `root` (sub-folders holding a `lab.toml`), sorted by name.
pub fn lab_dirs(root: &Path) -> Result<Vec<PathBuf>, LabError> {
    let entries = std::fs::read_dir(root).map_err(|e| LabError {
        file: root.to_path_buf(),
        line: None,
        message: format!("cannot list the labs folder: {e}"),
    })?;
    let mut dirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("lab.toml").is_file())
        .collect();
    dirs.sort();
    Ok(dirs)
}

/// Renders every lab under `root`, ordered by the manifests' `order`, then slug.
pub fn render_labs(root: &Path) -> Result<Vec<RenderedLab>, LabError> {
    let mut labs = lab_dirs(root)?.iter().map(|d| render_lab(d)).collect::<Result<Vec<_>, _>>()?;
    labs.sort_by(|a, b| a.lab.order.cmp(&b.lab.order).then_with(|| a.lab.slug.cmp(&b.lab.slug)));
    Ok(labs)
}

#[cfg(test)]
mod tests;
