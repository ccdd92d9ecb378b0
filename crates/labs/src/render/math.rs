//! LaTeX math to MathML, with no JavaScript at run time.

use super::html::strip_style_attributes;
use pulldown_latex::config::DisplayMode;
use pulldown_latex::{Parser, RenderConfig, Storage, push_mathml};

/// Renders the LaTeX source of one formula to a `<math>` element.
///
/// `display` selects block (`$$…$$`) or inline (`$…$`) layout. Errors in the LaTeX are returned
/// as a message instead of being drawn in red in the page, so that an author sees them at build
/// time. No `<annotation>` with the LaTeX source is written: browsers neither show nor copy it,
/// screen readers read the MathML itself, and on a lab page those copies were an eighth of the
/// gzipped HTML. The source is in the lab's Markdown.
pub fn latex_to_mathml(latex: &str, display: bool) -> Result<String, String> {
    let storage = Storage::new();
    let events: Vec<_> = Parser::new(latex, &storage).collect();
    if let Some(e) = events.iter().find_map(|e| e.as_ref().err()) {
        return Err(format!("LaTeX error in `{}`: {}", latex.trim(), one_line(&e.to_string())));
    }
    let config = RenderConfig {
        display_mode: if display { DisplayMode::Block } else { DisplayMode::Inline },
        annotation: None,
        ..RenderConfig::default()
    };
    let mut out = String::new();
    push_mathml(&mut out, events.into_iter(), config)
        .map_err(|e| format!("could not render `{}` to MathML: {e}", latex.trim()))?;
    // Inline is MathML's default display, so the attribute only costs bytes.
    let out = out.replacen("<math display=\"inline\">", "<math>", 1);
    Ok(strip_style_attributes(&out))
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn renders_a_fraction() {
        let m = latex_to_mathml(r"\tau = \frac{R J}{R B + K_t K_b}", false).unwrap();
        assert!(m.starts_with("<math"), "{m}");
        assert!(m.contains("<mfrac>"), "{m}");
        assert!(m.contains("τ"), "{m}");
        assert!(!m.contains("style="), "{m}");
    }

    #[test]
    fn inline_mode_is_the_default() {
        let m = latex_to_mathml(r"\omega", false).unwrap();
        assert!(m.starts_with("<math>"), "{m}");
        assert!(!m.contains("annotation"), "{m}");
    }

    #[test]
    fn block_mode_is_marked() {
        let m = latex_to_mathml(r"e_{ss} = \lim_{s \to 0} s E(s)", true).unwrap();
        assert!(m.contains("display=\"block\""), "{m}");
    }

    #[test]
    fn errors_are_reported_not_drawn() {
        let e = latex_to_mathml(r"\frac{1}{", false).unwrap_err();
        assert!(e.contains("LaTeX error"), "{e}");
        assert!(latex_to_mathml(r"\notacommand x", false).is_err());
    }

    #[test]
    fn colours_lose_their_inline_style() {
        let m = latex_to_mathml(r"\color{red} x", false).unwrap();
        assert!(!m.contains("style="), "{m}");
    }
}
