//! The last line of defence: a panic logs its message and shows a banner. No user input is meant
//! to reach a panic (the workspace lints forbid the usual sources); this is for the unforeseen.

use std::sync::Once;

static INSTALL: Once = Once::new();

/// Installs the panic hook once.
pub fn install() {
    INSTALL.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            console_error_panic_hook::hook(info);
            show_banner();
        }));
    });
}

fn show_banner() {
    let Some(document) = web_sys::window().and_then(|w| w.document()) else { return };
    let Some(body) = document.body() else { return };
    if document.get_element_by_id("lb-panic").is_some() {
        return;
    }
    let Ok(div) = document.create_element("div") else { return };
    div.set_id("lb-panic");
    div.set_class_name("lb-banner lb-banner-error");
    let _ = div.set_attribute("role", "alert");
    div.set_text_content(Some(
        "Something went wrong inside this page and its figures have stopped. \
         Your saved answers are safe: reload the page to continue.",
    ));
    let _ = body.prepend_with_node_1(&div);
}
