//! Linear time-invariant SISO models.
//!
//! Conventions: polynomial coefficients are in descending powers (MATLAB order); time is in
//! seconds and frequency in rad/s; a discrete model carries its sample time `ts` in its
//! [`Domain`], and mixing domains is a [`SimError::DomainMismatch`](crate::SimError).
//!
//! Models are single-input single-output, which is what every lab in Loopbook needs.

mod connect;
mod convert;
pub(crate) mod discrete;
mod ss;
mod tf;
mod zpk;

pub use connect::{feedback, parallel, series};
pub use discrete::{Discretization, c2d};
pub use ss::{StateSpace, ss};
pub use tf::{RootSet, TransferFunction, tf};
pub use zpk::{Zpk, zpk};

use serde::Serialize;

use crate::error::{Result, SimError};

/// Continuous time, or discrete time with a sample time in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Domain {
    /// Continuous time: the Laplace variable `s`.
    Continuous,
    /// Discrete time with sample time `ts` (s): the shift variable `z`.
    Discrete {
        /// Sample time in seconds, finite and positive.
        ts: f64,
    },
}

impl Domain {
    /// A discrete domain, checking the sample time.
    pub fn discrete(ts: f64) -> Result<Self> {
        if ts.is_finite() && ts > 0.0 {
            Ok(Domain::Discrete { ts })
        } else {
            Err(SimError::InvalidArgument(format!(
                "the sample time must be a positive number of seconds, not {}",
                crate::fmt::num(ts)
            )))
        }
    }

    /// The sample time, for a discrete domain.
    pub fn ts(self) -> Option<f64> {
        match self {
            Domain::Continuous => None,
            Domain::Discrete { ts } => Some(ts),
        }
    }

    /// True for continuous time.
    pub fn is_continuous(self) -> bool {
        matches!(self, Domain::Continuous)
    }

    /// The common domain of two operands, or the error that explains why there is none.
    pub fn join(self, other: Domain) -> Result<Domain> {
        match (self, other) {
            (Domain::Continuous, Domain::Continuous) => Ok(Domain::Continuous),
            (Domain::Discrete { ts }, Domain::Continuous)
            | (Domain::Continuous, Domain::Discrete { ts }) => Err(SimError::DomainMismatch { ts }),
            (Domain::Discrete { ts: a }, Domain::Discrete { ts: b }) => {
                if (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) {
                    Ok(Domain::Discrete { ts: a })
                } else {
                    Err(SimError::SampleTimeMismatch { a, b })
                }
            }
        }
    }
}
