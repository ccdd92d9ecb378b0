//! The wasm modules: cargo for wasm32, then wasm-bindgen at the version Cargo.lock pins, then
//! wasm-opt when binaryen is there.

use super::patch::repair_table_exports;
use super::{WASM_FEATURES, WASM_PROFILE, WASM_TARGET, path_str};
use std::path::{Path, PathBuf};

use crate::sh;

/// Compiles `package` for wasm32 with `features` and returns a copy of the `.wasm` file named
/// `<name>.module.wasm` (the lab and bench modules come out of cargo under the same name).
/// `defaults` keeps the package's default features; `fast` builds sim-core at opt-level 3
/// (everything else stays optimised for size).
pub(super) fn build_wasm(
    name: &str,
    package: &str,
    features: &[&str],
    defaults: bool,
    fast: bool,
) -> Result<PathBuf, String> {
    crate::test::ensure_wasm_target()?;
    let features = features.join(",");
    let mut args = vec![
        "build",
        "--locked",
        "-p",
        package,
        "--lib",
        "--target",
        WASM_TARGET,
        "--profile",
        WASM_PROFILE,
    ];
    if fast {
        args.extend_from_slice(&["--config", "profile.wasm-release.package.sim-core.opt-level=3"]);
    }
    if !defaults {
        args.push("--no-default-features");
    }
    if !features.is_empty() {
        args.extend_from_slice(&["--features", &features]);
    }
    // Keep the `target_features` section so that wasm-bindgen sees the wasm features in use
    // (wasm-opt strips the rest), and optimise for size: opt-level "z" ships about 6 % less
    // gzip than the profile's "s" (305 KB against 325 KB for the lab module when measured), and
    // the time-critical loops (simulation, decimation) stay well inside a frame.
    sh::run_env(
        &sh::root(),
        "cargo",
        &args,
        &[
            ("CARGO_PROFILE_WASM_RELEASE_STRIP", "debuginfo"),
            ("CARGO_PROFILE_WASM_RELEASE_OPT_LEVEL", "z"),
        ],
    )?;
    let dir = target_dir().join(WASM_TARGET).join(WASM_PROFILE);
    let wasm = dir.join(format!("{}.wasm", package.replace('-', "_")));
    if !wasm.is_file() {
        return Err(format!("cargo did not produce {}", wasm.display()));
    }
    let copy = dir.join(format!("{name}.module.wasm"));
    std::fs::copy(&wasm, &copy).map_err(|e| format!("could not copy {}: {e}", wasm.display()))?;
    Ok(copy)
}

/// Cargo's target folder, honouring `CARGO_TARGET_DIR`.
pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) if !d.is_empty() => {
            let d = PathBuf::from(d);
            if d.is_absolute() { d } else { sh::root().join(d) }
        }
        _ => sh::root().join("target"),
    }
}

/// The wasm-bindgen version pinned in Cargo.lock.
fn locked_version(package: &str) -> Result<String, String> {
    let lock = std::fs::read_to_string(sh::root().join("Cargo.lock"))
        .map_err(|e| format!("could not read Cargo.lock: {e}"))?;
    let wanted = format!("name = \"{package}\"");
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if line.trim() == wanted
            && let Some(v) = lines.next().and_then(|l| l.trim().strip_prefix("version = "))
        {
            return Ok(v.trim_matches('"').to_string());
        }
    }
    Err(format!("`{package}` is not in Cargo.lock"))
}

fn cargo_bin(name: &str) -> PathBuf {
    let home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")))
        .unwrap_or_else(|| PathBuf::from(".cargo"));
    home.join("bin").join(name)
}

fn tool_version(program: &str) -> Option<String> {
    let out = std::process::Command::new(program).arg("--version").output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    text.split_whitespace().nth(1).map(str::to_string)
}

/// Finds `wasm-bindgen` at the Cargo.lock version, installing wasm-bindgen-cli when it is
/// missing or at another version. Returns the program to run.
pub fn ensure_wasm_bindgen() -> Result<String, String> {
    let version = locked_version("wasm-bindgen")?;
    let candidates =
        [cargo_bin("wasm-bindgen").to_string_lossy().into_owned(), "wasm-bindgen".into()];
    for c in &candidates {
        if tool_version(c).as_deref() == Some(version.as_str()) {
            return Ok(c.clone());
        }
    }
    eprintln!("xtask: installing wasm-bindgen-cli {version} (a few minutes, once)");
    let locked =
        sh::run("cargo", &["install", "wasm-bindgen-cli", "--version", &version, "--locked"]);
    if locked.is_err() {
        sh::run("cargo", &["install", "wasm-bindgen-cli", "--version", &version, "--force"])?;
    }
    let installed = cargo_bin("wasm-bindgen").to_string_lossy().into_owned();
    match tool_version(&installed) {
        Some(v) if v == version => Ok(installed),
        other => Err(format!(
            "wasm-bindgen {version} is needed but {} was found after installing",
            other.unwrap_or_else(|| "nothing".into())
        )),
    }
}

/// `wasm-opt -Oz` in place, when binaryen is (or can be made) available.
pub(super) fn optimise_wasm(wasm: &Path, fast: bool) -> Result<(), String> {
    if !sh::have("wasm-opt")
        && let Err(e) = sh::apt_install(&["binaryen"])
    {
        eprintln!("xtask: wasm-opt is not available ({e}); the wasm is shipped unoptimised");
        return Ok(());
    }
    let tmp = wasm.with_extension("opt.wasm");
    // `--converge` repeats -Oz until it stops shrinking the module. `--low-memory-unused` lets
    // wasm-opt fold constant offsets into loads and stores, which is sound for rustc's output:
    // the stack comes first in memory and grows down towards address 0, so the lowest kilobyte
    // is only reached by a stack about to overflow. Together they take 2.6 KB off the gzipped
    // lab module.
    // A `fast` module gets -O3 instead, which keeps the speed its sim-core was built for.
    let mut args = if fast {
        vec!["-O3", "--low-memory-unused", "--strip-debug", "--strip-producers"]
    } else {
        vec!["-Oz", "--converge", "--low-memory-unused", "--strip-debug", "--strip-producers"]
    };
    args.extend_from_slice(WASM_FEATURES);
    let w = path_str(wasm)?;
    let t = path_str(&tmp)?;
    args.extend_from_slice(&[w, "-o", t]);
    sh::run("wasm-opt", &args)?;
    let mut bytes =
        std::fs::read(&tmp).map_err(|e| format!("could not read {}: {e}", tmp.display()))?;
    if repair_table_exports(&mut bytes)? {
        eprintln!("xtask: repaired the externref table export that this wasm-opt mis-wrote");
    }
    std::fs::write(wasm, &bytes).map_err(|e| format!("could not write {}: {e}", wasm.display()))?;
    std::fs::remove_file(&tmp).map_err(|e| format!("could not remove {}: {e}", tmp.display()))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
    use super::*;

    #[test]
    fn lock_file_pins_wasm_bindgen() {
        let v = locked_version("wasm-bindgen").unwrap();
        assert!(v.starts_with("0.2."), "{v}");
    }
}
