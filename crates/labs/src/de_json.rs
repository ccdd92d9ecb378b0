//! The page's reader of the lab types (feature `nanoserde`): `nanoserde::DeJson` for the types
//! whose serde form the derive cannot express, reading exactly the JSON that serde writes.
//!
//! The structs derive `DeJson` beside their serde derives, field by field with the same names
//! and defaults. Written here by hand:
//! - [`Scalar`] and [`Tolerance`], which serde reads untagged: a number or a string;
//! - the unit enums [`FigureKind`] and [`Marker`], read by the names of their `ALL` tables, so
//!   that the page's reader and serde's cannot drift apart.

use crate::{FigureKind, Marker, Scalar, Tolerance};
use core::str::Chars;
use nanoserde::{DeJson, DeJsonErr, DeJsonState, DeJsonTok};

/// Whether the current token is a number.
fn at_number(s: &DeJsonState) -> bool {
    matches!(s.tok, DeJsonTok::U64(_) | DeJsonTok::I64(_) | DeJsonTok::F64(_))
}

impl DeJson for Scalar {
    fn de_json(s: &mut DeJsonState, i: &mut Chars) -> Result<Self, DeJsonErr> {
        let value =
            if at_number(s) { Scalar::Number(s.as_f64()?) } else { Scalar::Expr(s.as_string()?) };
        s.next_tok(i)?;
        Ok(value)
    }
}

impl DeJson for Tolerance {
    fn de_json(s: &mut DeJsonState, i: &mut Chars) -> Result<Self, DeJsonErr> {
        let tol = if at_number(s) {
            Tolerance::from_number(s.as_f64()?)
        } else {
            s.as_string()?.parse::<Tolerance>()
        };
        let tol = tol.map_err(|e| s.err_parse(&e.0))?;
        s.next_tok(i)?;
        Ok(tol)
    }
}

/// The entry of `all` whose `name` is the current string token.
fn named<T: Copy>(
    all: &[T],
    name: fn(T) -> &'static str,
    s: &mut DeJsonState,
    i: &mut Chars,
) -> Result<T, DeJsonErr> {
    let text = s.as_string()?;
    let value = all.iter().copied().find(|&v| name(v) == text).ok_or_else(|| s.err_enum(&text))?;
    s.next_tok(i)?;
    Ok(value)
}

impl DeJson for FigureKind {
    fn de_json(s: &mut DeJsonState, i: &mut Chars) -> Result<Self, DeJsonErr> {
        named(&FigureKind::ALL, FigureKind::name, s, i)
    }
}

impl DeJson for Marker {
    fn de_json(s: &mut DeJsonState, i: &mut Chars) -> Result<Self, DeJsonErr> {
        named(&Marker::ALL, Marker::name, s, i)
    }
}
