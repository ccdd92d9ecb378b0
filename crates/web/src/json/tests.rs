//! The page's JSON against serde's, both ways, and against hostile text.
//!
//! - Every spec of every lab under `labs/`, as serde_json writes it when the site is built,
//!   reads back to the identical value.
//! - Progress as the earlier page saved it (serde's derive of the same structs through
//!   `JSON.stringify`, whose number forms are written out by hand below) reads back, and what
//!   the page writes now reads back through serde_json.
//! - Broken, mistyped or deeply nested text, and every one-byte change of valid documents, give
//!   an error or the value serde reads, never a panic.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing, clippy::float_cmp)]

use super::*;
use crate::store::{ExerciseProgress, LabProgress};
use loopbook_labs::{ExerciseSpec, FigureSpec, Param, Workbench};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fmt::Debug;
use std::path::PathBuf;

/// `json` read by the page's reader and by serde_json: the same value, or both refuse it.
fn agree<T: FromJson + DeserializeOwned + PartialEq + Debug>(json: &str) -> Option<T> {
    let ours = from_str::<T>(json);
    let serde = serde_json::from_str::<T>(json);
    match (ours, serde) {
        (Ok(a), Ok(b)) => {
            assert_eq!(a, b, "{json}");
            Some(a)
        }
        (Err(_), Err(_)) => None,
        (a, b) => panic!("the readers disagree on {json}:\n  page: {a:?}\n  serde: {b:?}"),
    }
}

/// `value` written by serde_json reads back identically through the page's reader.
fn reads_back<T: Serialize + FromJson + PartialEq + Debug>(value: &T) {
    let json = serde_json::to_string(value).unwrap();
    assert_eq!(&from_str::<T>(&json).unwrap(), value, "{json}");
    let pretty = serde_json::to_string_pretty(value).unwrap();
    assert_eq!(&from_str::<T>(&pretty).unwrap(), value, "{pretty}");
}

#[test]
fn reads_and_refuses() {
    let v: BTreeMap<String, f64> = from_str(r#"{"K": 2.42}"#).unwrap();
    assert_eq!(v.get("K"), Some(&2.42));
    assert!(from_str::<Vec<f64>>("[1, 2").is_err());
    assert_eq!(to_string(&v, false), r#"{"K":2.42}"#);
    assert_eq!(to_string(&v, true), "{\n  \"K\": 2.42\n}");
    assert_eq!(to_string(&BTreeMap::<String, f64>::new(), true), "{}");
    assert_eq!(to_string(&Vec::<f64>::new(), true), "[]");
}

#[test]
fn every_spec_of_every_lab_reads_as_serde_wrote_it() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../labs");
    let labs = loopbook_labs::render::render_labs(&root).unwrap();
    let (mut figures, mut exercises, mut setups) = (0, 0, 0);
    for lab in &labs {
        for f in &lab.figures {
            reads_back(f);
            let page = FigureSpec { caption: String::new(), ..f.clone() };
            assert_eq!(from_str::<FigureSpec>(&f.page_json()).unwrap(), page);
            figures += 1;
        }
        for f in lab.figures.iter().filter(|f| !f.setup.is_empty()) {
            let serde = loopbook_labs::setup::Setup::parse(f.kind, &f.setup).unwrap();
            let ours = super::setup::read(f.kind, &f.setup)
                .unwrap_or_else(|e| panic!("figure `{}`: {e}", f.id));
            assert_eq!(ours, serde, "figure `{}`", f.id);
            setups += 1;
        }
        for e in &lab.exercises {
            reads_back(e);
            let page = ExerciseSpec {
                prompt: String::new(),
                hint: String::new(),
                solution: String::new(),
                ..e.clone()
            };
            assert_eq!(from_str::<ExerciseSpec>(&e.page_json()).unwrap(), page);
            exercises += 1;
        }
        reads_back(&lab.lab.params);
        // The parameters as the article carries them, without their labels and units.
        let page: Vec<Param> = lab
            .lab
            .params
            .iter()
            .map(|p| Param { unit: String::new(), label: String::new(), ..p.clone() })
            .collect();
        reads_back(&page);
        if let Some(w) = &lab.lab.workbench {
            reads_back(w);
        }
    }
    assert!(figures > 5 && exercises > 5, "{figures} figures, {exercises} exercises");
    assert!(setups >= 9, "{setups} setups");
    assert!(labs.iter().any(|l| l.lab.workbench.is_some()));
}

#[test]
fn specs_written_by_hand_read_as_serde_reads_them() {
    let figures = [
        // Defaults everywhere: no caption, no sliders, no markers, a step of 0 → 1.
        r#"{"id":"s","kind":"step","title":"t","plant":"1/s","input":{}}"#,
        // Whole numbers where f64 is meant, numbers and expressions as scalars, nulls.
        r#"{"id":"s","kind":"step","title":"t","plant":"K/(tau*s+1)","markers":["final","tau"],
            "input":{"initial":-1,"final":"r_ref","at":0.5},"t_final":null,"editable":true,
            "sliders":[{"name":"K","min":0,"max":5,"step":1e-2,"default":2},
                       {"name":"w","min":0.1,"max":1E+3,"step":0.1,"log":true,"unit":"rad/s",
                        "label":"\u03c9","default":"2*pi"}]}"#,
        r#"{"id":"b","kind":"freq-table","title":"\"quoted\" \\ \/ \n","plant":"1/(s+1)",
            "frequencies":[0.1,1,10],"w_range":[0.01,100],"markers":["cutoff"],
            "y_axis":{"name":"angular velocity ω"},"u_axis":{"name":"voltage","unit":"V"}}"#,
        r#"{"id":"r","kind":"rlocus","title":"t","plant":"1/(s*(s+2))","gain":"k",
            "gain_range":[0,50]}"#,
        r#"{"id":"c","kind":"closed-loop","title":"t","plant":"1/s","controller":"Kp",
            "sensor":"1","prefilter":"1","reference":{"final":2},"ess_theory":"0"}"#,
        r#"{"id":"bb","kind":"ball-beam","title":"t","plant":"1/s^2","beam_length":1,
            "ball_radius":"0.02","csv_overlay":false}"#,
        // Refused by both: a required field missing, an unknown kind or marker, wrong types.
        r#"{"id":"s","kind":"step","plant":"1/s"}"#,
        r#"{"id":"s","kind":"nyquist","title":"t","plant":"1/s"}"#,
        r#"{"id":"s","kind":"step","title":"t","plant":"1/s","markers":["Final"]}"#,
        r#"{"id":"s","kind":"step","title":"t","plant":1}"#,
        r#"{"id":"s","kind":"step","title":"t","plant":"1/s","w_range":[1]}"#,
        r#"{"id":"s","kind":"step","title":"t","plant":"1/s","w_range":[1,2,3]}"#,
        r#"{"id":"s","kind":"step","title":"t","plant":"1/s","editable":"yes"}"#,
        r#"{"id":"s","kind":"step","title":"t","plant":"1/s","sliders":[{"name":"K"}]}"#,
    ];
    let read = figures.iter().filter_map(|j| agree::<FigureSpec>(j)).count();
    assert_eq!(read, 6);
    let exercises = [
        r#"{"id":"a","answer":"1/wc"}"#,
        r#"{"id":"a","answer":"1/wc","tolerance":"5% or 0.5","unit":"s"}"#,
        r#"{"id":"a","answer":"1","tolerance":0.25}"#,
        r#"{"id":"a","answer":"1","tolerance":2}"#,
        r#"{"id":"d","inputs":[{"name":"Kp","example":"1","label":"K_p"}],
            "checks":[{"label":"overshoot ≤ 15 %","value":"-1","max":0,"min":"-Kp"}]}"#,
        // Refused by both.
        r#"{"id":"a","answer":"1","tolerance":"two percent"}"#,
        r#"{"id":"a","answer":"1","tolerance":-1}"#,
        r#"{"id":"a","answer":"1","tolerance":true}"#,
        r#"{"answer":"1"}"#,
        r#"{"id":"d","inputs":[{"name":"Kp"}]}"#,
    ];
    let read = exercises.iter().filter_map(|j| agree::<ExerciseSpec>(j)).count();
    assert_eq!(read, 5);
    assert_eq!(
        agree::<ExerciseSpec>(exercises[0]).unwrap().tolerance,
        loopbook_labs::Tolerance::percent(2.0)
    );
    let params = [
        r#"[{"name":"K","default":2.42,"variant":[2,3],"step":0.01},{"name":"tau","default":0}]"#,
        r#"[{"name":"K","default":2.42,"unit":"rad/s/V","label":"gain"}]"#,
        r#"[{"name":"K"}]"#,
        r#"[{"name":"K","default":1,"variant":[1]}]"#,
    ];
    let read = params.iter().filter_map(|j| agree::<Vec<Param>>(j)).count();
    assert_eq!(read, 2);
    assert!(agree::<Workbench>(r#"{"expression":"1/(s+1)"}"#).is_some());
    assert!(agree::<Workbench>(r#"{"label":"G(s)"}"#).is_none());
}

/// A progress record with what students type and what sliders reach.
fn progress() -> LabProgress {
    let exercise = |answer: &str, attempts, correct, revealed| ExerciseProgress {
        answer: answer.into(),
        inputs: crate::store::map_of([
            ("Kp".to_string(), "1,5".to_string()),
            ("Ki".to_string(), " 1 000 \"x\" \\ \u{1} \t é ω 🎛".to_string()),
        ]),
        attempts,
        correct,
        revealed,
    };
    let values = [
        2.42,
        0.0705,
        1e-7,
        123_456.789,
        -3.5,
        0.1 + 0.2,
        5.0,
        0.0,
        -0.0,
        1e21,
        1.5e-300,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        979.62,
        u32::MAX as f64,
        9_007_199_254_740_992.0,
    ];
    LabProgress {
        exercises: crate::store::map_of([
            ("tau".to_string(), exercise("0,0705", 3, true, false)),
            ("design-pi".to_string(), exercise("", 0, false, true)),
            ("e".to_string(), ExerciseProgress::default()),
        ]),
        sliders: crate::store::map_of([
            (
                "fig-step".to_string(),
                crate::store::map_of(values.iter().enumerate().map(|(k, v)| (format!("v{k}"), *v))),
            ),
            ("fig-empty".to_string(), BTreeMap::new()),
        ]),
        rows: crate::store::map_of([
            ("fig-table".to_string(), values.to_vec()),
            ("fig-none".to_string(), Vec::new()),
        ]),
        workbench: "K/(tau*s + 1) // \"ω\"".into(),
    }
}

#[test]
fn progress_saved_by_serde_reads_back_and_the_new_writer_reads_through_serde() {
    let p = progress();
    for p in [p.clone(), LabProgress { workbench: String::new(), ..p }, LabProgress::default()] {
        reads_back(&p);
        for pretty in [false, true] {
            let ours = to_string(&p, pretty);
            assert_eq!(serde_json::from_str::<LabProgress>(&ours).unwrap(), p, "{ours}");
            assert_eq!(from_str::<LabProgress>(&ours).unwrap(), p, "{ours}");
        }
    }
    // The same field order and layout as serde's derive, the numbers aside.
    let e = ExerciseProgress {
        answer: "2.5".into(),
        inputs: BTreeMap::new(),
        attempts: 2,
        correct: true,
        revealed: false,
    };
    assert_eq!(to_string(&e, false), serde_json::to_string(&e).unwrap());
    assert_eq!(to_string(&e, true), serde_json::to_string_pretty(&e).unwrap());
    let p = LabProgress {
        exercises: crate::store::map_of([("a".to_string(), e)]),
        sliders: crate::store::map_of([(
            "f".to_string(),
            crate::store::map_of([("K".into(), 2.42)]),
        )]),
        rows: crate::store::map_of([("t".to_string(), vec![0.5, 1.5])]),
        workbench: "1/s".into(),
    };
    assert_eq!(to_string(&p, false), serde_json::to_string(&p).unwrap());
    assert_eq!(to_string(&p, true), serde_json::to_string_pretty(&p).unwrap());
}

#[test]
fn progress_as_json_stringify_wrote_it_reads_back() {
    // The earlier page wrote through `JSON.stringify`: integers without `.0`, `1e+21` and
    // `1e-7` forms, integers written out up to 1e21, `-0` as `0`.
    let text = r#"{"exercises":{"tau":{"answer":"0,0705","inputs":{"Kp":"1"},"attempts":3,"correct":true,"revealed":false}},"sliders":{"fig-step":{"a":5,"b":1e+21,"c":1e-7,"d":100000000000000000000,"e":0,"f":-3.5,"g":1.7976931348623157e+308,"h":5e-324,"i":18446744073709552000}},"rows":{"fig-table":[0.1,1,10,1000]},"workbench":"K/(s+1)"}"#;
    let p: LabProgress = agree(text).unwrap();
    let f = &p.sliders["fig-step"];
    assert_eq!(
        [f["a"], f["b"], f["c"], f["d"], f["g"], f["h"], f["i"]],
        [5.0, 1e21, 1e-7, 1e20, f64::MAX, 5e-324, 2f64.powi(64)]
    );
    assert_eq!(p.exercises["tau"].attempts, 3);
    // What an older page may have left out reads as the default.
    assert_eq!(agree::<LabProgress>("{}").unwrap(), LabProgress::default());
    assert_eq!(
        agree::<LabProgress>(r#"{"exercises":{"a":{"attempts":1}}}"#).unwrap().exercises["a"],
        ExerciseProgress { attempts: 1, ..ExerciseProgress::default() }
    );
}

#[test]
fn numbers_read_as_json_parse_reads_them() {
    for text in [
        "1e+21",
        "1E+2",
        "-1.5e+3",
        "100000000000000000000",
        "18446744073709551616",
        "-9223372036854775809",
        "123456789012345678",
        "-123456789012345678",
        "1234567890123456789",
        "0.30000000000000004",
        "1e400",
        "-1e400",
        "1e-400",
    ] {
        // Rust's reader rounds correctly, as `JSON.parse` does.
        let x: f64 = text.parse().unwrap();
        assert_eq!(from_str::<f64>(text).unwrap(), x, "{text}");
        assert_eq!(from_str::<Vec<f64>>(&format!("[{text}, {text}]")).unwrap(), [x, x]);
    }
    assert_eq!(from_str::<f64>("1e+21").unwrap(), 1e21);
    assert_eq!(from_str::<f64>("18446744073709551616").unwrap(), 2f64.powi(64));
    assert!(from_str::<f64>("-0").unwrap().is_sign_negative());
    assert!(from_str::<f64>("-0.0").unwrap().is_sign_negative());
    assert!(from_str::<f64>("0").unwrap().is_sign_positive());
    assert_eq!(from_str::<u32>("4294967295").unwrap(), u32::MAX);
    assert!(from_str::<u32>("4294967296").is_err());
    assert!(from_str::<u32>("-1").is_err());
    // `JSON.parse` does not tell 3 from 3.0, and the earlier page read both as 3.
    assert_eq!(from_str::<u32>("3.0").unwrap(), 3);
    assert!(from_str::<u32>("1.5").is_err());
}

#[test]
fn numbers_are_written_as_json_stringify_writes_them() {
    // What `JSON.stringify` gives for each (checked in a browser's console).
    for (x, text) in [
        (0.0, "0"),
        (-0.0, "0"),
        (5.0, "5"),
        (-3.5, "-3.5"),
        (2.42, "2.42"),
        (0.1 + 0.2, "0.30000000000000004"),
        (123_456.789, "123456.789"),
        (1e-6, "0.000001"),
        (1.5e-6, "0.0000015"),
        (1e-7, "1e-7"),
        (-1.25e-7, "-1.25e-7"),
        (1e20, "100000000000000000000"),
        (123_456_789_012_345_680_000.0, "123456789012345680000"),
        (1e21, "1e+21"),
        (1.5e300, "1.5e+300"),
        (f64::MAX, "1.7976931348623157e+308"),
        (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
        (5e-324, "5e-324"),
        (f64::NAN, "null"),
        (f64::INFINITY, "null"),
        (-f64::INFINITY, "null"),
    ] {
        assert_eq!(to_string(&x, false), text, "{x:e}");
        if x.is_finite() {
            assert_eq!(from_str::<f64>(text).unwrap(), x, "{text}");
            assert_eq!(serde_json::from_str::<f64>(text).unwrap(), x, "{text}");
        }
    }
    // An f32 with its own shortest digits, as serde_json writes it.
    for (x, text) in [
        (0.1_f32, "0.1"),
        (7.0, "7"),
        (-2.42, "-2.42"),
        (1e-7, "1e-7"),
        (f32::MAX, "3.4028235e+38"),
        (f32::NAN, "null"),
    ] {
        assert_eq!(to_string(&x, false), text, "{x:e}");
        if x.is_finite() {
            assert_eq!(from_str::<f64>(text).unwrap() as f32, x, "{text}");
            assert_eq!(serde_json::to_string(&x).unwrap().parse::<f32>().unwrap(), x);
        }
    }
    assert_eq!(to_string(&u8::MAX, false), "255");
    assert_eq!(to_string(&u16::MAX, false), "65535");
    assert_eq!(to_string(&i32::MIN, false), "-2147483648");
    assert_eq!(to_string(&u32::MAX, false), "4294967295");
    assert_eq!(to_string(&(1_usize << 53), false), "9007199254740992");
    assert_eq!(to_string(&vec![Some(1.5), None], false), "[1.5,null]");
    // Every magnitude reads back.
    let mut x = 5e-324_f64;
    while x.is_finite() {
        for y in [x, -x, x * 1.234_567_890_123_4, 1.0 / 3.0 * x] {
            let text = to_string(&y, false);
            assert_eq!(from_str::<f64>(&text).unwrap(), y, "{text}");
            assert_eq!(serde_json::from_str::<f64>(&text).unwrap(), y, "{text}");
        }
        x *= 7.3;
    }
}

#[test]
fn hostile_text_is_an_error_not_a_panic() {
    let deep = "[".repeat(100_000) + &"]".repeat(100_000);
    let deep_objects = r#"{"a":"#.repeat(100_000) + &"}".repeat(100_000);
    let just_deep_enough = "[".repeat(MAX_DEPTH) + &"]".repeat(MAX_DEPTH);
    let too_deep = format!("[{just_deep_enough}]");
    // Not JSON, or nested too deep: refused whatever the type.
    let not_json = [
        "",
        " ",
        "{bad",
        "{\"rows\": {\"t\": [1, 2}}",
        "{\"workbench\": \"x}",
        "{\"workbench\": \"a\u{1}b\"}",
        "{\"workbench\": \"\\x\"}",
        "{\"workbench\": \"\\u12\"}",
        "{\"workbench\": \"a\"} trailing",
        "{\"workbench\": \"a\"}}",
        "{\"workbench\": \"a\",}",
        "{\"exercises\": {}, }",
        "{\"unknown\": }",
        "{\"unknown\": ,\"rows\":{}}",
        "{\"unknown\": [[[[",
        "{\"unknown\": [1,]}",
        "{\"unknown\": 01}",
        "{\"unknown\": 1.}",
        "{\"unknown\": .5}",
        "{\"unknown\": +1}",
        "{\"unknown\": 1e}",
        "{\"unknown\": -}",
        "{\"unknown\": NaN}",
        "{\"unknown\": Infinity}",
        "{\"unknown\": tru}",
        "{\"unknown\": nul}",
        "{\"unknown\": 'x'}",
        "{unknown: 1}",
        "{\"a\" 1}",
        "{\"a\":1 \"b\":2}",
        "// a comment\n{}",
        "{/* a comment */}",
        "{\"rows\":{}}\u{0}",
        "\u{feff}{}",
        &deep,
        &deep_objects,
        &too_deep,
        &format!("{{\"exercises\": {{\"x\": {deep}}}}}"),
        &format!("{{\"unknown\": {deep}}}"),
        &format!("{{\"unknown\": {too_deep}}}"),
        &format!("{{\"unknown\": {deep_objects}}}"),
    ];
    for text in not_json {
        let short: String = text.chars().take(40).collect();
        assert!(from_str::<LabProgress>(text).is_err(), "read {short}");
        assert!(from_str::<FigureSpec>(text).is_err(), "read {short}");
        assert!(from_str::<BTreeMap<String, f64>>(text).is_err(), "read {short}");
        assert!(from_str::<f64>(text).is_err(), "read {short}");
    }
    // JSON, but not progress.
    let not_progress = [
        "null",
        "42",
        "\"x\"",
        "{\"exercises\": 5}",
        "{\"sliders\": {\"a\": {\"K\": \"fast\"}}}",
        "{\"sliders\": {\"a\": {\"K\": null}}}",
        "{\"exercises\": {\"x\": {\"attempts\": -1}}}",
        "{\"exercises\": {\"x\": {\"attempts\": 1.5}}}",
        "{\"exercises\": {\"x\": {\"correct\": 1}}}",
        "{\"rows\": {\"t\": [1, \"2\"]}}",
        "{\"workbench\": \"\\ud800\"}",
        "{\"workbench\": \"\\udc00\\ud800\"}",
        "{\"workbench\": [\"a\"]}",
    ];
    // serde also reads a struct from an array of its fields; the page never wrote one.
    assert!(from_str::<LabProgress>("[]").is_err());
    for text in not_progress {
        assert!(from_str::<LabProgress>(text).is_err(), "read {text}");
        assert!(serde_json::from_str::<LabProgress>(text).is_err(), "serde read {text}");
    }
    // Nesting up to the bound is read (and skipped, in an unknown field).
    let ok = format!("{{\"unknown\": {just_deep_enough}}}");
    let shallow = format!("{{\"unknown\": {}}}", &just_deep_enough[1..just_deep_enough.len() - 1]);
    assert!(from_str::<LabProgress>(&ok).is_err(), "the object itself is one level");
    assert_eq!(from_str::<LabProgress>(&shallow).unwrap(), LabProgress::default());
}

/// Every document made from `json` by replacing one ASCII byte with one of the bytes JSON is
/// made of, and every prefix of it.
fn mutations(json: &str) -> impl Iterator<Item = String> + '_ {
    const BYTES: &[u8] = b"{}[],:\"\\ 019-+.etn\x01";
    let b = json.as_bytes();
    let edits = (0..b.len()).filter(move |&i| b[i].is_ascii()).flat_map(move |i| {
        BYTES.iter().filter(move |&&c| c != b[i]).map(move |&c| {
            let mut m = b.to_vec();
            m[i] = c;
            String::from_utf8(m).unwrap()
        })
    });
    let cuts =
        (0..b.len()).filter(move |&i| json.is_char_boundary(i)).map(|i| json[..i].to_string());
    edits.chain(cuts)
}

/// Whether serde_json reads `text` as JSON at all (any value).
fn is_json(text: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(text).is_ok()
}

#[test]
fn one_byte_changes_give_an_error_or_serdes_value() {
    let mut p = progress();
    // Numbers that a one-byte change could push out of the range serde_json reads.
    p.sliders.values_mut().for_each(|m| m.retain(|_, v| v.abs() < 1e100 && v.abs() > 1e-100));
    p.rows.clear();
    p.rows.insert("t".into(), vec![0.5, 2.0, 1e-7, 1e21]);
    let text = serde_json::to_string(&p).unwrap();
    let mut checked = 0;
    for m in mutations(&text) {
        let ours = from_str::<LabProgress>(&m);
        let serde = serde_json::from_str::<LabProgress>(&m);
        match (&ours, &serde) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "{m}"),
            (Err(_), Err(_)) => {}
            // Of a repeated key the last wins, as with `JSON.parse`; serde refuses.
            (Ok(_), Err(e)) if e.to_string().contains("duplicate field") => {}
            // `1e999` is infinite for `JSON.parse` too; serde refuses.
            (Ok(_), Err(e)) if e.to_string().contains("number out of range") => {}
            _ => panic!("the readers disagree on {m}:\n  page: {ours:?}\n  serde: {serde:?}"),
        }
        checked += 1;
    }
    assert!(checked > 10_000, "{checked}");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../labs");
    let labs = loopbook_labs::render::render_labs(&root).unwrap();
    let lab = labs.iter().find(|l| l.lab.slug == "hexamotor-velocity").unwrap_or(&labs[0]);
    for f in lab.figures.iter().take(3) {
        for m in mutations(&f.page_json()) {
            // Not JSON for serde: not JSON for the page either.
            if from_str::<FigureSpec>(&m).is_ok() {
                assert!(is_json(&m), "read {m}");
            }
        }
    }
    for e in lab.exercises.iter().take(3) {
        for m in mutations(&e.page_json()) {
            if from_str::<ExerciseSpec>(&m).is_ok() {
                assert!(is_json(&m), "read {m}");
            }
        }
    }
}
