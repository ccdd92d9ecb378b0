//! "Export my answers": a JSON file of the student's work, and a print-friendly report in the
//! page (the browser's print dialog turns it into a PDF) with the figures as the student left
//! them. On a lab with a bench, `www/recordings.js` adds each experiment's part (its plot,
//! results and measurements, made by the bench module) once the report is shown.

use std::collections::BTreeMap;
use std::rc::Rc;

use crate::dom::{self, Res};
use crate::page::{Page, show_value};
use crate::plot::format::num;

#[derive(Debug)]
#[cfg_attr(test, derive(serde::Serialize))]
struct ExerciseRecord {
    id: String,
    prompt: String,
    unit: String,
    answer: String,
    inputs: BTreeMap<String, String>,
    attempts: u32,
    correct: bool,
    solution_viewed: bool,
}

#[derive(Debug)]
#[cfg_attr(test, derive(serde::Serialize))]
struct FigureRecord {
    id: String,
    title: String,
    sliders: BTreeMap<String, f64>,
}

/// The exported file (the tests hold it to the layout that serde's derive wrote).
#[derive(Debug)]
#[cfg_attr(test, derive(serde::Serialize))]
pub struct Answers {
    format: &'static str,
    lab: String,
    title: String,
    student_id: String,
    exported_at: String,
    params: BTreeMap<String, f64>,
    /// What the lab's bench experiments measured (`store::load_measurements`).
    measurements: BTreeMap<String, f64>,
    exercises: Vec<ExerciseRecord>,
    figures: Vec<FigureRecord>,
}

crate::json::json_object!(ExerciseRecord {
    id,
    prompt,
    unit,
    answer,
    inputs,
    attempts,
    correct,
    solution_viewed,
});
crate::json::json_object!(FigureRecord { id, title, sliders });
crate::json::json_object!(Answers {
    format,
    lab,
    title,
    student_id,
    exported_at,
    params,
    measurements,
    exercises,
    figures,
});

fn answers(page: &Page) -> Answers {
    let progress = page.state.progress();
    let exercises = page
        .exercises
        .borrow()
        .iter()
        .map(|w| {
            let w = w.borrow();
            let p = progress.exercises.get(w.id()).cloned().unwrap_or_default();
            ExerciseRecord {
                id: w.id().to_string(),
                prompt: w.prompt_text(),
                unit: w.spec().unit.clone(),
                answer: p.answer,
                inputs: p.inputs,
                attempts: p.attempts,
                correct: p.correct,
                solution_viewed: p.revealed,
            }
        })
        .collect();
    let figures = page
        .figures
        .borrow()
        .iter()
        .map(|f| {
            let f = f.borrow();
            FigureRecord {
                id: f.id().to_string(),
                title: f.title().to_string(),
                sliders: crate::store::map_of(
                    f.slider_values().into_iter().map(|(n, v, _)| (n, v)),
                ),
            }
        })
        .collect();
    Answers {
        format: "loopbook-answers/1",
        lab: page.state.slug.clone(),
        title: page
            .article
            .query_selector("h1")
            .ok()
            .flatten()
            .and_then(|h| h.text_content())
            .unwrap_or_else(|| page.state.title.clone()),
        student_id: page.state.student.clone(),
        exported_at: String::from(js_sys::Date::new_0().to_iso_string()),
        params: page.state.values.clone(),
        measurements: crate::store::load_measurements(&page.state.slug),
        exercises,
        figures,
    }
}

/// Downloads the JSON file and shows the report.
pub fn export(page: &Rc<Page>) -> Res<()> {
    let a = answers(page);
    let json = crate::json::to_string(&a, true);
    dom::download_bytes(
        &format!("{}-answers.json", page.state.slug),
        "application/json",
        json.as_bytes(),
    )?;
    show_report(page, &a)
}

fn show_report(page: &Rc<Page>, a: &Answers) -> Res<()> {
    let doc = dom::document()?;
    if let Some(old) = doc.get_element_by_id("lb-report") {
        old.remove();
    }
    let report = dom::el("section", "lb-report")?;
    report.set_id("lb-report");
    let bar = dom::el("div", "lb-report-tools")?;
    let print = dom::button("Print or save as PDF", "lb-btn lb-print")?;
    let back = dom::button("Back to the lab", "lb-btn lb-back")?;
    bar.append_child(&print)?;
    bar.append_child(&back)?;
    report.append_child(&bar)?;
    report.append_child(dom::text_el("h1", "", &format!("{}: my answers", a.title))?.as_ref())?;
    let who = if a.student_id.is_empty() {
        "no student ID (default numbers)".to_string()
    } else {
        format!("student ID {}", a.student_id)
    };
    report.append_child(
        dom::text_el("p", "lb-report-meta", &format!("{who} · exported {}", a.exported_at))?
            .as_ref(),
    )?;
    if !a.params.is_empty() {
        let p = a
            .params
            .iter()
            .map(|(k, v)| format!("{k} = {}", show_value(*v)))
            .collect::<Vec<_>>()
            .join(", ");
        report.append_child(
            dom::text_el("p", "lb-report-meta", &format!("My numbers: {p}"))?.as_ref(),
        )?;
    }
    report.append_child(dom::text_el("h2", "", "Exercises")?.as_ref())?;
    let table = dom::el("table", "lb-table lb-report-answers")?;
    let head = dom::el("tr", "")?;
    for h in ["Question", "My answer", "Result"] {
        head.append_child(dom::text_el("th", "", h)?.as_ref())?;
    }
    table.append_child(&head)?;
    for e in &a.exercises {
        let tr = dom::el("tr", "")?;
        let cell = dom::el("td", "")?;
        let copy = page
            .exercises
            .borrow()
            .iter()
            .find(|w| w.borrow().id() == e.id)
            .and_then(|w| w.borrow().prompt_copy());
        match copy {
            Some(c) => {
                cell.append_child(&c)?;
            }
            None => cell.set_text_content(Some(&e.prompt)),
        }
        tr.append_child(&cell)?;
        let given = if e.inputs.is_empty() {
            if e.answer.is_empty() {
                "—".to_string()
            } else {
                format!("{} {}", e.answer, e.unit).trim().to_string()
            }
        } else {
            e.inputs.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", ")
        };
        tr.append_child(dom::text_el("td", "", &given)?.as_ref())?;
        let result = match (e.attempts, e.correct) {
            (0, _) => "not attempted".to_string(),
            (n, true) => format!("correct ({n} attempt{})", if n == 1 { "" } else { "s" }),
            (n, false) => format!("not correct yet ({n} attempt{})", if n == 1 { "" } else { "s" }),
        };
        let result = if e.solution_viewed { format!("{result}; solution viewed") } else { result };
        tr.append_child(dom::text_el("td", "", &result)?.as_ref())?;
        table.append_child(&tr)?;
    }
    report.append_child(&table)?;
    report.append_child(dom::text_el("h2", "", "Figures")?.as_ref())?;
    for f in page.figures.borrow().iter() {
        let f = f.borrow();
        let fig = dom::el("figure", "lb-report-figure")?;
        for src in f.images() {
            let img = dom::el("img", "")?;
            img.set_attribute("src", &src)?;
            img.set_attribute("alt", f.title())?;
            fig.append_child(&img)?;
        }
        let settings = f
            .slider_values()
            .into_iter()
            .map(|(n, v, u)| format!("{n} = {} {u}", num(v, 4)).trim().to_string())
            .collect::<Vec<_>>();
        let mut cap = f.title().to_string();
        if !settings.is_empty() {
            cap.push_str(&format!(" ({})", settings.join(", ")));
        }
        fig.append_child(dom::text_el("figcaption", "", &cap)?.as_ref())?;
        let notes = dom::el("ul", "lb-notes")?;
        for n in f.notes() {
            notes.append_child(dom::text_el("li", "", &n)?.as_ref())?;
        }
        fig.append_child(&notes)?;
        report.append_child(&fig)?;
    }
    let main = doc.get_element_by_id("lb-main").ok_or("no main")?;
    main.append_child(&report)?;
    let body = doc.body().ok_or("no body")?;
    body.class_list().add_1("lb-report-mode")?;
    dom::window()?.scroll_to_with_x_and_y(0.0, 0.0);
    dom::on(&print, "click", move |_| {
        if let Ok(w) = dom::window() {
            let _ = w.print();
        }
    })?;
    let r2 = report.clone();
    dom::on(&back, "click", move |_| {
        let _ = body.class_list().remove_1("lb-report-mode");
        r2.remove();
    })?;
    Ok(())
}
