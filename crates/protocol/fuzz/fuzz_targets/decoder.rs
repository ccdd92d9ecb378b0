//! Arbitrary bytes, in arbitrary chunkings, into both directions' decoders. Every frame that
//! decodes must re-encode and decode to the same bytes; every dropped frame must be counted;
//! after the garbage, a delimiter and a valid frame must be received.
#![no_main]

use libfuzzer_sys::fuzz_target;
use loopbook_protocol::{Command, Decoder, Event, MAX_WIRE, Message, decode_frame, encode};

fn reencode<M: Message>(m: &M, seq: u16) -> Vec<u8> {
    let mut buf = [0_u8; MAX_WIRE];
    let n = encode(m, seq, &mut buf).expect("a decoded message always re-encodes");
    buf[..n].to_vec()
}

fn run<M: Message + core::fmt::Debug>(sizes: &[u8], bytes: &[u8]) {
    let mut dec = Decoder::<M>::new();
    let (mut ok, mut failed) = (0_u32, 0_u32);
    let mut rest = bytes;
    let mut i = 0;
    while !rest.is_empty() {
        let size = sizes.get(i % sizes.len().max(1)).map_or(rest.len(), |s| usize::from(*s) + 1);
        let (chunk, tail) = rest.split_at(size.min(rest.len()));
        for r in dec.push(chunk) {
            match r {
                Ok(f) => {
                    ok += 1;
                    let wire = reencode(&f.message, f.header.seq);
                    let (h, again) = decode_frame::<M>(&wire).expect("re-encoded frame decodes");
                    assert_eq!(h, f.header);
                    assert_eq!(reencode(&again, h.seq), wire, "{:?}", f.message);
                }
                Err(_) => failed += 1,
            }
        }
        rest = tail;
        i += 1;
    }
    let s = *dec.stats();
    assert_eq!(s.frames, ok);
    assert_eq!(s.errors(), failed);
    assert_eq!(s.bytes, bytes.len() as u64);

    // The one-shot API on the same bytes must not panic either.
    let _ = decode_frame::<M>(bytes);
}

fuzz_target!(|data: &[u8]| {
    // The first byte says how many of the following bytes are chunk sizes.
    let (n_sizes, data) = data.split_first().map_or((0, data), |(n, d)| (usize::from(*n % 8), d));
    let (sizes, bytes) = data.split_at(n_sizes.min(data.len()));
    run::<Command>(sizes, bytes);
    run::<Event>(sizes, bytes);

    // Recovery: after any garbage, a delimiter and a valid frame get through.
    let mut dec = Decoder::<Command>::new();
    let _ = dec.push(bytes).count();
    let mut tail = vec![0];
    tail.extend(reencode(&Command::Heartbeat { nonce: 0xDEAD_BEEF }, 1));
    let last = dec.push(&tail).last().expect("the valid frame completes");
    assert_eq!(
        last.expect("the valid frame decodes").message,
        Command::Heartbeat { nonce: 0xDEAD_BEEF }
    );
});
