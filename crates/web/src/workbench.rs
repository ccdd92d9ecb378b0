//! The workbench: an expression box that the page's `editable` figures follow, with the
//! system's numbers (DC gain, poles, zeros, step characteristics, margins, bandwidth) beside it.
//! An expression the language cannot read shows the message with a caret under the column and
//! leaves the figures on the last system that worked.

use std::cell::RefCell;
use std::rc::Rc;

use loopbook_figures::facts::facts;
use loopbook_labs::Workbench;
use web_sys::Element;

use crate::dom::{self, Fail, Res};
use crate::figure::{FigureRef, FigureWidget};
use crate::state::LabState;
use loopbook_figures::model::Expr;

/// Adds the box to the page and sets its starting system.
pub fn mount(
    state: &Rc<LabState>,
    article: &Element,
    figures: &Rc<RefCell<Vec<FigureRef>>>,
    json: &str,
) -> Res<()> {
    let wb: Workbench =
        crate::json::from_str(json).map_err(|e| Fail(format!("workbench settings: {e}")))?;
    let saved = state.progress().workbench.clone();
    let start = if saved.trim().is_empty() { wb.expression.clone() } else { saved };
    let section = dom::el("section", "lb-workbench")?;
    let label = dom::el("label", "lb-wb-label")?;
    label.append_child(
        dom::text_el("span", "lb-label", if wb.label.is_empty() { "System" } else { &wb.label })?
            .as_ref(),
    )?;
    let area = dom::el("textarea", "lb-wb-input")?;
    area.set_attribute("rows", "3")?;
    area.set_attribute("spellcheck", "false")?;
    area.set_attribute("autocomplete", "off")?;
    let area: web_sys::HtmlTextAreaElement =
        wasm_bindgen::JsCast::dyn_into(area).map_err(|_| Fail("no textarea".into()))?;
    area.set_value(&start);
    label.append_child(&area)?;
    section.append_child(&label)?;
    let reset = dom::button("Back to the example", "lb-btn lb-wb-reset")?;
    section.append_child(&reset)?;
    let error = dom::el("pre", "lb-wb-error")?;
    error.set_attribute("role", "alert")?;
    dom::set_hidden(&error, true)?;
    section.append_child(&error)?;
    let facts_el = dom::el("dl", "lb-wb-facts")?;
    section.append_child(&facts_el)?;
    // Under the page's title (and the toolbar, when the page has one).
    let above = match dom::query_all(article, ".lb-toolbar")?.into_iter().next() {
        Some(bar) => Some(bar),
        None => dom::query_all(article, "header.lb-lab-header")?.into_iter().next(),
    };
    match above {
        Some(h) => h.after_with_node_1(&section)?,
        None => article.prepend_with_node_1(&section)?,
    }
    let apply = {
        let state = state.clone();
        let figures = figures.clone();
        let error = error.clone();
        move |src: &str| -> Res<()> {
            let parsed = Expr::parse(src).and_then(|e| e.system(&state.values).map(|g| (e, g)));
            match parsed {
                Ok((expr, g)) => {
                    error.set_text_content(None);
                    dom::set_hidden(&error, true)?;
                    facts_el.set_inner_html("");
                    for (k, v) in facts(&g) {
                        facts_el.append_child(dom::text_el("dt", "", &k)?.as_ref())?;
                        facts_el.append_child(dom::text_el("dd", "", &v)?.as_ref())?;
                    }
                    state.set_workbench(expr, src);
                    let figures: Vec<_> = figures
                        .borrow()
                        .iter()
                        .filter(|f| f.borrow().editable())
                        .cloned()
                        .collect();
                    for f in figures {
                        FigureWidget::refresh(&f);
                    }
                }
                Err(msg) => {
                    error.set_text_content(Some(&msg));
                    dom::set_hidden(&error, false)?;
                }
            }
            Ok(())
        }
    };
    let apply = Rc::new(apply);
    // Set the starting system before the figures are built, so they draw it first.
    let first = apply(&start);
    if first.is_err() || state.workbench().is_none() {
        area.set_value(&wb.expression);
        let _ = apply(&wb.expression);
    }
    let a = apply.clone();
    let area2 = area.clone();
    dom::on(&area, "input", move |_| {
        let _ = a(&area2.value());
    })?;
    let area3 = area.clone();
    dom::on(&reset, "click", move |_| {
        area3.set_value(&wb.expression);
        let _ = apply(&wb.expression);
    })?;
    Ok(())
}
