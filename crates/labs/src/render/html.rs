//! HTML escaping and the post-processing that keeps the page within its Content-Security-Policy.

/// Escapes text for an HTML element body or a quoted attribute value (`&`, `<`, `>`, `"`, `'`).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + s.len() / 8);
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Removes every `style="…"` attribute from tags in `markup`, leaving text content alone.
///
/// The MathML writer adds inline styles for a few constructs (colours, negative spaces, row
/// spacing); the page's CSP forbids inline styles, so they would only produce console errors.
pub fn strip_style_attributes(markup: &str) -> String {
    let mut out = String::with_capacity(markup.len());
    let mut rest = markup;
    let mut in_tag = false;
    let mut quote: Option<char> = None;
    while let Some(c) = rest.chars().next() {
        if in_tag && quote.is_none() {
            let after = rest.strip_prefix(" style=\"").or_else(|| rest.strip_prefix(" style='"));
            if let Some(after) = after {
                let closing = if rest.starts_with(" style=\"") { '"' } else { '\'' };
                rest = after.find(closing).and_then(|end| after.get(end + 1..)).unwrap_or("");
                continue;
            }
        }
        match c {
            '<' if quote.is_none() => in_tag = true,
            '>' if quote.is_none() => in_tag = false,
            '"' | '\'' if in_tag => {
                quote = match quote {
                    None => Some(c),
                    Some(q) if q == c => None,
                    q => q,
                };
            }
            _ => {}
        }
        out.push(c);
        rest = rest.get(c.len_utf8()..).unwrap_or("");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_attribute_breakers() {
        assert_eq!(escape(r#"<a b="c" d='e'>&"#), "&lt;a b=&quot;c&quot; d=&#39;e&#39;&gt;&amp;");
    }

    #[test]
    fn strips_styles_only_inside_tags() {
        let m = r#"<mi style="color: rgb(1 2 3)">x</mi><mspace width="1em" style="margin-left: -1em" /><mtext> style="kept"</mtext>"#;
        assert_eq!(
            strip_style_attributes(m),
            r#"<mi>x</mi><mspace width="1em" /><mtext> style="kept"</mtext>"#
        );
    }

    #[test]
    fn a_style_inside_another_attribute_value_is_kept() {
        let m = r#"<a title=" style=&quot;x&quot;">y</a>"#;
        assert_eq!(strip_style_attributes(m), m);
    }
}
