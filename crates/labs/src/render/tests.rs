#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use super::*;
use std::fs;

/// A throw-away lab folder under the target directory's temp area.
struct TempLab {
    dir: PathBuf,
}

impl TempLab {
    fn new(name: &str, manifest: &str, sections: &[(&str, &str)]) -> TempLab {
        let base = std::env::temp_dir().join(format!("loopbook-labs-test-{}", std::process::id()));
        let dir = base.join(name);
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join("lab.toml"), manifest).unwrap();
        for (file, text) in sections {
            fs::write(dir.join(file), text).unwrap();
        }
        TempLab { dir }
    }
}

impl Drop for TempLab {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.dir);
    }
}

const MANIFEST: &str = r#"
title = "Test lab"
summary = "A lab for the renderer's tests."
sections = ["01.md"]

[[params]]
name = "K"
default = 2.42
unit = "rad/s/V"
label = "gain"
variant = [2.0, 2.9]
step = 0.01

[[params]]
name = "tau"
default = 0.0705
unit = "s"
"#;

fn render_one(name: &str, section: &str) -> Result<RenderedLab, LabError> {
    let lab = TempLab::new(name, MANIFEST, &[("01.md", section)]);
    render_lab(&lab.dir)
}

#[test]
fn renders_text_math_params_figures_and_exercises() {
    let md = r#"# Step response

The gain is {{K}} rad/s/V and $\tau = RJ/(RB + K_t K_b)$.

$$y(t) = K\left(1 - e^{-t/\tau}\right)$$

```figure
id = "step"
kind = "step"
title = "A <step> & \"quotes\""
plant = "K/(tau*s + 1)"
markers = ["final", "tau"]
input = { final = 7 }
sliders = [ { name = "K", min = 0.5, max = 5, step = 0.01 } ]
```

```exercise
id = "final"
prompt = "What is the final value for a 7 V step, with $K$ = {{K}}?"
answer = "7*K"
unit = "rad/s"
hint = "Multiply."
solution = '''
$y_\infty = 7 K$, with $\tau$ irrelevant.
'''
```
"#;
    let lab = render_one("ok", md).unwrap();
    assert_eq!(lab.slug(), "ok");
    assert_eq!(lab.figures.len(), 1);
    assert_eq!(lab.exercises.len(), 1);
    let sec = &lab.sections[0];
    assert_eq!(sec.title, "Step response");
    let h = &sec.html;
    assert!(h.contains("<h1 id=\"h-step-response\">"), "{h}");
    assert!(h.contains("<span class=\"lb-param\" data-param=\"K\">2.42</span>"), "{h}");
    assert!(h.contains("<math"), "{h}");
    assert!(h.contains("display=\"block\""), "{h}");
    assert!(h.contains("<figure class=\"lb-figure\" id=\"fig-step\" data-kind=\"step\""), "{h}");
    assert!(h.contains("<section class=\"lb-exercise\" id=\"ex-final\""), "{h}");
    assert!(h.contains("<div class=\"lb-exercise-hint\" hidden><p>Multiply.</p>"), "{h}");
    // The title is escaped in the caption and inside the JSON attribute.
    assert!(h.contains("A &lt;step&gt; &amp; &quot;quotes&quot;"), "{h}");
    assert!(!h.contains("<step>"));
    assert!(!h.contains("style="), "{h}");
    assert!(!h.contains("<script"), "{h}");

    // The data-spec attribute decodes back to the same spec, less the caption (on the page).
    let start = h.find("data-spec=\"").unwrap() + "data-spec=\"".len();
    let end = start + h[start..].find('"').unwrap();
    let json = h[start..end]
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    let spec = FigureSpec::from_json(&json).unwrap();
    assert_eq!(spec, FigureSpec { caption: String::new(), ..lab.figures[0].clone() });
    assert!(!json.contains("caption"), "{json}");

    let article = lab.article_html();
    assert!(article.starts_with("<article class=\"lb-lab\" id=\"lab-ok\" data-lab=\"ok\""));
    assert!(article.contains("data-params=\"[{&quot;name&quot;:&quot;K&quot;"), "{article}");
    // Labels and units are in the table, not repeated in the attribute.
    let params = article.split("data-params=\"").nth(1).and_then(|r| r.split('"').next()).unwrap();
    assert!(!params.contains("label") && !params.contains("unit"), "{params}");
    assert!(article.contains("<td>2 to 2.9</td>"), "{article}");
}

#[test]
fn raw_html_is_shown_as_text() {
    let lab = render_one("raw", "Hello <script>alert(1)</script> <b style=\"x\">b</b>\n").unwrap();
    let h = &lab.sections[0].html;
    assert!(!h.contains("<script"), "{h}");
    assert!(!h.contains("<b style"), "{h}");
    assert!(h.contains("&lt;script&gt;"), "{h}");
}

#[test]
fn errors_name_the_file_and_line() {
    let md = "# T\n\ntext\n\n```figure\nid = \"f\"\nkind = \"step\"\ntitle = \"t\"\nplant = \"1/s\"\nmarker = [\"final\"]\n```\n";
    let e = render_one("unknown-field", md).unwrap_err();
    assert!(e.file.ends_with("01.md"), "{e}");
    assert_eq!(e.line, Some(10), "{e}");
    assert!(e.message.contains("unknown field `marker`"), "{e}");
    assert!(e.to_string().contains("01.md:10: "), "{e}");
}

#[test]
fn kind_field_mismatch_points_at_the_fence() {
    let md = "intro\n\n```figure\nid = \"f\"\nkind = \"bode\"\ntitle = \"t\"\nplant = \"1/s\"\ncontroller = \"Kp\"\n```\n";
    let e = render_one("mismatch", md).unwrap_err();
    assert_eq!(e.line, Some(3), "{e}");
    assert!(e.message.contains("`controller` is not used by kind `bode`"), "{e}");
}

#[test]
fn latex_eaten_by_toml_escapes_is_caught() {
    // "\tau" inside a basic string becomes a tab followed by "au".
    let md = "```exercise\nid = \"e\"\nprompt = \"p\"\nanswer = \"tau\"\nsolution = \"the answer is $\\tau$\"\n```\n";
    let e = render_one("escape", md).unwrap_err();
    assert_eq!(e.line, Some(5), "{e}");
    assert!(e.message.contains("literal string"), "{e}");
    let md2 = "```exercise\nid = \"e\"\nprompt = \"p\"\nanswer = \"tau\"\nsolution = \"$\\omega$\"\n```\n";
    let e2 = render_one("escape2", md2).unwrap_err();
    assert!(e2.message.contains("''' quotes"), "{e2}");
}

#[test]
fn latex_errors_are_located() {
    let e = render_one("latex", "one\n\ntwo $\\notacommand x$ three\n").unwrap_err();
    assert_eq!(e.line, Some(3), "{e}");
    assert!(e.message.contains("LaTeX"), "{e}");
}

#[test]
fn unknown_param_reference_is_an_error() {
    let e = render_one("param", "first\n\nthe value {{Kx}}\n").unwrap_err();
    assert_eq!(e.line, Some(3));
    assert!(e.message.contains("names no parameter"), "{e}");
    assert!(e.message.contains("K, tau"), "{e}");
}

#[test]
fn sliders_must_cover_the_variant_range() {
    let md = "```figure\nid = \"f\"\nkind = \"step\"\ntitle = \"t\"\nplant = \"K/s\"\nsliders = [ { name = \"K\", min = 2.1, max = 5, step = 0.01 } ]\n```\n";
    let e = render_one("slider-range", md).unwrap_err();
    assert!(e.message.contains("widen the slider"), "{e}");
    let md2 = "```figure\nid = \"f\"\nkind = \"step\"\ntitle = \"t\"\nplant = \"Q/s\"\nsliders = [ { name = \"Q\", min = 0, max = 5, step = 0.01 } ]\n```\n";
    let e2 = render_one("slider-nodefault", md2).unwrap_err();
    assert!(e2.message.contains("no `default`"), "{e2}");
}

#[test]
fn duplicate_ids_and_nested_blocks_are_errors() {
    let fig = "```figure\nid = \"f\"\nkind = \"pzmap\"\ntitle = \"t\"\nplant = \"1/s\"\n```\n";
    let e = render_one("dup", &format!("{fig}\n{fig}")).unwrap_err();
    assert!(e.message.contains("used twice"), "{e}");
    let nested = "```exercise\nid = \"e\"\nprompt = '''\n~~~figure\nid = \"x\"\n~~~\n'''\nanswer = \"1\"\nsolution = \"s\"\n```\n";
    let e2 = render_one("nested", nested).unwrap_err();
    assert!(e2.message.contains("cannot appear inside"), "{e2}");
}

#[test]
fn images_and_script_links_are_refused() {
    assert!(render_one("img", "![x](https://example.org/a.png)\n").is_err());
    assert!(render_one("js", "[x](javascript:alert(1))\n").is_err());
    assert!(render_one("link", "[x](https://example.org/) and [y](#h-a)\n").is_ok());
}

#[test]
fn unclosed_block_is_reported() {
    let e = render_one("unclosed", "text\n\n```figure\nid = \"f\"\n").unwrap_err();
    assert!(e.message.contains("never closed") || e.message.contains("figure block"), "{e}");
}

#[test]
fn manifest_errors_have_lines() {
    let lab = TempLab::new("bad-manifest", "title = \"x\"\nsections = [\"a.md\"]\nfoo = 1\n", &[]);
    let e = render_lab(&lab.dir).unwrap_err();
    assert!(e.file.ends_with("lab.toml"));
    assert_eq!(e.line, Some(3), "{e}");
    let lab2 = TempLab::new(
        "bad-variant",
        "title = \"x\"\nsections = [\"a.md\"]\n[[params]]\nname = \"K\"\ndefault = 9\nvariant = [1, 2]\n",
        &[("a.md", "x")],
    );
    let e2 = render_lab(&lab2.dir).unwrap_err();
    assert!(e2.message.contains("outside its variant range"), "{e2}");
}

const EXPERIMENTS: &str = r#"# In the lab

```experiment
id = "dead-zone"
title = "Dead zone"
loop = "open"
signal = "ramp"
start = 0
rate = 0.1
end = 1.5
duration = 15
analysis = "breakaway"
measurements = [{ output = "u_breakaway", name = "V_dead", label = "breakaway", unit = "V" }]
caption = "A slow ramp."
```

```experiment
id = "step-07"
title = "Step 0 to 7 V"
loop = "open"
signal = "step"
initial = 0
final = 7
at = 1
duration = 5
ff-pos = "V_dead"
analysis = "step-fit"
measurements = [{ output = "K", name = "K_step", unit = "rad/s/V" }]
```
"#;

fn bench_manifest() -> String {
    MANIFEST.replace("sections = [\"01.md\"]", "sections = [\"01.md\"]\nbench = \"hexamotor\"")
}

#[test]
fn experiments_render_with_their_plan_and_measurements() {
    let lab = TempLab::new("experiments", &bench_manifest(), &[("01.md", EXPERIMENTS)]);
    let r = render_lab(&lab.dir).unwrap();
    assert_eq!(r.experiments.len(), 2);
    let html = r.article_html();
    assert!(html.contains("data-bench=\"hexamotor\""));
    assert!(html.contains("<section class=\"lb-experiment\" id=\"exp-dead-zone\""));
    assert!(html.contains("Open loop: a ramp from 0 to 1.5 V at 0.1 V/s, recorded for 15 s."));
    assert!(html.contains("Open loop: a step from 0 to 7 V at t = 1 s, recorded for 5 s."));
    assert!(html.contains("<tr data-measurement=\"V_dead\"><th scope=\"row\">breakaway</th>"));
    assert!(html.contains("<p>A slow ramp.</p>"));
    // Each experiment loads a recording file, and the bar opens the recordings, before any
    // bench module is loaded.
    assert_eq!(html.matches("data-recording-import").count(), 2);
    assert_eq!(
        html.matches("<input type=\"file\" accept=\".csv,.json,.mat\" data-recording-import>")
            .count(),
        2
    );
    assert_eq!(html.matches("data-bench-library").count(), 1);
    // The page JSON leaves the caption out.
    assert!(!r.experiments[0].page_json().contains("slow ramp"));
}

#[test]
fn experiments_need_a_bench_and_distinct_measurement_names() {
    let lab = TempLab::new("no-bench", MANIFEST, &[("01.md", EXPERIMENTS)]);
    let e = render_lab(&lab.dir).unwrap_err();
    assert!(e.message.contains("names no `bench`"), "{e}");
    let twice = EXPERIMENTS.replace("name = \"K_step\"", "name = \"V_dead\"");
    let lab = TempLab::new("twice", &bench_manifest(), &[("01.md", &twice)]);
    let e = render_lab(&lab.dir).unwrap_err();
    assert!(e.message.contains("`V_dead` is already made by an earlier experiment"), "{e}");
    let param = EXPERIMENTS.replace("name = \"K_step\"", "name = \"K\"");
    let lab = TempLab::new("param", &bench_manifest(), &[("01.md", &param)]);
    let e = render_lab(&lab.dir).unwrap_err();
    assert!(e.message.contains("has the name of a lab parameter"), "{e}");
    assert_eq!(e.line, Some(17));
    let unknown = bench_manifest().replace("\"hexamotor\"", "\"cart\"");
    let lab = TempLab::new("unknown-bench", &unknown, &[("01.md", EXPERIMENTS)]);
    assert!(render_lab(&lab.dir).unwrap_err().message.contains("not a bench Loopbook knows"));
}

#[test]
fn a_free_form_block_renders_its_form_with_the_blocks_values() {
    let free = EXPERIMENTS.replace(
        "id = \"step-07\"\ntitle = \"Step 0 to 7 V\"",
        "id = \"step-07\"\ntitle = \"Step 0 to 7 V\"\nfree-form = true\nsample-rate = 500\nomega = 12",
    );
    let lab = TempLab::new("free", &bench_manifest(), &[("01.md", &free)]);
    let r = render_lab(&lab.dir).unwrap();
    let html = r.article_html();
    let form_at =
        html.find("<form class=\"lb-experiment-form\" data-experiment=\"step-07\"").unwrap();
    let form = &html[form_at..html[form_at..].find("</form>").unwrap() + form_at];
    assert!(html.contains("data-free-form=\"true\""));
    assert!(html.contains("It starts as open loop: a step from 0 to 7 V at t = 1 s"));
    // Every shape has its fieldset, only the block's own shown; the loop's gains are hidden.
    for shape in crate::SignalShape::ALL {
        let hidden = if shape == crate::SignalShape::Step { "" } else { " hidden" };
        let tag =
            format!("<fieldset class=\"lb-form-group\" data-signal=\"{}\"{hidden}>", shape.name());
        assert!(form.contains(&tag), "{tag}");
    }
    assert!(form.contains("data-loops=\"velocity position\" hidden><legend>Controller"));
    assert!(form.contains("data-loops=\"position\" hidden><legend>Derivative action"));
    assert!(form.contains("<option value=\"position\">position PID loop"));
    assert!(form.contains(
        "name=\"kd\" value=\"0\"> <span class=\"lb-form-unit\" data-gain=\"kd\">V·s/rad"
    ));
    assert!(form.contains("name=\"omega-end\" value=\"60\""));
    // The block's values, including an expression and another shape's starting value.
    assert!(form.contains("name=\"final\" value=\"7\""));
    assert!(form.contains("name=\"ff-pos\" value=\"V_dead\""));
    assert!(form.contains("name=\"omega\" value=\"12\""));
    assert!(form.contains("name=\"ki\" value=\"0\""));
    assert!(form.contains("<option value=\"500\" selected>500 Hz</option>"));
    assert!(form.contains("<option value=\"step-fit\" selected>"));
    assert!(form.contains("<option value=\"1000\">1000 Hz</option>"));
    // Every input sits in its label (no loose controls for a screen reader).
    assert_eq!(
        form.matches("<input").count(),
        form.matches("<label class=\"lb-form-field").count() - 4
    );
    // An ordinary block has no form; a wrong sample rate is refused with the rates.
    assert_eq!(html.matches("<form").count(), 1);
    let bad = free.replace("sample-rate = 500", "sample-rate = 300");
    let lab = TempLab::new("free-bad", &bench_manifest(), &[("01.md", &bad)]);
    let e = render_lab(&lab.dir).unwrap_err();
    assert!(e.message.contains("the bench runs at 50, 100, 200, 250, 500, 1000 Hz"), "{e}");
}

#[test]
fn the_bench_page_is_a_lab_with_a_free_form_step_fit() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../labs/bench");
    let r = render_lab(&dir).unwrap();
    assert!(!r.lab.listed);
    assert_eq!(r.lab.bench.as_deref(), Some("hexamotor"));
    let free: Vec<_> = r.experiments.iter().filter(|e| e.free_form).collect();
    assert_eq!(free.len(), 1);
    let f = free[0];
    assert_eq!((f.signal, f.analysis), (crate::SignalShape::Step, crate::Analysis::StepFit));
    assert_eq!(f.final_value.as_ref().and_then(crate::Scalar::as_number), Some(7.0));
    // The ready-made runs the bench offers.
    let ids: Vec<&str> = r.experiments.iter().map(|e| e.id.as_str()).collect();
    for id in ["step-0-7", "step-2-9", "sine-6-3", "pulses-15"] {
        assert!(ids.contains(&id), "{ids:?}");
    }
}
