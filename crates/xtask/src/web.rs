//! The static site: build, serve, browser tests and the web benchmark.
//!
//! `cargo xtask build` writes a self-contained site to `dist/`:
//! - `pkg/` holds the wasm modules (built with the `wasm-release` profile, passed through
//!   `wasm-bindgen --target web` and, when binaryen is present, `wasm-opt -Oz --converge`);
//! - the files of `www/` (style sheet, bootstrap module, icon) are copied as they are;
//! - every page is an HTML file at the top level of `dist/`, so every URL in the site is relative
//!   and the site works from any static host under any sub-path.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};

use crate::sh;

mod site;

/// The file `build` leaves in `dist/` so that a later build may delete the folder safely.
const MARKER: &str = ".loopbook-dist";
const WASM_TARGET: &str = "wasm32-unknown-unknown";
const WASM_PROFILE: &str = "wasm-release";
const WASM_FEATURES: &[&str] = &[
    "--enable-bulk-memory",
    "--enable-mutable-globals",
    "--enable-nontrapping-float-to-int",
    "--enable-sign-ext",
    "--enable-multivalue",
    "--enable-reference-types",
];

struct BuildOptions {
    out: PathBuf,
    optimise: bool,
}

fn parse_build_args(args: &[String]) -> Result<(BuildOptions, Vec<String>), String> {
    let mut opts = BuildOptions { out: sh::root().join("dist"), optimise: true };
    let mut rest = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => {
                let v = it.next().ok_or("`--out` needs a folder")?;
                opts.out = PathBuf::from(v);
            }
            "--no-wasm-opt" => opts.optimise = false,
            _ => rest.push(a.clone()),
        }
    }
    Ok((opts, rest))
}

/// Builds the site into `dist/` (or `--out DIR`) and returns that folder.
pub fn build(args: &[String]) -> Result<PathBuf, String> {
    let (opts, rest) = parse_build_args(args)?;
    if let Some(a) = rest.first() {
        return Err(format!("`build` does not know `{a}` (it takes --out DIR and --no-wasm-opt)"));
    }
    build_with(&opts)
}

/// The wasm modules of the site, as (name, package, features): the lab pages', the in-lab
/// bench page's (feature `bench`), so that a lab page does not download the bench, and the
/// import module that a lab page loads only when a student imports a file.
const MODULES: &[(&str, &str, &[&str])] = &[
    ("loopbook_web", "loopbook-web", &[]),
    ("loopbook_bench", "loopbook-web", &["bench"]),
    ("loopbook_import", "loopbook-import", &[]),
];

fn build_with(opts: &BuildOptions) -> Result<PathBuf, String> {
    let root = sh::root();
    let bindgen = ensure_wasm_bindgen()?;
    let mut built = Vec::new();
    for (name, package, features) in MODULES {
        built.push((*name, build_wasm(name, package, features)?));
    }
    prepare_out_dir(&opts.out)?;
    let pkg = opts.out.join("pkg");
    let pkg_s = path_str(&pkg)?;
    let mut sizes = Vec::new();
    for (name, wasm) in &built {
        let wasm_s = path_str(wasm)?;
        sh::run(
            &bindgen,
            &["--target", "web", "--no-typescript", "--out-name", name, "--out-dir", pkg_s, wasm_s],
        )?;
        let bg = pkg.join(format!("{name}_bg.wasm"));
        let raw = file_len(&bg)?;
        if opts.optimise {
            optimise_wasm(&bg)?;
        }
        let shipped = std::fs::read(&bg).map_err(|e| format!("could not read wasm: {e}"))?;
        sizes.push((*name, raw, shipped.len(), gzip_len(&shipped)));
    }
    copy_www(&root.join("www"), &opts.out)?;
    site::render(&root, &opts.out)?;
    std::fs::write(opts.out.join(MARKER), "written by cargo xtask build\n")
        .map_err(|e| format!("could not write {}: {e}", opts.out.join(MARKER).display()))?;
    for (name, raw, size, gz) in sizes {
        eprintln!(
            "xtask: {name}_bg.wasm: {raw} bytes after wasm-bindgen, {size} bytes shipped, {gz} bytes gzip"
        );
    }
    eprintln!("xtask: site written to {}", opts.out.display());
    Ok(opts.out.clone())
}

/// Compiles `package` for wasm32 with `features` and returns a copy of the `.wasm` file named
/// `<name>.module.wasm` (the lab and bench modules come out of cargo under the same name).
fn build_wasm(name: &str, package: &str, features: &[&str]) -> Result<PathBuf, String> {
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
fn optimise_wasm(wasm: &Path) -> Result<(), String> {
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
    let mut args =
        vec!["-Oz", "--converge", "--low-memory-unused", "--strip-debug", "--strip-producers"];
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

/// A reader over the bytes of a wasm module, just enough to walk its sections.
struct WasmReader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl WasmReader<'_> {
    fn byte(&mut self) -> Result<u8, String> {
        let b = *self.bytes.get(self.pos).ok_or("the wasm file ends early")?;
        self.pos += 1;
        Ok(b)
    }

    fn leb(&mut self) -> Result<u64, String> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            value |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err("a LEB128 number in the wasm file is too long".into())
    }

    fn skip(&mut self, n: u64) -> Result<(), String> {
        let n = usize::try_from(n).map_err(|_| "a length in the wasm file is too large")?;
        self.pos = self
            .pos
            .checked_add(n)
            .filter(|&p| p <= self.bytes.len())
            .ok_or("the wasm file ends early")?;
        Ok(())
    }

    fn limits(&mut self) -> Result<(), String> {
        let flags = self.byte()?;
        self.leb()?;
        if flags & 1 != 0 {
            self.leb()?;
        }
        Ok(())
    }
}

/// Debian's binaryen 108 writes the export of wasm-bindgen's externref table
/// (`__wbindgen_externrefs`) as an export of table 0, the function table, and the page then
/// fails with "function-typed object must be null". This finds that export and points it back
/// at the externref table. Returns whether anything was changed.
fn repair_table_exports(bytes: &mut [u8]) -> Result<bool, String> {
    const EXTERNREF: u8 = 0x6f;
    if bytes.get(..4) != Some(b"\0asm".as_slice()) {
        return Err("not a wasm file".into());
    }
    let mut tables: Vec<u8> = Vec::new();
    let mut patch: Option<(usize, u64)> = None;
    let mut r = WasmReader { bytes, pos: 8 };
    while r.pos < r.bytes.len() {
        let id = r.byte()?;
        let len = r.leb()?;
        let start = r.pos;
        match id {
            2 => {
                for _ in 0..r.leb()? {
                    let m = r.leb()?;
                    r.skip(m)?;
                    let f = r.leb()?;
                    r.skip(f)?;
                    match r.byte()? {
                        0x00 => {
                            r.leb()?;
                        }
                        0x01 => {
                            tables.push(r.byte()?);
                            r.limits()?;
                        }
                        0x02 => r.limits()?,
                        0x03 => {
                            r.byte()?;
                            r.byte()?;
                        }
                        0x04 => {
                            r.byte()?;
                            r.leb()?;
                        }
                        k => return Err(format!("unknown import kind {k} in the wasm file")),
                    }
                }
            }
            4 => {
                for _ in 0..r.leb()? {
                    tables.push(r.byte()?);
                    r.limits()?;
                }
            }
            7 => {
                for _ in 0..r.leb()? {
                    let n = r.leb()?;
                    let name_start = r.pos;
                    r.skip(n)?;
                    let name = r.bytes.get(name_start..r.pos).unwrap_or_default();
                    let kind = r.byte()?;
                    let at = r.pos;
                    let index = r.leb()?;
                    if kind == 0x01 && name == b"__wbindgen_externrefs" {
                        patch = Some((at, index));
                    }
                }
            }
            _ => {}
        }
        r.pos = start;
        r.skip(len)?;
    }
    let Some((at, index)) = patch else { return Ok(false) };
    let current = usize::try_from(index).ok().and_then(|i| tables.get(i)).copied();
    if current == Some(EXTERNREF) {
        return Ok(false);
    }
    let externref: Vec<usize> =
        tables.iter().enumerate().filter(|(_, t)| **t == EXTERNREF).map(|(i, _)| i).collect();
    match (externref.as_slice(), u8::try_from(index)) {
        ([only], Ok(i)) if i < 0x80 && *only < 0x80 => {
            let slot = bytes.get_mut(at).ok_or("the wasm file ends early")?;
            *slot = u8::try_from(*only).map_err(|_| "table index too large")?;
            Ok(true)
        }
        _ => Err("the externref table export is wrong and cannot be repaired; \
                  rerun with --no-wasm-opt"
            .into()),
    }
}

/// Empties `out`, refusing to delete a folder that a build did not write.
fn prepare_out_dir(out: &Path) -> Result<(), String> {
    if out.exists() {
        let empty = std::fs::read_dir(out).map(|mut d| d.next().is_none()).unwrap_or(false);
        if !empty && !out.join(MARKER).exists() {
            return Err(format!(
                "{} exists and was not written by `cargo xtask build`; remove it or pass --out",
                out.display()
            ));
        }
        std::fs::remove_dir_all(out)
            .map_err(|e| format!("could not empty {}: {e}", out.display()))?;
    }
    std::fs::create_dir_all(out).map_err(|e| format!("could not create {}: {e}", out.display()))
}

/// Copies the static shell. Files whose names start with `_` are templates used by the page
/// renderer and are not copied.
fn copy_www(www: &Path, out: &Path) -> Result<(), String> {
    let entries =
        std::fs::read_dir(www).map_err(|e| format!("could not read {}: {e}", www.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| e.to_string())?;
        let name = entry.file_name();
        let name_s = name.to_string_lossy();
        if name_s.starts_with('_') || name_s.starts_with('.') {
            continue;
        }
        let from = entry.path();
        let to = out.join(&name);
        if from.is_dir() {
            std::fs::create_dir_all(&to).map_err(|e| e.to_string())?;
            copy_www(&from, &to)?;
        } else {
            std::fs::copy(&from, &to)
                .map_err(|e| format!("could not copy {}: {e}", from.display()))?;
        }
    }
    Ok(())
}

fn path_str(p: &Path) -> Result<&str, String> {
    p.to_str().ok_or_else(|| format!("path is not UTF-8: {}", p.display()))
}

fn file_len(p: &Path) -> Result<u64, String> {
    std::fs::metadata(p).map(|m| m.len()).map_err(|e| format!("{}: {e}", p.display()))
}

/// Size of `data` after gzip -9, using the system's gzip (0 when it is missing).
pub fn gzip_len(data: &[u8]) -> usize {
    let child = std::process::Command::new("gzip")
        .args(["-9", "-c"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn();
    let Ok(mut child) = child else { return 0 };
    if let Some(mut stdin) = child.stdin.take() {
        let data = data.to_vec();
        std::thread::spawn(move || {
            let _ = stdin.write_all(&data);
        });
    }
    child.wait_with_output().map(|o| o.stdout.len()).unwrap_or(0)
}

// ---------------------------------------------------------------------------------------------
// serve

/// Builds the site, then serves it on http://127.0.0.1:8080 (`--port N` to change,
/// `--no-build` to serve the existing `dist/`).
pub fn serve(args: &[String]) -> Result<(), String> {
    let (opts, rest) = parse_build_args(args)?;
    let mut port = 8080u16;
    let mut do_build = true;
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--port" => {
                let v = it.next().ok_or("`--port` needs a number")?;
                port = v.parse().map_err(|_| format!("`{v}` is not a port number"))?;
            }
            "--no-build" => do_build = false,
            other => return Err(format!("`serve` does not know `{other}`")),
        }
    }
    if do_build {
        build_with(&opts)?;
    }
    let listener = TcpListener::bind(("127.0.0.1", port))
        .map_err(|e| format!("could not listen on 127.0.0.1:{port}: {e}"))?;
    eprintln!("xtask: serving {} on http://127.0.0.1:{port}/ (Ctrl-C to stop)", opts.out.display());
    serve_forever(&listener, &opts.out);
    Ok(())
}

fn serve_forever(listener: &TcpListener, root: &Path) {
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        let root = root.to_path_buf();
        std::thread::spawn(move || {
            let _ = handle(stream, &root);
        });
    }
}

/// The MIME type for a file name.
pub fn mime(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("html") => "text/html; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        Some("js" | "mjs") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("json") => "application/json",
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        Some("ico") => "image/x-icon",
        Some("csv") => "text/csv; charset=utf-8",
        Some("txt" | "md") => "text/plain; charset=utf-8",
        Some("toml") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// Maps a request target to a file under `root`, or `None` when it must not be served.
pub fn resolve(root: &Path, target: &str) -> Option<PathBuf> {
    let path = target.split(['?', '#']).next().unwrap_or("");
    let decoded = percent_decode(path)?;
    let mut out = root.to_path_buf();
    for part in decoded.split('/') {
        match part {
            "" | "." => {}
            ".." => return None,
            p if p.contains('\\') || p.contains('\0') => return None,
            p => out.push(p),
        }
    }
    if out.is_dir() {
        out.push("index.html");
    }
    out.is_file().then_some(out)
}

fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        if b == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            let hex = std::str::from_utf8(hex).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn handle(stream: TcpStream, root: &Path) -> std::io::Result<()> {
    stream.set_read_timeout(Some(std::time::Duration::from_secs(10)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request_line = String::new();
    reader.by_ref().take(8192).read_line(&mut request_line)?;
    // Drain the headers (bounded) so the client sees a clean close.
    let mut header = String::new();
    for _ in 0..100 {
        header.clear();
        if reader.by_ref().take(8192).read_line(&mut header)? == 0 || header.trim().is_empty() {
            break;
        }
    }
    let mut parts = request_line.split_whitespace();
    let method = parts.next().unwrap_or("");
    let target = parts.next().unwrap_or("/");
    let mut stream = stream;
    if method != "GET" && method != "HEAD" {
        return respond(
            &mut stream,
            "405 Method Not Allowed",
            "text/plain",
            b"GET or HEAD only\n",
            true,
        );
    }
    let head_only = method == "HEAD";
    match resolve(root, target) {
        Some(file) => {
            let body = std::fs::read(&file)?;
            respond(&mut stream, "200 OK", mime(&file), &body, !head_only)
        }
        None => {
            let page = root.join("404.html");
            let body = std::fs::read(&page).unwrap_or_else(|_| b"not found\n".to_vec());
            respond(&mut stream, "404 Not Found", "text/html; charset=utf-8", &body, !head_only)
        }
    }
}

fn respond(
    stream: &mut TcpStream,
    status: &str,
    content_type: &str,
    body: &[u8],
    with_body: bool,
) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         Cache-Control: no-cache\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    if with_body {
        stream.write_all(body)?;
    }
    stream.flush()
}

// ---------------------------------------------------------------------------------------------
// browser tests and benchmark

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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
    use super::*;

    fn site() -> PathBuf {
        let dir = std::env::temp_dir().join(format!("xtask-serve-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("pkg")).unwrap();
        std::fs::write(dir.join("index.html"), "<p>home</p>").unwrap();
        std::fs::write(dir.join("pkg").join("a b.wasm"), b"\0asm").unwrap();
        dir
    }

    #[test]
    fn mime_types_cover_the_site() {
        assert_eq!(mime(Path::new("x/loopbook_web_bg.wasm")), "application/wasm");
        assert_eq!(mime(Path::new("main.js")), "text/javascript; charset=utf-8");
        assert_eq!(mime(Path::new("a.HTML")), "text/html; charset=utf-8");
        assert_eq!(mime(Path::new("style.css")), "text/css; charset=utf-8");
        assert_eq!(mime(Path::new("icon.svg")), "image/svg+xml");
    }

    #[test]
    fn resolve_maps_directories_and_refuses_escapes() {
        let root = site();
        assert_eq!(resolve(&root, "/"), Some(root.join("index.html")));
        assert_eq!(resolve(&root, "/index.html?x=1"), Some(root.join("index.html")));
        assert_eq!(resolve(&root, "/pkg/a%20b.wasm"), Some(root.join("pkg").join("a b.wasm")));
        assert_eq!(resolve(&root, "/../etc/passwd"), None);
        assert_eq!(resolve(&root, "/pkg/%2e%2e/%2e%2e/x"), None);
        assert_eq!(resolve(&root, "/missing.html"), None);
        assert_eq!(resolve(&root, "/%zz"), None);
    }

    #[test]
    fn server_answers_with_the_wasm_mime_type() {
        let root = site();
        let listener = TcpListener::bind(("127.0.0.1", 0)).unwrap();
        let addr = listener.local_addr().unwrap();
        let r = root.clone();
        std::thread::spawn(move || serve_forever(&listener, &r));
        let get = |target: &str| {
            let mut s = TcpStream::connect(addr).unwrap();
            write!(s, "GET {target} HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
            let mut out = Vec::new();
            s.read_to_end(&mut out).unwrap();
            String::from_utf8_lossy(&out).into_owned()
        };
        let wasm = get("/pkg/a%20b.wasm");
        assert!(wasm.starts_with("HTTP/1.1 200 OK\r\n"), "{wasm}");
        assert!(wasm.contains("Content-Type: application/wasm\r\n"), "{wasm}");
        assert!(wasm.ends_with("\0asm"));
        assert!(get("/nothing").starts_with("HTTP/1.1 404"));
        assert!(get("/").contains("<p>home</p>"));
    }

    /// A module with a function table, an externref table, and the externref table's export
    /// pointing at `index` (hand-assembled from the wasm binary format).
    fn module(index: u8) -> Vec<u8> {
        let mut m = b"\0asm\x01\0\0\0".to_vec();
        m.extend_from_slice(&[4, 7, 2, 0x70, 0, 1, 0x6f, 0, 4]);
        let name = b"__wbindgen_externrefs";
        let mut export = vec![1, name.len() as u8];
        export.extend_from_slice(name);
        export.extend_from_slice(&[1, index]);
        m.push(7);
        m.push(export.len() as u8);
        m.extend_from_slice(&export);
        m
    }

    #[test]
    fn table_export_repair_points_at_the_externref_table() {
        let mut broken = module(0);
        assert!(repair_table_exports(&mut broken).unwrap());
        assert_eq!(broken, module(1));
        let mut fine = module(1);
        assert!(!repair_table_exports(&mut fine).unwrap());
        assert_eq!(fine, module(1));
        assert!(repair_table_exports(&mut b"not wasm".to_vec()).is_err());
        let mut truncated = module(0);
        truncated.truncate(20);
        assert!(repair_table_exports(&mut truncated).is_err());
    }

    #[test]
    fn the_e2e_packages_are_read_from_package_json() {
        let manifest = std::fs::read_to_string(e2e_dir().join("package.json")).unwrap();
        let deps = dev_dependencies(&manifest);
        let names: Vec<&str> = deps.iter().map(|(n, _)| n.as_str()).collect();
        assert!(names.contains(&"playwright-core") && names.contains(&"axe-core"), "{deps:?}");
        assert!(deps.iter().all(|(_, v)| v.chars().all(|c| c.is_ascii_digit() || c == '.')));
        assert!(dev_dependencies("{}").is_empty());
    }

    #[test]
    fn lock_file_pins_wasm_bindgen() {
        let v = locked_version("wasm-bindgen").unwrap();
        assert!(v.starts_with("0.2."), "{v}");
    }
}
