//! No input makes a reader panic or hang: arbitrary bytes, and valid files with bytes changed,
//! cut short or grown, for every format. Each error still reads as a message with the file's
//! name. Fixed seed (proptest's default config with the regressions file).
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

mod common;

use loopbook_recording::Format;
use proptest::prelude::*;

fn check(format: Format, bytes: &[u8]) {
    if let Err(e) = format.read(bytes) {
        let m = e.in_file("run.x");
        assert!(m.starts_with("run.x") && m.len() > 10, "{m}");
    }
}

/// Valid files of a small recording, one per format.
fn valid() -> Vec<(Format, Vec<u8>)> {
    let rec = common::sample(12);
    Format::ALL.iter().map(|&f| (f, f.write(&rec).unwrap())).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..700)) {
        for f in Format::ALL {
            check(f, &bytes);
        }
    }

    #[test]
    fn a_mat_header_then_arbitrary_elements(tail in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut bytes = valid()[2].1[..128].to_vec();
        bytes.extend(tail);
        check(Format::Mat, &bytes);
    }

    #[test]
    fn valid_files_damaged(
        which in 0usize..3,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        cut_it in any::<bool>(),
    ) {
        let (format, mut bytes) = valid().swap_remove(which);
        for (at, b) in edits {
            let i = at.index(bytes.len());
            bytes[i] = b;
        }
        if cut_it {
            bytes.truncate(cut.index(bytes.len()));
        }
        check(format, &bytes);
    }

    #[test]
    fn mat_sizes_and_types_damaged(
        word in any::<prop::sample::Index>(),
        value in prop_oneof![Just(0u32), Just(1), Just(8), Just(u32::MAX), Just(0x7FFF_FFFF), any::<u32>()],
    ) {
        // Every aligned word of a valid file set to a size or type that lies.
        let mut bytes = valid()[2].1.clone();
        let i = 128 + 4 * word.index((bytes.len() - 128) / 4);
        bytes[i..i + 4].copy_from_slice(&value.to_le_bytes());
        check(Format::Mat, &bytes);
    }
}

#[test]
fn deep_nesting_is_refused_not_overflowed() {
    // A struct whose one field is a struct, 10 000 deep: refused past 32 levels.
    fn nested(depth: usize) -> Vec<u8> {
        let el = |ty: u32, data: &[u8]| {
            let mut v = Vec::new();
            if data.len() <= 4 {
                v.extend_from_slice(&(ty | ((data.len() as u32) << 16)).to_le_bytes());
                v.extend_from_slice(data);
                v.resize(8, 0);
            } else {
                v.extend_from_slice(&ty.to_le_bytes());
                v.extend_from_slice(&(data.len() as u32).to_le_bytes());
                v.extend_from_slice(data);
                v.resize(8 + data.len().div_ceil(8) * 8, 0);
            }
            v
        };
        let mut inner: Vec<u8> = Vec::new();
        for _ in 0..depth {
            let mut body = el(6, &[2, 0, 0, 0, 0, 0, 0, 0]);
            body.extend(el(5, &[1, 0, 0, 0, 1, 0, 0, 0]));
            body.extend(el(1, b""));
            body.extend(el(5, &8u32.to_le_bytes()));
            body.extend(el(1, b"a\0\0\0\0\0\0\0"));
            body.extend(&inner);
            inner = 14u32.to_le_bytes().to_vec();
            inner.extend_from_slice(&(body.len() as u32).to_le_bytes());
            inner.extend(body);
        }
        let mut f = b"MATLAB 5.0 MAT-file".to_vec();
        f.resize(124, b' ');
        f.extend_from_slice(&[0, 1, b'I', b'M']);
        f.extend(inner);
        f
    }
    let e = Format::Mat.read(&nested(10_000)).unwrap_err().to_string();
    assert!(e.contains("nested more than 32 deep"), "{e}");
}
