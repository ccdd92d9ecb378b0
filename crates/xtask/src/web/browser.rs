//! The browser tests (the plot layer's wasm-bindgen tests and the Playwright suite) and the web
//! benchmark, in headless Chromium.

use super::{BuildOptions, WASM_TARGET, build_with, ensure_wasm_bindgen, path_str, target_dir};
use std::path::Path;
use std::path::PathBuf;

use crate::sh;

fn e2e_dir() -> PathBuf {
    sh::root().join("tests").join("e2e")
}

/// Installs chromium, chromedriver and node when they are missing, and the npm test packages
/// (`npm ci`) when one is missing or not at the version that tests/e2e/package.json pins.
fn ensure_browser_tools() -> Result<(), String> {
    sh::apt_install(&["chromium", "chromium-driver"])?;
    if !sh::have("node") || !sh::have("npm") {
        sh::apt_install(&["nodejs", "npm"])?;
    }
    let dir = e2e_dir();
    let manifest = std::fs::read_to_string(dir.join("package.json"))
        .map_err(|e| format!("could not read tests/e2e/package.json: {e}"))?;
    let missing = dev_dependencies(&manifest).into_iter().any(|(name, version)| {
        let installed = dir.join("node_modules").join(&name).join("package.json");
        let text = std::fs::read_to_string(installed).unwrap_or_default();
        !text.contains(&format!("\"version\": \"{version}\""))
    });
    if missing {
        sh::run_in(&dir, "npm", &["ci", "--no-audit", "--no-fund"])?;
    }
    Ok(())
}

/// The `devDependencies` of a package.json, as (name, version): the test suite pins exact
/// versions, one `"name": "version"` per line.
fn dev_dependencies(manifest: &str) -> Vec<(String, String)> {
    let Some(start) = manifest.find("\"devDependencies\"") else { return Vec::new() };
    let rest = manifest.get(start..).unwrap_or_default();
    let body = rest.split_once('{').map(|(_, b)| b).unwrap_or_default();
    let body = body.split_once('}').map(|(b, _)| b).unwrap_or_default();
    body.split(',')
        .filter_map(|entry| {
            let (name, version) = entry.split_once(':')?;
            let unquote = |s: &str| s.trim().trim_matches('"').to_string();
            Some((unquote(name), unquote(version)))
        })
        .filter(|(name, _)| !name.is_empty())
        .collect()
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

/// The page's firmware installer against the real bootloaders on the simavr harness
/// (`tests/e2e/flash.fil.mjs`), called by `cargo xtask firmware` once the harness is built. It
/// uses the site the browser tests built, and builds it when they have not run.
pub fn flash_test(harness: &str) -> Result<(), String> {
    ensure_browser_tools()?;
    let out = target_dir().join("site-test");
    let dist = if out.join(super::MARKER).exists() {
        out
    } else {
        build_with(&BuildOptions { out, optimise: true })?
    };
    let dist_s = path_str(&dist)?.to_string();
    let args = ["--test".to_string(), "flash.fil.mjs".to_string()];
    run_node_with(&args, &dist_s, &[("LOOPBOOK_FIL_HARNESS", harness)])
}

fn run_node(args: &[String], dist: &str) -> Result<(), String> {
    run_node_with(args, dist, &[])
}

fn run_node_with(args: &[String], dist: &str, env: &[(&str, &str)]) -> Result<(), String> {
    eprintln!("+ node {} (in tests/e2e, LOOPBOOK_DIST={dist})", args.join(" "));
    let status = std::process::Command::new("node")
        .args(args)
        .current_dir(e2e_dir())
        .env("LOOPBOOK_DIST", dist)
        .envs(env.iter().copied())
        .status()
        .map_err(|e| format!("could not start node: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("node {} failed ({status})", args.join(" ")))
    }
}

/// `cargo xtask bench-web`: slider-to-frame latency on a step + Bode page at 2 000 points in
/// headless Chromium, the gzip weight of the first page, and Lighthouse's scores of every lab
/// page against the goals for a phone.
pub fn bench(args: &[String]) -> Result<(), String> {
    ensure_browser_tools()?;
    let out = target_dir().join("site-bench");
    let dist = build_with(&BuildOptions { out, optimise: true })?;
    let dist_s = path_str(&dist)?.to_string();
    // sim-core's lsim natively, for the wasm figure bench.mjs measures in the same run.
    let native = sh::output(
        "cargo",
        &[
            "run",
            "--quiet",
            "--release",
            "-p",
            "sim-core",
            "--example",
            "lsim_timing",
            "--",
            "200000",
            "7",
        ],
    )?;
    let native_ns = native
        .split("\"lsim_ns_per_sample\":")
        .nth(1)
        .and_then(|r| r.split(',').next())
        .map(str::to_string)
        .ok_or_else(|| format!("the lsim_timing example printed no figure: {native}"))?;
    let mut node_args = vec!["bench.mjs".to_string()];
    node_args.extend(args.iter().cloned());
    run_node_with(&node_args, &dist_s, &[("LOOPBOOK_NATIVE_LSIM_NS", native_ns.trim())])?;
    lighthouse(&dist)
}

/// Lighthouse's mobile and desktop performance audits of every lab page (`bench/lighthouse`,
/// its npm packages installed there on first use), the site served by `cargo xtask serve`'s
/// server with the build's gzip copies, as a static host would.
fn lighthouse(dist: &std::path::Path) -> Result<(), String> {
    let dir = sh::root().join("bench").join("lighthouse");
    if !dir.join("node_modules").join("lighthouse").exists() {
        sh::run_in(&dir, "npm", &["ci", "--no-audit", "--no-fund"])?;
    }
    let listener = std::net::TcpListener::bind(("127.0.0.1", 0))
        .map_err(|e| format!("could not listen on 127.0.0.1: {e}"))?;
    let port = listener.local_addr().map_err(|e| e.to_string())?.port();
    let root = dist.to_path_buf();
    std::thread::spawn(move || super::server::serve_forever(&listener, &root));
    let mut pages: Vec<String> = std::fs::read_dir(dist)
        .map_err(|e| format!("could not list {}: {e}", dist.display()))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".html") && n != "404.html" && n != "index.html")
        .collect();
    pages.sort();
    let mut args = vec!["run.mjs".to_string(), format!("http://127.0.0.1:{port}/")];
    args.extend(pages);
    eprintln!("+ node {} (in bench/lighthouse)", args.join(" "));
    let status = std::process::Command::new("node")
        .args(&args)
        .current_dir(&dir)
        .status()
        .map_err(|e| format!("could not start node: {e}"))?;
    if status.success() { Ok(()) } else { Err(format!("lighthouse failed ({status})")) }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_e2e_packages_are_read_from_package_json() {
        let manifest = std::fs::read_to_string(e2e_dir().join("package.json")).unwrap();
        let deps = dev_dependencies(&manifest);
        let names: Vec<&str> = deps.iter().map(|(n, _)| n.as_str()).collect();
        assert!(names.contains(&"playwright-core") && names.contains(&"axe-core"), "{deps:?}");
        assert!(deps.iter().all(|(_, v)| v.chars().all(|c| c.is_ascii_digit() || c == '.')));
        assert!(dev_dependencies("{}").is_empty());
    }
}
