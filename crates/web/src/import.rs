//! Measured data from a file. The reading is done by the import module (`crates/import`,
//! `pkg/loopbook_import*`, driven by `www/import.js`), which loads the first time a student
//! imports a file; `main.js` passes in the function: `readMeasured(file, done)` calls
//! `done(t, u, y, source)` with the columns, or `done(null, null, null, message)`.

use std::cell::RefCell;

use wasm_bindgen::prelude::*;
use web_sys::File;

use loopbook_figures::Measured;

thread_local! {
    static READER: RefCell<Option<js_sys::Function>> = const { RefCell::new(None) };
}

/// Keeps the page's file reader (from `start`).
pub fn set_reader(f: js_sys::Function) {
    READER.with(|r| *r.borrow_mut() = Some(f));
}

/// Reads `file`, then calls `done` with the samples or the message for the student.
pub fn read_file(file: &File, done: impl FnOnce(Result<Measured, String>) + 'static) {
    let Some(reader) = READER.with(|r| r.borrow().clone()) else {
        return done(Err("this page cannot import files".into()));
    };
    let name = file.name();
    let back = Closure::once_into_js(
        move |t: Option<Vec<f64>>, u: Option<Vec<f64>>, y: Option<Vec<f64>>, text: String| {
            done(match (t, y) {
                (Some(t), Some(y)) => Ok(Measured { t, u, y, name, source: text }),
                _ => Err(text),
            })
        },
    );
    // `readMeasured` answers through `done`, also when it fails; it cannot throw here.
    let _ = reader.call2(&JsValue::NULL, file, &back);
}
