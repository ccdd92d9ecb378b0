//! Controllers: the discrete [`Pid`] that also runs on the bench, the continuous [`pid`]
//! transfer function, and design helpers.

pub mod design;
mod pid;

pub use pid::{Pid, PidConfig, pid};
