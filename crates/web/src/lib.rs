//! Loopbook in the browser.
//!
//! This file holds the only `#[wasm_bindgen]` items of the crate; each returns
//! `Result<_, JsError>`. Everything below it is plain Rust:
//! - `plot/` draws charts with plotters and never computes;
//! - `import` hands an imported file to the import module (`crates/import`, its own wasm
//!   module, loaded by `main.js` when first needed) and takes the columns back;
//! - the figure models (charts built from lab specs with sim-core) are the
//!   `loopbook-figures` crate; `figure` puts them on the page, `view` is the chart widget,
//!   `exercise`, `workbench` and `report` the other widgets, `page` ties a lab page together;
//! - `serial/` is the only module that touches Web Serial.

use wasm_bindgen::prelude::*;

mod dom;
mod exercise;
mod figure;
mod import;
mod json;
mod page;
mod panic;
pub mod plot;
mod report;
mod state;
mod store;
pub mod view;
#[cfg(feature = "workbench")]
mod workbench;

thread_local! {
    static PAGE: std::cell::RefCell<Option<std::rc::Rc<page::Page>>> = const { std::cell::RefCell::new(None) };
}

/// Hydrates the page: called once by `main.js` after the module is loaded, with the function
/// that reads an imported file (`readMeasured(file, done)`, which loads the import module on
/// first use; see `import`). Marks the body with `data-ready="true"` when done.
#[wasm_bindgen]
pub fn start(read_measured: Option<js_sys::Function>) -> Result<(), JsError> {
    panic::install();
    if let Some(f) = read_measured {
        import::set_reader(f);
    }
    let document = dom::document().map_err(|e| JsError::new(&e.0))?;
    let page = page::hydrate().map_err(|e| JsError::new(&e.0))?;
    PAGE.with(|p| *p.borrow_mut() = page);
    if let Some(body) = document.body() {
        body.set_attribute("data-ready", "true").map_err(|_| JsError::new("no body"))?;
    }
    Ok(())
}

/// Brings to life the figures that the page's own module left for this one (the deferred
/// kinds, `data-deferred-module`): called by `main.js` when the first of them nears the
/// viewport, after `start` of the page's module. Marks the body `data-deferred-ready="true"`.
/// Only the modules of deferred kinds (all of which read a `[setup]`) have it.
#[cfg(feature = "setup")]
#[wasm_bindgen]
pub fn start_deferred(read_measured: Option<js_sys::Function>) -> Result<(), JsError> {
    panic::install();
    if let Some(f) = read_measured {
        import::set_reader(f);
    }
    let document = dom::document().map_err(|e| JsError::new(&e.0))?;
    let page = page::hydrate_deferred().map_err(|e| JsError::new(&e.0))?;
    PAGE.with(|p| *p.borrow_mut() = page);
    if let Some(body) = document.body() {
        body.set_attribute("data-deferred-ready", "true").map_err(|_| JsError::new("no body"))?;
    }
    Ok(())
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> Result<String, JsError> {
    Ok(env!("CARGO_PKG_VERSION").to_string())
}

/// Evaluates an expression of the Loopbook language to a number, with the variables given as a
/// JSON object (`{"K": 2.42}`). The message of an error is the student-facing one, with a
/// caret under the column.
#[wasm_bindgen]
pub fn evaluate(src: &str, variables_json: &str) -> Result<f64, JsError> {
    let env: sim_core::expr::Env = if variables_json.trim().is_empty() {
        sim_core::expr::Env::new()
    } else {
        json::from_str(variables_json).map_err(|e| JsError::new(&format!("variables: {e}")))?
    };
    loopbook_figures::model::Expr::parse(src)
        .and_then(|e| e.number(&env))
        .map_err(|e| JsError::new(&e))
}

// ---- bench ----
// The bench of a lab page with `experiment` blocks (the bench page `bench.html` is one):
// `bench/` is the bar and the experiments, `serial/` the Web Serial link. It ships as its own
// wasm module (feature `bench`, `pkg/loopbook_bench*`), which `main.js` loads on the first
// connect, so a lab page does not download it before; natively it is always compiled, for its
// tests.

#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
pub mod bench;
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
mod serial;

/// Brings a lab page's bench to life and connects it: `kind` is `virtual` or `serial`, and for
/// `serial` `port` is the `navigator.serial.requestPort()` promise that `main.js` made inside
/// the click. Called by `main.js`, which loads this module only then.
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
#[wasm_bindgen]
pub fn lab_bench_mount(
    kind: &str,
    port: Option<js_sys::Promise>,
    journal: JsValue,
) -> Result<(), JsError> {
    panic::install();
    bench::mount_lab(kind, port, Some(journal)).map_err(|e| JsError::new(&e.0))
}

/// Saves a recording that the browser's journal kept from an interrupted run (`meta` and
/// `data` as `www/recordings.js` returns them) as a file in `format` (`csv`, `json`, `mat`),
/// named after `name`.
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
#[wasm_bindgen]
pub fn lab_bench_save_recovered(
    meta: &str,
    data: &[f64],
    format: &str,
    name: &str,
) -> Result<(), JsError> {
    panic::install();
    let fmt = loopbook_recording::Format::from_name(&format!("x.{format}"))
        .map_err(|e| JsError::new(&e.to_string()))?;
    let bytes = bench::export::recovered(meta, data, fmt).map_err(|e| JsError::new(&e))?;
    let mime = if format == "mat" { "application/octet-stream" } else { "text/plain" };
    dom::download_bytes(&format!("{name}.{}", fmt.extension()), mime, &bytes)
        .map_err(|e| JsError::new(&e.0))
}

/// A recording of the lab's library (`www/recordings.js`): the journal's `meta` and `data` of a
/// run, or the `recording` JSON of a loaded file.
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
fn library_entry(
    meta: &str,
    data: &[f64],
    recording: &str,
) -> Result<loopbook_recording::Recording, JsError> {
    bench::library::from_entry(meta, data, recording).map_err(|e| JsError::new(&e))
}

/// What the library lists of a recording: a JSON array of `[what, value]` pairs.
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
#[wasm_bindgen]
pub fn lab_bench_describe(meta: &str, data: &[f64], recording: &str) -> Result<String, JsError> {
    let rec = library_entry(meta, data, recording)?;
    serde_json::to_string(&bench::library::describe(&rec)).map_err(|e| JsError::new(&e.to_string()))
}

/// Saves a recording of the library as a file in `format` (`csv`, `json`, `mat`) named
/// `name`, labelled `title` (the name the student gave it).
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
#[wasm_bindgen]
pub fn lab_bench_export(
    meta: &str,
    data: &[f64],
    recording: &str,
    title: &str,
    format: &str,
    name: &str,
) -> Result<(), JsError> {
    panic::install();
    let fmt = loopbook_recording::Format::from_name(&format!("x.{format}"))
        .map_err(|e| JsError::new(&e.to_string()))?;
    let mut rec = library_entry(meta, data, recording)?;
    if !title.is_empty() {
        let m = loopbook_recording::Meta { label: Some(title.into()), ..rec.meta().clone() };
        rec.set_meta(m).map_err(|e| JsError::new(&e.to_string()))?;
    }
    let bytes = bench::export::bytes(&rec, fmt).map_err(|e| JsError::new(&e))?;
    let mime = if format == "mat" { "application/octet-stream" } else { "text/plain" };
    dom::download_bytes(&format!("{name}.{}", fmt.extension()), mime, &bytes)
        .map_err(|e| JsError::new(&e.0))
}

/// Shows a recording of the library in its experiment (drawn, analysed, its measurements
/// filled in), without connecting a bench.
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
#[wasm_bindgen]
pub fn lab_bench_show(
    journal: JsValue,
    meta: &str,
    data: &[f64],
    recording: &str,
    title: &str,
) -> Result<(), JsError> {
    panic::install();
    let rec = library_entry(meta, data, recording)?;
    bench::lab_show(Some(journal), &rec, title).map_err(|e| JsError::new(&e.0))
}

/// Loads the recording file `name` (its bytes) into experiment `exp`: the recording's JSON for
/// the library, or `undefined` when the file was refused (the experiment says why).
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
#[wasm_bindgen]
pub fn lab_bench_import(
    journal: JsValue,
    exp: &str,
    name: &str,
    bytes: &[u8],
) -> Result<Option<String>, JsError> {
    panic::install();
    bench::lab_import(Some(journal), exp, name, bytes).map_err(|e| JsError::new(&e.0))
}

/// Prepares the lab report's part for a recording of the library, for an experiment not shown
/// on this visit (no measurement changes).
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
#[wasm_bindgen]
pub fn lab_bench_fragment(
    journal: JsValue,
    meta: &str,
    data: &[f64],
    recording: &str,
    title: &str,
) -> Result<(), JsError> {
    panic::install();
    let rec = library_entry(meta, data, recording)?;
    bench::lab_fragment(Some(journal), &rec, title).map_err(|e| JsError::new(&e.0))
}

/// `sim_core::response::lsim` timed in this module, for `cargo xtask bench-web`: the system,
/// input and hold of `crates/sim-core/examples/lsim_timing.rs` (the native figure it is
/// compared with in the same run), `samples` long, the best of `repetitions`, in ns per sample.
#[cfg(any(feature = "bench", not(target_arch = "wasm32")))]
#[wasm_bindgen]
pub fn bench_lsim_ns_per_sample(samples: usize, repetitions: usize) -> Result<f64, JsError> {
    use sim_core::response::{Hold, lsim};
    let dt = 1e-4;
    let g = sim_core::lti::tf(&[2.42], &[0.0705 * 0.05, 0.0705 + 0.05, 1.0])
        .map_err(|e| JsError::new(&e.to_string()))?;
    let t: Vec<f64> = (0..samples).map(|k| k as f64 * dt).collect();
    let u: Vec<f64> = t.iter().map(|t| (std::f64::consts::TAU * 5.0 * t).sin()).collect();
    let mut best = f64::INFINITY;
    for _ in 0..repetitions.max(1) {
        let start = dom::now_ms();
        let r = lsim(&g, &t, &u, Hold::Foh).map_err(|e| JsError::new(&e.to_string()))?;
        best = best.min(dom::now_ms() - start);
        std::hint::black_box(&r);
    }
    Ok(best * 1e6 / samples.max(1) as f64)
}
