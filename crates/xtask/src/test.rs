//! `cargo xtask test`: the one command CI runs.

use crate::{firmware, sh, web};

pub fn run(_args: &[String]) -> Result<(), String> {
    sh::run("cargo", &["fmt", "--all", "--check"])?;
    sh::run(
        "cargo",
        &["clippy", "--workspace", "--all-targets", "--locked", "--", "-D", "warnings"],
    )?;
    sh::run("cargo", &["test", "--workspace", "--locked"])?;
    // The lab renderer is behind a feature that only the build and the tests enable.
    sh::run("cargo", &["test", "--locked", "-p", "loopbook-labs", "--features", "render"])?;
    ensure_wasm_target()?;
    // The pure crates must keep building for the browser.
    sh::run(
        "cargo",
        &[
            "build",
            "--locked",
            "-p",
            "sim-core",
            "-p",
            "loopbook-labs",
            "-p",
            "loopbook-protocol",
            "-p",
            "loopbook-virtual-bench",
            "-p",
            "loopbook-tabular",
            "--target",
            "wasm32-unknown-unknown",
        ],
    )?;
    // Web Serial code only exists for wasm32, so the native clippy run above never sees it.
    sh::run(
        "cargo",
        &[
            "clippy",
            "--locked",
            "-p",
            "loopbook-web",
            "--lib",
            "--features",
            "bench",
            "--target",
            "wasm32-unknown-unknown",
            "--",
            "-D",
            "warnings",
        ],
    )?;
    // The lighter lab module (no pole-zero/root-locus plots, animation or workbench).
    sh::run(
        "cargo",
        &[
            "clippy",
            "--locked",
            "-p",
            "loopbook-web",
            "--lib",
            "--no-default-features",
            "--target",
            "wasm32-unknown-unknown",
            "--",
            "-D",
            "warnings",
        ],
    )?;
    // The fuzz target lives in its own workspace (cargo fuzz needs that); keep it compiling.
    sh::run("cargo", &["check", "--manifest-path", "crates/protocol/fuzz/Cargo.toml"])?;
    web::test(&[])?;
    firmware::test(&[])?;
    eprintln!("xtask: all checks passed");
    Ok(())
}

/// Adds the wasm32 target through rustup when it is missing.
pub fn ensure_wasm_target() -> Result<(), String> {
    let installed = sh::output("rustup", &["target", "list", "--installed"])?;
    if installed.lines().any(|l| l.trim() == "wasm32-unknown-unknown") {
        return Ok(());
    }
    sh::run("rustup", &["target", "add", "wasm32-unknown-unknown"])
}
