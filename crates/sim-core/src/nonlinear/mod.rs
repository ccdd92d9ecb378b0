//! Nonlinear elements simulated with [`crate::ode`]: friction with stick–slip.

mod friction;

pub use friction::{Friction, Motion, StickSlip, stick_slip};
