//! Exercise blocks: a numeric answer checked against an expression, or a design checked by
//! conditions.

use crate::{Scalar, SpecError, Tolerance, is_block_id};
use serde::{Deserialize, Serialize};

/// An exercise block.
///
/// Two forms:
/// - **answer**: the student types one number; it is accepted when [`Tolerance::accepts`] the
///   value of `answer` evaluated with the lab's parameters (the student's variant);
/// - **design**: the student types the values of `inputs` (e.g. gains); each `checks` entry is
///   an expression over the parameters and the inputs that must land in `[min, max]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExerciseSpec {
    /// Unique within the lab; the element id is `ex-<id>` and progress is stored under it.
    pub id: String,
    /// The question, Markdown with `$math$`. (Required: see [`ExerciseSpec::validate`].)
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub prompt: String,
    /// Answer form: the expected value as an expression over the parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub answer: Option<String>,
    /// Answer form: how close the student must be (default `"2%"`).
    #[serde(default)]
    pub tolerance: Tolerance,
    /// Unit of the answer, shown next to the box; empty for a pure number.
    #[serde(default)]
    pub unit: String,
    /// Shown after a wrong attempt. Markdown.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub hint: String,
    /// Worked solution, revealed after an attempt. Markdown with math. (Required.)
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub solution: String,
    /// Design form: the numbers the student enters.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<InputSpec>,
    /// Design form: the conditions the entered numbers must meet.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub checks: Vec<CheckSpec>,
}

/// One number a student enters in a design exercise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// Variable name in the checks (shadows a parameter of the same name).
    pub name: String,
    /// Label next to the box (Unicode allowed).
    #[serde(default)]
    pub label: String,
    /// Unit next to the box.
    #[serde(default)]
    pub unit: String,
    /// A value that passes every check, as an expression over the parameters: it proves the
    /// design is possible for every variant, and the worked solution can quote it.
    pub example: String,
}

/// One condition of a design exercise: `min ≤ value ≤ max`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckSpec {
    /// What is checked, shown with a tick or a cross, e.g. `"overshoot ≤ 15 %"`.
    pub label: String,
    /// Expression over the parameters and the inputs.
    pub value: String,
    /// Lower bound (inclusive), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<Scalar>,
    /// Upper bound (inclusive), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<Scalar>,
}

impl CheckSpec {
    /// Whether `value` passes, given the evaluated bounds. A non-finite value never passes.
    pub fn passes(value: f64, min: Option<f64>, max: Option<f64>) -> bool {
        value.is_finite() && min.is_none_or(|m| value >= m) && max.is_none_or(|m| value <= m)
    }
}

impl ExerciseSpec {
    /// Parses an exercise spec from JSON (the `data-spec` attribute) and validates it.
    pub fn from_json(json: &str) -> Result<ExerciseSpec, SpecError> {
        let spec: ExerciseSpec = serde_json::from_str(json)
            .map_err(|e| SpecError::new(format!("exercise spec JSON: {e}")))?;
        spec.validate()?;
        Ok(spec)
    }

    /// The spec as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Whether this is the design form (inputs and checks) rather than a single answer.
    pub fn is_design(&self) -> bool {
        self.answer.is_none()
    }

    /// Every expression with the field it came from, for evaluation checks.
    pub fn expressions(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        if let Some(a) = &self.answer {
            out.push(("answer".to_string(), a.clone()));
        }
        for i in &self.inputs {
            out.push((format!("inputs.{}.example", i.name), i.example.clone()));
        }
        for (k, c) in self.checks.iter().enumerate() {
            out.push((format!("checks[{k}].value"), c.value.clone()));
            for (b, s) in [("min", &c.min), ("max", &c.max)] {
                if let Some(Scalar::Expr(e)) = s {
                    out.push((format!("checks[{k}].{b}"), e.clone()));
                }
            }
        }
        out
    }

    /// The spec as the page carries it in `data-spec`: the prompt, hint and solution are on the
    /// page already as HTML, so the JSON leaves them out.
    pub fn page_json(&self) -> String {
        let page = ExerciseSpec {
            prompt: String::new(),
            hint: String::new(),
            solution: String::new(),
            ..self.clone()
        };
        page.to_json()
    }

    /// Checks the spec on its own, as written in a lab.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.validate_page()?;
        let err = |m: &str| Err(SpecError::new(format!("exercise `{}`: {m}", self.id)));
        if self.prompt.trim().is_empty() {
            return err("needs a `prompt`");
        }
        if self.solution.trim().is_empty() {
            return err("needs a worked `solution`");
        }
        Ok(())
    }

    /// Checks what the page needs to check answers: everything but the texts, which a
    /// [`page_json`](Self::page_json) spec does not carry.
    pub fn validate_page(&self) -> Result<(), SpecError> {
        let err = |m: String| Err(SpecError::new(format!("exercise `{}`: {m}", self.id)));
        if !is_block_id(&self.id) {
            return Err(SpecError::new(format!(
                "exercise id `{}` must be lowercase letters, digits and `-`, starting with a \
                 letter",
                self.id
            )));
        }
        match (&self.answer, self.inputs.is_empty(), self.checks.is_empty()) {
            (Some(a), true, true) => {
                if a.trim().is_empty() {
                    return err("`answer` is an empty expression".into());
                }
            }
            (Some(_), _, _) => {
                return err("give either `answer` (one number) or `inputs` with `checks` (a \
                            design), not both"
                    .into());
            }
            (None, false, false) => {}
            (None, _, _) => {
                return err(
                    "needs `answer = \"...\"`, or both `inputs` and `checks` for a design \
                            exercise"
                        .into(),
                );
            }
        }
        // A few inputs: a quadratic check for repeats, no set (see `FigureSpec::validate`).
        for (k, i) in self.inputs.iter().enumerate() {
            if let Some(problem) = crate::name_problem("input", &i.name) {
                return err(problem);
            }
            if self.inputs.iter().take(k).any(|o| o.name == i.name) {
                return err(format!("input `{}` is declared twice", i.name));
            }
            if i.example.trim().is_empty() {
                return err(format!(
                    "input `{}` needs an `example` that passes the checks",
                    i.name
                ));
            }
        }
        for c in &self.checks {
            if c.label.trim().is_empty() || c.value.trim().is_empty() {
                return err("every check needs a `label` and a `value` expression".into());
            }
            if c.min.is_none() && c.max.is_none() {
                return err(format!("check `{}` needs `min`, `max` or both", c.label));
            }
            for (b, s) in [("min", &c.min), ("max", &c.max)] {
                if let Some(s) = s {
                    s.check(b).or_else(|e| err(format!("check `{}`: {}", c.label, e.0)))?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn answer_form() {
        let e = ExerciseSpec::from_json(
            r#"{"id":"tau","prompt":"p","answer":"1/wc","tolerance":"2%","unit":"s",
                "solution":"s"}"#,
        )
        .unwrap();
        assert!(!e.is_design());
        assert_eq!(e.tolerance, Tolerance::percent(2.0));
        let back = ExerciseSpec::from_json(&e.to_json()).unwrap();
        assert_eq!(back, e);
    }

    #[test]
    fn page_json_leaves_the_texts_to_the_page() {
        let e = ExerciseSpec::from_json(
            r#"{"id":"tau","prompt":"What is $\\tau$?","answer":"1/wc","unit":"s",
                "hint":"Use the cutoff.","solution":"tau = 1/wc"}"#,
        )
        .unwrap();
        let json = e.page_json();
        for text in ["prompt", "hint", "solution", "Use the cutoff"] {
            assert!(!json.contains(text), "{json}");
        }
        let page: ExerciseSpec = serde_json::from_str(&json).unwrap();
        page.validate_page().unwrap();
        assert_eq!((page.answer.as_deref(), page.unit.as_str()), (Some("1/wc"), "s"));
        assert_eq!(page.tolerance, e.tolerance);
        // A spec as written must still have its texts.
        assert!(page.validate().unwrap_err().0.contains("prompt"));
        assert!(ExerciseSpec::from_json(&json).is_err());
    }

    #[test]
    fn default_tolerance_is_two_percent() {
        let e = ExerciseSpec::from_json(r#"{"id":"a","prompt":"p","answer":"1","solution":"s"}"#)
            .unwrap();
        assert_eq!(e.tolerance, Tolerance::percent(2.0));
    }

    #[test]
    fn design_form_needs_inputs_and_checks() {
        let ok = r#"{"id":"d","prompt":"p","solution":"s",
            "inputs":[{"name":"Kp","example":"1"}],
            "checks":[{"label":"stable","value":"-1","max":0}]}"#;
        assert!(ExerciseSpec::from_json(ok).unwrap().is_design());
        let no_checks = r#"{"id":"d","prompt":"p","solution":"s",
            "inputs":[{"name":"Kp","example":"1"}]}"#;
        assert!(ExerciseSpec::from_json(no_checks).is_err());
        let both = r#"{"id":"d","prompt":"p","solution":"s","answer":"1",
            "inputs":[{"name":"Kp","example":"1"}],
            "checks":[{"label":"stable","value":"-1","max":0}]}"#;
        assert!(ExerciseSpec::from_json(both).is_err());
        let twice = r#"{"id":"d","prompt":"p","solution":"s",
            "inputs":[{"name":"Kp","example":"1"},{"name":"Ki","example":"1"},
                      {"name":"Kp","example":"2"}],
            "checks":[{"label":"stable","value":"-1","max":0}]}"#;
        let e = ExerciseSpec::from_json(twice).unwrap_err().0;
        assert!(e.contains("input `Kp` is declared twice"), "{e}");
    }

    #[test]
    fn check_bounds() {
        assert!(CheckSpec::passes(10.0, None, Some(15.0)));
        assert!(!CheckSpec::passes(16.0, None, Some(15.0)));
        assert!(CheckSpec::passes(0.5, Some(0.5), Some(0.5)));
        assert!(!CheckSpec::passes(f64::NAN, None, None));
    }
}
