//! Renders every lab folder and reports what it found, or the first problem with its file and
//! line. For lab authors:
//!
//! ```text
//! cargo run -p loopbook-labs --features render --example check_labs [labs-dir] [out-dir]
//! ```
//!
//! With `out-dir`, each lab's article HTML is also written there as `<slug>.html` for a look.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let root = PathBuf::from(args.next().unwrap_or_else(|| "labs".into()));
    let out = args.next().map(PathBuf::from);
    match loopbook_labs::render::render_labs(&root) {
        Ok(labs) => {
            for lab in &labs {
                println!(
                    "{:<22} {} sections, {} figures, {} exercises, {} parameters",
                    lab.slug(),
                    lab.sections.len(),
                    lab.figures.len(),
                    lab.exercises.len(),
                    lab.params().len()
                );
                if let Some(dir) = &out {
                    let path = dir.join(format!("{}.html", lab.slug()));
                    if let Err(e) = std::fs::create_dir_all(dir)
                        .and_then(|()| std::fs::write(&path, lab.article_html()))
                    {
                        eprintln!("cannot write {}: {e}", path.display());
                        return ExitCode::FAILURE;
                    }
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
