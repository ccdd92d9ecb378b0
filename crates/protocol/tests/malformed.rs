//! Every malformed-frame class of `docs/protocol.md` section 2.4 is classified, counted and
//! survived; sequence gaps are counted.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

mod common;

use loopbook_protocol::{
    Command, Decoder, Event, FrameError, Header, MAX_ENCODED, NackReason, SeqCheck, Stats, codes,
    crc16, encode_raw, encode_vec,
};

fn arm(seq: u16) -> Vec<u8> {
    encode_vec(&Command::Arm { nonce: 0xCAFE_F00D }, seq).unwrap()
}

/// Pushes `bytes` and returns what came out.
fn run(dec: &mut Decoder<Command>, bytes: &[u8]) -> Vec<Result<Command, FrameError>> {
    dec.push(bytes).map(|r| r.map(|f| f.message)).collect()
}

/// `bytes`, then a good frame: the good frame must always come out last.
fn assert_recovers(dec: &mut Decoder<Command>, bytes: &[u8]) -> Vec<Result<Command, FrameError>> {
    let mut out = run(dec, bytes);
    let after = run(dec, &arm(9));
    assert_eq!(after, vec![Ok(Command::Arm { nonce: 0xCAFE_F00D })]);
    out.extend(after);
    out
}

fn raw(version: u8, msg_type: u8, seq: u16, body: &[u8]) -> Vec<u8> {
    let mut buf = [0_u8; 300];
    let n = encode_raw(Header { version, msg_type, seq }, body, &mut buf).unwrap();
    buf[..n].to_vec()
}

#[test]
fn garbage_then_resync() {
    let mut dec = Decoder::new();
    // Garbage without a delimiter joins the next frame; that combined frame is lost (counted),
    // and the frame after it is received.
    let mut bytes = b"\x13\x37hello, motor".to_vec();
    bytes.extend(arm(1));
    let out = run(&mut dec, &bytes);
    assert_eq!(out.len(), 1);
    assert!(out[0].is_err());
    assert_eq!(dec.stats().errors(), 1);
    assert_recovers(&mut dec, &[]);
    // A lone 0x00 before a frame (what a host sends after opening the port) isolates garbage.
    let mut dec = Decoder::new();
    let mut bytes = b"\xFF\xFE\xFD".to_vec();
    bytes.push(0);
    bytes.extend(arm(1));
    let out = run(&mut dec, &bytes);
    assert_eq!(out.len(), 2);
    assert!(out[0].is_err());
    assert_eq!(out[1], Ok(Command::Arm { nonce: 0xCAFE_F00D }));
}

#[test]
fn empty_frames_are_not_errors() {
    let mut dec = Decoder::<Command>::new();
    assert!(run(&mut dec, &[0, 0, 0]).is_empty());
    assert_eq!(dec.stats().empty, 3);
    assert_eq!(dec.stats().errors(), 0);
}

#[test]
fn text_lines_are_skipped_and_the_next_frame_survives() {
    // The device's replies to a serial monitor (section 10) sit between two frames, with no
    // delimiter before the next frame: they are text lines, not a dropped frame.
    let hello = b"loopbook protocol=1 firmware=0.1.0 board=uno-hbridge cpr=979.62 supply=12.00\r\n";
    let mut bytes = arm(1);
    bytes.extend_from_slice(hello);
    bytes.extend_from_slice(b"ok\r\n");
    bytes.extend(arm(2));
    let mut dec = Decoder::<Command>::new();
    let out = run(&mut dec, &bytes);
    assert_eq!(out, vec![Ok(Command::Arm { nonce: 0xCAFE_F00D }); 2]);
    let s = dec.stats();
    assert_eq!((s.text_lines, s.errors(), s.seq_gaps, s.frames), (2, 0, 0, 2));
    // A line longer than a frame is still one text line.
    let mut dec = Decoder::<Command>::new();
    let mut long = vec![b'a'; MAX_ENCODED + 10];
    long.push(b'\n');
    assert_recovers(&mut dec, &long);
    assert_eq!((dec.stats().text_lines, dec.stats().errors()), (1, 0));
    // A '\r' is ignored, also in front of the letter; a line of '\r' alone is no text line.
    let mut dec = Decoder::<Command>::new();
    assert_recovers(&mut dec, b"\rs\r\n");
    assert_eq!((dec.stats().text_lines, dec.stats().errors()), (1, 0));
    let mut dec = Decoder::<Command>::new();
    let out = assert_recovers(&mut dec, b"\r\n\x00");
    assert_eq!((out.len(), dec.stats().text_lines, dec.stats().errors()), (2, 0, 1));
    // Not text: a non-letter first, or a byte that is not printable. The '\n' then belongs to
    // the frame, which is dropped and counted as before.
    for bytes in [&b"1 ok\n\x00"[..], b"ok\x01\n\x00", b"o\tk\n\x00", b"\nok\x00"] {
        let mut dec = Decoder::<Command>::new();
        let out = assert_recovers(&mut dec, bytes);
        assert_eq!(out.len(), 2, "{bytes:?}");
        assert_eq!((dec.stats().text_lines, dec.stats().errors()), (0, 1), "{bytes:?}");
    }
}

#[test]
fn a_frame_full_of_line_feeds_is_never_text() {
    // The COBS code byte is 'A' (64 bytes before the first zero) and the body is all 0x0A:
    // the second wire byte, the version, keeps it from ever looking like a text line.
    let frame = raw(1, codes::ARM, 0x0101, &[b'\n'; 58]);
    assert_eq!(frame[0], b'A');
    assert_eq!(frame[1], codes::PROTOCOL_VERSION);
    let mut dec = Decoder::<Command>::new();
    let out = assert_recovers(&mut dec, &frame);
    assert!(matches!(out[0], Err(FrameError::BadLength { .. })), "{:?}", out[0]);
    assert_eq!((dec.stats().text_lines, dec.stats().bad_length), (0, 1));
}

#[test]
fn truncation_at_every_length() {
    let frame = arm(1);
    for cut in 1..frame.len() - 1 {
        let mut dec = Decoder::new();
        let mut bytes = frame[..cut].to_vec();
        bytes.push(0);
        let out = assert_recovers(&mut dec, &bytes);
        assert_eq!(out.len(), 2, "cut {cut}");
        assert!(
            matches!(
                out[0],
                Err(FrameError::Cobs | FrameError::TooShort { .. } | FrameError::Crc { .. })
            ),
            "cut {cut}: {:?}",
            out[0]
        );
        assert_eq!(dec.stats().errors(), 1, "cut {cut}");
    }
}

#[test]
fn every_single_bit_flip_is_caught() {
    // CRC-16 detects all 1-bit errors; flips of a COBS code byte are caught by COBS or the CRC.
    // A flip may create a 0x00, which splits the frame: then two frames fail.
    for (_, cmd) in common::commands() {
        let frame = encode_vec(&cmd, 5).unwrap();
        for byte in 0..frame.len() - 1 {
            for bit in 0..8 {
                let mut bad = frame.clone();
                bad[byte] ^= 1 << bit;
                let mut dec = Decoder::new();
                let out = run(&mut dec, &bad);
                assert!(out.iter().all(Result::is_err), "{cmd:?} byte {byte} bit {bit}: {out:?}");
                assert_eq!(dec.stats().frames, 0);
                assert_eq!(dec.stats().errors() as usize, out.len());
                assert_recovers(&mut dec, &[]);
            }
        }
    }
}

#[test]
fn oversize_is_counted_once_and_survived() {
    let mut dec = Decoder::<Command>::new();
    let mut bytes = vec![0x42; MAX_ENCODED + 1000];
    bytes.push(0);
    let out = assert_recovers(&mut dec, &bytes);
    assert_eq!(out[0], Err(FrameError::Oversize));
    assert_eq!(dec.stats().oversize, 1);
    assert_eq!(dec.stats().errors(), 1);
    // Exactly MAX_ENCODED bytes is not oversize (it fails later, as COBS).
    let mut dec = Decoder::<Command>::new();
    let mut bytes = vec![0x42; MAX_ENCODED];
    bytes.push(0);
    assert_eq!(run(&mut dec, &bytes), vec![Err(FrameError::Cobs)]);
}

#[test]
fn structural_errors_carry_the_header_and_the_nack() {
    let cases: Vec<(Vec<u8>, NackReason, u8)> = vec![
        (raw(2, codes::HELLO, 11, &[]), NackReason::UnsupportedVersion, codes::NO_FIELD),
        (raw(1, 0x7E, 11, &[]), NackReason::UnknownType, codes::NO_FIELD),
        // An event type sent to the device is unknown in this direction.
        (raw(1, codes::ACK, 11, &[0, 0, 2]), NackReason::UnknownType, codes::NO_FIELD),
        (raw(1, codes::ARM, 11, &[1, 2, 3]), NackReason::BadLength, codes::NO_FIELD),
        (raw(1, codes::HELLO, 11, &[0]), NackReason::BadLength, codes::NO_FIELD),
        (
            raw(1, codes::SET_MODE, 11, &[3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
            NackReason::BadEnum,
            0,
        ),
        (
            // 6: the first signal code protocol 1 leaves undefined (5 is the ramp).
            raw(1, codes::SET_MODE, 11, &[0, 6, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
            NackReason::BadEnum,
            1,
        ),
    ];
    for (bytes, reason, field) in cases {
        let mut dec = Decoder::<Command>::new();
        let out: Vec<_> = dec.push(&bytes).collect();
        let err = out[0].unwrap_err();
        assert_eq!(err.header().unwrap().seq, 11);
        let nack = err.nack().unwrap();
        assert_eq!((nack.seq, nack.reason, nack.field), (11, reason, field), "{err}");
        assert_eq!(dec.stats().errors(), 1);
        assert_recovers(&mut dec, &[]);
    }
    // Errors before the CRC check are never answered.
    for e in [FrameError::Oversize, FrameError::Cobs, FrameError::TooShort { len: 3 }] {
        assert_eq!(e.nack(), None);
    }
}

#[test]
fn bad_crc_is_counted() {
    let mut decoded = vec![1, codes::ARM, 1, 0, 1, 2, 3, 4];
    let crc = crc16(&decoded) ^ 0x0100;
    decoded.extend(crc.to_le_bytes());
    let mut wire = cobs::encode_vec(&decoded);
    wire.push(0);
    let mut dec = Decoder::<Command>::new();
    let out = assert_recovers(&mut dec, &wire);
    assert_eq!(out[0], Err(FrameError::Crc { computed: crc ^ 0x0100, received: crc }));
    assert_eq!(dec.stats().crc, 1);
}

#[test]
fn wrong_direction_and_event_errors() {
    // The host decoder rejects commands and bad event bodies the same way.
    let mut host = Decoder::<Event>::new();
    let out: Vec<_> = host.push(&arm(0)).collect();
    assert!(matches!(out[0], Err(FrameError::UnknownType { .. })));
    // Samples with n = 0, n = 13, and n disagreeing with the length.
    for body in [vec![0, 0, 0, 0], vec![0, 0, 13, 0], {
        let mut b = vec![0, 0, 2, 0];
        b.extend([0; 20]);
        b
    }] {
        let out: Vec<_> = host.push(&raw(1, codes::SAMPLES, 1, &body)).collect();
        assert!(matches!(out[0], Err(FrameError::BadLength { .. })), "{body:?}");
    }
    // Status with armed = 2, Nack with an undefined reason.
    let mut status = vec![2_u8];
    status.extend([0; 59]);
    let out: Vec<_> = host.push(&raw(1, codes::STATUS, 2, &status)).collect();
    assert!(matches!(out[0], Err(FrameError::BadValue { field: 0, .. })));
    let out: Vec<_> = host.push(&raw(1, codes::NACK, 3, &[0, 0, 1, 99, 0])).collect();
    assert!(matches!(out[0], Err(FrameError::BadValue { field: 3, .. })));
    let s = host.stats();
    assert_eq!((s.unknown_type, s.bad_length, s.bad_value, s.frames), (1, 3, 2, 0));
}

#[test]
fn sequence_gaps_are_counted() {
    let mut dec = Decoder::<Command>::new();
    let mut checks = Vec::new();
    for seq in [65_533, 65_534, 65_535, 0, 1, 5, 6, 6, 2, 10] {
        for f in dec.push(&arm(seq)) {
            checks.push(f.unwrap().seq);
        }
    }
    assert_eq!(
        checks,
        vec![
            SeqCheck::First,
            SeqCheck::InOrder,
            SeqCheck::InOrder,
            SeqCheck::InOrder, // 65535 → 0 wraps in order
            SeqCheck::InOrder,
            SeqCheck::Gap { lost: 3 },
            SeqCheck::InOrder,
            SeqCheck::Reset, // repeated
            SeqCheck::Reset, // backwards (a reboot)
            SeqCheck::Gap { lost: 7 },
        ]
    );
    let s: &Stats = dec.stats();
    assert_eq!((s.seq_gaps, s.seq_lost, s.seq_resets, s.frames), (2, 10, 2, 10));
    // A frame with a good CRC but an unknown type still advances the sequence.
    let mut dec = Decoder::<Command>::new();
    let _ = dec.push(&arm(1)).count();
    let _ = dec.push(&raw(1, 0x7E, 2, &[])).count();
    let f = dec.push(&arm(3)).next().unwrap().unwrap();
    assert_eq!(f.seq, SeqCheck::InOrder);
    // resync() forgets the sequence, not the counters.
    dec.resync();
    let f = dec.push(&arm(100)).next().unwrap().unwrap();
    assert_eq!(f.seq, SeqCheck::First);
    assert_eq!(dec.stats().unknown_type, 1);
}
