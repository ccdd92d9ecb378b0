//! `cargo xtask test`: the one command CI runs.

use crate::{firmware, sh, web};

pub fn run(_args: &[String]) -> Result<(), String> {
    sh::run("cargo", &["fmt", "--all", "--check"])?;
    sh::run(
        "cargo",
        &["clippy", "--workspace", "--all-targets", "--locked", "--", "-D", "warnings"],
    )?;
    // The recording formats are also checked by readers that share no code with ours
    // (scipy.io.loadmat, Python's json and csv): their test requires the venv.
    let python = ensure_scipy_venv()?;
    sh::run_env(
        &sh::root(),
        "cargo",
        &["test", "--workspace", "--locked"],
        &[("LOOPBOOK_PYTHON", &python), ("LOOPBOOK_REQUIRE_PYTHON", "1")],
    )?;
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
            "-p",
            "loopbook-recording",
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

/// The scipy and numpy of the reference checks, as `bench/lsim_vs_scipy.sh` and
/// `tests/reference/generate.py` pin them.
const SCIPY: &str = "scipy==1.17.1";
const NUMPY: &str = "numpy==2.4.6";

/// Sets up `bench/.venv` with scipy from PyPI when it is missing or lacks scipy (about 20 s
/// from a warm pip cache), and returns its python.
pub fn ensure_scipy_venv() -> Result<String, String> {
    let venv = sh::root().join("bench/.venv");
    let python = venv.join("bin/python");
    let shown = python.display().to_string();
    let ready = std::process::Command::new(&python)
        .args(["-c", "import scipy.io, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ready {
        eprintln!("xtask: setting up {} with {SCIPY} and {NUMPY} from PyPI", venv.display());
        let dir = venv.display().to_string();
        sh::run("python3", &["-m", "venv", &dir])?;
        sh::run(&shown, &["-m", "pip", "install", "--quiet", SCIPY, NUMPY])?;
    }
    Ok(shown)
}

/// Adds the wasm32 target through rustup when it is missing.
pub fn ensure_wasm_target() -> Result<(), String> {
    let installed = sh::output("rustup", &["target", "list", "--installed"])?;
    if installed.lines().any(|l| l.trim() == "wasm32-unknown-unknown") {
        return Ok(());
    }
    sh::run("rustup", &["target", "add", "wasm32-unknown-unknown"])
}
