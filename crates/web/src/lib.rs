//! Loopbook in the browser.
//!
//! This file holds the only `#[wasm_bindgen]` items of the crate; each returns
//! `Result<_, JsError>`. Everything below it is plain Rust:
//! - `plot/` draws charts with plotters and never computes;
//! - the figure and widget modules build charts from lab specs with sim-core;
//! - `serial/` is the only module that touches Web Serial.

use wasm_bindgen::prelude::*;

mod panic;

/// Hydrates the page: called once by `main.js` after the module is loaded.
#[wasm_bindgen]
pub fn start() -> Result<(), JsError> {
    panic::install();
    let document =
        web_sys::window().and_then(|w| w.document()).ok_or_else(|| JsError::new("no document"))?;
    if let Some(el) = document.get_element_by_id("lb-version") {
        el.set_text_content(Some(&format!("v{}", env!("CARGO_PKG_VERSION"))));
    }
    if let Some(body) = document.body() {
        body.set_attribute("data-ready", "true").map_err(|_| JsError::new("no body"))?;
    }
    Ok(())
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> Result<String, JsError> {
    Ok(env!("CARGO_PKG_VERSION").to_string())
}
