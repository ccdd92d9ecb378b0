//! The recording of a bench run: metadata and columns, checked once when it is made.

use crate::error::Error;
use crate::fmt::num;
use crate::meta::Meta;

/// The time column, s since an origin of the caller's choosing (the page's: the first sample).
pub const T_S: &str = "t_s";
/// The applied voltage `v_applied` of section 5.2 of `docs/protocol.md`, V.
pub const U_V: &str = "u_V";
/// The raw encoder count, unwrapped (an `i64` sum of wrapping differences, section 8).
pub const COUNT: &str = "count";
/// The host's velocity over the sample interval that ends at `t_s`, rad/s (section 8).
pub const VELOCITY_RAD_S: &str = "velocity_rad_s";
/// The reference `r(t)` of the loop (V, rad/s or rad).
pub const SETPOINT: &str = "setpoint";

/// The columns every recording has, in the order the files write them.
pub const REQUIRED: [&str; 5] = [T_S, U_V, COUNT, VELOCITY_RAD_S, SETPOINT];

/// The largest |count| a recording holds: 2⁵³, the largest range in which every integer is an
/// `f64`, so that a MAT-file's double column keeps the counts exactly. At the rig's speeds
/// (below 16 000 counts/s) that is more than 17 000 years of turning one way.
pub const COUNT_MAX: i64 = 1 << 53;

/// The values of a column.
#[derive(Debug, Clone)]
pub enum Values {
    /// Numbers; NaN is a missing value (the velocity of the first sample, where there is no
    /// interval before it), and every other value is finite.
    Real(Vec<f64>),
    /// The encoder count.
    Count(Vec<i64>),
}

impl Values {
    pub fn len(&self) -> usize {
        match self {
            Values::Real(v) => v.len(),
            Values::Count(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value of row `i` (0-based) as an `f64` (exact: counts are within ±2⁵³).
    pub fn get(&self, i: usize) -> Option<f64> {
        match self {
            Values::Real(v) => v.get(i).copied(),
            // Exact within ±2⁵³ (COUNT_MAX), which `Recording::new` checks.
            #[allow(clippy::cast_precision_loss)]
            Values::Count(v) => v.get(i).map(|&c| c as f64),
        }
    }
}

/// Two columns are the same when they hold the same bits, every missing value (NaN) being one
/// and the same: `0.0` and `-0.0` differ, as they do in a file.
impl PartialEq for Values {
    fn eq(&self, other: &Values) -> bool {
        match (self, other) {
            (Values::Real(a), Values::Real(b)) => {
                a.len() == b.len()
                    && a.iter()
                        .zip(b)
                        .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
            }
            (Values::Count(a), Values::Count(b)) => a == b,
            _ => false,
        }
    }
}

/// A named column. The name carries the unit (`u_V`, `velocity_rad_s`).
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub name: String,
    pub values: Values,
}

impl Column {
    pub fn real(name: impl Into<String>, values: Vec<f64>) -> Column {
        Column { name: name.into(), values: Values::Real(values) }
    }

    pub fn count(values: Vec<i64>) -> Column {
        Column { name: COUNT.into(), values: Values::Count(values) }
    }
}

/// A recording of a bench run: its metadata and its columns, `t_s` first, then at least
/// `u_V`, `count`, `velocity_rad_s` and `setpoint`, then any further ones, all of the same
/// length (one value per sample), with the time increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    meta: Meta,
    columns: Vec<Column>,
}

/// Whether a column name can be written in every format: a CSV header cell that needs no
/// quoting and is no number, a MATLAB label.
fn name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("a column needs a name")
    } else if name.trim() != name {
        Some("a column name cannot start or end with a space")
    } else if name.chars().any(|c| {
        matches!(c, ',' | ';' | '"' | '\t') || c.is_control() || c == '\u{2028}' || c == '\u{2029}'
    }) {
        Some("a column name cannot hold `,`, `;`, `\"`, tabs or line breaks")
    } else if name.starts_with('#') {
        Some("a column name cannot start with #")
    } else if loopbook_tabular::looks_numeric(name) {
        Some("a column name cannot be a number")
    } else {
        None
    }
}

impl Recording {
    /// Checks and makes a recording. Every problem is said for a student: which column, which
    /// row (counting samples from 1), what to change.
    pub fn new(meta: Meta, columns: Vec<Column>) -> Result<Recording, Error> {
        meta.check()?;
        let mut seen: Vec<String> = Vec::with_capacity(columns.len());
        for c in &columns {
            if let Some(why) = name_problem(&c.name) {
                return Err(Error::at(format!("the column `{}`", c.name), why));
            }
            let lower = c.name.to_lowercase();
            if seen.contains(&lower) {
                return Err(Error::at(
                    format!("the column `{}`", c.name),
                    "it is there twice; give every column its own name",
                ));
            }
            seen.push(lower);
        }
        let missing: Vec<&str> =
            REQUIRED.iter().copied().filter(|r| !columns.iter().any(|c| c.name == *r)).collect();
        if !missing.is_empty() {
            return Err(Error::new(format!(
                "the recording has no column{} {}; a recording has the columns {} (then any further ones)",
                if missing.len() == 1 { "" } else { "s" },
                missing.join(", "),
                REQUIRED.join(", ")
            )));
        }
        let Some(first) = columns.first().filter(|c| c.name == T_S) else {
            return Err(Error::new("the first column must be the time, `t_s`"));
        };
        let rows = first.values.len();
        if rows == 0 {
            return Err(Error::new("the recording has no samples; record at least one"));
        }
        for c in &columns {
            if c.values.len() != rows {
                return Err(Error::at(
                    format!("the column `{}`", c.name),
                    format!(
                        "it has {} values, but `t_s` has {rows}; every column needs one value per sample",
                        c.values.len()
                    ),
                ));
            }
            match (&c.values, c.name == COUNT) {
                (Values::Count(v), true) => {
                    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| x.abs() > COUNT_MAX) {
                        return Err(Error::at(
                            format!("row {}, column `count`", i + 1),
                            format!(
                                "{x} is beyond ±2^53 counts; zero the encoder before recording"
                            ),
                        ));
                    }
                }
                (Values::Real(_), true) => {
                    return Err(Error::new("the column `count` must hold whole numbers (counts)"));
                }
                (Values::Count(_), false) => {
                    return Err(Error::at(
                        format!("the column `{}`", c.name),
                        "only the column `count` holds counts; the others hold numbers",
                    ));
                }
                (Values::Real(v), false) => {
                    let time = c.name == T_S;
                    for (i, x) in v.iter().enumerate() {
                        if x.is_infinite() || (time && x.is_nan()) {
                            return Err(Error::at(
                                format!("row {}, column `{}`", i + 1, c.name),
                                if time {
                                    "the time must be a finite number in every row".to_string()
                                } else {
                                    format!(
                                        "{x} is not finite; give a number, or leave the value missing (NaN)"
                                    )
                                },
                            ));
                        }
                    }
                    if time {
                        for (i, w) in v.windows(2).enumerate() {
                            if let [a, b] = *w
                                && b <= a
                            {
                                return Err(Error::at(
                                    format!("row {}, column `t_s`", i + 2),
                                    format!(
                                        "t_s = {} does not come after the previous time {}; the time column must increase",
                                        num(b),
                                        num(a)
                                    ),
                                ));
                            }
                        }
                    }
                }
            }
        }
        Ok(Recording { meta, columns })
    }

    pub fn meta(&self) -> &Meta {
        &self.meta
    }

    /// Every column, `t_s` first.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The number of samples (at least 1).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// The time column, s.
    pub fn t_s(&self) -> &[f64] {
        self.real(T_S).unwrap_or(&[])
    }

    /// The encoder count.
    pub fn count(&self) -> &[i64] {
        match self.column(COUNT).map(|c| &c.values) {
            Some(Values::Count(v)) => v,
            _ => &[],
        }
    }

    /// A column of numbers by name (NaN where a value is missing).
    pub fn real(&self, name: &str) -> Option<&[f64]> {
        match self.column(name).map(|c| &c.values) {
            Some(Values::Real(v)) => Some(v),
            _ => None,
        }
    }

    /// Replaces the metadata (checked as in [`Recording::new`]).
    pub fn set_meta(&mut self, meta: Meta) -> Result<(), Error> {
        meta.check()?;
        self.meta = meta;
        Ok(())
    }

    /// The metadata and the columns.
    pub fn into_parts(self) -> (Meta, Vec<Column>) {
        (self.meta, self.columns)
    }
}
