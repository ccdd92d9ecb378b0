//! Reading JSON: the specs in the page's `data-` attributes, the saved progress, the workbench
//! settings.
//!
//! In the browser the text goes through the browser's own `JSON.parse` and then into the Rust
//! type with serde-wasm-bindgen. serde_json would do the same job, but its text parser is
//! generic over the type being filled, so every spec type read from text compiles its own copy
//! of the parser into the wasm module; that cost tens of kilobytes of the first page's
//! download. Natively (the crate's unit tests) serde_json reads the same text.

use serde::de::DeserializeOwned;

/// Parses `text` into `T`. The error is a one-line description.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    #[cfg(target_arch = "wasm32")]
    {
        let value = js_sys::JSON::parse(text).map_err(|e| crate::dom::Fail::from(e).0)?;
        serde_wasm_bindgen::from_value(value).map_err(|e| e.to_string())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn reads_and_refuses() {
        let v: std::collections::BTreeMap<String, f64> = from_str(r#"{"K": 2.42}"#).unwrap();
        assert_eq!(v.get("K"), Some(&2.42));
        assert!(from_str::<Vec<f64>>("[1, 2").is_err());
    }
}
