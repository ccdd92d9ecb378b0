//! The pages of the site, each written into the shell `www/_page.html`: the index of labs, one
//! page per lab folder under `labs/` (rendered by `loopbook_labs::render`, the workbench
//! included), and a 404 page. Every page sits at the top of `dist/`, so every link is a plain
//! relative file name.

use std::path::Path;

use loopbook_labs::FigureKind;
use loopbook_labs::render::html::escape;
use loopbook_labs::render::{RenderedLab, render_labs};

/// One HTML page of the site.
struct Page {
    file: String,
    title: String,
    description: String,
    kind: &'static str,
    slug: String,
    /// The lab module the page loads (`data-module`), empty for pages without one.
    module: String,
    /// The module of the page's deferred figures (`data-deferred-module`), loaded when the
    /// first of them nears the viewport; empty when it has none.
    deferred: String,
    body: String,
}

/// The file a lab is written to.
fn lab_file(lab: &RenderedLab) -> String {
    format!("{}.html", lab.slug())
}

/// Renders every page into `out`. A lab that does not render stops the build with its file and
/// line.
pub fn render(root: &Path, out: &Path) -> Result<(), String> {
    let shell = read(&root.join("www").join("_page.html"))?;
    let labs = render_labs(&root.join("labs")).map_err(|e| format!("lab content: {e}"))?;
    let mut pages = vec![Page {
        file: "index.html".into(),
        title: "Labs".into(),
        description: "Interactive control-systems labs: read, drag, answer, export.".into(),
        kind: "index",
        slug: String::new(),
        module: String::new(),
        deferred: String::new(),
        body: index_body(&labs),
    }];
    for lab in &labs {
        if lab_file(lab) == "index.html" || lab_file(lab) == "404.html" {
            return Err(format!("a lab may not be called `{}`", lab.slug()));
        }
        pages.push(Page {
            file: lab_file(lab),
            title: lab.title().to_string(),
            description: lab.lab.summary.clone(),
            kind: "lab",
            slug: lab.slug().to_string(),
            module: lab_module(lab),
            deferred: deferred_module(lab),
            body: lab.article_html(),
        });
    }
    pages.push(Page {
        file: "404.html".into(),
        title: "Not found".into(),
        description: "Page not found".into(),
        kind: "404",
        slug: String::new(),
        module: String::new(),
        deferred: String::new(),
        body: "<h1>Page not found</h1>\n<p><a href=\"index.html\">Back to the labs</a></p>".into(),
    });
    let nav = nav(&labs);
    for page in &pages {
        let html = fill(&shell, page, &nav);
        let path = out.join(&page.file);
        std::fs::write(&path, html)
            .map_err(|e| format!("could not write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// The figure kinds whose code a page loads only when one of them nears the viewport, in a
/// second module: each brings a part of sim-core that no other kind uses (block models and the
/// ODE solver; dynamic matrices, the Riccati equation and least squares), some 40 KB of gzip
/// that would take a page over its first-load budget of 300 KB.
pub const DEFERRED: [FigureKind; 5] = [
    FigureKind::Nonlinear,
    FigureKind::PhasePortrait,
    FigureKind::Estimator,
    FigureKind::PiMap,
    FigureKind::Identify,
];

/// The figure kinds of `lab`, in the fixed order of [`FigureKind::ALL`], deferred or not.
fn kinds(lab: &RenderedLab, deferred: bool) -> Vec<String> {
    FigureKind::ALL
        .iter()
        .filter(|k| lab.figures.iter().any(|f| f.kind == **k))
        .filter(|k| DEFERRED.contains(k) == deferred)
        .map(|k| k.name().to_string())
        .collect()
}

/// The module of a lab's deferred figures: the lab module with those kinds, empty without any.
fn deferred_module(lab: &RenderedLab) -> String {
    let kinds = kinds(lab, true);
    if kinds.is_empty() { String::new() } else { module_name(&kinds) }
}

/// The web crate's features a lab page needs: its figure kinds that are not deferred (the
/// features are named as the kinds are in the lab format) and `workbench` on the workbench
/// page, in a fixed order.
fn lab_features(lab: &RenderedLab) -> Vec<String> {
    let mut features = kinds(lab, false);
    if lab.lab.workbench.is_some() {
        features.push("workbench".into());
    }
    features
}

/// The name of the lab module with `features`: `loopbook_lab_` and the features, so that pages
/// with the same figure kinds share one module (and the browser's cache).
fn module_name(features: &[String]) -> String {
    let mut name = String::from("loopbook_lab");
    for f in features {
        name.push('_');
        name.push_str(&f.replace('-', "_"));
    }
    name
}

/// The lab module a lab page loads.
fn lab_module(lab: &RenderedLab) -> String {
    module_name(&lab_features(lab))
}

/// Every lab module the site needs, as (name, web-crate features), one per set of features.
pub fn lab_modules(root: &Path) -> Result<Vec<(String, Vec<String>)>, String> {
    let labs = render_labs(&root.join("labs")).map_err(|e| format!("lab content: {e}"))?;
    let mut modules: Vec<(String, Vec<String>)> = Vec::new();
    for lab in &labs {
        let mut wanted = vec![lab_features(lab)];
        let deferred = kinds(lab, true);
        if !deferred.is_empty() {
            wanted.push(deferred);
        }
        for features in wanted {
            let name = module_name(&features);
            if !modules.iter().any(|(n, _)| *n == name) {
                modules.push((name, features));
            }
        }
    }
    Ok(modules)
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("could not read {}: {e}", path.display()))
}

/// The file of the bench page: the lab `labs/bench/`, linked as "Lab bench".
const BENCH_PAGE: &str = "bench.html";

fn nav(labs: &[RenderedLab]) -> String {
    let mut s = String::from("<a href=\"index.html\">Labs</a>");
    for lab in labs.iter().filter(|l| l.lab.listed) {
        s.push_str(&format!(" <a href=\"{}\">{}</a>", escape(&lab_file(lab)), escape(lab.title())));
    }
    if labs.iter().any(|l| lab_file(l) == BENCH_PAGE) {
        s.push_str(&format!(" <a href=\"{BENCH_PAGE}\">Lab bench</a>"));
    }
    s
}

fn index_body(labs: &[RenderedLab]) -> String {
    let mut s = String::from(
        "<h1>Loopbook</h1>\n<p class=\"lb-summary\">Control-systems labs you can run in the \
         browser: drag the sliders, check your answers, and export what you hand in.</p>\n\
         <ul class=\"lb-lab-list\">\n",
    );
    for lab in labs.iter().filter(|l| l.lab.listed) {
        s.push_str(&format!(
            "<li><a href=\"{}\">{}</a><p>{}</p></li>\n",
            escape(&lab_file(lab)),
            escape(lab.title()),
            escape(&lab.lab.summary)
        ));
    }
    if let Some(bench) = labs.iter().find(|l| lab_file(l) == BENCH_PAGE) {
        s.push_str(&format!(
            "<li><a href=\"{BENCH_PAGE}\">Lab bench</a><p>{}</p></li>\n",
            escape(&bench.lab.summary)
        ));
    }
    s.push_str("</ul>\n");
    s
}

fn fill(shell: &str, page: &Page, nav: &str) -> String {
    shell
        .replace("{{title}}", &escape(&page.title))
        .replace("{{description}}", &escape(&page.description))
        .replace("{{kind}}", page.kind)
        .replace("{{slug}}", &escape(&page.slug))
        .replace("{{module}}", &page.module)
        .replace("{{deferred}}", &page.deferred)
        .replace("{{nav}}", nav)
        .replace("{{version}}", env!("CARGO_PKG_VERSION"))
        .replace("{{body}}", &page.body)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    #[test]
    fn every_url_in_the_shell_is_relative() {
        let shell = read(&crate::sh::root().join("www").join("_page.html")).unwrap();
        for attr in ["href=\"", "src=\""] {
            for (i, _) in shell.match_indices(attr) {
                let rest = &shell[i + attr.len()..];
                assert!(!rest.starts_with('/'), "absolute URL in the shell: {}", &rest[..20]);
                assert!(!rest.starts_with("http"), "remote URL in the shell: {}", &rest[..20]);
            }
        }
    }

    #[test]
    fn the_shell_allows_no_inline_code() {
        let shell = read(&crate::sh::root().join("www").join("_page.html")).unwrap();
        assert!(shell.contains("script-src 'self' 'wasm-unsafe-eval'"));
        assert!(!shell.contains("unsafe-inline") && !shell.contains("'unsafe-eval'"));
        assert!(!shell.contains("style=") && !shell.contains("<style"));
        for (i, _) in shell.match_indices("<script") {
            assert!(shell[i..].starts_with("<script type=\"module\" src=\"main.js\">"));
        }
    }

    #[test]
    fn each_lab_page_names_the_module_with_its_figure_kinds() {
        let labs = render_labs(&crate::sh::root().join("labs")).unwrap();
        let module = |slug: &str| lab_module(labs.iter().find(|l| l.slug() == slug).unwrap());
        // The HexaMotor chapter has no pole-zero map, root locus or animation; the ball and beam
        // has no Bode plot, sine or frequency table; the workbench has its box.
        assert_eq!(
            module("hexamotor-velocity"),
            "loopbook_lab_step_sine_freq_table_bode_closed_loop"
        );
        assert_eq!(module("ball-beam"), "loopbook_lab_step_closed_loop_pzmap_rlocus_ball_beam");
        assert_eq!(module("workbench"), "loopbook_lab_step_bode_pzmap_workbench");
        // The bench page has no figures: its module is the bare lab module.
        assert_eq!(module("bench"), "loopbook_lab");
        // The nonlinear chapters load their deferred kinds' module as those figures near the
        // viewport; the page's own module has the rest.
        assert_eq!(module("nonlinear"), "loopbook_lab_friction");
        let deferred =
            |slug: &str| deferred_module(labs.iter().find(|l| l.slug() == slug).unwrap());
        assert_eq!(deferred("nonlinear"), "loopbook_lab_nonlinear_phase_portrait");
        assert_eq!(module("estimation"), "loopbook_lab");
        assert_eq!(deferred("estimation"), "loopbook_lab_estimator_pi_map_identify");
        assert_eq!(deferred("hexamotor-velocity"), "");
        let modules = lab_modules(&crate::sh::root()).unwrap();
        assert_eq!(modules.len(), 7);
        for (name, features) in &modules {
            assert_eq!(*name, module_name(features));
        }
        let out = std::env::temp_dir().join(format!("xtask-module-test-{}", std::process::id()));
        std::fs::create_dir_all(&out).unwrap();
        render(&crate::sh::root(), &out).unwrap();
        let page = std::fs::read_to_string(out.join("hexamotor-velocity.html")).unwrap();
        assert!(page.contains(&format!("data-module=\"{}\"", module("hexamotor-velocity"))));
        let index = std::fs::read_to_string(out.join("index.html")).unwrap();
        assert!(index.contains("data-module=\"\""));
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn every_lab_renders_into_a_page() {
        let out = std::env::temp_dir().join(format!("xtask-site-test-{}", std::process::id()));
        std::fs::create_dir_all(&out).unwrap();
        render(&crate::sh::root(), &out).unwrap();
        let index = std::fs::read_to_string(out.join("index.html")).unwrap();
        // The bench page is a lab page, linked once as "Lab bench" rather than among the labs.
        assert_eq!(index.matches("href=\"bench.html\"").count(), 2, "nav and contents");
        assert!(index.contains("<a href=\"bench.html\">Lab bench</a>"));
        for lab in render_labs(&crate::sh::root().join("labs")).unwrap() {
            assert!(index.contains(&format!("href=\"{}\"", lab_file(&lab))));
            let page = std::fs::read_to_string(out.join(lab_file(&lab))).unwrap();
            assert!(page.contains("data-page=\"lab\""));
            assert!(page.contains("<article class=\"lb-lab\""));
            assert!(!page.contains(" style=\""), "{} has an inline style", lab.slug());
            for slot in [
                "{{title}}",
                "{{description}}",
                "{{kind}}",
                "{{slug}}",
                "{{nav}}",
                "{{body}}",
                "{{version}}",
            ] {
                assert!(!page.contains(slot), "{} has an unfilled {slot}", lab.slug());
            }
        }
        std::fs::remove_dir_all(&out).unwrap();
    }
}
