//! Controllers: the discrete [`Pid`] that also runs on the bench, the continuous [`pid`]
//! transfer function, design helpers, and the root locus of a loop under a varying gain.

pub mod design;
mod pid;
mod rlocus;

pub use pid::{Pid, PidConfig, pid};
pub use rlocus::{RootLocus, default_gains, rlocus, rlocus_between, rlocus_poles};
