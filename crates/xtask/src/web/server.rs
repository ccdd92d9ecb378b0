//! The static file server of `cargo xtask serve` and of the browser tests: `dist/` on
//! 127.0.0.1, with the MIME types a wasm site needs, and nothing outside `dist/`. A client that
//! accepts gzip gets the compressed copy the build wrote beside each file (`X.gz`), as a static
//! host set up for it serves them, so that what is measured here is what a student downloads.

use super::{build_with, parse_build_args};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};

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

pub(super) fn serve_forever(listener: &TcpListener, root: &Path) {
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
    // Read the headers (bounded) for Accept-Encoding, so the client also sees a clean close.
    let mut header = String::new();
    let mut gzip = false;
    for _ in 0..100 {
        header.clear();
        if reader.by_ref().take(8192).read_line(&mut header)? == 0 || header.trim().is_empty() {
            break;
        }
        gzip |= accepts_gzip(&header);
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
            let packed = compressed(&file).filter(|_| gzip);
            let body = std::fs::read(packed.as_ref().unwrap_or(&file))?;
            let encoding = if packed.is_some() { Some("gzip") } else { None };
            respond_with(&mut stream, "200 OK", mime(&file), encoding, &body, !head_only)
        }
        None => {
            let page = root.join("404.html");
            let body = std::fs::read(&page).unwrap_or_else(|_| b"not found\n".to_vec());
            respond(&mut stream, "404 Not Found", "text/html; charset=utf-8", &body, !head_only)
        }
    }
}

/// Whether a request header line says the client takes gzip.
fn accepts_gzip(line: &str) -> bool {
    let Some((name, value)) = line.split_once(':') else { return false };
    name.trim().eq_ignore_ascii_case("accept-encoding")
        && value.split(',').any(|v| {
            let mut parts = v.split(';');
            let coding = parts.next().unwrap_or("").trim();
            // `gzip;q=0` refuses it.
            let refused = parts.any(|p| p.trim().replace(' ', "") == "q=0");
            coding.eq_ignore_ascii_case("gzip") && !refused
        })
}

/// The build's gzip copy of `file`, when there is one.
pub fn compressed(file: &Path) -> Option<PathBuf> {
    let mut name = file.file_name()?.to_os_string();
    name.push(".gz");
    let gz = file.with_file_name(name);
    gz.is_file().then_some(gz)
}

fn respond(
    stream: &mut TcpStream,
    status: &str,
    content_type: &str,
    body: &[u8],
    with_body: bool,
) -> std::io::Result<()> {
    respond_with(stream, status, content_type, None, body, with_body)
}

fn respond_with(
    stream: &mut TcpStream,
    status: &str,
    content_type: &str,
    encoding: Option<&str>,
    body: &[u8],
    with_body: bool,
) -> std::io::Result<()> {
    let encoding = encoding
        .map(|e| format!("Content-Encoding: {e}\r\nVary: Accept-Encoding\r\n"))
        .unwrap_or_default();
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\n{encoding}Content-Length: {}\r\n\
         Cache-Control: no-cache\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    if with_body {
        stream.write_all(body)?;
    }
    stream.flush()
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
    fn gzip_is_taken_only_when_accepted() {
        assert!(accepts_gzip("Accept-Encoding: gzip, deflate, br, zstd\r\n"));
        assert!(accepts_gzip("accept-encoding: br;q=1.0, gzip;q=0.8"));
        assert!(!accepts_gzip("Accept-Encoding: gzip;q=0"));
        assert!(!accepts_gzip("Accept-Encoding: br"));
        assert!(!accepts_gzip("X-Gzip: gzip"));
        let root = site();
        std::fs::write(root.join("index.html.gz"), b"\x1f\x8b").unwrap();
        assert_eq!(compressed(&root.join("index.html")), Some(root.join("index.html.gz")));
        assert_eq!(compressed(&root.join("pkg").join("a b.wasm")), None);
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
}
