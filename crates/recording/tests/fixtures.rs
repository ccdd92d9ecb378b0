//! Files that other programs wrote, read by ours: `tests/data/sample.mat` (our conversion of
//! `sample.csv`) as scipy.io.savemat saves it again, plain and compressed, and as Octave saves
//! it with -v6 and with -v7 (compressed, as MATLAB's default `save`). `tests/data/make.sh`
//! made them; `tests/data/VERSIONS` names the tools. Each must read as the very recording of
//! `sample.csv`, and our writers must still write `sample.csv` and `sample.mat` byte for byte.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

use loopbook_recording::Format;

fn data(name: &str) -> Vec<u8> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn our_writers_still_write_the_samples() {
    let csv = data("sample.csv");
    let rec = Format::Csv.read(&csv).unwrap();
    assert_eq!(Format::Csv.write(&rec).unwrap(), csv);
    assert_eq!(Format::Mat.write(&rec).unwrap(), data("sample.mat"));
    assert!(rec.real("velocity_rad_s").unwrap()[0].is_nan());
}

#[test]
fn files_written_by_scipy_and_octave_read_as_the_sample() {
    let rec = Format::Csv.read(&data("sample.csv")).unwrap();
    for f in ["sample.mat", "scipy.mat", "scipy-compressed.mat", "octave-v6.mat", "octave-v7.mat"] {
        let back = Format::Mat.read(&data(f)).unwrap_or_else(|e| panic!("{}", e.in_file(f)));
        assert_eq!(back, rec, "{f}");
        assert_eq!(format!("{:?}", back.meta()), format!("{:?}", rec.meta()), "{f}");
    }
}
