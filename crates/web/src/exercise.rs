//! Exercises: a numeric answer checked against the expected value with the tolerance, or a
//! design checked condition by condition; feedback, the hint after a wrong attempt, and the
//! worked solution after any attempt. Progress is saved as the student works.

use std::cell::RefCell;
use std::rc::Rc;

use loopbook_labs::{CheckSpec, ExerciseSpec, Scalar};
use sim_core::expr::Env;
use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlInputElement};

use crate::dom::{self, Fail, Res};
use crate::plot::format::num;
use crate::state::LabState;
use crate::store::ExerciseProgress;
use loopbook_figures::model::{Expr, Num, parse_answer};

/// The outcome of checking an answer.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// The text is not a number; no attempt is counted.
    Unreadable(String),
    Right,
    Wrong,
    /// A design: each check's label, value (if it could be computed) and pass.
    Design(Vec<(String, Option<f64>, bool)>),
}

/// Checks a single answer: `text` against `answer` evaluated with `env`.
pub fn check_answer(spec: &ExerciseSpec, env: &Env, text: &str) -> Result<Verdict, String> {
    let given = match parse_answer(text) {
        Ok(v) => v,
        Err(e) => return Ok(Verdict::Unreadable(e)),
    };
    let answer = spec.answer.as_deref().ok_or("this exercise has no answer expression")?;
    let expected = Expr::parse(answer)?.number(env)?;
    Ok(if spec.tolerance.accepts(expected, given) { Verdict::Right } else { Verdict::Wrong })
}

/// Checks a design: the inputs' texts by name.
pub fn check_design(
    spec: &ExerciseSpec,
    env: &Env,
    inputs: &[(String, String)],
) -> Result<Verdict, String> {
    let mut env = env.clone();
    for (name, text) in inputs {
        match parse_answer(text) {
            Ok(v) => {
                env.insert(name.clone(), v);
            }
            Err(e) => return Ok(Verdict::Unreadable(format!("{name}: {e}"))),
        }
    }
    let bound = |s: &Option<Scalar>, env: &Env| -> Result<Option<f64>, String> {
        s.as_ref().map(|s| Num::new(s).and_then(|n| n.get(env))).transpose()
    };
    let mut results = Vec::new();
    for c in &spec.checks {
        let value = Expr::parse(&c.value).and_then(|e| e.number(&env)).ok();
        let (lo, hi) = (bound(&c.min, &env)?, bound(&c.max, &env)?);
        let pass = value.is_some_and(|v| CheckSpec::passes(v, lo, hi));
        results.push((c.label.clone(), value, pass));
    }
    Ok(Verdict::Design(results))
}

/// Whether `expr` uses the identifier `name` (not as part of a longer one).
///
/// By bytes rather than `str::match_indices`, whose substring searcher would bring its panic
/// path's text formatting into the lab module (see `Tolerance`'s split).
fn mentions(expr: &str, name: &str) -> bool {
    let (e, n) = (expr.as_bytes(), name.as_bytes());
    let ident = |b: &u8| b.is_ascii_alphanumeric() || *b == b'_';
    !n.is_empty()
        && (0..e.len()).any(|i| {
            e.get(i..).is_some_and(|rest| rest.starts_with(n))
                && !i.checked_sub(1).and_then(|j| e.get(j)).is_some_and(ident)
                && !e.get(i + n.len()).is_some_and(ident)
        })
}

/// An exercise on the page.
pub struct ExerciseWidget {
    spec: ExerciseSpec,
    state: Rc<LabState>,
    root: Element,
    inputs: Vec<(String, HtmlInputElement)>,
    feedback: Element,
    checks: Element,
    reveal: Element,
    hint: Option<Element>,
    solution: Option<Element>,
}

impl std::fmt::Debug for ExerciseWidget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExerciseWidget").field("id", &self.spec.id).finish()
    }
}

impl ExerciseWidget {
    pub fn mount(state: &Rc<LabState>, el: &Element) -> Res<Rc<RefCell<ExerciseWidget>>> {
        let json = el.get_attribute("data-spec").ok_or("the exercise has no data-spec")?;
        let spec: ExerciseSpec =
            crate::json::from_str(&json).map_err(|e| Fail(format!("exercise spec JSON: {e}")))?;
        spec.validate_page().map_err(|e| Fail(e.0))?;
        let hint = el.query_selector(".lb-exercise-hint")?;
        let solution = el.query_selector(".lb-exercise-solution")?;
        let form = dom::el("div", "lb-answer")?;
        let saved = state.progress().exercises.get(&spec.id).cloned().unwrap_or_default();
        let mut inputs = Vec::new();
        let mut add_box = |name: &str, label: &str, unit: &str, value: &str| -> Res<()> {
            let l = dom::el("label", "lb-answer-field")?;
            l.append_child(dom::text_el("span", "lb-label", label)?.as_ref())?;
            let inp = dom::input(&dom::el("input", "lb-answer-input")?)?;
            inp.set_type("text");
            inp.set_attribute("inputmode", "decimal")?;
            inp.set_attribute("autocomplete", "off")?;
            inp.set_attribute("data-name", name)?;
            inp.set_value(value);
            l.append_child(&inp)?;
            if !unit.is_empty() {
                l.append_child(dom::text_el("span", "lb-unit", unit)?.as_ref())?;
            }
            form.append_child(&l)?;
            inputs.push((name.to_string(), inp));
            Ok(())
        };
        if spec.is_design() {
            for i in &spec.inputs {
                let label = if i.label.is_empty() { i.name.clone() } else { i.label.clone() };
                let v = saved.inputs.get(&i.name).cloned().unwrap_or_default();
                add_box(&i.name, &label, &i.unit, &v)?;
            }
        } else {
            add_box("answer", "Your answer", &spec.unit, &saved.answer)?;
        }
        let check = dom::button(
            if spec.is_design() { "Check my design" } else { "Check" },
            "lb-btn lb-check",
        )?;
        form.append_child(&check)?;
        let feedback = dom::el("span", "lb-feedback")?;
        feedback.set_attribute("role", "status")?;
        form.append_child(&feedback)?;
        let checks = dom::el("ul", "lb-checks")?;
        let reveal = dom::button("Show the worked solution", "lb-btn lb-reveal")?;
        dom::set_hidden(&reveal, saved.attempts == 0)?;
        match &hint {
            Some(h) => h.before_with_node_1(&form)?,
            None => match &solution {
                Some(s) => s.before_with_node_1(&form)?,
                None => {
                    el.append_child(&form)?;
                }
            },
        }
        form.after_with_node_1(&checks)?;
        match &solution {
            Some(s) => s.before_with_node_1(&reveal)?,
            None => {
                el.append_child(&reveal)?;
            }
        }
        let this = Rc::new(RefCell::new(ExerciseWidget {
            spec,
            state: state.clone(),
            root: el.clone(),
            inputs,
            feedback,
            checks,
            reveal: reveal.clone(),
            hint,
            solution,
        }));
        if saved.revealed {
            this.borrow().show_solution()?;
        }
        if saved.attempts > 0 {
            // Show the state the student left the exercise in.
            let _ = this.borrow_mut().run_check(false);
        }
        let t = this.clone();
        dom::on(&check, "click", move |_| {
            let _ = t.borrow_mut().run_check(true);
        })?;
        let inputs: Vec<HtmlInputElement> =
            this.borrow().inputs.iter().map(|(_, i)| i.clone()).collect();
        for inp in inputs {
            let t = this.clone();
            dom::on(&inp, "keydown", move |e| {
                if wasm_bindgen::JsCast::dyn_ref::<web_sys::KeyboardEvent>(&e)
                    .is_some_and(|k| k.key() == "Enter")
                {
                    let _ = t.borrow_mut().run_check(true);
                }
            })?;
        }
        let t = this.clone();
        dom::on(&reveal, "click", move |_| {
            let w = t.borrow();
            let _ = w.show_solution();
            w.state.update(|p| p.exercises.entry(w.spec.id.clone()).or_default().revealed = true);
        })?;
        Ok(this)
    }

    fn show_solution(&self) -> Res<()> {
        if let Some(s) = &self.solution {
            dom::set_hidden(s, false)?;
        }
        dom::set_hidden(&self.reveal, true)?;
        self.root.set_attribute("data-revealed", "true")?;
        Ok(())
    }

    fn set_feedback(&self, class: &str, text: &str) -> Res<()> {
        self.feedback.set_class_name(&format!("lb-feedback {class}"));
        self.feedback.set_text_content(Some(text));
        // `strip_prefix`, not `trim_start_matches`: a `&str` pattern there is the substring
        // searcher, whose panic path brings `Debug` escaping into the module.
        self.root.set_attribute("data-result", class.strip_prefix("lb-").unwrap_or(class))?;
        Ok(())
    }

    /// A bench measurement this exercise's answer names that has not been made yet: the names
    /// are those of the page's measurement tables.
    fn missing_measurement(&self) -> Option<String> {
        let answer = self.spec.answer.as_deref()?;
        let doc = self.root.owner_document()?;
        let rows = doc.query_selector_all("tr[data-measurement]").ok()?;
        (0..rows.length())
            .filter_map(|i| rows.get(i))
            .filter_map(|n| {
                wasm_bindgen::JsCast::dyn_into::<Element>(n).ok()?.get_attribute("data-measurement")
            })
            .find(|name| mentions(answer, name) && !self.state.has_measured(name))
    }

    /// Checks what is in the boxes; `count` records an attempt (false when restoring).
    fn run_check(&mut self, count: bool) -> Res<()> {
        let texts: Vec<(String, String)> =
            self.inputs.iter().map(|(n, i)| (n.clone(), i.value())).collect();
        if let Some(name) = self.missing_measurement() {
            self.set_feedback(
                "lb-error",
                &format!(
                    "This exercise compares with your own measurement `{name}`: run its experiment on the bench first."
                ),
            )?;
            return Ok(());
        }
        let env = &self.state.answer_env();
        let verdict = if self.spec.is_design() {
            check_design(&self.spec, env, &texts)
        } else {
            check_answer(&self.spec, env, texts.first().map(|t| t.1.as_str()).unwrap_or(""))
        };
        let verdict = match verdict {
            Ok(v) => v,
            Err(e) => {
                self.set_feedback("lb-error", &format!("This exercise could not be checked: {e}"))?;
                return Ok(());
            }
        };
        self.checks.set_inner_html("");
        let correct = match &verdict {
            Verdict::Unreadable(e) => {
                self.set_feedback("lb-unreadable", &format!("Not a number: {e}"))?;
                return Ok(());
            }
            Verdict::Right => {
                self.set_feedback("lb-right", "✓ Correct.")?;
                true
            }
            Verdict::Wrong => {
                let tol = self.spec.tolerance;
                self.set_feedback(
                    "lb-wrong",
                    &format!("✗ Not quite (the check allows {tol}). Try again."),
                )?;
                false
            }
            Verdict::Design(results) => {
                for (label, value, pass) in results {
                    let v = value.map_or("cannot be computed".to_string(), |v| num(v, 4));
                    let li = dom::text_el(
                        "li",
                        if *pass { "lb-pass" } else { "lb-fail" },
                        &format!("{} {label}: {v}", if *pass { "✓" } else { "✗" }),
                    )?;
                    self.checks.append_child(&li)?;
                }
                let all = results.iter().all(|r| r.2);
                if all {
                    self.set_feedback("lb-right", "✓ Your design meets every requirement.")?;
                } else {
                    self.set_feedback(
                        "lb-wrong",
                        "✗ Not every requirement is met yet. Adjust and check again.",
                    )?;
                }
                all
            }
        };
        if let Some(h) = &self.hint {
            dom::set_hidden(h, correct)?;
        }
        if !self.root.has_attribute("data-revealed") {
            dom::set_hidden(&self.reveal, false)?;
        }
        let answer = self.inputs.first().map(|(_, i)| i.value()).unwrap_or_default();
        let design = self.spec.is_design();
        self.state.update(|p| {
            let e: &mut ExerciseProgress = p.exercises.entry(self.spec.id.clone()).or_default();
            if design {
                // `extend`, not `collect` (see `store::map_of`).
                e.inputs.clear();
                e.inputs.extend(texts);
            } else {
                e.answer = answer;
            }
            if count {
                e.attempts = e.attempts.saturating_add(1);
            }
            e.correct = correct;
        });
        Ok(())
    }

    /// The exercise's id.
    pub fn id(&self) -> &str {
        &self.spec.id
    }

    /// The prompt as plain text, for the exported file
    /// (MathML without its LaTeX annotations, so `$\tau$` reads "τ", not "τ\tau").
    pub fn prompt_text(&self) -> String {
        let Some(copy) = self.prompt_copy() else { return String::new() };
        if let Ok(notes) = dom::query_all(&copy, "annotation, annotation-xml") {
            for n in notes {
                n.remove();
            }
        }
        copy.text_content().unwrap_or_default().split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// A copy of the prompt's rendered HTML (math included), for the report.
    pub fn prompt_copy(&self) -> Option<Element> {
        let p = self.root.query_selector(".lb-exercise-prompt").ok().flatten()?;
        p.clone_node_with_deep(true).ok()?.dyn_into::<Element>().ok()
    }

    /// The spec.
    pub fn spec(&self) -> &ExerciseSpec {
        &self.spec
    }
}

#[cfg(test)]
mod mention_tests {
    use super::mentions;

    #[test]
    fn a_name_is_found_whole() {
        assert!(mentions("15/(1 + K_step_07)", "K_step_07"));
        assert!(mentions("ess_p1", "ess_p1"));
        assert!(!mentions("15/(1 + K_step_07x)", "K_step_07"));
        assert!(!mentions("xK_step_07", "K_step_07"));
        assert!(!mentions("K", ""));
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]
    use super::*;

    fn spec(json: &str) -> ExerciseSpec {
        ExerciseSpec::from_json(json).unwrap()
    }

    #[test]
    fn answers_are_checked_against_the_students_numbers() {
        let s = spec(
            r#"{"id":"tau","prompt":"p","answer":"1/wc","tolerance":"2%","unit":"s","solution":"s"}"#,
        );
        let env: Env = [("wc".to_string(), 14.5)].into_iter().collect();
        assert_eq!(check_answer(&s, &env, "0.069").unwrap(), Verdict::Right);
        assert_eq!(check_answer(&s, &env, "1/14.5").unwrap(), Verdict::Right);
        assert_eq!(check_answer(&s, &env, "0.08").unwrap(), Verdict::Wrong);
        assert!(matches!(check_answer(&s, &env, "tau").unwrap(), Verdict::Unreadable(_)));
        let other: Env = [("wc".to_string(), 20.0)].into_iter().collect();
        assert_eq!(check_answer(&s, &other, "0.069").unwrap(), Verdict::Wrong);
    }

    #[test]
    fn designs_are_checked_condition_by_condition() {
        let s = spec(
            r#"{"id":"d","prompt":"p","solution":"s",
            "inputs":[{"name":"Kp","example":"1"}],
            "checks":[{"label":"stable","value":"pole_real_max(feedback(Kp*2/(s+1), 1))","max":0},
                      {"label":"small error","value":"1/(1 + 2*Kp)","max":"e_max"}]}"#,
        );
        let env: Env = [("e_max".to_string(), 0.1)].into_iter().collect();
        let Verdict::Design(r) = check_design(&s, &env, &[("Kp".into(), "10".into())]).unwrap()
        else {
            panic!()
        };
        assert!(r.iter().all(|c| c.2), "{r:?}");
        let Verdict::Design(r) = check_design(&s, &env, &[("Kp".into(), "1".into())]).unwrap()
        else {
            panic!()
        };
        assert!(r[0].2 && !r[1].2, "{r:?}");
    }
}
