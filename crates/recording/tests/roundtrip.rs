//! Lossless between the formats: any recording goes CSV → JSON → MAT → CSV and comes back with
//! every value bit for bit (also -0 and subnormals), every metadata field and the order of the
//! columns and of the extra fields; and each writer, given what its reader read, writes the
//! same bytes again. Fixed seed (proptest's default config with the regressions file).
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

mod common;

use loopbook_recording::{
    Column, Controller, Format, KEYS, LoopKind, Meta, Recording, Signal, Source,
};
use proptest::prelude::*;

/// Any finite f64, from its bits (all magnitudes, subnormals, -0).
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits).prop_filter("finite", |x| x.is_finite()),
        -1e4..1e4f64,
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE / 3.0),
    ]
}

/// A value of a column: finite, or missing.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![9 => finite(), 1 => Just(f64::NAN)]
}

/// Any text, with the characters that need care in some format made likely.
fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<String>(),
        "[ a-zA-Z0-9,;:#\"\\\\\n\r\t→µ≈𝄞\u{2028}\u{85}\u{feff}]{0,24}",
        Just(String::new()),
    ]
}

fn date() -> impl Strategy<Value = String> {
    (1990u32..2100, 1u32..=12, 1u32..=28, proptest::option::of((0u32..24, 0u32..60, 0u32..60)))
        .prop_map(|(y, m, d, t)| match t {
            None => format!("{y:04}-{m:02}-{d:02}"),
            Some((h, mi, s)) => format!("{y:04}-{m:02}-{d:02}T{h:02}:{mi:02}:{s:02}Z"),
        })
}

fn signal() -> impl Strategy<Value = Signal> {
    (0usize..6, proptest::collection::vec(finite(), 4)).prop_map(|(k, p)| {
        let kind = ["constant", "step", "sine", "square", "chirp", "ramp"][k];
        let n = Signal::names(kind).unwrap().len();
        Signal::from_parts(kind, &p[..n]).unwrap()
    })
}

fn controller() -> impl Strategy<Value = Controller> {
    proptest::collection::vec(finite(), 7).prop_map(|v| Controller {
        kp: v[0],
        ki: v[1],
        kd: v[2],
        tf_s: v[3],
        ff_pos_v: v[4],
        ff_neg_v: v[5],
        v_limit: v[6],
    })
}

fn positive() -> impl Strategy<Value = f64> {
    finite().prop_map(f64::abs).prop_filter("above 0", |x| *x > 0.0)
}

fn extra() -> impl Strategy<Value = Vec<(String, String)>> {
    proptest::collection::vec(("[A-Za-z][A-Za-z0-9_]{0,12}", text()), 0..4).prop_map(|v| {
        let mut seen: Vec<String> = Vec::new();
        v.into_iter()
            .filter(|(k, _)| {
                let fresh = !KEYS.contains(&k.as_str()) && !seen.contains(k);
                seen.push(k.clone());
                fresh
            })
            .collect()
    })
}

fn meta() -> impl Strategy<Value = Meta> {
    use proptest::option::of;
    (
        (
            of(text()),
            of(text()),
            of(text()),
            of(date()),
            of(prop_oneof![Just(Source::Board), Just(Source::Virtual)]),
        ),
        (of(text()), of(text()), of(any::<u32>()), of(positive())),
        (
            of(prop_oneof![
                Just(LoopKind::OpenLoop),
                Just(LoopKind::Velocity),
                Just(LoopKind::Position)
            ]),
            of(signal()),
            of(controller()),
        ),
        (of(finite().prop_map(f64::abs)), of(positive()), of(text()), extra()),
    )
        .prop_map(
            |(
                (label, lab, experiment, date, source),
                (board, firmware, protocol, rate_hz),
                (loop_kind, signal, controller),
                (vel_filter_s, counts_per_rev, notes, extra),
            )| Meta {
                label,
                lab,
                experiment,
                date,
                source,
                board,
                firmware,
                protocol,
                rate_hz,
                loop_kind,
                signal,
                controller,
                vel_filter_s,
                counts_per_rev,
                notes,
                extra,
            },
        )
}

/// Further column names: plain, with units, and a few beyond ASCII.
fn extra_names() -> impl Strategy<Value = Vec<String>> {
    proptest::collection::vec(
        prop_oneof![
            "[a-z][a-z0-9_]{0,10}",
            Just("θ_rad".to_string()),
            Just("i_A (motor)".to_string())
        ],
        0..3,
    )
    .prop_map(|v| {
        let mut out: Vec<String> = Vec::new();
        for n in v {
            let taken = |n: &str| {
                out.iter().any(|o| o.eq_ignore_ascii_case(n))
                    || loopbook_recording::REQUIRED.iter().any(|r| r.eq_ignore_ascii_case(n))
            };
            if !taken(&n) && !loopbook_tabular::looks_numeric(&n) {
                out.push(n);
            }
        }
        out
    })
}

fn recording() -> impl Strategy<Value = Recording> {
    (1usize..16, extra_names(), meta()).prop_flat_map(|(n, names, meta)| {
        let times = proptest::collection::vec(finite(), n).prop_map(|mut t| {
            t.sort_by(f64::total_cmp);
            t.dedup_by(|a, b| a == b);
            t
        });
        let k = 3 + names.len();
        (
            times,
            proptest::collection::vec(proptest::collection::vec(value(), n), k),
            proptest::collection::vec(-(1i64 << 53)..=(1i64 << 53), n),
            Just(names),
            Just(meta),
        )
            .prop_map(|(t, cols, counts, names, meta)| {
                let n = t.len();
                let cut = |v: &Vec<f64>| v[..n].to_vec();
                let mut columns = vec![
                    Column::real("t_s", t),
                    Column::real("u_V", cut(&cols[0])),
                    Column::count(counts[..n].to_vec()),
                    Column::real("velocity_rad_s", cut(&cols[1])),
                    Column::real("setpoint", cut(&cols[2])),
                ];
                for (name, v) in names.iter().zip(&cols[3..]) {
                    columns.push(Column::real(name.clone(), cut(v)));
                }
                Recording::new(meta, columns).unwrap()
            })
    })
}

/// The same recording, metadata numbers compared by their bits (`-0` is not `0`).
fn same(a: &Recording, b: &Recording) -> bool {
    a == b && format!("{:?}", a.meta()) == format!("{:?}", b.meta())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn csv_json_mat_csv_loses_nothing(rec in recording()) {
        let csv = Format::Csv.write(&rec).unwrap();
        let from_csv = Format::Csv.read(&csv).unwrap_or_else(|e| panic!("{e}\n{}", String::from_utf8_lossy(&csv)));
        prop_assert!(same(&from_csv, &rec), "CSV:\n{}", String::from_utf8_lossy(&csv));
        let json = Format::Json.write(&from_csv).unwrap();
        let from_json = Format::Json.read(&json).unwrap_or_else(|e| panic!("{e}\n{}", String::from_utf8_lossy(&json)));
        prop_assert!(same(&from_json, &rec), "JSON:\n{}", String::from_utf8_lossy(&json));
        let mat = Format::Mat.write(&from_json).unwrap();
        let from_mat = Format::Mat.read(&mat).unwrap_or_else(|e| panic!("{e}"));
        prop_assert!(same(&from_mat, &rec));
        let again = Format::Csv.write(&from_mat).unwrap();
        prop_assert_eq!(&again, &csv);
        prop_assert_eq!(Format::Json.write(&from_mat).unwrap(), json);
        prop_assert_eq!(Format::Mat.write(&from_csv).unwrap(), mat);
    }
}

#[test]
fn the_bench_sample_goes_round() {
    let rec = common::sample(400);
    let csv = Format::Csv.write(&rec).unwrap();
    let json = Format::Json.write(&Format::Csv.read(&csv).unwrap()).unwrap();
    let mat = Format::Mat.write(&Format::Json.read(&json).unwrap()).unwrap();
    let back = Format::Mat.read(&mat).unwrap();
    assert!(same(&back, &rec));
    assert_eq!(Format::Csv.write(&back).unwrap(), csv);
}
