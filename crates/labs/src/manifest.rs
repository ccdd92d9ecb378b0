//! The lab manifest (`lab.toml`) and its parameters.

use crate::SpecError;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// A lab: the contents of `labs/<slug>/lab.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lab {
    /// The folder name. Filled in by the loader; a manifest may omit it.
    #[serde(default)]
    pub slug: String,
    /// Page title.
    pub title: String,
    /// One or two sentences for the table of contents.
    #[serde(default)]
    pub summary: String,
    /// Position in the site's table of contents (ascending; ties sorted by slug).
    #[serde(default)]
    pub order: i64,
    /// The Markdown section files, in reading order, relative to the lab folder.
    pub sections: Vec<String>,
    /// Named numbers available to every expression of the lab.
    #[serde(default)]
    pub params: Vec<Param>,
    /// Present on the self-study workbench page only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub workbench: Option<Workbench>,
    /// The bench the lab's `experiment` blocks run on (`"hexamotor"`); such a page gets the
    /// bench bar (connect, armed state, Stop).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bench: Option<String>,
    /// Whether the contents page and the navigation list the lab among the labs (`true` when
    /// omitted). The bench page (`labs/bench/`) is reached by its own link instead.
    #[serde(default = "listed", skip_serializing_if = "is_listed")]
    pub listed: bool,
}

fn listed() -> bool {
    true
}

fn is_listed(listed: &bool) -> bool {
    *listed
}

/// The benches a lab may name: the rigs the firmware and the virtual bench know.
pub const BENCHES: [&str; 1] = ["hexamotor"];

/// A named number of a lab, optionally varied per student.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Param {
    /// Identifier used in expressions and in `{{name}}` references in the Markdown.
    pub name: String,
    /// The value used when no student ID is given.
    pub default: f64,
    /// Unit as shown to the student, e.g. `"rad/s/V"`; empty for a pure number.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub unit: String,
    /// What the parameter is, for the parameter table.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub label: String,
    /// Range `[lo, hi]` that per-student variants are drawn from (see [`crate::variant`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<[f64; 2]>,
    /// Grid that variant values are rounded to; without it they keep 3 significant digits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
}

/// Settings of the workbench page: the expression box that the figures marked `editable`
/// follow.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Workbench {
    /// The expression shown in the box when the page opens.
    pub expression: String,
    /// Label of the expression box.
    #[serde(default)]
    pub label: String,
}

impl Param {
    /// Checks the parameter on its own.
    pub fn validate(&self) -> Result<(), SpecError> {
        if let Some(problem) = crate::name_problem("parameter", &self.name) {
            return Err(SpecError::new(problem));
        }
        if !self.default.is_finite() {
            return Err(SpecError::new(format!(
                "parameter `{}` has a non-finite default",
                self.name
            )));
        }
        if let Some(step) = self.step
            && !(step.is_finite() && step > 0.0)
        {
            return Err(SpecError::new(format!(
                "parameter `{}`: `step` must be a positive number",
                self.name
            )));
        }
        if let Some([lo, hi]) = self.variant {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(SpecError::new(format!(
                    "parameter `{}`: `variant = [lo, hi]` needs finite numbers with lo < hi",
                    self.name
                )));
            }
            if !(lo <= self.default && self.default <= hi) {
                return Err(SpecError::new(format!(
                    "parameter `{}`: the default {} lies outside its variant range [{lo}, {hi}]",
                    self.name, self.default
                )));
            }
        }
        Ok(())
    }
}

impl Lab {
    /// Parses a manifest from JSON (the form the web crate receives).
    pub fn from_json(json: &str) -> Result<Lab, SpecError> {
        serde_json::from_str(json).map_err(|e| SpecError::new(format!("lab manifest JSON: {e}")))
    }

    /// The manifest as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Checks the manifest: a title, at least one section, valid and unique parameters.
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.title.trim().is_empty() {
            return Err(SpecError::new("the manifest needs a non-empty `title`"));
        }
        if self.sections.is_empty() {
            return Err(SpecError::new(
                "the manifest needs `sections = [\"01-intro.md\", ...]` listing the Markdown files",
            ));
        }
        let mut seen = BTreeSet::new();
        for s in &self.sections {
            if s.contains("..") || s.starts_with('/') || !s.ends_with(".md") {
                return Err(SpecError::new(format!(
                    "section `{s}` must be a `.md` file inside the lab folder"
                )));
            }
            if !seen.insert(s.as_str()) {
                return Err(SpecError::new(format!("section `{s}` is listed twice")));
            }
        }
        let mut names = BTreeSet::new();
        for p in &self.params {
            p.validate()?;
            if !names.insert(p.name.as_str()) {
                return Err(SpecError::new(format!("parameter `{}` is declared twice", p.name)));
            }
        }
        if let Some(w) = &self.workbench
            && w.expression.trim().is_empty()
        {
            return Err(SpecError::new("`workbench.expression` must not be empty"));
        }
        if let Some(b) = &self.bench
            && !BENCHES.contains(&b.as_str())
        {
            return Err(SpecError::new(format!(
                "`bench = \"{b}\"` is not a bench Loopbook knows (it knows: {})",
                BENCHES.join(", ")
            )));
        }
        Ok(())
    }

    /// The parameter called `name`.
    pub fn param(&self, name: &str) -> Option<&Param> {
        self.params.iter().find(|p| p.name == name)
    }

    /// Every parameter's value: the defaults, or the variant of `student_id` when one is given
    /// (see [`crate::variant::param_values`]).
    pub fn param_values(&self, student_id: Option<&str>) -> BTreeMap<String, f64> {
        crate::variant::param_values(&self.params, student_id)
    }
}
