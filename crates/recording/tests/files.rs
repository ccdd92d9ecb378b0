//! Files as they reach the reader: the page's exports of today, a CSV saved again by a
//! spreadsheet, and every message for a file that is not right, word for word.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing, clippy::float_cmp)]

mod common;

use loopbook_recording::{Format, LoopKind, Meta, Signal, Source};

fn err(format: Format, text: &str) -> String {
    match format.read(text.as_bytes()) {
        Ok(r) => panic!("read {text:?} as {r:?}"),
        Err(e) => e.in_file(&format!("run.{format}")),
    }
}

#[test]
fn the_pages_csv_of_today_reads() {
    // `Recording::to_csv` of crates/web/src/bench/recording.rs: no metadata, t_s to the µs,
    // the first velocity empty.
    let text = "t_s,u_V,count,velocity_rad_s,setpoint\n0.000000,0,0,,0\n0.005000,7,3,3.847,7\n0.010000,7,9,7.694,7\n";
    let r = Format::Csv.read(text.as_bytes()).unwrap();
    assert_eq!(r.meta(), &Meta::default());
    assert_eq!(r.t_s(), [0.0, 0.005, 0.01]);
    assert_eq!(r.count(), [0, 3, 9]);
    let w = r.real("velocity_rad_s").unwrap();
    assert!(w[0].is_nan() && w[2] == 7.694);
}

#[test]
fn the_pages_json_of_today_reads() {
    // `Recording::to_json` of crates/web/src/bench/recording.rs, as it writes it.
    let text = r#"{
  "format": "loopbook-bench-recording",
  "version": 1,
  "experiment": "Step 0 → 7 V",
  "state": "interrupted",
  "interruption": "the cable was unplugged",
  "samples": 2,
  "duration_s": 0.005,
  "device": {"board": "virtual bench (simulated HexaMotor)", "firmware": "1.2.0", "protocol": 1,
             "counts_per_rev": 979.62, "supply_v": 12.0, "rate_hz": 200},
  "counters": {"crc_errors": 0, "framing_errors": 1, "seq_gaps": 0, "lost_frames": 0,
               "lost_batches": 0, "watchdog_trips": 0, "overruns": 0},
  "fit": null,
  "columns": {"t_s": [0.0, 0.005], "u_V": [7.0, 7.0], "count": [0, 3],
              "velocity_rad_s": [null, 3.847], "setpoint": [7.0, 7.0]}
}"#;
    let r = Format::Json.read(text.as_bytes()).unwrap();
    let m = r.meta();
    assert_eq!(m.label.as_deref(), Some("Step 0 → 7 V"));
    assert_eq!(m.source, Some(Source::Virtual));
    assert_eq!((m.protocol, m.rate_hz, m.counts_per_rev), (Some(1), Some(200.0), Some(979.62)));
    let extra: Vec<(&str, &str)> = m.extra.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    assert_eq!(
        extra[..3],
        [("supply_v", "12"), ("state", "interrupted"), ("interruption", "the cable was unplugged")]
    );
    assert!(extra.contains(&("framing_errors", "1")));
    assert_eq!(r.count(), [0, 3]);
}

#[test]
fn a_csv_saved_again_by_a_spreadsheet_reads_the_same() {
    // A German spreadsheet: `;`, decimal commas, quoted names, CRLF, and the `#` lines padded
    // with separators to the width of the table.
    let rec = common::sample(5);
    let ours = String::from_utf8(Format::Csv.write(&rec).unwrap()).unwrap();
    let mut sheet = String::new();
    for line in ours.lines() {
        if line.starts_with('#') {
            sheet.push_str(line);
            sheet.push_str(";;;;;\r\n");
        } else if line.starts_with("t_s") {
            let names: Vec<String> = line.split(',').map(|n| format!("\"{n}\"")).collect();
            sheet.push_str(&names.join(";"));
            sheet.push_str("\r\n");
        } else {
            sheet.push_str(&line.replace(',', ";").replace('.', ","));
            sheet.push_str("\r\n");
        }
    }
    let back = Format::Csv.read(sheet.as_bytes()).unwrap_or_else(|e| panic!("{e}\n{sheet}"));
    assert_eq!(back, rec);
}

#[test]
fn metadata_reads_from_hand_written_lines() {
    let text = "\u{feff}# Bench 3, Tuesday\n# label: step  \n# loop: velocity\n# signal.kind: square\n# signal.amplitude: 15\n# signal.period_s: 4\n# signal.width_s: 2\n# signal.delay_s: 1\n# rate_hz: 200,0\n# Note: motor was warm\n\nt_s,u_V,count,velocity_rad_s,setpoint\n0,0,0,,0\n";
    let r = Format::Csv.read(text.as_bytes()).unwrap();
    let m = r.meta();
    assert_eq!(m.label.as_deref(), Some("step"));
    assert_eq!(m.loop_kind, Some(LoopKind::Velocity));
    assert_eq!(
        m.signal,
        Some(Signal::Square { amplitude: 15.0, period_s: 4.0, width_s: 2.0, delay_s: 1.0 })
    );
    assert_eq!(m.rate_hz, Some(200.0));
    // A comment of the student's own in `key: value` form is kept as an extra field.
    assert_eq!(m.extra, [("Note".to_string(), "motor was warm".to_string())]);
}

#[test]
fn csv_messages() {
    use Format::Csv;
    let head = "t_s,u_V,count,velocity_rad_s,setpoint\n";
    assert_eq!(
        err(Csv, "t,y\n0,1\n0.1,2\n"),
        "run.csv: the header `t,y` has no columns t_s, u_V, count, velocity_rad_s, setpoint; a recording's header is `t_s,u_V,count,velocity_rad_s,setpoint` (further columns may follow)"
    );
    assert_eq!(
        err(Csv, "t_s;u_V;count;setpoint\n0;1;2;3\n"),
        "run.csv: the header `t_s;u_V;count;setpoint` has no column velocity_rad_s; a recording's header is `t_s,u_V,count,velocity_rad_s,setpoint` (further columns may follow)"
    );
    assert_eq!(
        err(Csv, "# label: x\n0,1,2,3,4\n"),
        "run.csv: the file has no header: after the # lines, the first line must name the columns, `t_s,u_V,count,velocity_rad_s,setpoint`"
    );
    assert_eq!(
        err(Csv, &format!("{head}0,0,0,,0\n0.005,7,2.5,1,7\n")),
        "run.csv: row 2 (line 3), column 3 (`count`): `2.5` is not a whole number of encoder counts"
    );
    assert_eq!(
        err(Csv, &format!("# version: 1\n{head}0,0,0,,0\n0.01,7,2,1,7\n0.005,7,3,1,7\n")),
        "run.csv: row 3 (line 5), column 1 (`t_s`): t_s = 0.005 does not come after the previous time 0.01; the time column must increase"
    );
    assert_eq!(
        err(Csv, &format!("{head}0,0,,,0\n")),
        "run.csv: row 1 (line 2), column 3 (`count`): is empty; every sample has a count"
    );
    assert_eq!(
        err(Csv, &format!("{head}0,0,0,abc,0\n")),
        "run.csv: row 1 (line 2), column 4 (`velocity_rad_s`): `abc` is not a number"
    );
    assert_eq!(
        err(Csv, head),
        "run.csv has the header `t_s,u_V,count,velocity_rad_s,setpoint` but no rows of numbers"
    );
    assert_eq!(
        err(Csv, &format!("# version: 2\n{head}0,0,0,,0\n")),
        "run.csv: line 1: the recording is of format version 2, newer than this Loopbook reads (1); update Loopbook to read it"
    );
    assert_eq!(
        err(Csv, &format!("# format: something-else\n{head}0,0,0,,0\n")),
        "run.csv: line 1: the format is `something-else`, not `loopbook-recording`; this is not a Loopbook recording"
    );
    assert_eq!(
        err(Csv, &format!("# date: 12/03/2025\n{head}0,0,0,,0\n")),
        "run.csv: metadata field `date`: is `12/03/2025`; write the date as ISO-8601, e.g. 2025-03-12 or 2025-03-12T14:05:00Z"
    );
    assert_eq!(
        err(Csv, &format!("# loop: closed\n{head}0,0,0,,0\n")),
        "run.csv: metadata field `loop`: is `closed`; write one of open-loop, velocity, position"
    );
    assert_eq!(
        err(
            Csv,
            &format!(
                "# signal.kind: step\n# signal.initial: 0\n# signal.final: 7\n{head}0,0,0,,0\n"
            )
        ),
        "run.csv: metadata field `signal.t_step_s`: is missing: a step signal needs initial, final, t_step_s"
    );
    assert_eq!(
        err(
            Csv,
            &format!(
                "# signal.kind: constant\n# signal.level: 1\n# signal.offset: 2\n{head}0,0,0,,0\n"
            )
        ),
        "run.csv: metadata field `signal.offset`: is not a field of a constant signal; it has level"
    );
    assert_eq!(
        err(Csv, &format!("# rate_hz: fast\n{head}0,0,0,,0\n")),
        "run.csv: metadata field `rate_hz`: is `fast`, which is not a number"
    );
    assert_eq!(
        err(Csv, &format!("# notes: \"unfinished\n{head}0,0,0,,0\n")),
        "run.csv: line 1: the value of `notes` starts with \" but is not a complete quoted text; write it without the quote, or as \"…\" with \\\" for a quote inside"
    );
    assert_eq!(
        err(Csv, &format!("# label: a\n# label: b\n{head}0,0,0,,0\n")),
        "run.csv: metadata field `label`: is given twice; keep one of the lines"
    );
    assert_eq!(
        err(Csv, "t_s,u_V,count,velocity_rad_s,setpoint,u_v\n0,0,0,,0,1\n"),
        "run.csv: the column `u_V`: it is there twice; give every column its own name"
    );
    assert!(
        err(Csv, "PK\u{3}\u{4}rest")
            .ends_with("is a spreadsheet, not a text file; export the sheet as CSV first")
    );
}

#[test]
fn json_messages() {
    use Format::Json;
    assert_eq!(
        err(Json, "t_s,u_V\n"),
        "run.json: this is not a JSON recording: it does not start with `{`; give the file the extension of its format (.csv or .mat)"
    );
    assert_eq!(
        err(
            Json,
            "{\"format\": \"loopbook-recording\", \"version\": 1, \"columns\": {\"t_s\": [0 1]}}"
        ),
        "run.json: line 1, column 70: the file is not valid JSON here (expected `,` or `]`)"
    );
    assert_eq!(
        err(
            Json,
            "{\"format\": \"loopbook-recording\", \"version\": 1, \"columns\": {\"t_s\": [0, 1"
        ),
        "run.json: line 1, column 71: the file ends in the middle of the JSON; it may have been cut off while saving"
    );
    assert_eq!(
        err(Json, "{\"a\": 1}"),
        "run.json: the JSON object has no \"format\": \"loopbook-recording\"; this is not a Loopbook recording"
    );
    assert_eq!(
        err(
            Json,
            "{\"format\": \"loopbook-recording\", \"version\": 1, \"columns\": {\"t_s\": [0], \"u_V\": [\"7\"]}}"
        ),
        "run.json: line 1, column 82: column `u_V`: invalid type: string \"7\", expected f64"
    );
    assert_eq!(
        err(Json, "{\"format\": \"loopbook-recording\", \"version\": 3, \"columns\": {}}"),
        "run.json: the field `version`: the recording is of format version 3, newer than this Loopbook reads (1); update Loopbook to read it"
    );
    assert_eq!(
        err(
            Json,
            "{\"format\": \"loopbook-recording\", \"version\": 1, \"meta\": {\"mass_kg\": 0.1}, \"columns\": {\"t_s\": [0]}}"
        ),
        "run.json: metadata field `mass_kg`: is not a field Loopbook knows, and only such fields with text values are kept; write its value as text"
    );
    assert_eq!(
        err(
            Json,
            "{\"format\": \"loopbook-recording\", \"version\": 1, \"columns\": {\"t_s\": [0], \"u_V\": [1], \"count\": [0], \"velocity_rad_s\": [null], \"setpoint\": [0, 1]}}"
        ),
        "run.json: the column `setpoint`: it has 2 values, but `t_s` has 1; every column needs one value per sample"
    );
}

#[test]
fn mat_messages() {
    use Format::Mat;
    assert_eq!(
        err(Mat, "t_s,u_V,count,velocity_rad_s,setpoint\n0,0,0,,0\n"),
        "run.mat: this is not a MAT-file: it is shorter than a MAT-file's header (128 bytes)"
    );
    let text = "t_s,u_V,count,velocity_rad_s,setpoint\n".repeat(5);
    assert_eq!(
        err(Mat, &text),
        "run.mat: this is not a MAT-file but text; give the file the extension of its format (.csv or .json)"
    );
    let mut hdf = vec![0u8; 600];
    hdf[..19].copy_from_slice(b"MATLAB 7.3 MAT-file");
    assert_eq!(
        Mat.read(&hdf).unwrap_err().in_file("run.mat"),
        "run.mat: this is a MAT-file of version 7.3 (HDF5), which Loopbook does not read; in MATLAB save it again with save('run.mat', '-v7')"
    );
    let good = Mat.write(&common::sample(10)).unwrap();
    let cut = Mat.read(&good[..good.len() / 2]).unwrap_err().in_file("run.mat");
    assert_eq!(
        cut,
        "run.mat: byte 1992: the file ends in the middle of a variable; it may have been cut off while copying; save the recording again"
    );
    // ScopeData renamed: only the metadata is left.
    let mut renamed = good.clone();
    let at = good.windows(9).position(|w| w == b"ScopeData").unwrap();
    renamed[at + 8] = b'2';
    assert_eq!(
        Mat.read(&renamed).unwrap_err().in_file("run.mat"),
        "run.mat: the MAT-file has no variable `ScopeData` (only ScopeDat2, LoopbookMeta); a recording is saved as the struct ScopeData with the fields time and signals"
    );
}
