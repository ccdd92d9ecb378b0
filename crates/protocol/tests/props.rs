//! Property tests: arbitrary messages round-trip through arbitrary chunkings, also with text
//! lines between them; arbitrary bytes never panic the decoder, every dropped frame is counted,
//! and it recovers for the next valid frame.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use loopbook_protocol::{
    Ack, BatchFlags, Board, Command, Decoder, DeviceHello, DisarmReason, Event, FirmwareVersion,
    LoopKind, MAX_BATCH, MAX_WIRE, Message, Mode, Nack, NackReason, Params, RateConfig, RateSet,
    Sample, SampleBatch, SeqCheck, Signal, SignalKind, Status, decode_frame, encode,
};
use proptest::prelude::*;

/// Any f32 bit pattern, NaNs and infinities included: the codec must carry them bit-exactly.
fn any_f32() -> impl Strategy<Value = f32> {
    any::<u32>().prop_map(f32::from_bits)
}

fn loop_kind() -> impl Strategy<Value = LoopKind> {
    (0_u8..3).prop_map(|c| LoopKind::from_code(c).unwrap())
}

fn signal_kind() -> impl Strategy<Value = SignalKind> {
    proptest::sample::select(SignalKind::ALL.to_vec())
}

fn command() -> impl Strategy<Value = Command> {
    prop_oneof![
        Just(Command::Hello),
        any::<u32>().prop_map(|nonce| Command::Arm { nonce }),
        Just(Command::Disarm),
        Just(Command::Stop),
        any::<u32>().prop_map(|nonce| Command::Heartbeat { nonce }),
        (loop_kind(), signal_kind(), [any_f32(), any_f32(), any_f32(), any_f32()]).prop_map(
            |(loop_kind, kind, p)| {
                // Unused parameters are not carried: zero them so values compare equal.
                let signal = Signal::from_params(kind, p);
                Command::SetMode(Mode {
                    loop_kind,
                    signal: Signal::from_params(kind, signal.params()),
                })
            }
        ),
        (
            [
                any_f32(),
                any_f32(),
                any_f32(),
                any_f32(),
                any_f32(),
                any_f32(),
                any_f32(),
                any_f32()
            ],
            any::<u16>()
        )
            .prop_map(|(f, heartbeat_timeout_ms)| Command::SetParams(Params {
                kp: f[0],
                ki: f[1],
                kd: f[2],
                tf_s: f[3],
                ff_pos_v: f[4],
                ff_neg_v: f[5],
                vel_filter_s: f[6],
                v_limit: f[7],
                heartbeat_timeout_ms,
            })),
        (any::<u16>(), any::<u8>(), any::<u8>()).prop_map(
            |(rate_hz, samples_per_batch, stream_divider)| {
                Command::SetRate(RateConfig { rate_hz, samples_per_batch, stream_divider })
            }
        ),
        Just(Command::ZeroEncoder),
        Just(Command::GetStatus),
    ]
}

fn sample() -> impl Strategy<Value = Sample> {
    (any::<u32>(), any_f32(), any::<i32>(), any_f32(), any_f32()).prop_map(
        |(t_us, v_applied, count, velocity, setpoint)| Sample {
            t_us,
            v_applied,
            count,
            velocity,
            setpoint,
        },
    )
}

fn event() -> impl Strategy<Value = Event> {
    let hello = (
        (any::<u8>(), 0_u8..5, any::<[u8; 3]>(), any::<u8>(), any::<u16>()),
        [any_f32(), any_f32(), any_f32(), any_f32(), any_f32(), any_f32(), any_f32(), any_f32()],
        (any::<u32>(), any::<u16>(), any::<u16>()),
    )
        .prop_map(|((protocol, board, fw, max_batch, rates), f, (baud, rate_hz, hb))| {
            Event::Hello(DeviceHello {
                protocol,
                board: Board::from_code(board).unwrap(),
                firmware: FirmwareVersion { major: fw[0], minor: fw[1], patch: fw[2] },
                max_batch,
                rates: RateSet(rates),
                counts_per_rev: f[0],
                supply_v: f[1],
                v_max: f[2],
                kp_max: f[3],
                ki_max: f[4],
                kd_max: f[5],
                vel_ref_max_rad_s: f[6],
                pos_ref_max_rad: f[7],
                baud,
                rate_hz,
                heartbeat_timeout_ms: hb,
            })
        });
    let samples = (any::<u16>(), any::<u8>(), prop::collection::vec(sample(), 1..=MAX_BATCH))
        .prop_map(|(seq, flags, s)| {
            Event::Samples(SampleBatch::from_samples(seq, BatchFlags(flags), &s).unwrap())
        });
    let status = (
        (any::<bool>(), loop_kind(), signal_kind(), 0_u8..5, any::<u32>(), any::<u32>()),
        (any::<u16>(), any::<u8>(), any::<u8>()),
        any::<[u32; 10]>(),
        (any::<u16>(), any::<u16>()),
    )
        .prop_map(
            |(
                (armed, loop_kind, signal, reason, session_nonce, uptime_ms),
                (rate_hz, n, d),
                c,
                (j, e),
            )| {
                Event::Status(Status {
                    armed,
                    loop_kind,
                    signal,
                    disarm_reason: DisarmReason::from_code(reason).unwrap(),
                    session_nonce,
                    uptime_ms,
                    rate_hz,
                    samples_per_batch: n,
                    stream_divider: d,
                    watchdog_trips: c[0],
                    stall_trips: c[1],
                    rx_frames: c[2],
                    rx_crc_errors: c[3],
                    rx_framing_errors: c[4],
                    rx_oversize: c[5],
                    rx_seq_gaps: c[6],
                    nacks_sent: c[7],
                    tx_overruns: c[8],
                    loop_overruns: c[9],
                    jitter_max_us: j,
                    exec_max_us: e,
                })
            },
        );
    prop_oneof![
        hello,
        samples,
        status,
        (any::<u16>(), any::<u8>()).prop_map(|(seq, msg_type)| Event::Ack(Ack { seq, msg_type })),
        (any::<u16>(), any::<u8>(), 1_u8..=12, any::<u8>()).prop_map(
            |(seq, msg_type, r, field)| {
                Event::Nack(Nack {
                    seq,
                    msg_type,
                    reason: NackReason::from_code(r).unwrap(),
                    field,
                })
            }
        ),
    ]
}

fn wire<M: Message>(m: &M, seq: u16) -> Vec<u8> {
    let mut buf = [0_u8; MAX_WIRE];
    let n = encode(m, seq, &mut buf).unwrap();
    buf[..n].to_vec()
}

/// Splits `bytes` at the given chunk sizes (cycled), and pushes every chunk.
fn push_chunked<M: Message>(dec: &mut Decoder<M>, bytes: &[u8], sizes: &[usize]) -> Vec<(u16, M)> {
    let mut out = Vec::new();
    let mut rest = bytes;
    let mut i = 0;
    while !rest.is_empty() {
        let n = sizes[i % sizes.len()].clamp(1, rest.len());
        let (chunk, tail) = rest.split_at(n);
        for f in dec.push(chunk) {
            let f = f.unwrap();
            out.push((f.header.seq, f.message));
        }
        rest = tail;
        i += 1;
    }
    out
}

fn same<M: Message>(a: &M, b: &M) -> bool {
    // Bit-exact: NaN payloads included.
    wire(a, 0) == wire(b, 0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn commands_round_trip_through_any_chunking(
        msgs in prop::collection::vec(command(), 1..20),
        first_seq in any::<u16>(),
        sizes in prop::collection::vec(1_usize..80, 1..10),
    ) {
        let mut stream = Vec::new();
        for (i, m) in msgs.iter().enumerate() {
            stream.extend(wire(m, first_seq.wrapping_add(i as u16)));
        }
        let mut dec = Decoder::<Command>::new();
        let got = push_chunked(&mut dec, &stream, &sizes);
        prop_assert_eq!(got.len(), msgs.len());
        for (i, ((seq, m), orig)) in got.iter().zip(&msgs).enumerate() {
            prop_assert_eq!(*seq, first_seq.wrapping_add(i as u16));
            prop_assert!(same(m, orig), "{:?} != {:?}", m, orig);
        }
        let s = dec.stats();
        prop_assert_eq!((s.errors(), s.seq_gaps, s.seq_resets), (0, 0, 0));
    }

    #[test]
    fn events_round_trip_through_any_chunking(
        msgs in prop::collection::vec(event(), 1..20),
        sizes in prop::collection::vec(1_usize..300, 1..10),
    ) {
        let mut stream = Vec::new();
        for (i, m) in msgs.iter().enumerate() {
            stream.extend(wire(m, i as u16));
        }
        let mut dec = Decoder::<Event>::new();
        let got = push_chunked(&mut dec, &stream, &sizes);
        prop_assert_eq!(got.len(), msgs.len());
        for ((_, m), orig) in got.iter().zip(&msgs) {
            prop_assert!(same(m, orig), "{:?} != {:?}", m, orig);
        }
        prop_assert_eq!(dec.stats().errors(), 0);
    }

    #[test]
    fn text_lines_between_frames_lose_nothing(
        msgs in prop::collection::vec(event(), 1..12),
        lines in prop::collection::vec(("[a-zA-Z][ -~]{0,90}", any::<bool>()), 0..12),
        sizes in prop::collection::vec(1_usize..300, 1..10),
    ) {
        // Text lines (section 10) after any of the frames, ended by "\r\n" or "\n".
        let mut stream = Vec::new();
        for (i, m) in msgs.iter().enumerate() {
            stream.extend(wire(m, i as u16));
            if let Some((line, crlf)) = lines.get(i) {
                stream.extend_from_slice(line.as_bytes());
                stream.extend_from_slice(if *crlf { b"\r\n" } else { b"\n" });
            }
        }
        let mut dec = Decoder::<Event>::new();
        let got = push_chunked(&mut dec, &stream, &sizes);
        prop_assert_eq!(got.len(), msgs.len());
        for ((_, m), orig) in got.iter().zip(&msgs) {
            prop_assert!(same(m, orig), "{:?} != {:?}", m, orig);
        }
        let s = dec.stats();
        prop_assert_eq!(s.text_lines as usize, lines.len().min(msgs.len()));
        prop_assert_eq!((s.errors(), s.seq_gaps, s.seq_resets), (0, 0, 0));
    }

    #[test]
    fn finite_messages_compare_equal(cmd in command(), ev in event()) {
        let finite = |m: &dyn Fn() -> String| !m().contains("NaN");
        let (_, back) = decode_frame::<Command>(&wire(&cmd, 1)).unwrap();
        if finite(&|| format!("{cmd:?}")) { prop_assert_eq!(back, cmd); }
        let (_, back) = decode_frame::<Event>(&wire(&ev, 1)).unwrap();
        if finite(&|| format!("{ev:?}")) { prop_assert_eq!(back, ev); }
    }

    #[test]
    fn arbitrary_bytes_never_panic_and_the_decoder_recovers(
        garbage in prop::collection::vec(any::<u8>(), 0..2000),
        sizes in prop::collection::vec(1_usize..300, 1..10),
        cmd in command(),
    ) {
        let mut dec = Decoder::<Command>::new();
        let mut delivered = 0_u32;
        let mut failed = 0_u32;
        let mut rest = garbage.as_slice();
        let mut i = 0;
        while !rest.is_empty() {
            let n = sizes[i % sizes.len()].clamp(1, rest.len());
            let (chunk, tail) = rest.split_at(n);
            for r in dec.push(chunk) {
                match r {
                    Ok(f) => {
                        delivered += 1;
                        // Whatever decodes re-encodes and decodes to the same message.
                        let again = decode_frame::<Command>(&wire(&f.message, f.header.seq)).unwrap();
                        prop_assert!(same(&again.1, &f.message));
                    }
                    Err(_) => failed += 1,
                }
            }
            rest = tail;
            i += 1;
        }
        // Nothing is silently dropped: every non-empty frame is delivered or counted.
        let s = *dec.stats();
        prop_assert_eq!(s.frames, delivered);
        prop_assert_eq!(s.errors(), failed);
        prop_assert_eq!(s.bytes, garbage.len() as u64);
        // A delimiter, then a valid frame: it is received.
        let mut tail = vec![0];
        tail.extend(wire(&cmd, 77));
        let got: Vec<_> = dec.push(&tail).collect();
        let last = got.last().unwrap().as_ref().unwrap();
        prop_assert_eq!(last.header.seq, 77);
        prop_assert!(same(&last.message, &cmd));
    }

    #[test]
    fn sequence_gaps_add_up(steps in prop::collection::vec(1_u16..40, 1..50)) {
        let mut dec = Decoder::<Command>::new();
        let mut seq = 65_500_u16;
        let _ = dec.push(&wire(&Command::Stop, seq)).count();
        let mut lost = 0_u32;
        for step in &steps {
            seq = seq.wrapping_add(*step);
            lost += u32::from(step - 1);
            let f = dec.push(&wire(&Command::Stop, seq)).next().unwrap().unwrap();
            let expected = if *step == 1 { SeqCheck::InOrder } else { SeqCheck::Gap { lost: step - 1 } };
            prop_assert_eq!(f.seq, expected);
        }
        prop_assert_eq!(dec.stats().seq_lost, lost);
        prop_assert_eq!(dec.stats().seq_gaps as usize, steps.iter().filter(|s| **s > 1).count());
    }
}
