//! A lab page: the student's parameters, the toolbar (student ID, export, reset), and the
//! figures and exercises brought to life from their placeholders.

use std::cell::RefCell;
use std::rc::Rc;

use loopbook_labs::Param;
use web_sys::Element;

use crate::dom::{self, Res};
use crate::exercise::ExerciseWidget;
use crate::figure::{FigureRef, FigureWidget};
use crate::state::LabState;
use crate::store::{self, LabProgress};

/// A lab page: the state its widgets share and the widgets themselves. Only the page holds
/// the widget list (for the resize redraw, the export and the report); each widget holds the
/// `LabState` alone.
pub struct Page {
    pub state: Rc<LabState>,
    pub figures: Rc<RefCell<Vec<FigureRef>>>,
    pub exercises: RefCell<Vec<Rc<RefCell<ExerciseWidget>>>>,
    pub article: Element,
}

impl std::fmt::Debug for Page {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Page").field("state", &self.state).finish()
    }
}

/// A parameter value as the page prints it: the shortest text that reads back the same.
pub fn show_value(x: f64) -> String {
    if x == 0.0 { "0".into() } else { format!("{x}") }
}

/// Whether the page loads a second module for the figure kinds this one lacks.
fn has_deferred_module(doc: &web_sys::Document) -> bool {
    doc.body().and_then(|b| b.get_attribute("data-deferred-module")).is_some_and(|m| !m.is_empty())
}

/// The kind a figure placeholder names, when this module was built with it.
fn kind_here(el: &Element) -> Option<loopbook_labs::FigureKind> {
    let name = el.get_attribute("data-kind")?;
    loopbook_labs::FigureKind::ALL
        .into_iter()
        .find(|k| k.name() == name)
        .filter(|k| crate::figure::compiled(*k))
}

/// Hydrates the figures of the kinds the page's own module lacks, which it marked
/// `data-deferred="waiting"` (see [`hydrate`]): this module was built with those kinds.
#[cfg(feature = "setup")]
pub fn hydrate_deferred() -> Res<Option<Rc<Page>>> {
    let doc = dom::document()?;
    let Some(article) = doc.query_selector("article.lb-lab")? else { return Ok(None) };
    let slug = article.get_attribute("data-lab").unwrap_or_default();
    let params: Vec<Param> = article
        .get_attribute("data-params")
        .and_then(|j| crate::json::from_str(&j).ok())
        .unwrap_or_default();
    // The same student's numbers as the page's module (both read them from the storage); this
    // module answers nothing, so it saves no progress.
    let state = Rc::new(LabState::new(
        slug.clone(),
        doc.title(),
        params,
        store::student_id(),
        store::load(&slug),
        Box::new(|_: &str, _: &LabProgress| {}),
    ));
    if !dom::query_all(&article, "tr[data-measurement]")?.is_empty() {
        state.set_measured(store::load_measurements(&state.slug));
    }
    let page = Rc::new(Page {
        state,
        figures: Rc::new(RefCell::new(Vec::new())),
        exercises: RefCell::new(Vec::new()),
        article: article.clone(),
    });
    for el in dom::query_all(&article, "figure.lb-figure[data-deferred=\"waiting\"]")? {
        if kind_here(&el).is_none() {
            continue;
        }
        for p in dom::query_all(&el, ".lb-figure-loading")? {
            p.remove();
        }
        el.remove_attribute("data-deferred")?;
        mount_figure(&page, &el)?;
    }
    redraw_on_resize(&page)?;
    Ok(Some(page))
}

fn mount_figure(page: &Rc<Page>, el: &Element) -> Res<()> {
    match FigureWidget::mount(&page.state, el) {
        Ok(w) => page.figures.borrow_mut().push(w),
        Err(e) => {
            let msg = dom::text_el(
                "p",
                "lb-figure-error",
                &format!("This figure could not be set up: {e}"),
            )?;
            el.append_child(&msg)?;
        }
    }
    Ok(())
}

/// Charts are drawn at the canvas's pixel size: redraws them when the window changes size (or
/// the zoom, which changes the device pixel ratio), once per frame.
fn redraw_on_resize(page: &Rc<Page>) -> Res<()> {
    let p = page.clone();
    let pending = Rc::new(std::cell::Cell::new(false));
    let window = dom::window()?;
    dom::on(&window, "resize", move |_| {
        if pending.replace(true) {
            return;
        }
        let p = p.clone();
        let pending = pending.clone();
        let _ = dom::next_frame(move || {
            pending.set(false);
            for f in p.figures.borrow().iter() {
                f.borrow().redraw();
            }
        });
    })?;
    Ok(())
}

/// Hydrates the lab on this page, if there is one.
pub fn hydrate() -> Res<Option<Rc<Page>>> {
    let doc = dom::document()?;
    let Some(article) = doc.query_selector("article.lb-lab")? else { return Ok(None) };
    let deferred = has_deferred_module(&doc);
    let slug = article.get_attribute("data-lab").unwrap_or_default();
    let params: Vec<Param> = article
        .get_attribute("data-params")
        .and_then(|j| crate::json::from_str(&j).ok())
        .unwrap_or_default();
    let title = doc.title();
    let state = Rc::new(LabState::new(
        slug.clone(),
        title,
        params,
        store::student_id(),
        store::load(&slug),
        Box::new(|slug: &str, progress: &LabProgress| store::save(slug, progress)),
    ));
    article.set_attribute("data-values", &crate::json::to_string(&state.values, false))?;
    article.set_attribute("data-student", &state.student)?;
    for span in dom::query_all(&article, ".lb-param[data-param]")? {
        if let Some(v) =
            span.get_attribute("data-param").and_then(|n| state.values.get(&n).copied())
        {
            span.set_text_content(Some(&show_value(v)));
        }
    }
    // What the bench measured on an earlier visit, in the experiments' tables (the bench
    // module fills them as it measures).
    let rows = dom::query_all(&article, "tr[data-measurement]")?;
    if !rows.is_empty() {
        let measured = store::load_measurements(&state.slug);
        state.set_measured(measured.clone());
        // The bench module says when it has measured (and saved) something new.
        let s = state.clone();
        dom::on(&article, "lb-measured", move |_| {
            s.set_measured(store::load_measurements(&s.slug));
        })?;
        for row in rows {
            let v = row.get_attribute("data-measurement").and_then(|n| measured.get(&n).copied());
            if let (Some(v), Some(cell)) = (v, row.query_selector(".lb-measured")?) {
                row.set_attribute("data-value", &format!("{v}"))?;
                cell.set_text_content(Some(&loopbook_figures::format::num(v, 4)));
            }
        }
    }
    let page = Rc::new(Page {
        state,
        figures: Rc::new(RefCell::new(Vec::new())),
        exercises: RefCell::new(Vec::new()),
        article: article.clone(),
    });
    // The student ID, export and reset bar belongs to pages with something to answer or with
    // per-student numbers; the workbench has neither.
    let exercises = dom::query_all(&article, "section.lb-exercise")?;
    if !exercises.is_empty() || page.state.has_variants() {
        toolbar(&page)?;
    }
    if let Some(json) = article.get_attribute("data-workbench") {
        #[cfg(feature = "workbench")]
        crate::workbench::mount(&page.state, &page.article, &page.figures, &json)?;
        #[cfg(not(feature = "workbench"))]
        return Err(dom::Fail(format!(
            "this page's module was built without the workbench ({} bytes of settings unread): rebuild the site with `cargo xtask build`",
            json.len()
        )));
    }
    for el in dom::query_all(&article, "figure.lb-figure")? {
        // A kind this module lacks is the page's second module's, which loads when the figure
        // nears the viewport.
        if deferred && kind_here(&el).is_none() {
            el.set_attribute("data-deferred", "waiting")?;
            let note = dom::text_el(
                "p",
                "lb-figure-loading",
                "The simulation of this figure loads as you scroll to it.",
            )?;
            el.prepend_with_node_1(&note)?;
            continue;
        }
        mount_figure(&page, &el)?;
    }
    for el in exercises {
        match ExerciseWidget::mount(&page.state, &el) {
            Ok(w) => page.exercises.borrow_mut().push(w),
            Err(e) => {
                let msg = dom::text_el(
                    "p",
                    "lb-figure-error",
                    &format!("This exercise could not be set up: {e}"),
                )?;
                el.append_child(&msg)?;
            }
        }
    }
    redraw_on_resize(&page)?;
    Ok(Some(page))
}

/// The bar under the lab's title: student ID, export, reset.
fn toolbar(page: &Rc<Page>) -> Res<()> {
    let bar = dom::el("section", "lb-toolbar")?;
    bar.set_attribute("aria-label", "Your work on this lab")?;
    let label = dom::el("label", "lb-student")?;
    label.append_child(dom::text_el("span", "", "Student ID")?.as_ref())?;
    let input = dom::input(&dom::el("input", "lb-student-id")?)?;
    input.set_type("text");
    input.set_attribute("autocomplete", "off")?;
    input.set_attribute("placeholder", "optional")?;
    input.set_value(&page.state.student);
    label.append_child(&input)?;
    bar.append_child(&label)?;
    let apply = dom::button("Use my numbers", "lb-btn lb-student-apply")?;
    bar.append_child(&apply)?;
    let status = if !page.state.has_variants() {
        "This lab uses the same numbers for everyone.".to_string()
    } else if page.state.student.is_empty() {
        "Default numbers. Type your student ID to get your own.".to_string()
    } else {
        format!("Numbers for student ID {}.", page.state.student)
    };
    bar.append_child(dom::text_el("span", "lb-student-status", &status)?.as_ref())?;
    let export = dom::button("Export my answers", "lb-btn lb-export")?;
    let reset = dom::button("Clear my answers", "lb-btn lb-reset-progress")?;
    bar.append_child(&export)?;
    bar.append_child(&reset)?;
    let header = dom::query_all(&page.article, "header.lb-lab-header")?.into_iter().next();
    match header {
        Some(h) => h.after_with_node_1(&bar)?,
        None => page.article.prepend_with_node_1(&bar)?,
    }
    let inp = input.clone();
    dom::on(&apply, "click", move |_| {
        store::set_student_id(&inp.value());
        if let Ok(w) = dom::window() {
            let _ = w.location().reload();
        }
    })?;
    let inp = input.clone();
    let apply2 = apply.clone();
    dom::on(&input, "keydown", move |e| {
        if let Some(k) = wasm_bindgen::JsCast::dyn_ref::<web_sys::KeyboardEvent>(&e)
            && k.key() == "Enter"
        {
            let _ = inp.value();
            if let Some(b) = wasm_bindgen::JsCast::dyn_ref::<web_sys::HtmlElement>(&apply2) {
                b.click();
            }
        }
    })?;
    let p = page.clone();
    dom::on(&export, "click", move |_| {
        if let Err(e) = crate::report::export(&p) {
            web_sys::console::warn_1(&format!("export: {e}").into());
        }
    })?;
    let p = page.clone();
    dom::on(&reset, "click", move |_| {
        let ok = dom::window()
            .and_then(|w| Ok(w.confirm_with_message("Clear every answer you saved on this lab?")?))
            .unwrap_or(false);
        if ok {
            store::clear(&p.state.slug);
            if let Ok(w) = dom::window() {
                let _ = w.location().reload();
            }
        }
    })?;
    Ok(())
}
