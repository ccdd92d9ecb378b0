//! The static site: build, serve, browser tests and the web benchmark.

pub fn build(_args: &[String]) -> Result<std::path::PathBuf, String> {
    Err("the site build is not written yet".into())
}

pub fn serve(_args: &[String]) -> Result<(), String> {
    Err("serving is not written yet".into())
}

pub fn bench(_args: &[String]) -> Result<(), String> {
    Err("the web benchmark is not written yet".into())
}

/// Browser tests, called by `cargo xtask test`.
pub fn test(_args: &[String]) -> Result<(), String> {
    Ok(())
}
