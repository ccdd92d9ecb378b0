//! Loopbook numerics.
