//! The state every widget of a lab page shares: which lab, the numbers in use, who the student
//! is, their saved work and the workbench's system. No DOM: widgets get an `Rc<LabState>` (not
//! the page and its widget list), and saving goes through the function the page hands in, so
//! the state is built and tested without a browser.

use std::cell::{Ref, RefCell};

use loopbook_figures::model::Expr;
use loopbook_labs::Param;
use sim_core::expr::Env;

use crate::store::LabProgress;

/// Writes a lab's progress somewhere (localStorage on the page).
pub type Saver = Box<dyn Fn(&str, &LabProgress)>;

/// What the widgets of one lab page read and write.
pub struct LabState {
    /// The lab's folder name, the key of its saved progress.
    pub slug: String,
    /// The page's title.
    pub title: String,
    /// The lab's parameters, as the manifest declares them.
    pub params: Vec<Param>,
    /// The parameter values in use: the defaults, or the student's variant.
    pub values: Env,
    /// The student ID the numbers were drawn for, empty for the defaults.
    pub student: String,
    progress: RefCell<LabProgress>,
    workbench: RefCell<Option<Expr>>,
    /// What the lab's bench has measured (kept by the bench module, read from storage).
    measured: RefCell<Env>,
    save: Saver,
}

impl std::fmt::Debug for LabState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LabState")
            .field("slug", &self.slug)
            .field("student", &self.student)
            .finish()
    }
}

impl LabState {
    /// The state of a lab page, with the progress loaded for it and the function that saves.
    pub fn new(
        slug: String,
        title: String,
        params: Vec<Param>,
        student: String,
        progress: LabProgress,
        save: Saver,
    ) -> Self {
        let values = loopbook_labs::variant::param_values(
            &params,
            (!student.is_empty()).then_some(student.as_str()),
        );
        LabState {
            slug,
            title,
            params,
            values,
            student,
            progress: RefCell::new(progress),
            workbench: RefCell::new(None),
            measured: RefCell::new(Env::new()),
            save,
        }
    }

    /// The saved work, to read.
    pub fn progress(&self) -> Ref<'_, LabProgress> {
        self.progress.borrow()
    }

    /// Changes the saved work with `f`, then saves it.
    pub fn update(&self, f: impl FnOnce(&mut LabProgress)) {
        f(&mut self.progress.borrow_mut());
        (self.save)(&self.slug, &self.progress.borrow());
    }

    /// Replaces the bench's measurements (on loading the page, and each time the bench
    /// measures).
    pub fn set_measured(&self, m: Env) {
        *self.measured.borrow_mut() = m;
    }

    /// Whether the bench has measured `name`.
    pub fn has_measured(&self, name: &str) -> bool {
        self.measured.borrow().contains_key(name)
    }

    /// The values an answer is checked with: the parameters in use and the bench's
    /// measurements, so that an exercise can compare a student's numbers with their own data.
    pub fn answer_env(&self) -> Env {
        let mut env = self.values.clone();
        env.extend(self.measured.borrow().iter().map(|(k, v)| (k.clone(), *v)));
        env
    }

    /// Whether some parameter has per-student numbers.
    pub fn has_variants(&self) -> bool {
        self.params.iter().any(|p| p.variant.is_some())
    }

    /// The workbench's current system, when the page has the box and it holds one.
    pub fn workbench(&self) -> Option<Expr> {
        self.workbench.borrow().clone()
    }

    /// Sets the workbench's system and saves its text.
    #[cfg_attr(not(feature = "workbench"), allow(dead_code))]
    pub fn set_workbench(&self, expr: Expr, src: &str) {
        *self.workbench.borrow_mut() = Some(expr);
        self.update(|p| p.workbench = src.to_string());
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use std::rc::Rc;

    fn param(name: &str, default: f64, variant: Option<(f64, f64)>) -> Param {
        let json = match variant {
            Some((lo, hi)) => {
                format!(r#"{{"name":"{name}","default":{default},"variant":[{lo},{hi}]}}"#)
            }
            None => format!(r#"{{"name":"{name}","default":{default}}}"#),
        };
        crate::json::from_str(&json).unwrap()
    }

    type Saved = Rc<RefCell<Vec<(String, LabProgress)>>>;

    fn recorder() -> (Saved, Saver) {
        let saved = Rc::new(RefCell::new(Vec::new()));
        let s = saved.clone();
        (
            saved,
            Box::new(move |slug: &str, p: &LabProgress| {
                s.borrow_mut().push((slug.to_string(), p.clone()))
            }),
        )
    }

    #[test]
    fn every_change_is_saved_under_the_lab() {
        let (saved, save) = recorder();
        let st = LabState::new(
            "hexamotor-velocity".into(),
            "t".into(),
            vec![param("K", 2.42, None)],
            String::new(),
            LabProgress::default(),
            save,
        );
        assert_eq!(st.values["K"], 2.42);
        assert!(!st.has_variants());
        st.update(|p| p.workbench = "1/(s+1)".into());
        let expr = Expr::parse("2/(s+1)").unwrap();
        st.set_workbench(expr, "2/(s+1)");
        let saved = saved.borrow();
        assert_eq!(saved.len(), 2);
        assert!(saved.iter().all(|(slug, _)| slug == "hexamotor-velocity"));
        assert_eq!(saved[0].1.workbench, "1/(s+1)");
        assert_eq!(saved[1].1.workbench, "2/(s+1)");
        assert_eq!(st.progress().workbench, "2/(s+1)");
        assert!(st.workbench().is_some());
        // Measurements join the values answers are checked with.
        assert!(!st.has_measured("V_dead_pos"));
        st.set_measured([("V_dead_pos".to_string(), 0.34)].into_iter().collect());
        assert!(st.has_measured("V_dead_pos"));
        let env = st.answer_env();
        assert_eq!((env["K"], env["V_dead_pos"]), (2.42, 0.34));
    }

    #[test]
    fn a_student_id_draws_that_students_numbers() {
        let make = |id: &str| {
            let (_, save) = recorder();
            LabState::new(
                "l".into(),
                "t".into(),
                vec![param("K", 2.0, Some((1.0, 3.0)))],
                id.into(),
                LabProgress::default(),
                save,
            )
        };
        let default = make("");
        assert_eq!(default.values["K"], 2.0);
        assert!(default.has_variants());
        let a = make("s1234567");
        let again = make("s1234567");
        assert_eq!(a.values["K"], again.values["K"]);
        assert!((1.0..=3.0).contains(&a.values["K"]));
    }
}
