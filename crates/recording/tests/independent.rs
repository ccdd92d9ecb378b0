//! The three files as readers that share no code with Loopbook see them: scipy.io.loadmat for
//! the MAT-file (values, shapes, labels, the nested metadata struct), Python's json and csv
//! modules for the others; and scipy.io.savemat's files of the same ScopeData read back here.
//!
//! Runs `tests/read_back.py` with `$LOOPBOOK_PYTHON`, or else the venv `bench/.venv` (which
//! `cargo xtask test` sets up with scipy 1.17.1 from PyPI, as `bench/lsim_vs_scipy.sh` does).
//! Without either the test prints a note and passes; with `LOOPBOOK_REQUIRE_PYTHON` set (as
//! `cargo xtask test` sets it) a missing Python fails it.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use loopbook_recording::{Format, Node, Recording, Tree, Values};
use serde_json::{Value, json};

fn python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("LOOPBOOK_PYTHON") {
        return Some(p.into());
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/.venv/bin/python");
    venv.exists().then_some(venv)
}

fn bits(x: f64) -> Value {
    if x.is_nan() { Value::Null } else { json!(x.to_bits()) }
}

/// The metadata as read_back.py reports a tree: texts as {"text"}, numbers as {"bits"}.
fn expected(tree: &Tree) -> Value {
    let mut m = serde_json::Map::new();
    for (k, v) in &tree.0 {
        let e = match v {
            Node::Text(s) => json!({ "text": s }),
            Node::Number(x) => json!({ "bits": x.to_bits() }),
            Node::Tree(t) => expected(t),
        };
        m.insert(k.clone(), e);
    }
    Value::Object(m)
}

/// Every column as read_back.py reports the JSON and CSV columns.
fn expected_columns(rec: &Recording) -> Value {
    rec.columns()
        .iter()
        .map(|c| match &c.values {
            Values::Count(v) => json!({ "name": c.name, "ints": v }),
            Values::Real(v) => {
                json!({ "name": c.name, "bits": v.iter().map(|&x| bits(x)).collect::<Vec<_>>() })
            }
        })
        .collect()
}

#[test]
fn scipy_json_and_csv_read_what_we_write_and_we_read_scipy() {
    let Some(python) = python() else {
        assert!(
            std::env::var_os("LOOPBOOK_REQUIRE_PYTHON").is_none(),
            "LOOPBOOK_REQUIRE_PYTHON is set, but there is no bench/.venv nor LOOPBOOK_PYTHON"
        );
        eprintln!(
            "note: skipped the scipy/json/csv read-back: no bench/.venv (run `cargo xtask test`, or python3 -m venv bench/.venv && bench/.venv/bin/pip install scipy==1.17.1 numpy==2.4.6) and no LOOPBOOK_PYTHON"
        );
        return;
    };
    let rec = common::sample(400);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("recording-independent");
    std::fs::create_dir_all(&dir).unwrap();
    for f in Format::ALL {
        std::fs::write(dir.join(format!("run.{f}")), f.write(&rec).unwrap()).unwrap();
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/read_back.py");
    let out = Command::new(&python).arg(&script).arg(&dir).output().expect("python runs");
    assert!(out.status.success(), "read_back.py failed:\n{}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    eprintln!("read back with scipy {} and numpy {}", report["scipy"], report["numpy"]);

    let n = rec.rows();
    let names: Vec<&str> = rec.columns().iter().skip(1).map(|c| c.name.as_str()).collect();
    let k = names.len();
    let mut meta = Tree(vec![
        ("format".into(), Node::Text("loopbook-recording".into())),
        ("version".into(), Node::Number(1.0)),
    ]);
    meta.0.extend(rec.meta().to_tree().0);

    // MAT: the shapes MATLAB gives, the labels, the values bit for bit, the nested struct.
    let mat = &report["mat"];
    assert_eq!(mat["variables"], json!(["LoopbookMeta", "ScopeData"]));
    assert!(
        mat["header"].as_str().unwrap().starts_with("MATLAB 5.0 MAT-file"),
        "{}",
        mat["header"]
    );
    assert_eq!(mat["time_shape"], json!([n, 1]));
    assert_eq!(mat["values_shape"], json!([n, k]));
    assert_eq!(
        (mat["time_dtype"].as_str(), mat["values_dtype"].as_str()),
        (Some("float64"), Some("float64"))
    );
    assert_eq!(mat["dimensions"], json!(k as f64));
    assert_eq!(mat["labels"], json!(names));
    assert_eq!(mat["labels_simple"], json!(names));
    assert_eq!(mat["plot_style_shape"], json!([1, k]));
    assert_eq!(mat["title"], json!(rec.meta().label));
    assert_eq!(mat["block_name"], json!("loopbook/hexamotor-velocity/open-loop-step"));
    assert_eq!(mat["time"], json!(rec.t_s().iter().map(|&x| bits(x)).collect::<Vec<_>>()));
    for (j, c) in rec.columns().iter().skip(1).enumerate() {
        let want: Vec<Value> = (0..n).map(|i| bits(c.values.get(i).unwrap())).collect();
        assert_eq!(mat["values"][j], json!(want), "column {}", c.name);
    }
    assert_eq!(mat["meta"], expected(&meta));

    // JSON: the documented object, columns in order, null where a value is missing.
    let js = &report["json"];
    assert_eq!(
        (js["format"].as_str(), js["version"].as_u64()),
        (Some("loopbook-recording"), Some(1))
    );
    assert_eq!(js["meta"], expected(&rec.meta().to_tree()));
    assert_eq!(js["columns"], expected_columns(&rec));

    // CSV: Python's csv module on the rows, and the metadata lines as a student sees them.
    let csv = &report["csv"];
    assert_eq!(csv["columns"], expected_columns(&rec));
    let comments: Vec<&str> =
        csv["comments"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
    assert_eq!(
        comments[..4],
        [
            "# format: loopbook-recording",
            "# version: 1",
            "# label: Step 0 → 7 V, \"warm\" motor",
            "# lab: hexamotor-velocity",
        ]
    );
    assert!(comments.contains(&"# signal.final: 7"), "{comments:?}");
    assert!(comments.contains(&"# counts_per_rev: 979.62"), "{comments:?}");
    assert!(
        comments.contains(&"# notes: \"second try, µs timing\\nstiction ≈ 0.32 V; 100% duty\""),
        "{comments:?}"
    );
    assert!(comments.contains(&"# operator: \" Ana \""), "{comments:?}");

    // scipy's writer, plain and compressed, read by ours.
    for f in ["scipy.mat", "scipy-compressed.mat"] {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        let back = Format::Mat.read(&bytes).unwrap_or_else(|e| panic!("{}", e.in_file(f)));
        assert_eq!(back, rec, "{f}");
    }
}
