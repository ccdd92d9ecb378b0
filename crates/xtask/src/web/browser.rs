//! The browser tests (the plot layer's wasm-bindgen tests and the Playwright suite) and the web
//! benchmark, in headless Chromium.

use super::{BuildOptions, WASM_TARGET, build_with, ensure_wasm_bindgen, path_str, target_dir};
use std::path::Path;
use std::path::PathBuf;

use crate::sh;

fn e2e_dir() -> PathBuf {
    sh::root().join("tests").join("e2e")
}

/// Installs chromium, chromedriver, node and the npm test packages when they are missing.
fn ensure_browser_tools() -> Result<(), String> {
    sh::apt_install(&["chromium", "chromium-driver"])?;
    if !sh::have("node") || !sh::have("npm") {
        sh::apt_install(&["nodejs", "npm"])?;
    }
    let dir = e2e_dir();
    if !dir.join("node_modules").join("playwright-core").is_dir() {
        sh::run_in(&dir, "npm", &["ci", "--no-audit", "--no-fund"])?;
    }
    Ok(())
}

/// Runs the plot layer's wasm-bindgen tests in headless Chromium.
fn wasm_bindgen_tests() -> Result<(), String> {
    let bindgen = ensure_wasm_bindgen()?;
    let runner = Path::new(&bindgen).with_file_name("wasm-bindgen-test-runner");
    let runner = if runner.is_file() {
        runner.to_string_lossy().into_owned()
    } else {
        "wasm-bindgen-test-runner".to_string()
    };
    let chromedriver = ["/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver"]
        .into_iter()
        .find(|p| Path::new(p).is_file())
        .ok_or("chromedriver was not found (Debian package chromium-driver)")?;
    // The runner reads the headless Chromium flags from crates/web/webdriver.json (cargo runs
    // it in the package folder).
    eprintln!(
        "+ cargo test -p loopbook-web --target {WASM_TARGET} --test browser (headless Chromium)"
    );
    let status = std::process::Command::new("cargo")
        .args([
            "test",
            "--locked",
            "-p",
            "loopbook-web",
            "--target",
            WASM_TARGET,
            "--test",
            "browser",
        ])
        .current_dir(sh::root())
        .env(format!("CARGO_TARGET_{}_RUNNER", "WASM32_UNKNOWN_UNKNOWN"), &runner)
        .env("CHROMEDRIVER", chromedriver)
        .env("WASM_BINDGEN_TEST_TIMEOUT", "120")
        .status()
        .map_err(|e| format!("could not start cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("the wasm tests of loopbook-web failed ({status})"))
    }
}

/// Browser tests, called by `cargo xtask test`: the plot layer's wasm-bindgen tests in headless
/// Chromium, then the Playwright suite against a fresh build of the site.
pub fn test(args: &[String]) -> Result<(), String> {
    ensure_browser_tools()?;
    wasm_bindgen_tests()?;
    let out = target_dir().join("site-test");
    let dist = build_with(&BuildOptions { out, optimise: true })?;
    let dist_s = path_str(&dist)?.to_string();
    let mut node_args = vec!["--test".to_string(), "--test-concurrency=1".to_string()];
    if args.is_empty() {
        let mut files: Vec<String> = std::fs::read_dir(e2e_dir())
            .map_err(|e| format!("could not list tests/e2e: {e}"))?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| n.ends_with(".test.mjs"))
            .collect();
        files.sort();
        node_args.extend(files);
    } else {
        node_args.extend(args.iter().cloned());
    }
    run_node(&node_args, &dist_s)
}

fn run_node(args: &[String], dist: &str) -> Result<(), String> {
    eprintln!("+ node {} (in tests/e2e, LOOPBOOK_DIST={dist})", args.join(" "));
    let status = std::process::Command::new("node")
        .args(args)
        .current_dir(e2e_dir())
        .env("LOOPBOOK_DIST", dist)
        .status()
        .map_err(|e| format!("could not start node: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("node {} failed ({status})", args.join(" ")))
    }
}

/// `cargo xtask bench-web`: slider-to-frame latency on a step + Bode page at 2 000 points in
/// headless Chromium, and the gzip weight of the first page.
pub fn bench(args: &[String]) -> Result<(), String> {
    ensure_browser_tools()?;
    let out = target_dir().join("site-bench");
    let dist = build_with(&BuildOptions { out, optimise: true })?;
    let dist_s = path_str(&dist)?.to_string();
    let mut node_args = vec!["bench.mjs".to_string()];
    node_args.extend(args.iter().cloned());
    run_node(&node_args, &dist_s)
}
