//! Small helpers over web-sys: elements, events, downloads, timing. Every fallible call
//! returns a [`Fail`] instead of panicking.

use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use web_sys::{Document, Element, Event, HtmlInputElement, Window};

/// A failure inside the page's own machinery (a missing element, a refused browser call).
/// Student mistakes are not `Fail`s: they are shown where they happen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fail(pub String);

impl std::fmt::Display for Fail {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<JsValue> for Fail {
    fn from(v: JsValue) -> Self {
        let text = v
            .dyn_ref::<js_sys::Error>()
            .map(|e| String::from(e.message()))
            .or_else(|| v.as_string())
            .unwrap_or_else(|| format!("{v:?}"));
        Fail(text)
    }
}

impl From<String> for Fail {
    fn from(s: String) -> Self {
        Fail(s)
    }
}

impl From<&str> for Fail {
    fn from(s: &str) -> Self {
        Fail(s.to_string())
    }
}

impl From<crate::plot::PlotError> for Fail {
    fn from(e: crate::plot::PlotError) -> Self {
        Fail(e.to_string())
    }
}

pub type Res<T> = Result<T, Fail>;

pub fn window() -> Res<Window> {
    web_sys::window().ok_or_else(|| Fail("no window".into()))
}

pub fn document() -> Res<Document> {
    window()?.document().ok_or_else(|| Fail("no document".into()))
}

/// Creates `<tag class="…">`.
pub fn el(tag: &str, class: &str) -> Res<Element> {
    let e = document()?.create_element(tag)?;
    if !class.is_empty() {
        e.set_class_name(class);
    }
    Ok(e)
}

/// Creates `<tag class="…">text</tag>`.
pub fn text_el(tag: &str, class: &str, text: &str) -> Res<Element> {
    let e = el(tag, class)?;
    e.set_text_content(Some(text));
    Ok(e)
}

/// Creates a `<button type="button">`.
pub fn button(label: &str, class: &str) -> Res<Element> {
    let b = text_el("button", class, label)?;
    b.set_attribute("type", "button")?;
    Ok(b)
}

/// Casts to an `<input>`.
pub fn input(e: &Element) -> Res<HtmlInputElement> {
    e.clone().dyn_into::<HtmlInputElement>().map_err(|_| Fail("not an input element".into()))
}

/// Every element matching `selector` under `root`.
pub fn query_all(root: &Element, selector: &str) -> Res<Vec<Element>> {
    let list = root.query_selector_all(selector)?;
    Ok((0..list.length())
        .filter_map(|i| list.item(i))
        .filter_map(|n| n.dyn_into::<Element>().ok())
        .collect())
}

/// Calls `f` on every `event` at `target`, for the life of the page.
pub fn on<F: FnMut(Event) + 'static>(target: &web_sys::EventTarget, event: &str, f: F) -> Res<()> {
    let cb = Closure::<dyn FnMut(Event)>::new(f);
    target.add_event_listener_with_callback(event, cb.as_ref().unchecked_ref())?;
    cb.forget();
    Ok(())
}

/// Runs `f` once at the next animation frame.
pub fn next_frame<F: FnOnce() + 'static>(f: F) -> Res<()> {
    let cb = Closure::once_into_js(f);
    window()?.request_animation_frame(cb.unchecked_ref())?;
    Ok(())
}

/// Milliseconds since the page started (`performance.now()`), 0 when unavailable.
pub fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map(|p| p.now()).unwrap_or(0.0)
}

/// Offers `bytes` to the student as a file download.
pub fn download_bytes(filename: &str, mime: &str, bytes: &[u8]) -> Res<()> {
    let array = js_sys::Uint8Array::from(bytes);
    let parts = js_sys::Array::of1(&array);
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &opts)?;
    download_blob(filename, &blob)
}

/// Offers a blob as a file download.
pub fn download_blob(filename: &str, blob: &web_sys::Blob) -> Res<()> {
    let url = web_sys::Url::create_object_url_with_blob(blob)?;
    let a: web_sys::HtmlAnchorElement =
        el("a", "")?.dyn_into().map_err(|_| Fail("no <a>".into()))?;
    a.set_href(&url);
    a.set_download(filename);
    let body = document()?.body().ok_or("no body")?;
    body.append_child(&a)?;
    a.click();
    a.remove();
    // Revoke after the click has been handled.
    let url2 = url.clone();
    let cb = Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url2);
    });
    window()?.set_timeout_with_callback_and_timeout_and_arguments_0(cb.unchecked_ref(), 10_000)?;
    Ok(())
}

/// Shows or hides an element through the `hidden` attribute.
pub fn set_hidden(e: &Element, hidden: bool) -> Res<()> {
    if hidden {
        e.set_attribute("hidden", "")?;
    } else {
        e.remove_attribute("hidden")?;
    }
    Ok(())
}

/// Dispatches a `CustomEvent` with a JSON-like detail object on `target`.
pub fn emit(target: &web_sys::EventTarget, name: &str, detail: &[(&str, f64)]) -> Res<()> {
    let obj = js_sys::Object::new();
    for (k, v) in detail {
        js_sys::Reflect::set(&obj, &JsValue::from_str(k), &JsValue::from_f64(*v))?;
    }
    let init = web_sys::CustomEventInit::new();
    init.set_detail(&obj);
    init.set_bubbles(true);
    let ev = web_sys::CustomEvent::new_with_event_init_dict(name, &init)?;
    target.dispatch_event(&ev)?;
    Ok(())
}

/// The device pixel ratio, clamped to [1, 4].
pub fn device_pixel_ratio() -> f64 {
    web_sys::window().map(|w| w.device_pixel_ratio()).unwrap_or(1.0).clamp(1.0, 4.0)
}
