//! Firmware: host unit tests of the portable core, AVR builds, firmware-in-the-loop tests.

/// Called by `cargo xtask test` and `cargo xtask firmware`.
pub fn test(_args: &[String]) -> Result<(), String> {
    Ok(())
}
