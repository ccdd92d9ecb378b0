//! Numbers as the files write them: the shortest text that reads back as the same `f64`.

/// `0.005`, `-0`, `1e-7`, `2.5e300`: plain digits between 1e-5 and 1e16, the exponent form
/// outside (Rust prints both forms with the fewest digits that read back exactly).
pub(crate) fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) { format!("{x}") } else { format!("{x:e}") }
}

/// `s` as a JSON string literal, quotes included.
pub(crate) fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            // Every control character, and the separators that some readers take for line
            // breaks (Python's `str.splitlines`), so that a quoted value stays on its line.
            c if c.is_control() || c == '\u{2028}' || c == '\u{2029}' => {
                out.push_str(&format!("\\u{:04x}", u32::from(c)));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::{json_string, num};

    #[test]
    fn json_strings() {
        let s = "a \"b\" \\ c\nd\te\u{1}µ";
        assert_eq!(json_string(s), r#""a \"b\" \\ c\nd\te\u0001µ""#);
        assert_eq!(serde_json::from_str::<String>(&json_string(s)).unwrap(), s);
    }

    #[test]
    fn shortest_and_exact() {
        assert_eq!(num(0.005), "0.005");
        assert_eq!(num(7.0), "7");
        assert_eq!(num(-0.0), "-0");
        assert_eq!(num(1e-7), "1e-7");
        assert_eq!(num(2.5e300), "2.5e300");
        assert_eq!(num(979.62), "979.62");
        for x in [f64::MIN_POSITIVE, 5e-324, f64::MAX, 0.1 + 0.2, -1.0 / 3.0, 1e16, 1e16 - 2.0] {
            assert_eq!(num(x).parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x}");
        }
    }
}
