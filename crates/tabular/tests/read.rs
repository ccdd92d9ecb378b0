//! Every dialect the reader detects, and every error it reports, on small files.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing, clippy::float_cmp)]

use loopbook_tabular::{Decimal, ErrorKind, Options, Separator, Table, read};

/// What the page accepts: `t, y` or `t, u, y`, a header optional, at least 3 rows.
const PAGE: Options<'static> = Options {
    layouts: &[&["t", "y"], &["t", "u", "y"]],
    header_required: false,
    min_rows: 3,
    max_rows: 200_000,
    increasing: true,
    missing: false,
};

/// What `loopbook lsim` accepts: the header `t,u`.
const CLI: Options<'static> = Options {
    layouts: &[&["t", "u"]],
    header_required: true,
    min_rows: 1,
    max_rows: usize::MAX,
    increasing: true,
    missing: false,
};

fn page(text: &str) -> Table {
    read(text.as_bytes(), &PAGE).unwrap_or_else(|e| panic!("{text:?}: {e}"))
}

fn page_err(text: &str) -> String {
    read(text.as_bytes(), &PAGE).unwrap_err().in_file("run.csv")
}

fn cli_err(text: &str) -> String {
    read(text.as_bytes(), &CLI).unwrap_err().in_file("in.csv")
}

const T: [f64; 3] = [0.0, 0.5, 1.0];
const Y: [f64; 3] = [0.0, 1.25, 2.5];

fn is_ty(t: &Table) {
    assert_eq!(t.columns, vec![T.to_vec(), Y.to_vec()]);
    assert_eq!(t.rows(), 3);
}

#[test]
fn comma_and_point() {
    let t = page("t,y\n0,0\n0.5,1.25\n1,2.5\n");
    is_ty(&t);
    assert_eq!(t.dialect.separator, Separator::Comma);
    assert_eq!(t.dialect.decimal, Decimal::Point);
    assert_eq!(t.dialect.to_string(), "separator ',', decimal point, header `t,y`, 3 rows");
}

#[test]
fn semicolon_and_decimal_comma() {
    let t = page("t;y\n0;0\n0,5;1,25\n1;2,5\n");
    is_ty(&t);
    assert_eq!(t.dialect.to_string(), "separator ';', decimal comma, header `t;y`, 3 rows");
    // Semicolons with decimal points, as some programs write them.
    let t = page("t;y\n0;0\n0.5;1.25\n1;2.5\n");
    is_ty(&t);
    assert_eq!(t.dialect.decimal, Decimal::Point);
}

#[test]
fn tab() {
    let t = page("time (s)\tspeed (rad/s)\n0\t0\n0.5\t1.25\n1\t2.5\n");
    is_ty(&t);
    assert_eq!(t.dialect.separator, Separator::Tab);
    assert_eq!(t.name(1), "speed (rad/s)");
    assert_eq!(
        t.dialect.to_string(),
        "separator tab, decimal point, header `time (s) speed (rad/s)`, 3 rows"
    );
    let t = page("0\t0\n0,5\t1,25\n1\t2,5\n");
    is_ty(&t);
    assert_eq!(t.dialect.decimal, Decimal::Comma);
}

#[test]
fn runs_of_spaces() {
    // As numpy.savetxt and MATLAB's save -ascii write them.
    let t = page(
        "  0.0000000e+00   0.0000000e+00\n  5.0000000e-01   1.2500000e+00\n  1.0000000e+00   2.5000000e+00\n",
    );
    is_ty(&t);
    assert_eq!(t.dialect.separator, Separator::Spaces);
    assert_eq!(
        t.dialect.to_string(),
        "separator spaces, decimal point, no header (2 columns), 3 rows"
    );
}

#[test]
fn quoted_spreadsheet_export() {
    // A spreadsheet program in a decimal-comma locale: quoted names, CRLF, a BOM.
    let t = page("\u{feff}\"t\";\"y\"\r\n\"0\";\"0\"\r\n\"0,5\";\"1,25\"\r\n\"1\";\"2,5\"\r\n");
    is_ty(&t);
    assert_eq!(t.dialect.header, Some(vec!["t".to_string(), "y".to_string()]));
    // A comma-separated export quotes numbers with thousands separators, and names with
    // commas or quotes in them.
    let t = page("\"t, s\",\"y \"\"raw\"\"\"\n0,\"1,000.5\"\n0.5,2\n1,3\n");
    assert_eq!(t.columns[1], vec![1000.5, 2.0, 3.0]);
    assert_eq!(t.name(0), "t, s");
    assert_eq!(t.name(1), "y \"raw\"");
    // An empty column after the data (`0;1;`) is not a column.
    let t = page("t;y;\n0;0;\n0,5;1,25;\n1;2,5;\n");
    is_ty(&t);
}

#[test]
fn header_or_not() {
    let t = page("0,0\n0.5,1.25\n1,2.5\n");
    is_ty(&t);
    assert_eq!(t.dialect.header, None);
    assert_eq!(t.name(1), "column 2");
    let t = page("t,u,y\n0,7,0\n0.01,7,2.1\n0.02,7,3.9\n");
    assert_eq!(t.columns, vec![vec![0.0, 0.01, 0.02], vec![7.0; 3], vec![0.0, 2.1, 3.9]]);
    // A header in a Latin-1 file (a western spreadsheet's "CSV"): the names survive.
    let mut bytes = b"t;\xB0/s\n".to_vec();
    bytes.extend_from_slice(b"0;0\n0,5;1,25\n1;2,5\n");
    let t = read(&bytes, &PAGE).unwrap();
    is_ty(&t);
    assert_eq!(t.name(1), "°/s");
}

#[test]
fn comments_blank_lines_and_line_ends() {
    let text =
        "# recorded on the bench\r\n# K = 2.42\r\n\r\nt,y\r\n0,0\r\n\r\n  \r\n0.5,1.25\r1,2.5";
    let t = page(text);
    is_ty(&t);
    assert_eq!(t.line_of(1), 5);
    assert_eq!(t.line_of(2), 8);
    assert_eq!(t.line_of(3), 9);
    // The line numbers in messages count the skipped lines.
    let e = page_err("# x\n\nt,y\n0,0\n\n0.5,oops\n");
    assert_eq!(e, "run.csv: row 2 (line 6), column 2 (`y`): `oops` is not a number");
}

#[test]
fn the_command_line_wants_its_header() {
    assert_eq!(
        cli_err("0,1\n1,2\n"),
        "in.csv: the header is missing: line 1 must be `t,u`, but it holds numbers (`0,1`); add the line `t,u` at the top"
    );
    assert_eq!(
        cli_err("time,u\n0,1\n"),
        "in.csv: the header must be `t,u`, but line 1 is `time,u`"
    );
    assert_eq!(
        cli_err("t,u,v\n0,1,2\n"),
        "in.csv: the header must be `t,u`, but line 1 is `t,u,v`"
    );
    // In a file separated by semicolons the header to add is written with them.
    assert!(cli_err("0;1\n1;2\n").contains("line 1 must be `t;u`"));
    let t = read(b" T ; U \n0;1,5\n", &CLI).unwrap();
    assert_eq!(t.columns, vec![vec![0.0], vec![1.5]]);
    assert_eq!(cli_err("t,u\n"), "in.csv has the header `t,u` but no rows of numbers");
}

#[test]
fn errors_name_the_place_and_the_fix() {
    let cases: &[(&str, &str)] = &[
        (
            "",
            "run.csv is empty: it needs one row of numbers per sample, with 2 columns (t, y) or 3 columns (t, u, y)",
        ),
        ("# only a comment\n\n", "run.csv is empty"),
        ("t,y\n", "run.csv has the header `t,y` but no rows of numbers"),
        ("t,y\n0,1\n1,2\n", "run.csv has only 2 rows of numbers; at least 3 are needed"),
        (
            "0,1,2,3\n1,2,3,4\n",
            "run.csv: line 1: expected 2 columns (t, y) or 3 columns (t, u, y), found 4",
        ),
        (
            "0\n1\n2\n",
            "run.csv: line 1: expected 2 columns (t, y) or 3 columns (t, u, y), found 1; separate the columns with `,`, `;` or a tab",
        ),
        (
            "t,y\n0,1\n0.1,2,3\n",
            "run.csv: row 2 (line 3): it has 3 values, but the header `t,y` has 2 columns",
        ),
        ("0,1\n0.1\n0.2,3\n", "run.csv: row 2 (line 2): it has 1 value, but the first row has 2"),
        ("t,y\n0,1\n0.1,\n", "run.csv: row 2 (line 3), column 2 (`y`) is empty"),
        ("t,y\n0,1\nx,3\n", "run.csv: row 2 (line 3), column 1 (`t`): `x` is not a number"),
        ("0,1\n1,2\nx,3\n", "run.csv: row 3 (line 3), column 1 (`t`): `x` is not a number"),
        (
            "t,y\ns,rad/s\n0,1\n",
            "run.csv: row 1 (line 2), column 1 (`t`): `s` is not a number; only the first line may be a header: delete this line or start it with #",
        ),
        ("t,y\n0,NaN\n", "run.csv: row 1 (line 2), column 2 (`y`): `NaN` is not a finite number"),
        (
            "t,y\n0,1e999\n",
            "run.csv: row 1 (line 2), column 2 (`y`): `1e999` is too large to be a finite number",
        ),
        (
            "t,y\n0,1\n0,2\n1,3\n",
            "run.csv: row 2 (line 3), column 1 (`t`): t = 0 does not come after the previous time 0; the time column must increase",
        ),
        (
            "t;y\n0;0,5\n0,1;1.5\n0,2;2\n",
            "run.csv: row 2 (line 3), column 2 (`y`): `1.5` has a decimal point, but the numbers here use a decimal comma: write 1,5",
        ),
        (
            "t,y\n0,\"0,5\"\n",
            "run.csv: row 1 (line 2), column 2 (`y`): `0,5` has a decimal comma, but the numbers here use a decimal point: write 0.5",
        ),
        (
            "t;y\n0;1,2,3\n",
            "run.csv: row 1 (line 2), column 2 (`y`): `1,2,3` has separators in unusual places",
        ),
        ("\u{feff}\u{feff}", "run.csv: line 1: expected 2 columns"),
    ];
    for (text, want) in cases {
        let e = page_err(text);
        assert!(e.starts_with(want), "{text:?}:\n  got  {e}\n  want {want}");
    }
}

#[test]
fn files_that_are_not_text() {
    let e = read(b"\xFF\xFEt\0,\0y\0", &PAGE).unwrap_err();
    assert_eq!(e.kind(), &ErrorKind::Utf16);
    assert_eq!(e.in_file("a.txt"), "a.txt is saved as UTF-16 text; save it as CSV (UTF-8) instead");
    let e = read(b"PK\x03\x04\x14\0\x06\0", &PAGE).unwrap_err();
    assert_eq!(
        e.in_file("run.xlsx"),
        "run.xlsx is a spreadsheet, not a text file; export the sheet as CSV first"
    );
    let e = read(b"\x7fELF\x02\x01\x01\0\0\0", &PAGE).unwrap_err();
    assert!(e.in_file("a.out").starts_with("a.out is not a text file"), "{e}");
    // Bytes that are not UTF-8 in a cell are not a number, with the cell shown.
    let e = read(b"t,y\n0,1\xff\n", &PAGE).unwrap_err();
    assert_eq!(e.to_string(), "row 1 (line 2), column 2 (`y`): `1\u{fffd}` is not a number");
}

#[test]
fn limits() {
    let mut text = String::from("t,y\n");
    for k in 0..11 {
        text.push_str(&format!("{k},0\n"));
    }
    let few = Options { max_rows: 10, ..PAGE };
    let e = read(text.as_bytes(), &few).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the file has more than 10 rows; keep at most that many (for example every second sample)"
    );
    let e =
        read(text.as_bytes(), &Options { max_rows: 200_000, min_rows: 20, ..PAGE }).unwrap_err();
    assert_eq!(e.to_string(), "the file has only 11 rows of numbers; at least 20 are needed");
}

#[test]
fn the_decimal_mark_is_decided_late_when_the_sample_has_none() {
    let mut text = String::from("t;y\n");
    for k in 0..100 {
        text.push_str(&format!("{k};{k}\n"));
    }
    text.push_str("100;100,5\n");
    let t = page(&text);
    assert_eq!(t.columns[1].last(), Some(&100.5));
    assert_eq!(t.dialect.decimal, Decimal::Comma);
}

#[test]
fn a_single_row_separated_by_spaces_is_data() {
    let t = read("0   -0,5\n".as_bytes(), &Options::default()).unwrap();
    assert_eq!(t.columns, vec![vec![0.0], vec![-0.5]]);
    assert_eq!(t.dialect.separator, Separator::Spaces);
}

#[test]
fn missing_values_when_allowed() {
    // The bench recording leaves the velocity of the first sample empty (section 8 of
    // docs/protocol.md: there is no interval before it).
    let opts = Options { increasing: true, missing: true, ..Options::default() };
    let t = read(b"t_s;w\n0;\n0,005;1,5\n0,01;\"\"\n", &opts).unwrap();
    assert!(t.columns[1][0].is_nan() && t.columns[1][2].is_nan());
    assert_eq!(t.columns[1][1], 1.5);
    assert_eq!(t.columns[0], vec![0.0, 0.005, 0.01]);
    // The time is never missing.
    let e = read(b"t_s,w\n0,1\n,2\n", &opts).unwrap_err().in_file("run.csv");
    assert_eq!(e, "run.csv: row 2 (line 3), column 1 (`t_s`) is empty");
    // Without the option an empty cell is still an error.
    assert!(page_err("t,y\n0,1\n0.1,\n0.2,3\n").contains("is empty"));
}
