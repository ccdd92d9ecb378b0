//! Characters → tokens. Columns are 0-based character offsets into the whole source.

use super::ExprError;

/// One token kind.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Tok {
    /// A real number literal.
    Num(f64),
    /// An imaginary literal such as `4i` or `2.5j` (the value is the imaginary part).
    Imag(f64),
    /// A name: `s`, `pi`, `G`, `feedback`, a parameter.
    Ident(String),
    /// Text in single or double quotes (only the `c2d` method and `tf('s')` use it).
    Str(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
    Semi,
    Assign,
    Eof,
}

impl Tok {
    /// How the token reads in a message: "`)`", "the number 2", "the end of the input".
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::Num(v) => format!("the number {}", crate::fmt::num(*v)),
            Tok::Imag(v) => format!("the imaginary number {}i", crate::fmt::num(*v)),
            Tok::Ident(n) => format!("the name `{n}`"),
            Tok::Str(s) => format!("the text '{s}'"),
            Tok::Plus => "`+`".into(),
            Tok::Minus => "`-`".into(),
            Tok::Star => "`*`".into(),
            Tok::Slash => "`/`".into(),
            Tok::Caret => "`^`".into(),
            Tok::LParen => "`(`".into(),
            Tok::RParen => "`)`".into(),
            Tok::LBracket => "`[`".into(),
            Tok::RBracket => "`]`".into(),
            Tok::Comma => "`,`".into(),
            Tok::Semi => "`;`".into(),
            Tok::Assign => "`=`".into(),
            Tok::Eof => "the end of the input".into(),
        }
    }
}

/// A token with its position and the white space around it (inside `[...]`, `[1 -2]` is two
/// entries while `[1 - 2]` and `[1-2]` are one, as in MATLAB).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Token {
    pub tok: Tok,
    pub col: usize,
    pub space_before: bool,
    pub space_after: bool,
}

fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

fn err(message: impl Into<String>, col: usize) -> ExprError {
    ExprError::at(message, col)
}

/// Splits `src` into tokens, ending with [`Tok::Eof`].
pub(crate) fn lex(src: &str) -> Result<Vec<Token>, ExprError> {
    let chars: Vec<char> = src.chars().collect();
    let mut out: Vec<Token> = Vec::new();
    let mut i = 0usize;
    let mut space = false;
    let at = |k: usize| chars.get(k).copied();
    while let Some(c) = at(i) {
        if c.is_whitespace() {
            space = true;
            i += 1;
            continue;
        }
        let start = i;
        let tok = if c.is_ascii_digit()
            || (c == '.' && at(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            while at(i).is_some_and(|d| d.is_ascii_digit()) {
                i += 1;
            }
            if at(i) == Some('.') {
                i += 1;
                while at(i).is_some_and(|d| d.is_ascii_digit()) {
                    i += 1;
                }
            }
            if matches!(at(i), Some('e' | 'E')) {
                let sign = usize::from(matches!(at(i + 1), Some('+' | '-')));
                if at(i + 1 + sign).is_some_and(|d| d.is_ascii_digit()) {
                    i += 1 + sign;
                    while at(i).is_some_and(|d| d.is_ascii_digit()) {
                        i += 1;
                    }
                }
            }
            let text: String = chars.get(start..i).unwrap_or(&[]).iter().collect();
            let value: f64 =
                text.parse().map_err(|_| err(format!("`{text}` is not a number"), start))?;
            if !value.is_finite() {
                return Err(err(
                    format!("the number {text} is too large (the limit is about 1.8e308)"),
                    start,
                ));
            }
            if matches!(at(i), Some('i' | 'j')) && !at(i + 1).is_some_and(is_ident_char) {
                i += 1;
                Tok::Imag(value)
            } else {
                Tok::Num(value)
            }
        } else if is_ident_start(c) {
            while at(i).is_some_and(is_ident_char) {
                i += 1;
            }
            Tok::Ident(chars.get(start..i).unwrap_or(&[]).iter().collect())
        } else if c == '\'' || c == '"' {
            i += 1;
            let body_start = i;
            while at(i).is_some_and(|d| d != c) {
                i += 1;
            }
            if at(i).is_none() {
                return Err(err(
                    format!("this text has no closing {c}: write it as {c}zoh{c} or {c}tustin{c}"),
                    start,
                ));
            }
            let body: String = chars.get(body_start..i).unwrap_or(&[]).iter().collect();
            i += 1;
            Tok::Str(body)
        } else {
            i += 1;
            match c {
                '+' => Tok::Plus,
                '-' => Tok::Minus,
                '*' => Tok::Star,
                '/' => Tok::Slash,
                '^' => Tok::Caret,
                '(' => Tok::LParen,
                ')' => Tok::RParen,
                '[' => Tok::LBracket,
                ']' => Tok::RBracket,
                ',' => Tok::Comma,
                ';' => Tok::Semi,
                '=' => Tok::Assign,
                other => return Err(err(unexpected_char(other), start)),
            }
        };
        if let Some(prev) = out.last_mut() {
            prev.space_after = space;
        }
        out.push(Token { tok, col: start, space_before: space, space_after: false });
        space = false;
    }
    if let Some(prev) = out.last_mut() {
        prev.space_after = space;
    }
    out.push(Token { tok: Tok::Eof, col: chars.len(), space_before: space, space_after: false });
    Ok(out)
}

fn unexpected_char(c: char) -> String {
    let hint = match c {
        '×' | '·' | '⋅' | '∙' => " (use * to multiply, e.g. 2*s)",
        '−' | '–' | '—' => " (use the plain minus sign -, e.g. s-1)",
        '÷' => " (use / to divide)",
        '{' | '}' => " (use [ ] for a list of coefficients, e.g. tf([1], [1 2]))",
        '%' | '#' => " (comments are not supported)",
        '!' | '<' | '>' | '&' | '|' => " (comparisons and logic are not part of the language)",
        '.' => " (write a number with digits after the point, e.g. 0.5)",
        '\\' => " (use / to divide)",
        _ if looks_like_a_letter(c) => " (names use plain letters a-z, A-Z, digits and _)",
        _ => "",
    };
    format!("unexpected character `{c}`{hint}")
}

/// The letters a student is likely to type in a name by mistake: accented Latin, Greek (τ, ω,
/// ζ) and Cyrillic. (`char::is_alphabetic` would answer for every script, but it links a
/// several-kilobyte Unicode table into the page's wasm module for the sake of this hint.)
fn looks_like_a_letter(c: char) -> bool {
    matches!(c, '\u{00C0}'..='\u{024F}' | '\u{0370}'..='\u{03FF}' | '\u{0400}'..='\u{04FF}')
        && !matches!(c, '×' | '÷')
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<Tok> {
        lex(src).unwrap().into_iter().map(|t| t.tok).collect()
    }

    #[test]
    fn numbers_names_and_imaginary_literals() {
        assert_eq!(
            kinds("1e-3 .5 2. 4i 2.5j s2 3in"),
            vec![
                Tok::Num(1e-3),
                Tok::Num(0.5),
                Tok::Num(2.0),
                Tok::Imag(4.0),
                Tok::Imag(2.5),
                Tok::Ident("s2".into()),
                Tok::Num(3.0),
                Tok::Ident("in".into()),
                Tok::Eof
            ]
        );
        // `2e` is the number 2 followed by the name e, not a malformed exponent.
        assert_eq!(kinds("2e"), vec![Tok::Num(2.0), Tok::Ident("e".into()), Tok::Eof]);
    }

    #[test]
    fn foreign_letters_get_the_naming_hint() {
        for src in ["τ + 1", "ω", "é", "ж"] {
            let e = lex(src).unwrap_err().to_string();
            assert!(e.contains("names use plain letters"), "{src}: {e}");
        }
        for src in ["€", "×"] {
            let e = lex(src).unwrap_err().to_string();
            assert!(!e.contains("names use plain letters"), "{src}: {e}");
        }
    }

    #[test]
    fn spacing_is_recorded() {
        let t = lex("[1 -2]").unwrap();
        assert!(t[2].space_before && !t[2].space_after); // the `-`
        let t = lex("1 - 2").unwrap();
        assert!(t[1].space_before && t[1].space_after);
    }

    #[test]
    fn errors_carry_columns_and_hints() {
        let e = lex("2×s").unwrap_err();
        assert_eq!(e.column, Some(1));
        assert!(e.message.contains("use * to multiply"), "{}", e.message);
        let e = lex("c2d(G, 0.1, 'zoh)").unwrap_err();
        assert_eq!(e.column, Some(12));
        let e = lex("1e999").unwrap_err();
        assert!(e.message.contains("too large"));
    }
}
