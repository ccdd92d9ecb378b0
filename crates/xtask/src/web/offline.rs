//! The offline site: `sw.js`, the service worker that precaches every file of the build
//! (written from `www/_sw.js`), named by a hash of the build's contents.
//!
//! The cache name is the first 16 hex digits of the SHA-256 of every file's path and bytes, in
//! path order: the same build gives the same name, any change gives a new one, so a browser
//! fills the new cache whole before the new worker serves anything from it.

use std::path::Path;

use sha2::{Digest, Sha256};

/// Every file under `dir`, as paths relative to it with `/` separators, sorted.
fn files(dir: &Path, prefix: &str, out: &mut Vec<String>) -> Result<(), String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("could not read {}: {e}", dir.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| e.to_string())?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let rel = format!("{prefix}{name}");
        if entry.path().is_dir() {
            files(&entry.path(), &format!("{rel}/"), out)?;
        } else {
            out.push(rel);
        }
    }
    Ok(())
}

/// The files the worker precaches: all of `out` but the worker itself, the build marker and
/// the gzip copies.
pub fn precache_list(out: &Path) -> Result<Vec<String>, String> {
    let mut all = Vec::new();
    files(out, "", &mut all)?;
    // The gzip copies are the same files to a server, not more of them.
    all.retain(|f| f != "sw.js" && f != super::MARKER && !f.ends_with(".gz"));
    all.sort();
    Ok(all)
}

/// The build's version: a hash of every precached file's path and contents.
pub fn version(out: &Path, list: &[String]) -> Result<String, String> {
    let mut h = Sha256::new();
    for f in list {
        let bytes = std::fs::read(out.join(f)).map_err(|e| format!("could not read {f}: {e}"))?;
        h.update(f.as_bytes());
        h.update([0]);
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    let digest = h.finalize();
    Ok(digest.iter().take(8).map(|b| format!("{b:02x}")).collect())
}

/// Writes `out/sw.js` from `www/_sw.js`; returns the version and the number of files.
pub fn write_service_worker(www: &Path, out: &Path) -> Result<(String, usize), String> {
    let template = std::fs::read_to_string(www.join("_sw.js"))
        .map_err(|e| format!("could not read www/_sw.js: {e}"))?;
    let list = precache_list(out)?;
    let version = version(out, &list)?;
    let files: Vec<String> =
        list.iter().map(|f| format!("\"{}\"", f.replace('"', "\\\""))).collect();
    let js = template
        .replace("{{version}}", &version)
        .replace("{{files}}", &format!("[{}]", files.join(", ")));
    std::fs::write(out.join("sw.js"), js).map_err(|e| format!("could not write sw.js: {e}"))?;
    Ok((version, list.len()))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_version_follows_the_contents_and_the_list_holds_every_file() {
        let dir = std::env::temp_dir().join(format!("xtask-offline-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("pkg")).unwrap();
        std::fs::write(dir.join("index.html"), "a").unwrap();
        std::fs::write(dir.join("pkg").join("m.wasm"), "b").unwrap();
        std::fs::write(dir.join(super::super::MARKER), "x").unwrap();
        std::fs::write(dir.join("sw.js"), "old").unwrap();
        let list = precache_list(&dir).unwrap();
        assert_eq!(list, ["index.html", "pkg/m.wasm"]);
        let v1 = version(&dir, &list).unwrap();
        assert_eq!(v1.len(), 16);
        assert_eq!(version(&dir, &list).unwrap(), v1, "the same build, the same version");
        std::fs::write(dir.join("pkg").join("m.wasm"), "c").unwrap();
        assert_ne!(version(&dir, &list).unwrap(), v1, "a changed file, a new version");
        let www = dir.join("www");
        std::fs::create_dir_all(&www).unwrap();
        std::fs::write(www.join("_sw.js"), "const V = '{{version}}'; const F = {{files}};")
            .unwrap();
        let (v, n) = write_service_worker(&www, &dir).unwrap();
        let sw = std::fs::read_to_string(dir.join("sw.js")).unwrap();
        assert_eq!(n, 3, "index.html, pkg/m.wasm and the template folder's file");
        assert!(sw.contains(&v) && sw.contains("\"pkg/m.wasm\""), "{sw}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
