//! What a recording holds, in brief: its metadata and, per column, the range of its values.

use serde::Serialize;

use crate::meta::Tree;
use crate::model::{Recording, Values};

/// One column in brief.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnSummary {
    pub name: String,
    /// The smallest and largest value (missing values aside); `None` when every value is
    /// missing.
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// How many values are missing.
    pub missing: usize,
}

/// A recording in brief, as `loopbook recording info` prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub meta: Tree,
    pub rows: usize,
    /// The first and last time, s.
    pub t_first_s: f64,
    pub t_last_s: f64,
    pub columns: Vec<ColumnSummary>,
}

impl Recording {
    /// The recording in brief.
    pub fn summary(&self) -> Summary {
        let columns = self
            .columns()
            .iter()
            .map(|c| {
                let rows = c.values.len();
                let present = (0..rows).filter_map(|i| c.values.get(i)).filter(|x| !x.is_nan());
                let (min, max) =
                    present.fold((None, None), |(lo, hi): (Option<f64>, Option<f64>), x| {
                        (Some(lo.map_or(x, |l| l.min(x))), Some(hi.map_or(x, |h| h.max(x))))
                    });
                let missing = match &c.values {
                    Values::Real(v) => v.iter().filter(|x| x.is_nan()).count(),
                    Values::Count(_) => 0,
                };
                ColumnSummary { name: c.name.clone(), min, max, missing }
            })
            .collect();
        let t = self.t_s();
        Summary {
            meta: self.meta().to_tree(),
            rows: self.rows(),
            t_first_s: t.first().copied().unwrap_or(0.0),
            t_last_s: t.last().copied().unwrap_or(0.0),
            columns,
        }
    }
}
