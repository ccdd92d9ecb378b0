//! Loopbook web front end.
