//! # sim-core: Loopbook's numerics
//!
//! Pure computation: no clock, no I/O, no web, no plotting. Builds for native and `wasm32`.
//!
//! ## Conventions
//! - Models are SISO. Polynomials are in **descending** powers of `s` (or `z`), MATLAB order.
//! - Time is in seconds, frequency in rad/s, phase in degrees, magnitude in dB only where a name
//!   says `db`.
//! - The time domain is part of every model ([`Domain`]): continuous, or discrete with a sample
//!   time. Mixing them is a typed error.
//! - Every fallible function returns [`SimError`], whose message is written for a student.
//!   "Does not exist" (a response that never settles, an infinite margin) is `None`, never a
//!   made-up number.
//!
//! ## Shape
//! `lti` (models, conversion, connection, discretisation) → `analysis` (poles, zeros, DC gain,
//! damping) → `response` (time responses, stepinfo, frequency responses) → `control` (PID and
//! design helpers) → `expr` (the expression language students type).
//!
//! ```
//! use sim_core::{lti::tf, response::{step, stepinfo, StepInfoOptions, TimeSpec}};
//! let g = tf(&[1.0], &[1.0, 1.0]).unwrap();
//! let r = step(&g, &TimeSpec::Uniform { t_final: 5.0, dt: 0.01 }).unwrap();
//! assert!((r.y[100] - (1.0 - (-1.0f64).exp())).abs() < 1e-12); // 1 - e^-t at t = 1
//! let info = stepinfo(&g, &StepInfoOptions::default()).unwrap();
//! assert!((info.rise_time.unwrap() - 9f64.ln()).abs() < 1e-3); // ln 9 for a first-order lag
//! ```

pub mod analysis;
pub mod control;
pub mod error;
pub mod estimate;
pub mod expr;
pub mod fmt;
pub mod ident;
pub mod lti;
pub mod model;
pub mod noise;
pub mod nonlinear;
pub mod ode;
pub mod poly;
pub mod response;

pub use error::{Result, SimError};
pub use lti::{Domain, StateSpace, TransferFunction, Zpk};
pub use num_complex::Complex64;
