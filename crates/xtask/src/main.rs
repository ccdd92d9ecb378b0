//! Project automation. `cargo xtask <command>`; see `cargo xtask help`.
//!
//! Every command installs what it needs (rustup targets, wasm-bindgen-cli, Debian packages, npm
//! packages) so that a fresh clone on a fresh machine works with no other step.

mod firmware;
mod sh;
mod test;
mod web;

use std::process::ExitCode;

const HELP: &str = "\
cargo xtask <command>

commands:
  test        everything CI runs: fmt, clippy, native tests, wasm build, browser and firmware tests
  build       build the static site into dist/
  serve       build, then serve dist/ on http://127.0.0.1:8080
  bench-web   slider-to-frame latency and page weight in headless Chromium
  firmware    host tests, AVR builds and firmware-in-the-loop tests only
  help        this text
";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (cmd, rest) = match args.split_first() {
        Some((c, r)) => (c.as_str(), r),
        None => ("help", &[][..]),
    };
    let result = match cmd {
        "test" => test::run(rest),
        "build" => web::build(rest).map(|_| ()),
        "serve" => web::serve(rest),
        "bench-web" => web::bench(rest),
        "firmware" => firmware::test(rest),
        "help" | "--help" | "-h" => {
            print!("{HELP}");
            Ok(())
        }
        other => Err(format!("unknown command `{other}`\n\n{HELP}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}
