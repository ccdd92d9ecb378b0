//! Every message round-trips, and the bytes are the layouts of `docs/protocol.md`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]
// The float comparisons below are of exactly representable values, on purpose.
#![allow(clippy::float_cmp)]

mod common;

use loopbook_protocol::{
    Command, Event, FirmwareVersion, MAX_WIRE, Message, NackReason, RateConfig, RateSet,
    SampleBatch, Signal, SignalKind, codes, crc16, decode_frame, encode, encode_vec,
};

/// COBS-decodes a wire frame back to `header ‖ body ‖ crc`, to look at the layout.
fn decoded_bytes(wire: &[u8]) -> Vec<u8> {
    assert_eq!(wire.last(), Some(&0), "a frame ends with its delimiter");
    assert!(!wire[..wire.len() - 1].contains(&0), "no 0x00 inside a frame");
    cobs::decode_vec(&wire[..wire.len() - 1]).unwrap()
}

#[test]
fn every_command_round_trips() {
    for (i, (name, cmd)) in common::commands().into_iter().enumerate() {
        let seq = 0xFFF0_u16.wrapping_add(i as u16 * 3);
        let wire = encode_vec(&cmd, seq).unwrap();
        let (header, back) = decode_frame::<Command>(&wire).unwrap();
        assert_eq!(header.seq, seq, "{name}");
        assert_eq!(header.version, codes::PROTOCOL_VERSION, "{name}");
        assert_eq!(header.msg_type, cmd.msg_type(), "{name}");
        // NaN != NaN, so compare the re-encoded bytes (bit-exact) as well as the values.
        assert_eq!(encode_vec(&back, seq).unwrap(), wire, "{name}");
        if cmd.non_finite_field().is_none() {
            assert_eq!(back, cmd, "{name}");
        }
    }
}

#[test]
fn every_event_round_trips() {
    for (name, ev) in common::events() {
        let wire = encode_vec(&ev, 42).unwrap();
        let (header, back) = decode_frame::<Event>(&wire).unwrap();
        assert_eq!(header.seq, 42, "{name}");
        assert_eq!(back, ev, "{name}");
        assert_eq!(encode_vec(&back, 42).unwrap(), wire, "{name}");
    }
}

#[test]
fn body_lengths_are_the_spec_table() {
    // docs/protocol.md section 4: (code, body bytes).
    let cmd_len = |c: &Command| decoded_bytes(&encode_vec(c, 0).unwrap()).len() - 6;
    let expected = [
        (codes::HELLO, 0),
        (codes::ARM, 4),
        (codes::DISARM, 0),
        (codes::STOP, 0),
        (codes::HEARTBEAT, 4),
        (codes::SET_MODE, 18),
        (codes::SET_PARAMS, 34),
        (codes::SET_RATE, 4),
        (codes::ZERO_ENCODER, 0),
        (codes::GET_STATUS, 0),
    ];
    for (_, cmd) in common::commands() {
        let (_, len) = expected.iter().find(|(c, _)| *c == cmd.msg_type()).unwrap();
        assert_eq!(cmd_len(&cmd), *len, "{cmd:?}");
    }
    let ev_len = |e: &Event| decoded_bytes(&encode_vec(e, 0).unwrap()).len() - 6;
    for (name, ev) in common::events() {
        let len = match ev {
            Event::Hello(_) => 48,
            Event::Samples(b) => 4 + 20 * b.len(),
            Event::Status(_) => 60,
            Event::Ack(_) => 3,
            Event::Nack(_) => 5,
        };
        assert_eq!(ev_len(&ev), len, "{name}");
        // Section 2.2: every protocol-1 frame costs exactly decoded + 2 bytes on the wire.
        assert_eq!(encode_vec(&ev, 0).unwrap().len(), len + 6 + 2, "{name}");
    }
}

#[test]
fn header_and_crc_layout() {
    let wire = encode_vec(&Command::Arm { nonce: 0x1234_5678 }, 0xBEEF).unwrap();
    let d = decoded_bytes(&wire);
    // version, type, seq (LE), nonce (LE), crc (LE)
    assert_eq!(&d[..8], &[1, 0x02, 0xEF, 0xBE, 0x78, 0x56, 0x34, 0x12]);
    let crc = crc16(&d[..8]);
    assert_eq!(&d[8..], &crc.to_le_bytes());
    // The second wire byte is the version: never printable, so never a text line (section 10).
    assert_eq!(wire[1], codes::PROTOCOL_VERSION);
}

#[test]
fn set_mode_layout() {
    let cmd = Command::SetMode(loopbook_protocol::Mode {
        loop_kind: loopbook_protocol::LoopKind::Velocity,
        signal: Signal::Square { amplitude: 15.0, period_s: 4.0, width_s: 2.0, delay_s: 1.0 },
    });
    let d = decoded_bytes(&encode_vec(&cmd, 0).unwrap());
    let body = &d[4..d.len() - 2];
    assert_eq!(body[0], 1, "loop: velocity");
    assert_eq!(body[1], 3, "signal: square");
    for (i, v) in [15.0_f32, 4.0, 2.0, 1.0].into_iter().enumerate() {
        assert_eq!(&body[2 + 4 * i..6 + 4 * i], &v.to_le_bytes());
    }
    // Unused parameters go out as 0.0.
    let cmd = Command::SetMode(loopbook_protocol::Mode {
        loop_kind: loopbook_protocol::LoopKind::OpenLoop,
        signal: Signal::Constant { level: 1.0 },
    });
    let d = decoded_bytes(&encode_vec(&cmd, 0).unwrap());
    assert_eq!(&d[10..22], &[0; 12]);
}

#[test]
fn samples_layout_offsets() {
    let (_, ev) = common::events().into_iter().find(|(n, _)| *n == "evt_samples_wrap").unwrap();
    let d = decoded_bytes(&encode_vec(&ev, 0).unwrap());
    let body = &d[4..d.len() - 2];
    assert_eq!(&body[..4], &[7, 0, 2, 0], "batch_seq, n, flags");
    let s1 = &body[24..44];
    assert_eq!(&s1[0..4], &2_501_u32.to_le_bytes());
    assert_eq!(&s1[4..8], &(-12.0_f32).to_le_bytes());
    assert_eq!(&s1[8..12], &i32::MIN.to_le_bytes());
    assert_eq!(&s1[12..16], &(-1.25_f32).to_le_bytes());
    assert_eq!(&s1[16..20], &(-12.0_f32).to_le_bytes());
}

#[test]
fn status_and_hello_offsets() {
    let events = common::events();
    let status = &events.iter().find(|(n, _)| *n == "evt_status").unwrap().1;
    let d = decoded_bytes(&encode_vec(status, 0).unwrap());
    let b = &d[4..d.len() - 2];
    assert_eq!(&b[0..4], &[1, 1, 3, 2], "armed, loop, signal, disarm_reason");
    assert_eq!(&b[4..8], &0x1234_5678_u32.to_le_bytes());
    assert_eq!(&b[12..16], &[200, 0, 2, 1], "rate_hz, batch, divider");
    assert_eq!(&b[28..32], &3_u32.to_le_bytes(), "rx_crc_errors at 28");
    assert_eq!(&b[56..60], &[12, 0, 0xE0, 0x01], "jitter_max_us, exec_max_us");

    let hello = &events.iter().find(|(n, _)| *n == "evt_hello_uno").unwrap().1;
    let d = decoded_bytes(&encode_vec(hello, 0).unwrap());
    let b = &d[4..d.len() - 2];
    assert_eq!(&b[0..8], &[1, 2, 0, 1, 0, 12, 0b1_1111, 0]);
    assert_eq!(&b[8..12], &979.62_f32.to_le_bytes());
    assert_eq!(&b[40..44], &115_200_u32.to_le_bytes());
    assert_eq!(&b[44..48], &[200, 0, 0xF4, 0x01]);
}

#[test]
fn crc_is_ccitt_false() {
    // Check values from the Catalogue of parametrised CRC algorithms (reveng):
    // CRC-16/IBM-3740 (alias CCITT-FALSE) check = 0x29B1.
    assert_eq!(crc16(b"123456789"), 0x29B1);
    // The spec's byte-at-a-time reference gives the same CRC on arbitrary data.
    let reference = |data: &[u8]| {
        let mut crc: u16 = 0xFFFF;
        for &b in data {
            crc ^= u16::from(b) << 8;
            for _ in 0..8 {
                crc = if crc & 0x8000 != 0 { (crc << 1) ^ 0x1021 } else { crc << 1 };
            }
        }
        crc
    };
    let data: Vec<u8> = (0..=255_u8).chain((0..100_u8).map(|i| i.wrapping_mul(7))).collect();
    for end in 0..data.len() {
        assert_eq!(crc16(&data[..end]), reference(&data[..end]));
    }
    // avr-libc's _crc_ccitt_update is the reflected KERMIT CRC (check 0x2189): not this one.
    assert_ne!(crc16(b"123456789"), 0x2189);
}

#[test]
fn encode_reports_small_buffers_and_bad_batches() {
    let mut small = [0_u8; 5];
    assert_eq!(
        encode(&Command::Arm { nonce: 1 }, 0, &mut small),
        Err(loopbook_protocol::EncodeError::BufferTooSmall)
    );
    let mut buf = [0_u8; MAX_WIRE];
    let empty = Event::Samples(SampleBatch::new(0, Default::default()));
    assert_eq!(encode(&empty, 0, &mut buf), Err(loopbook_protocol::EncodeError::BatchEmpty));
    let too_many: Vec<_> = (0..13).map(common::sample).collect();
    assert_eq!(
        SampleBatch::from_samples(0, Default::default(), &too_many),
        Err(loopbook_protocol::EncodeError::BatchTooLarge)
    );
    // The largest frame fits MAX_WIRE exactly as the spec says (12 samples: 252 bytes).
    let full = &common::events()[3].1;
    assert_eq!(encode(full, 0, &mut buf).unwrap(), 252);
}

#[test]
fn helpers_follow_the_spec() {
    // Section 9: recommended batch sizes.
    assert_eq!(RateConfig::recommended(200, 1).samples_per_batch, 2);
    assert_eq!(RateConfig::recommended(1000, 1).samples_per_batch, 10);
    assert_eq!(RateConfig::recommended(1000, 4).samples_per_batch, 2);
    assert_eq!(RateConfig::recommended(50, 1).samples_per_batch, 1);
    assert_eq!(RateConfig::recommended(50, 0).samples_per_batch, 1);
    // Section 5.3 LinkBudget, against the section-9 table.
    let at = |rate_hz, n, d| RateConfig { rate_hz, samples_per_batch: n, stream_divider: d };
    assert!(at(200, 2, 1).fits_link(115_200));
    assert!(at(250, 2, 1).fits_link(115_200));
    assert!(at(1000, 2, 4).fits_link(115_200));
    assert!(!at(500, 10, 1).fits_link(115_200), "500 Hz streamed does not fit 115200");
    assert!(!at(1000, 12, 1).fits_link(115_200), "1 kHz never fits 115200");
    assert!(at(1000, 10, 1).fits_link(500_000));
    assert!(at(1000, 1, 1).fits_link(1_000_000));
    assert!(at(1000, 1, 1).fits_link(0), "native USB");
    // Rates bit set.
    let rates = RateSet::from_rates(&[200, 1000, 333]);
    assert_eq!(rates.0, 0b10_0100);
    assert!(rates.contains(1000) && !rates.contains(500) && !rates.contains(333));
    assert_eq!(rates.iter().collect::<Vec<_>>(), vec![200, 1000]);
    // Non-finite detection names the field index used in Nack.field.
    let cmds = common::commands();
    let nan = &cmds.iter().find(|(n, _)| *n == "cmd_set_params_nan_kp").unwrap().1;
    assert_eq!(nan.non_finite_field(), Some(0));
    let inf_p1 = Command::SetMode(loopbook_protocol::Mode {
        loop_kind: loopbook_protocol::LoopKind::OpenLoop,
        signal: Signal::Sine { amplitude: 1.0, w_rad_s: f32::INFINITY, offset: 0.0 },
    });
    assert_eq!(inf_p1.non_finite_field(), Some(3));
    assert_eq!(NackReason::from_code(NackReason::LinkBudget.code()), Some(NackReason::LinkBudget));
    // Peaks (section 6).
    assert_eq!(Signal::Sine { amplitude: -2.0, w_rad_s: 1.0, offset: 6.0 }.peak(), 8.0);
    assert_eq!(Signal::Step { initial: 2.0, final_value: -9.0, t_step_s: 1.0 }.peak(), 9.0);
}

#[test]
fn signal_kinds_are_one_table() {
    // `ALL` lists every code in order, and nothing past it decodes: a new kind cannot be half
    // added.
    for (i, kind) in SignalKind::ALL.iter().enumerate() {
        assert_eq!(usize::from(kind.code()), i);
        assert_eq!(SignalKind::from_code(kind.code()), Some(*kind));
        let p = [1.0, 2.0, 3.0, 4.0];
        let s = Signal::from_params(*kind, p);
        assert_eq!(s.kind(), *kind);
        assert_eq!(s.params()[..s.param_count()], p[..s.param_count()]);
    }
    for code in SignalKind::ALL.len()..=255 {
        assert_eq!(SignalKind::from_code(u8::try_from(code).unwrap()), None, "{code}");
    }
    // The ramp is the only signal newer than the first firmware.
    let first = FirmwareVersion::new(0, 1, 0);
    for kind in SignalKind::ALL {
        assert_eq!(kind.since_firmware() > first, kind == SignalKind::Ramp, "{kind:?}");
    }
    assert_eq!(SignalKind::Ramp.since_firmware().to_string(), "0.2.0");
    assert!(FirmwareVersion::new(0, 10, 0) > FirmwareVersion::new(0, 9, 9));
    assert!(FirmwareVersion::new(1, 0, 0) > FirmwareVersion::new(0, 255, 255));
}

#[test]
fn a_ramp_is_checked_as_section_6_says() {
    use NackReason::{NotFinite, OutOfRange};
    use codes::set_mode_field::{P0, P1, P2, P3};
    let ramp =
        |start, rate_per_s, t_start_s, end| Signal::Ramp { start, rate_per_s, t_start_s, end };
    let check = |s: Signal| s.check(12.0, 200);
    assert_eq!(check(ramp(0.0, 0.05, 1.0, 1.0)), Ok(()));
    assert_eq!(check(ramp(0.5, -0.05, 0.0, -1.0)), Ok(()));
    assert_eq!(ramp(0.5, -0.05, 0.0, -1.0).peak(), 1.0);
    // A ramp that has already arrived is a constant, and allowed.
    assert_eq!(check(ramp(0.0, 0.05, 1.0, 0.0)), Ok(()));
    // Step 1: all four parameters are used.
    assert_eq!(check(ramp(0.0, 0.05, 1.0, f32::NAN)), Err((NotFinite, P3)));
    assert_eq!(check(ramp(0.0, 0.05, f32::INFINITY, 1.0)), Err((NotFinite, P2)));
    // Step 2: a slope, a start time that has not passed, an end in the ramp's direction.
    assert_eq!(check(ramp(0.0, 0.0, 1.0, 1.0)), Err((OutOfRange, P1)));
    assert_eq!(check(ramp(0.0, -0.0, 1.0, 1.0)), Err((OutOfRange, P1)));
    assert_eq!(check(ramp(0.0, 0.05, -0.1, 1.0)), Err((OutOfRange, P2)));
    assert_eq!(check(ramp(0.0, 0.05, 1.0, -1.0)), Err((OutOfRange, P3)));
    assert_eq!(check(ramp(0.5, -0.05, 0.0, 1.0)), Err((OutOfRange, P3)));
    // No overflow in that comparison.
    assert_eq!(check(ramp(-f32::MAX, 1.0, 0.0, f32::MAX)), Err((OutOfRange, P0)));
    // Step 3: both levels within the loop's bound, blaming the larger one.
    assert_eq!(check(ramp(0.0, 0.05, 1.0, 12.5)), Err((OutOfRange, P3)));
    assert_eq!(check(ramp(13.0, -0.05, 0.0, -1.0)), Err((OutOfRange, P0)));
    assert_eq!(check(ramp(0.0, 0.05, 1.0, 12.0)), Ok(()));
    // ... and at most the bound per tick (12 V at 200 Hz: 2400 V/s); faster is a step.
    assert_eq!(check(ramp(0.0, 2400.0, 1.0, 1.0)), Ok(()));
    assert_eq!(check(ramp(0.5, -2401.0, 0.0, -1.0)), Err((OutOfRange, P1)));
    assert_eq!(ramp(0.0, 2401.0, 1.0, 1.0).check(12.0, 1000), Ok(()));
    // A NaN bound refuses everything (blaming the larger level, as for a bound too low).
    assert_eq!(ramp(0.0, 0.05, 1.0, 1.0).check(f32::NAN, 200), Err((OutOfRange, P3)));
}

#[test]
fn checks_name_the_offending_field() {
    let nan = Signal::Step { initial: 0.0, final_value: f32::NAN, t_step_s: 1.0 };
    assert_eq!(nan.check(12.0, 200), Err((NackReason::NotFinite, 3)));
    let high = Signal::Step { initial: 0.0, final_value: 13.0, t_step_s: 1.0 };
    assert_eq!(high.check(12.0, 200), Err((NackReason::OutOfRange, 3)));
    let early = Signal::Step { initial: 0.0, final_value: 7.0, t_step_s: -1.0 };
    assert_eq!(early.check(12.0, 200), Err((NackReason::OutOfRange, 4)));
    let fast = Signal::Sine { amplitude: 1.0, w_rad_s: 700.0, offset: 0.0 };
    assert_eq!(fast.check(12.0, 200), Err((NackReason::OutOfRange, 3)));
    let wide = Signal::Square { amplitude: 1.0, period_s: 1.0, width_s: 2.0, delay_s: 0.0 };
    assert_eq!(wide.check(12.0, 200), Err((NackReason::OutOfRange, 4)));
    let flat = Signal::Square { amplitude: 1.0, period_s: 0.0, width_s: 0.0, delay_s: 0.0 };
    assert_eq!(flat.check(12.0, 200), Err((NackReason::OutOfRange, 3)));
    let off = Signal::Sine { amplitude: 1.0, w_rad_s: 1.0, offset: 20.0 };
    assert_eq!(off.check(12.0, 200), Err((NackReason::OutOfRange, 4)));
    let aliased = Signal::Chirp { amplitude: 1.0, f0_hz: 1.0, f1_hz: 100.0, duration_s: 10.0 };
    assert_eq!(aliased.check(12.0, 200), Err((NackReason::OutOfRange, 4)));
    // Unused parameters are not checked.
    let c = Signal::from_params(SignalKind::Constant, [3.0, f32::NAN, f32::INFINITY, 0.0]);
    assert_eq!(c.check(12.0, 200), Ok(()));
}
