//! Nonlinear and sampled-data systems simulated with [`crate::ode`]: friction with stick–slip,
//! and continuous plants under a discrete controller with a zero-order hold.

mod friction;
mod sampled;

pub use friction::{Friction, Motion, StickSlip, stick_slip};
pub use sampled::{Sample, sampled_loop};
