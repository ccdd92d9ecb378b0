#![cfg_attr(
    test,
    allow(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::float_cmp
    )
)]
//! Recordings of bench runs, and the three formats people use for them: CSV, JSON and
//! MAT-file. Bytes in, bytes out: no I/O, no clock, no panics on any input; it builds for
//! native and `wasm32`.
//!
//! Conventions:
//!
//! - A [`Recording`] is [`Meta`] (what ran, on what, with which settings; every field
//!   optional) and named columns, one value per sample. The name carries the unit.
//! - The columns are `t_s` first (s, increasing), then at least `u_V` (the applied voltage,
//!   V), `count` (the raw encoder count, unwrapped, an `i64` within ±2⁵³), `velocity_rad_s`
//!   (the host's velocity over the interval ending at `t_s`, rad/s, section 8 of
//!   `docs/protocol.md`) and `setpoint` (the loop's `r(t)`: V, rad/s or rad), then any
//!   further ones (`device_velocity_rad_s`, …).
//! - A missing value is NaN in memory, an empty cell in CSV, `null` in JSON and NaN in a
//!   MAT-file. Every other value is finite.
//! - The formats keep everything: each value bit for bit (also `-0`), every metadata field,
//!   the order of the columns and of the extra fields. `docs/recordings.md` describes them.
//! - Errors are written for a student ([`Error::in_file`] puts the file's name first).
//!
//! ```
//! use loopbook_recording::{Column, Format, Meta, Recording, Signal, Source};
//! let meta = Meta {
//!     label: Some("Step 0 → 7 V".into()),
//!     lab: Some("hexamotor-velocity".into()),
//!     source: Some(Source::Virtual),
//!     signal: Some(Signal::Step { initial: 0.0, r#final: 7.0, t_step_s: 0.0 }),
//!     counts_per_rev: Some(979.62),
//!     ..Meta::default()
//! };
//! let rec = Recording::new(meta, vec![
//!     Column::real("t_s", vec![0.0, 0.005, 0.01]),
//!     Column::real("u_V", vec![7.0, 7.0, 7.0]),
//!     Column::count(vec![0, 3, 9]),
//!     Column::real("velocity_rad_s", vec![f64::NAN, 3.85, 7.69]),
//!     Column::real("setpoint", vec![7.0, 7.0, 7.0]),
//! ])?;
//! let csv = Format::Csv.write(&rec)?;
//! let text = String::from_utf8_lossy(&csv);
//! assert!(text.starts_with("# format: loopbook-recording\n# version: 1\n# label: Step 0 → 7 V\n"));
//! assert!(text.contains("# signal.final: 7\n"));
//! assert!(text.ends_with("t_s,u_V,count,velocity_rad_s,setpoint\n0,7,0,,7\n0.005,7,3,3.85,7\n0.01,7,9,7.69,7\n"));
//! let mat = Format::Mat.write(&Format::Json.read(&Format::Json.write(&Format::Csv.read(&csv)?)?)?)?;
//! assert_eq!(Format::Mat.read(&mat)?, rec);
//!
//! let e = Format::Csv.read(b"t,y\n0,1\n0.1,2\n").unwrap_err();
//! assert_eq!(
//!     e.in_file("run.csv"),
//!     "run.csv: the header `t,y` has no columns t_s, u_V, count, velocity_rad_s, setpoint; a recording's header is `t_s,u_V,count,velocity_rad_s,setpoint` (further columns may follow)"
//! );
//! # Ok::<(), loopbook_recording::Error>(())
//! ```
//!
//! Depends on loopbook-tabular (the CSV table, read as every other table of the book),
//! serde and serde_json (JSON) and miniz_oxide (inflating MATLAB's compressed variables).

mod csv;
mod error;
mod fmt;
mod format;
mod json;
mod mat;
mod meta;
mod model;
mod summary;

pub use csv::{FORMAT, VERSION, from_csv, to_csv};
pub use error::Error;
pub use format::Format;
pub use json::{from_json, to_json};
pub use mat::{from_mat, to_mat};
pub use meta::{Controller, KEYS, LoopKind, Meta, Node, Signal, Source, Tree};
pub use model::{
    COUNT, COUNT_MAX, Column, REQUIRED, Recording, SETPOINT, T_S, U_V, VELOCITY_RAD_S, Values,
};
pub use summary::{ColumnSummary, Summary};
