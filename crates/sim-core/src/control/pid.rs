//! PID.
