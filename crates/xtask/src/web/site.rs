//! The pages of the site: the lab index, one page per lab, the workbench and a 404 page, each
//! written into the shell `www/_page.html`.

use std::path::Path;

/// One HTML page of the site.
struct Page {
    file: String,
    title: String,
    description: String,
    kind: &'static str,
    slug: String,
    body: String,
}

/// Renders every page into `out`.
pub fn render(root: &Path, out: &Path) -> Result<(), String> {
    let www = root.join("www");
    let shell = read(&www.join("_page.html"))?;
    let pages = vec![
        Page {
            file: "index.html".into(),
            title: "Labs".into(),
            description: "Interactive control-systems labs".into(),
            kind: "index",
            slug: String::new(),
            body: index_body(&[]),
        },
        Page {
            file: "workbench.html".into(),
            title: "Workbench".into(),
            description: "Type a transfer function and see its step, Bode and pole-zero plots"
                .into(),
            kind: "workbench",
            slug: "workbench".into(),
            body: read(&www.join("_workbench.html"))?,
        },
        Page {
            file: "404.html".into(),
            title: "Not found".into(),
            description: "Page not found".into(),
            kind: "404",
            slug: String::new(),
            body: "<h1>Page not found</h1>\n<p><a href=\"index.html\">Back to the labs</a></p>"
                .into(),
        },
    ];
    let nav = "<a href=\"index.html\">Labs</a> <a href=\"workbench.html\">Workbench</a>";
    for page in &pages {
        let html = fill(&shell, page, nav);
        let path = out.join(&page.file);
        std::fs::write(&path, html)
            .map_err(|e| format!("could not write {}: {e}", path.display()))?;
    }
    Ok(())
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("could not read {}: {e}", path.display()))
}

/// A lab as listed on the index page.
struct Listing {
    file: String,
    title: String,
    summary: String,
}

fn index_body(labs: &[Listing]) -> String {
    let mut s = String::from("<h1>Labs</h1>\n<ul class=\"lb-lab-list\">\n");
    for lab in labs {
        s.push_str(&format!(
            "<li><a href=\"{}\">{}</a><p>{}</p></li>\n",
            escape(&lab.file),
            escape(&lab.title),
            escape(&lab.summary)
        ));
    }
    s.push_str(
        "<li><a href=\"workbench.html\">Workbench</a><p>Type any transfer function and see its \
         step response, Bode plot, poles and zeros; overlay your own measurements.</p></li>\n",
    );
    s.push_str("</ul>\n");
    s
}

fn fill(shell: &str, page: &Page, nav: &str) -> String {
    shell
        .replace("{{title}}", &escape(&page.title))
        .replace("{{description}}", &escape(&page.description))
        .replace("{{kind}}", page.kind)
        .replace("{{slug}}", &escape(&page.slug))
        .replace("{{nav}}", nav)
        .replace("{{body}}", &page.body)
}

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    #[test]
    fn escape_covers_attribute_quotes() {
        assert_eq!(escape(r#"<a href="x">&'"#), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    }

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
}
