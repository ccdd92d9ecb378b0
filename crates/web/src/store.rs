//! Progress in localStorage: the student ID, each lab's answers and each figure's settings.
//!
//! Keys: `loopbook:v1:student` (the ID, shared by every lab) and `loopbook:v1:lab:<slug>` (a
//! [`LabProgress`] as JSON). Storage can be missing or full (private windows, quotas): reading
//! then gives defaults and writing reports nothing, so the page keeps working without it.

use std::collections::BTreeMap;

use crate::json::{Fields, FromJson, Value};

const PREFIX: &str = "loopbook:v1:";

/// A map of the stored kind from name–value pairs (later pairs win, as with `collect`).
///
/// Built with `extend` rather than `collect`: collecting into a `BTreeMap` sorts a vector
/// first, and each collect site compiles its own copy of the stable sort into the wasm module.
pub fn map_of<V>(pairs: impl IntoIterator<Item = (String, V)>) -> BTreeMap<String, V> {
    let mut map = BTreeMap::new();
    map.extend(pairs);
    map
}

/// What a student did with one exercise.
///
/// Stored as serde's derive wrote it, every field optional on reading; the serde derive is
/// kept for the tests, which hold the page's reader and writer to that format.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(test, derive(serde::Serialize, serde::Deserialize), serde(default))]
pub struct ExerciseProgress {
    /// The text in the answer box (answer form), as typed.
    pub answer: String,
    /// The numbers typed in the boxes (design form), by input name.
    pub inputs: BTreeMap<String, String>,
    /// How many times the student pressed "Check".
    pub attempts: u32,
    /// Whether the last check passed.
    pub correct: bool,
    /// Whether the worked solution was opened.
    pub revealed: bool,
}

crate::json::json_object!(ExerciseProgress { answer, inputs, attempts, correct, revealed });

impl FromJson for ExerciseProgress {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let p = ExerciseProgress {
            answer: f.or_default("answer"),
            inputs: f.or_default("inputs"),
            attempts: f.or_default("attempts"),
            correct: f.or_default("correct"),
            revealed: f.or_default("revealed"),
        };
        // Progress ignores what it does not know (serde's default).
        f.finish(false)?;
        Ok(p)
    }
}

/// Everything saved for one lab (stored as serde wrote it, like [`ExerciseProgress`]).
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(test, derive(serde::Serialize, serde::Deserialize), serde(default))]
pub struct LabProgress {
    pub exercises: BTreeMap<String, ExerciseProgress>,
    /// Slider values by figure id, then slider name.
    pub sliders: BTreeMap<String, BTreeMap<String, f64>>,
    /// Rows of frequency tables by figure id (rad/s).
    pub rows: BTreeMap<String, Vec<f64>>,
    /// The workbench's expression.
    #[cfg_attr(test, serde(skip_serializing_if = "String::is_empty"))]
    pub workbench: String,
}

crate::json::json_object!(LabProgress {
    exercises,
    sliders,
    rows,
    workbench if |w: &String| !w.is_empty(),
});

impl FromJson for LabProgress {
    fn from_json(v: Value) -> Result<Self, String> {
        let mut f = Fields::of(v)?;
        let p = LabProgress {
            exercises: f.or_default("exercises"),
            sliders: f.or_default("sliders"),
            rows: f.or_default("rows"),
            workbench: f.or_default("workbench"),
        };
        // Progress ignores what it does not know (serde's default).
        f.finish(false)?;
        Ok(p)
    }
}

fn storage() -> Option<web_sys::Storage> {
    web_sys::window().and_then(|w| w.local_storage().ok().flatten())
}

fn get(key: &str) -> Option<String> {
    storage().and_then(|s| s.get_item(&format!("{PREFIX}{key}")).ok().flatten())
}

fn set(key: &str, value: &str) {
    if let Some(s) = storage() {
        let _ = s.set_item(&format!("{PREFIX}{key}"), value);
    }
}

fn remove(key: &str) {
    if let Some(s) = storage() {
        let _ = s.remove_item(&format!("{PREFIX}{key}"));
    }
}

/// The saved student ID (empty when none).
pub fn student_id() -> String {
    get("student").unwrap_or_default()
}

/// Saves the student ID (an empty one clears it).
pub fn set_student_id(id: &str) {
    let id = id.trim();
    if id.is_empty() { remove("student") } else { set("student", id) }
}

/// The saved progress of a lab (defaults when nothing or something unreadable is stored).
pub fn load(slug: &str) -> LabProgress {
    get(&format!("lab:{slug}")).and_then(|s| crate::json::from_str(&s).ok()).unwrap_or_default()
}

/// Saves the progress of a lab.
pub fn save(slug: &str, progress: &LabProgress) {
    set(&format!("lab:{slug}"), &crate::json::to_string(progress, false));
}

/// The measurements made on a lab's bench (none when nothing or something unreadable is
/// stored).
pub fn load_measurements(slug: &str) -> sim_core::expr::Env {
    get(&format!("measured:{slug}"))
        .and_then(|s| crate::json::from_str(&s).ok())
        .unwrap_or_default()
}

/// Saves the measurements of a lab's bench; a full or refused storage is an error to show.
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
pub fn save_measurements(slug: &str, m: &sim_core::expr::Env) -> Result<(), String> {
    let s = storage().ok_or("this browser keeps no local storage for the page")?;
    s.set_item(&format!("{PREFIX}measured:{slug}"), &crate::json::to_string(m, false))
        .map_err(|e| format!("the browser refused to store them ({e:?})"))
}

/// Forgets the progress of a lab.
pub fn clear(slug: &str) {
    remove(&format!("lab:{slug}"));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_of_keeps_the_last_value_of_a_name() {
        let m = map_of([("K".to_string(), 1.0), ("tau".to_string(), 0.07), ("K".to_string(), 2.0)]);
        assert_eq!(m.into_iter().collect::<Vec<_>>(), [("K".into(), 2.0), ("tau".into(), 0.07)]);
    }
}
