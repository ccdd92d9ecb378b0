//! JSON: reading the specs in the page's `data-` attributes, the saved progress and the
//! workbench settings; writing the progress and the exported answers.
//!
//! In the browser the text goes through the browser's own `JSON.parse` and then into the Rust
//! type with serde-wasm-bindgen. serde_json would do the same job, but its text parser is
//! generic over the type being filled, so every spec type read from text compiles its own copy
//! of the parser into the wasm module; that cost tens of kilobytes of the first page's
//! download. Writing goes through `JSON.stringify` the same way. Natively (the crate's unit
//! tests) serde_json reads and writes the same text.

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

/// Writes `value` as JSON, indented by two spaces when `pretty` (for files people read).
pub fn to_string<T: serde::Serialize>(value: &T, pretty: bool) -> Result<String, String> {
    #[cfg(target_arch = "wasm32")]
    {
        // Maps become plain objects, as in serde_json.
        let s = serde_wasm_bindgen::Serializer::json_compatible();
        let v = value.serialize(&s).map_err(|e| e.to_string())?;
        let text = if pretty {
            js_sys::JSON::stringify_with_replacer_and_space(
                &v,
                &wasm_bindgen::JsValue::NULL,
                &wasm_bindgen::JsValue::from_f64(2.0),
            )
        } else {
            js_sys::JSON::stringify(&v)
        };
        text.map(String::from).map_err(|e| crate::dom::Fail::from(e).0)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let text =
            if pretty { serde_json::to_string_pretty(value) } else { serde_json::to_string(value) };
        text.map_err(|e| e.to_string())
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
        assert_eq!(to_string(&v, false).unwrap(), r#"{"K":2.42}"#);
        assert_eq!(to_string(&v, true).unwrap(), "{\n  \"K\": 2.42\n}");
    }
}
