#![no_std]
//! The Loopbook bench link codec.
