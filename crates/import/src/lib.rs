#![cfg_attr(test, allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::float_cmp))]
//! The page's import of measured data, as its own wasm module (`pkg/loopbook_import*`): the
//! table reader would add about 9 KB (gzip) to every lab page, and only a student who imports a
//! file needs it, so `www/import.js` loads this module the first time one does and hands it the
//! bytes.
//!
//! [`read`] is the whole format: `(t, y)` or `(t, u, y)` columns, a header optional, 3 to
//! 200 000 rows, the time increasing, in any dialect `loopbook_tabular::read` detects. The one
//! export, [`read_measured`], returns its columns to the lab module.

use loopbook_tabular::Options;
use wasm_bindgen::prelude::*;

/// What the page imports.
pub const FORMAT: Options<'static> = Options {
    layouts: &[&["t", "y"], &["t", "u", "y"]],
    header_required: false,
    min_rows: 3,
    max_rows: 200_000,
    increasing: true,
    missing: false,
};

/// Measured samples, and what the reader detected (`run.csv: separator ';', …`).
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub t: Vec<f64>,
    pub u: Option<Vec<f64>>,
    pub y: Vec<f64>,
    pub source: String,
}

/// Reads the bytes of the file `name`. The error names the file, the row, the line and the
/// column, and says what to fix.
pub fn read(bytes: &[u8], name: &str) -> Result<Measured, String> {
    let table = loopbook_tabular::read(bytes, &FORMAT).map_err(|e| e.in_file(name))?;
    let source = format!("{name}: {}", table.dialect);
    let three = table.columns.len() == 3;
    let mut columns = table.columns.into_iter();
    let t = columns.next().unwrap_or_default();
    let u = if three { columns.next() } else { None };
    let y = columns.next().unwrap_or_default();
    Ok(Measured { t, u, y, source })
}

/// [`read`] for the lab module: `{t, u, y, source}` with `Float64Array` columns (`u` is
/// `null` for two columns), or an error whose message is the student's.
#[wasm_bindgen]
pub fn read_measured(bytes: &[u8], name: &str) -> Result<JsValue, JsError> {
    let m = read(bytes, name).map_err(|e| JsError::new(&e))?;
    let out = js_sys::Object::new();
    let set = |key: &str, value: &JsValue| {
        js_sys::Reflect::set(&out, &JsValue::from_str(key), value)
            .map(|_| ())
            .map_err(|_| JsError::new("could not hand the imported columns to the page"))
    };
    set("t", &js_sys::Float64Array::from(m.t.as_slice()).into())?;
    match &m.u {
        Some(u) => set("u", &js_sys::Float64Array::from(u.as_slice()).into())?,
        None => set("u", &JsValue::NULL)?,
    }
    set("y", &js_sys::Float64Array::from(m.y.as_slice()).into())?;
    set("source", &JsValue::from_str(&m.source))?;
    Ok(out.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_and_three_columns_in_any_dialect() {
        let m = read(b"t,u,y\n0,7,0\n0.01,7,2.1\n0.02,7,3.9\n", "bench.csv").unwrap();
        assert_eq!(m.t, vec![0.0, 0.01, 0.02]);
        assert_eq!(m.u, Some(vec![7.0, 7.0, 7.0]));
        assert_eq!(m.y, vec![0.0, 2.1, 3.9]);
        assert_eq!(m.source, "bench.csv: separator ',', decimal point, header `t,u,y`, 3 rows");
        // A spreadsheet in a decimal-comma locale: every row used to be skipped as a header.
        let m =
            read("\u{feff}\"t\";\"y\"\r\n0;0\r\n0,005;1,25\r\n0,01;2,5\r\n".as_bytes(), "run.csv")
                .unwrap();
        assert_eq!(m.t, vec![0.0, 0.005, 0.01]);
        assert_eq!(m.y, vec![0.0, 1.25, 2.5]);
        assert_eq!(m.u, None);
        assert_eq!(m.source, "run.csv: separator ';', decimal comma, header `t;y`, 3 rows");
        assert!(read(b"0\t1\n1\t2\n2\t3\n", "x.txt").is_ok());
    }

    #[test]
    fn errors_name_the_file_and_the_place() {
        let r = |s: &str| read(s.as_bytes(), "run.csv").unwrap_err();
        assert_eq!(
            r("0,1\n1,2\nx,3\n"),
            "run.csv: row 3 (line 3), column 1 (`t`): `x` is not a number"
        );
        assert!(r("0,1\n0,2\n1,3\n").contains("does not come after the previous time 0"));
        assert!(
            r("0,1,2,3\n").contains("expected 2 columns (t, y) or 3 columns (t, u, y), found 4")
        );
        assert_eq!(
            r("t;y\n0;1\n1;2\n"),
            "run.csv has only 2 rows of numbers; at least 3 are needed"
        );
        assert!(r("").starts_with("run.csv is empty"));
    }
}
