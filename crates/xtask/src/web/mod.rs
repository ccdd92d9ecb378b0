//! The static site: build, serve, browser tests and the web benchmark.
//!
//! - this module builds the site (below);
//! - `wasm` compiles the wasm modules and runs wasm-bindgen and wasm-opt on them;
//! - `patch` repairs what Debian's wasm-opt mis-writes in a module;
//! - `server` is the static file server of `serve` and of the browser tests;
//! - `browser` runs the browser tests and the web benchmark;
//! - `site` renders the pages from `labs/`.
//!
//! `cargo xtask build` writes a self-contained site to `dist/`:
//! - `pkg/` holds the wasm modules (built with the `wasm-release` profile, passed through
//!   `wasm-bindgen --target web` and, when binaryen is present, `wasm-opt -Oz --converge`);
//! - the files of `www/` (style sheet, bootstrap module, icon) are copied as they are;
//! - every page is an HTML file at the top level of `dist/`, so every URL in the site is relative
//!   and the site works from any static host under any sub-path.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::sh;

mod browser;
mod offline;
mod patch;
mod server;
mod site;
mod wasm;

pub use browser::{bench, flash_test, test};
pub use server::serve;
use wasm::{build_wasm, optimise_wasm};
pub use wasm::{ensure_wasm_bindgen, target_dir};

/// The file `build` leaves in `dist/` so that a later build may delete the folder safely.
pub(super) const MARKER: &str = ".loopbook-dist";
pub(super) const WASM_TARGET: &str = "wasm32-unknown-unknown";
pub(super) const WASM_PROFILE: &str = "wasm-release";
pub(super) const WASM_FEATURES: &[&str] = &[
    "--enable-bulk-memory",
    "--enable-mutable-globals",
    "--enable-nontrapping-float-to-int",
    "--enable-sign-ext",
    "--enable-multivalue",
    "--enable-reference-types",
];

pub(super) struct BuildOptions {
    pub(super) out: PathBuf,
    pub(super) optimise: bool,
}

pub(super) fn parse_build_args(args: &[String]) -> Result<(BuildOptions, Vec<String>), String> {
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

/// The wasm modules of the site besides the lab pages' own, as (name, package, features,
/// fast): the in-lab bench page's (feature `bench`), so that a lab page does not download the
/// bench, and the import module that a lab page loads only when a student imports a file.
/// `fast` builds sim-core for speed rather than size: the bench module loads lazily, and its
/// analyses and `lsim` run near native speed only that way (`cargo xtask bench-web` compares).
const MODULES: &[(&str, &str, &[&str], bool)] = &[
    ("loopbook_bench", "loopbook-web", &["bench"], true),
    ("loopbook_import", "loopbook-import", &[], false),
];

pub(super) fn build_with(opts: &BuildOptions) -> Result<PathBuf, String> {
    let root = sh::root();
    let bindgen = ensure_wasm_bindgen()?;
    let mut built = Vec::new();
    // One lab module per set of figure kinds the lab pages have (`site::lab_modules`), built
    // without the web crate's defaults.
    for (name, features) in site::lab_modules(&root)? {
        let features: Vec<&str> = features.iter().map(String::as_str).collect();
        built.push((
            name.clone(),
            build_wasm(&name, "loopbook-web", &features, false, false)?,
            false,
        ));
    }
    for (name, package, features, fast) in MODULES {
        // Without the crates' defaults: the bench module needs no figure kind of its own (the
        // page's lab module draws the figures), and would otherwise carry all of them.
        built.push((name.to_string(), build_wasm(name, package, features, false, *fast)?, *fast));
    }
    prepare_out_dir(&opts.out)?;
    let pkg = opts.out.join("pkg");
    let pkg_s = path_str(&pkg)?;
    let mut sizes = Vec::new();
    for (name, wasm, fast) in &built {
        let wasm_s = path_str(wasm)?;
        sh::run(
            &bindgen,
            &["--target", "web", "--no-typescript", "--out-name", name, "--out-dir", pkg_s, wasm_s],
        )?;
        let bg = pkg.join(format!("{name}_bg.wasm"));
        let raw = file_len(&bg)?;
        if opts.optimise {
            optimise_wasm(&bg, *fast)?;
            minify_glue(&pkg.join(format!("{name}.js")))?;
        }
        let shipped = std::fs::read(&bg).map_err(|e| format!("could not read wasm: {e}"))?;
        sizes.push((name.clone(), raw, shipped.len(), gzip_len(&shipped)));
    }
    copy_www(&root.join("www"), &opts.out)?;
    // The page bootstrap every page loads first, minified like the glue (an ES module, so
    // mangling its names changes nothing outside it).
    if opts.optimise {
        minify_glue(&opts.out.join("main.js"))?;
    }
    site::render(&root, &opts.out)?;
    // The firmware images the page's flasher writes (Uno and Mega, with their hashes).
    let images = crate::firmware::ship(&root, &opts.out)?;
    eprintln!("xtask: firmware/ holds {images} firmware images");
    // Last: the worker lists, and hashes, every other file of the build.
    let (version, files) = offline::write_service_worker(&root.join("www"), &opts.out)?;
    eprintln!("xtask: sw.js precaches {files} files as version {version}");
    let packed = precompress(&opts.out)?;
    eprintln!("xtask: {packed} files have a gzip copy beside them");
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

/// The files a server sends compressed: text and wasm (images are compressed already).
const COMPRESSIBLE: &[&str] = &["html", "css", "js", "wasm", "json", "svg", "webmanifest", "hex"];

/// Writes `X.gz` beside every compressible file of `out` (`gzip -9 -n`: no name or time in
/// it, so the same build gives the same bytes), for a static host that serves them, and for
/// `cargo xtask serve`. Returns how many.
fn precompress(out: &Path) -> Result<usize, String> {
    let list = offline::precache_list(out)?;
    let mut files: Vec<String> = list
        .iter()
        .filter(|f| f.rsplit_once('.').is_some_and(|(_, ext)| COMPRESSIBLE.contains(&ext)))
        .map(|f| out.join(f).display().to_string())
        .collect();
    files.push(out.join("sw.js").display().to_string());
    let mut args = vec!["-9".to_string(), "-n".to_string(), "-k".to_string(), "-f".to_string()];
    args.extend(files.iter().cloned());
    let status = std::process::Command::new("gzip")
        .args(&args)
        .status()
        .map_err(|e| format!("could not run gzip: {e}"))?;
    if !status.success() {
        return Err(format!("gzip failed ({status})"));
    }
    Ok(files.len())
}

/// Minifies the JS glue wasm-bindgen wrote, in place: local names mangled, whitespace and
/// comments dropped (oxc's parser, mangler and printer; no compression passes, so every
/// statement stays as wasm-bindgen wrote it). Glue that does not parse stops the build.
fn minify_glue(js: &Path) -> Result<(), String> {
    use oxc_codegen::{Codegen, CodegenOptions};
    use oxc_minifier::{Minifier, MinifierOptions};
    let source =
        std::fs::read_to_string(js).map_err(|e| format!("could not read {}: {e}", js.display()))?;
    let allocator = oxc_allocator::Allocator::default();
    let parsed = oxc_parser::Parser::new(&allocator, &source, oxc_span::SourceType::mjs()).parse();
    if let Some(d) = parsed.diagnostics.first() {
        return Err(format!("{} does not parse as a JS module: {d:?}", js.display()));
    }
    let mut program = parsed.program;
    let options = MinifierOptions {
        mangle: Some(Default::default()),
        compress: None,
        ..MinifierOptions::default()
    };
    let minified = Minifier::new(options).minify(&allocator, &mut program);
    let code = Codegen::new()
        .with_options(CodegenOptions::minify())
        .with_scoping(minified.scoping)
        .build(&program)
        .code;
    std::fs::write(js, code).map_err(|e| format!("could not write {}: {e}", js.display()))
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

pub(super) fn path_str(p: &Path) -> Result<&str, String> {
    p.to_str().ok_or_else(|| format!("path is not UTF-8: {}", p.display()))
}

pub(super) fn file_len(p: &Path) -> Result<u64, String> {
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
