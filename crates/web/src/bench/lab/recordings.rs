//! The lab bench's recordings beyond the live run: a recording of the library (`www/recordings.js`
//! lists the lab's runs kept in the browser) or a file loaded into its experiment is drawn,
//! analysed by that experiment's analysis and fills its measurements as a live run does; and
//! every experiment shown so gets its part of the lab report (the plot as SVG, the analysis's
//! results and the measurements), kept hidden in its section until `www/recordings.js` copies
//! it into the report. None of it needs a connected bench.

use loopbook_recording::Recording;
use wasm_bindgen::JsValue;

use super::{AppRef, LabBench, Level, Samples, app, with};
use crate::bench::library;
use crate::bench::procedure::Outcome;
use crate::dom::{self, Fail, Res};
use crate::plot::format::num;
use crate::plot::{self, Chart, View};

/// Runs `f` on the lab's bench, brought to life without connecting.
fn on_bench<T>(
    journal: Option<JsValue>,
    f: impl FnOnce(&mut LabBench, &AppRef) -> Result<T, String>,
) -> Res<T> {
    let app = app(journal)?;
    let mut out = Err(Fail("the bench is busy: try again".into()));
    with(&app, |b, app| {
        out = f(b, app).map_err(Fail);
        b.settle(app);
    });
    out
}

/// Shows a recording of the library (`title`, as the student named it) in its experiment:
/// drawn, analysed, its measurements filled in.
///
/// # Errors
/// A recording of no experiment on this page, or one its experiment refuses, in words for the
/// student (also shown in the experiment's status).
pub fn show(journal: Option<JsValue>, rec: &Recording, title: &str) -> Res<()> {
    on_bench(journal, |b, _| {
        let exp = rec.meta().experiment.clone().unwrap_or_default();
        let Some(i) = b.find(&exp) else {
            return Err(format!(
                "the recording “{title}” is of no experiment on this page (`{exp}`)"
            ));
        };
        b.load(i, rec, &format!("the recording “{title}”"))
            .inspect_err(|e| b.set_status(i, "refused", &format!("Not shown: {e}.")))
    })
}

/// Loads the recording file `name` into experiment `exp`: read by the reader its extension
/// picks, checked against the experiment, drawn, analysed, its measurements filled in. The
/// recording's JSON for the library, or `None` when the file was refused (the experiment's
/// status says why, and nothing else changed).
///
/// # Errors
/// An experiment that is not on this page.
pub fn import(
    journal: Option<JsValue>,
    exp: &str,
    name: &str,
    bytes: &[u8],
) -> Res<Option<String>> {
    on_bench(journal, |b, _| {
        let i = b.find(exp).ok_or_else(|| format!("this page has no experiment `{exp}`"))?;
        let loaded = library::read_file(name, bytes).and_then(|rec| {
            b.load(i, &rec, &format!("the file {name}"))?;
            loopbook_recording::Format::Json
                .write(&rec)
                .map_err(|e| e.to_string())
                .and_then(|j| String::from_utf8(j).map_err(|e| e.to_string()))
        });
        match loaded {
            Ok(json) => Ok(Some(json)),
            Err(e) => {
                b.set_status(i, "refused", &format!("Not loaded: {e}."));
                Ok(None)
            }
        }
    })
}

/// Prepares the report's part for a recording of the library (`title`) without showing it or
/// changing any measurement: for the experiments not shown on this visit.
///
/// # Errors
/// A recording of no experiment on this page.
pub fn fragment(journal: Option<JsValue>, rec: &Recording, title: &str) -> Res<()> {
    on_bench(journal, |b, _| {
        let exp = rec.meta().experiment.clone().unwrap_or_default();
        let i = b.find(&exp).ok_or_else(|| format!("this page has no experiment `{exp}`"))?;
        let spec = b.experiments.get(i).map(|e| e.spec.clone()).ok_or("no experiment")?;
        let a = library::analyse(rec, &spec, &b.values())?;
        let origin = format!("the recording “{title}”{}", when(rec));
        b.write_fragment(i, &a.samples, a.outcome.as_ref().ok(), &origin).map_err(|e| e.0)
    })
}

fn when(rec: &Recording) -> String {
    rec.meta().date.as_deref().map(|d| format!(" of {d}")).unwrap_or_default()
}

impl LabBench {
    fn find(&self, exp: &str) -> Option<usize> {
        self.experiments.iter().position(|e| e.spec.id == exp)
    }

    /// Experiment `i` shows `rec` (from `origin`) as if it had just run.
    fn load(&mut self, i: usize, rec: &Recording, origin: &str) -> Result<(), String> {
        if self.running.as_ref().is_some_and(|(j, _)| *j == i) {
            return Err("this experiment is running: stop it first".into());
        }
        let spec = self.experiments.get(i).map(|e| e.spec.clone()).ok_or("no experiment")?;
        let mut notes = library::check(rec, &self.slug, &spec, &self.values())?;
        let library::Analysed { samples, outcome: out, note } =
            library::analyse(rec, &spec, &self.values())?;
        notes.extend(note);
        let notes: String = notes.iter().map(|n| format!(" Note: {n}.")).collect();
        match &out {
            Ok(o) => {
                self.record(i, o);
                let parts: Vec<String> = o
                    .measured
                    .iter()
                    .map(|m| format!("{} = {}", m.name, num(m.value, 4)))
                    .collect();
                let parts = if parts.is_empty() { "drawn below".into() } else { parts.join(", ") };
                self.set_status(i, "done", &format!("Loaded {origin}: {parts}.{notes}"));
            }
            Err(e) => self.set_status(
                i,
                "failed",
                &format!("Loaded {origin}, but nothing was measured: {e}.{notes}"),
            ),
        }
        // The experiment's own save buttons are for its live runs; the library saves this one.
        if let Some(e) = self.experiments.get_mut(i) {
            e.last = None;
            let _ = dom::set_hidden(&e.exports, true);
        }
        if let Some(c) = self.chart(i, &samples, true) {
            self.draw_chart(i, c);
        }
        if let Err(e) =
            self.write_fragment(i, &samples, out.as_ref().ok(), &format!("{origin}{}", when(rec)))
        {
            self.say(
                Level::Warn,
                &format!("The report's part for this experiment is missing: {}.", e.0),
            );
        }
        Ok(())
    }

    /// After a live run of experiment `i`: its part of the report.
    pub(super) fn report_live(&self, i: usize, out: Option<&Outcome>) {
        let Some(rec) = self.session.recording() else { return };
        let date = String::from(js_sys::Date::new_0().to_iso_string());
        if let Err(e) = self.write_fragment(i, rec, out, &format!("the run of {date}")) {
            self.say(
                Level::Warn,
                &format!("The report's part for this experiment is missing: {}.", e.0),
            );
        }
    }

    /// Experiment `i`'s part of the report, hidden in its section: title, where the recording
    /// came from, the plot as SVG, the analysis's results, the measurements, a sweep's rows.
    fn write_fragment(
        &self,
        i: usize,
        samples: &Samples,
        out: Option<&Outcome>,
        origin: &str,
    ) -> Res<()> {
        let Some(e) = self.experiments.get(i) else { return Ok(()) };
        for old in dom::query_all(&e.root, ".lb-experiment-report")? {
            old.remove();
        }
        let part = dom::el("div", "lb-experiment-report")?;
        part.set_attribute("data-exp", &e.spec.id)?;
        // Shown in the report only (`www/recordings.js` copies it there).
        part.set_attribute("hidden", "")?;
        part.append_child(dom::text_el("h3", "", &e.spec.title)?.as_ref())?;
        part.append_child(
            dom::text_el(
                "p",
                "lb-report-meta",
                &format!(
                    "From {origin}: {} samples over {} s.",
                    samples.points.len(),
                    num(samples.duration_s(), 4)
                ),
            )?
            .as_ref(),
        )?;
        if let Some(c) = self.chart(i, samples, true) {
            let fig = figure(&c)?;
            part.append_child(&fig)?;
        }
        match out {
            None => {
                part.append_child(
                    dom::text_el("p", "", "Nothing was measured from this recording.")?.as_ref(),
                )?;
            }
            Some(o) => {
                let rows: Vec<Vec<String>> = o
                    .outputs
                    .iter()
                    .map(|(output, v)| {
                        let m = e.spec.measurements.iter().find(|m| m.output == *output);
                        vec![
                            (*output).to_string(),
                            m.map(|m| m.name.clone()).unwrap_or_else(|| "—".into()),
                            num(*v, 6),
                            m.map(|m| m.unit.clone()).unwrap_or_default(),
                        ]
                    })
                    .collect();
                let results =
                    table("lb-report-results", &["Result", "Measurement", "Value", "Unit"], &rows)?;
                part.append_child(&results)?;
                let points = o.bode_rows();
                if !points.is_empty() {
                    let (head, rows) = o.freq_table();
                    let rows: Vec<Vec<String>> =
                        rows.iter().map(|r| r.iter().map(|v| num(*v, 4)).collect()).collect();
                    let sweep = table("lb-report-sweep", head, &rows)?;
                    part.append_child(&sweep)?;
                    // The rows on Bode axes over the fitted model, as the page draws them.
                    if let Ok(charts) =
                        loopbook_figures::recording::sweep_charts(&points, o.sweep_fit)
                    {
                        for c in &charts {
                            let fig = figure(c)?;
                            part.append_child(&fig)?;
                        }
                    }
                }
            }
        }
        e.root.append_child(&part)?;
        Ok(())
    }
}

/// The chart as an SVG figure with its title as caption.
fn figure(c: &Chart) -> Res<web_sys::Element> {
    let fig = dom::el("figure", "lb-report-figure")?;
    match plot::to_svg(c, &View::fit(c), 720, 360) {
        Ok(svg) => fig.set_inner_html(&svg),
        Err(e) => fig.set_text_content(Some(&format!("The plot could not be drawn: {e}."))),
    }
    fig.append_child(dom::text_el("figcaption", "", &c.title)?.as_ref())?;
    Ok(fig)
}

fn table(class: &str, head: &[&str], rows: &[Vec<String>]) -> Res<web_sys::Element> {
    let t = dom::el("table", &format!("lb-table {class}"))?;
    let tr = dom::el("tr", "")?;
    for h in head {
        tr.append_child(dom::text_el("th", "", h)?.as_ref())?;
    }
    t.append_child(&tr)?;
    for row in rows {
        let tr = dom::el("tr", "")?;
        for cell in row {
            tr.append_child(dom::text_el("td", "", cell)?.as_ref())?;
        }
        t.append_child(&tr)?;
    }
    Ok(t)
}
