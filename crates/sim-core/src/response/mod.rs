//! Responses: time ([`step`], [`impulse`], [`initial`], [`lsim`]), step metrics ([`stepinfo`]) and
//! frequency ([`freqresp`], [`bode`], [`margin`], [`bandwidth`]).
//!
//! Computation never plots: every function returns data.

mod freq;
mod stepinfo;
mod time;
mod warning;

pub use freq::{Bode, Margins, bandwidth, bode, freqresp, logspace, margin, phase_deg};
pub use stepinfo::{StepInfo, StepInfoOptions, stepinfo, stepinfo_data};
pub use time::{
    AUTO_T_MAX, Hold, Simulator, TimeResponse, TimeSpec, auto_time, auto_window, impulse, initial,
    lsim, lsim_owned, step,
};
pub use warning::Warning;
