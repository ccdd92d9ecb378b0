//! Properties: numbers written in any accepted form read back to the same `f64`; tables
//! written in any dialect read back to the same columns; no input makes the reader panic.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing, clippy::float_cmp)]

use loopbook_tabular::{NumberError, Options, parse_number, read};
use proptest::prelude::*;
use proptest::test_runner::Config;

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        (-1e6f64..1e6),
        (-1000i64..1000).prop_map(|k| k as f64 / 8.0),
    ]
}

proptest! {
    #![proptest_config(Config { cases: 2000, ..Config::default() })]

    /// What Rust prints, with `{}` and with `{:e}`, is read back exactly.
    #[test]
    fn rust_formatting_round_trips(x in finite()) {
        for text in [format!("{x}"), format!("{x:e}"), format!("{x:E}")] {
            let back = parse_number(&text);
            prop_assert_eq!(back.map(f64::to_bits), Ok(x.to_bits()), "{}", text);
        }
    }

    /// A number written with thousands separators and either decimal mark reads back as the
    /// plain ASCII form says, or is refused as ambiguous exactly when the rules say so.
    #[test]
    fn grouped_and_decimal_comma_forms_round_trip(
        negative in any::<bool>(),
        whole in prop_oneof![0u64..1000, 0u64..10_000_000, any::<u64>()],
        fraction in proptest::option::of("[0-9]{1,6}"),
        exponent in proptest::option::of(-30i32..30),
        group in 0usize..8,
        comma_decimal in any::<bool>(),
        minus in prop_oneof![Just("-"), Just("\u{2212}")],
    ) {
        let decimal = if comma_decimal { ',' } else { '.' };
        let separator = [None, Some(' '), Some('\u{a0}'), Some('\u{202f}'), Some('\u{2009}'), Some('\''), Some(','), Some('.')][group];
        prop_assume!(separator != Some(decimal));
        let digits = whole.to_string();
        let mut text = String::new();
        if negative {
            text.push_str(minus);
        }
        let mut groups = 0;
        for (i, c) in digits.chars().enumerate() {
            if i > 0
                && (digits.len() - i).is_multiple_of(3)
                && let Some(s) = separator
            {
                text.push(s);
                groups += 1;
            }
            text.push(c);
        }
        if let Some(f) = &fraction {
            text.push(decimal);
            text.push_str(f);
        }
        if let Some(e) = exponent {
            text.push_str(&format!("e{e}"));
        }
        let plain = format!(
            "{}{digits}{}{}",
            if negative { "-" } else { "" },
            fraction.as_ref().map(|f| format!(".{f}")).unwrap_or_default(),
            exponent.map(|e| format!("e{e}")).unwrap_or_default(),
        );
        let want: f64 = plain.parse().unwrap();
        let got = parse_number(&text);
        let punct_groups = matches!(separator, Some(',' | '.')) && groups > 0;
        if punct_groups && groups == 1 && fraction.is_none() {
            // `1.000` is one; `1,000` is ambiguous.
            match separator {
                Some('.') => prop_assert!(got.is_ok(), "{}", text),
                _ => prop_assert!(matches!(got, Err(NumberError::Ambiguous { .. })), "{}: {:?}", text, got),
            }
        } else if comma_decimal
            && groups == 0
            && whole != 0
            && whole < 1000
            && fraction.as_ref().is_some_and(|f| f.len() == 3)
        {
            prop_assert!(matches!(got, Err(NumberError::Ambiguous { .. })), "{}: {:?}", text, got);
        } else {
            prop_assert_eq!(got.map(f64::to_bits), Ok(want.to_bits()), "{}", text);
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Sep {
    Comma,
    Semicolon,
    Tab,
    Spaces,
}

#[derive(Debug, Clone)]
struct Written {
    columns: Vec<Vec<f64>>,
    header: Option<Vec<String>>,
    text: Vec<u8>,
}

fn name() -> impl Strategy<Value = String> {
    "[a-zA-Z_][a-zA-Z0-9_ ()/,;\"]{0,8}[a-zA-Z)]".prop_filter("not a word for a number", |n| {
        !["inf", "infinity", "nan"].iter().any(|w| n.eq_ignore_ascii_case(w))
    })
}

fn table() -> impl Strategy<Value = Written> {
    (2usize..=3, 1usize..30)
        .prop_flat_map(|(ncols, nrows)| {
            (
                proptest::collection::vec(proptest::collection::vec(finite(), nrows), ncols),
                proptest::option::of(proptest::collection::vec(name(), ncols)),
                prop_oneof![
                    Just(Sep::Comma),
                    Just(Sep::Semicolon),
                    Just(Sep::Tab),
                    Just(Sep::Spaces)
                ],
                any::<bool>(),
                prop_oneof![Just("\n"), Just("\r\n")],
                any::<bool>(),
                any::<bool>(),
                any::<bool>(),
                any::<bool>(),
            )
        })
        .prop_map(|(columns, header, sep, comma, eol, bom, quote_all, comments, exp)| {
            let comma = comma && sep != Sep::Comma;
            // Runs of spaces have no quoting: names without spaces or quotes.
            let header = header.map(|h| {
                h.into_iter()
                    .map(|n| match sep {
                        Sep::Spaces => n.replace([' ', '"', ',', ';'], "_"),
                        _ => n,
                    })
                    .collect::<Vec<_>>()
            });
            let between = match sep {
                Sep::Comma => ",",
                Sep::Semicolon => ";",
                Sep::Tab => "\t",
                Sep::Spaces => "   ",
            };
            let quote = |s: &str| {
                let special = s.contains(['"', ',', ';', '\t']);
                if sep != Sep::Spaces && (quote_all || special) {
                    format!("\"{}\"", s.replace('"', "\"\""))
                } else {
                    s.to_string()
                }
            };
            let mut text = Vec::new();
            if bom {
                text.extend_from_slice("\u{feff}".as_bytes());
            }
            if comments {
                text.extend_from_slice(format!("# written by a test{eol}{eol}").as_bytes());
            }
            if let Some(h) = &header {
                let cells: Vec<String> = h.iter().map(|n| quote(n)).collect();
                text.extend_from_slice(format!("{}{eol}", cells.join(between)).as_bytes());
            }
            let rows = columns.first().map_or(0, Vec::len);
            for r in 0..rows {
                let cells: Vec<String> = columns
                    .iter()
                    .map(|c| {
                        let s = if exp { format!("{:e}", c[r]) } else { format!("{}", c[r]) };
                        quote(&if comma { s.replace('.', ",") } else { s })
                    })
                    .collect();
                text.extend_from_slice(format!("{}{eol}", cells.join(between)).as_bytes());
                if comments && r % 7 == 3 {
                    text.extend_from_slice(format!("# a note{eol}").as_bytes());
                }
            }
            Written { columns, header, text }
        })
}

/// Bytes that tables are made of, and a few that they should not hold.
const TABLE_BYTES: &[u8] = b"015,;\t .e-\"#\r\nt\xC2\xA0\xFF";

proptest! {
    #![proptest_config(Config { cases: 300, ..Config::default() })]

    #[test]
    fn tables_round_trip_in_every_dialect(w in table()) {
        let t = read(&w.text, &Options::default());
        let shown = String::from_utf8_lossy(&w.text).into_owned();
        let t = match t {
            Ok(t) => t,
            Err(e) => return Err(TestCaseError::fail(format!("{e}\n{shown}"))),
        };
        let bits = |c: &Vec<Vec<f64>>| -> Vec<Vec<u64>> {
            c.iter().map(|v| v.iter().map(|x| x.to_bits()).collect()).collect()
        };
        prop_assert_eq!(bits(&t.columns), bits(&w.columns), "{}", shown);
        let names = w.header.map(|h| h.iter().map(|n| n.trim().to_string()).collect::<Vec<_>>());
        prop_assert_eq!(t.dialect.header, names, "{}", shown);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let _ = read(&bytes, &Options::default());
        let page = Options {
            layouts: &[&["t", "y"], &["t", "u", "y"]],
            min_rows: 3,
            max_rows: 5,
            increasing: true,
            ..Options::default()
        };
        if let Err(e) = read(&bytes, &page) {
            let _ = e.in_file("x.csv");
        }
    }

    #[test]
    fn table_like_bytes_never_panic(
        bytes in proptest::collection::vec(proptest::sample::select(TABLE_BYTES), 0..400),
        required in any::<bool>(),
    ) {
        let opts = Options {
            layouts: &[&["t", "u"]],
            header_required: required,
            increasing: true,
            ..Options::default()
        };
        match read(&bytes, &opts) {
            Ok(t) => {
                prop_assert!(t.columns.iter().all(|c| c.len() == t.rows()));
                prop_assert!(t.columns.iter().flatten().all(|x| x.is_finite()));
                for r in 1..=t.rows() {
                    let _ = t.line_of(r);
                }
            }
            Err(e) => {
                let _ = e.in_file("x.csv");
            }
        }
    }

    #[test]
    fn arbitrary_text_never_panics_the_number_reader(s in "\\PC{0,24}") {
        let _ = parse_number(&s).map_err(|e| e.to_string());
    }
}
