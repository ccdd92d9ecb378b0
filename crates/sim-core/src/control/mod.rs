//! Controllers: the discrete [`Pid`] that also runs on the bench, the continuous [`pid`]
//! transfer function, design helpers, and the root locus of a loop under a varying gain.

pub mod design;
mod pid;
mod rlocus;
mod sampled_pi;

pub use pid::{Pid, PidConfig, pid};
pub use rlocus::{RootLocus, default_gains, rlocus, rlocus_between, rlocus_poles};
pub use sampled_pi::{
    IsoPoint, SampledPlant, design_sampled_pi, iso_overshoot, sampled_overshoot, sampled_step,
};
