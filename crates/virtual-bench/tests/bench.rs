//! The virtual bench driven as the page drives a real one: bytes in, bytes out, with
//! `loopbook_protocol` on the host side.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

mod common;

use common::{Host, K, NONCE, TAU, host_velocity, open_loop};
use loopbook_protocol::{
    Command, DisarmReason, Event, LoopKind, Mode, NackReason, Params, RateConfig, Signal, codes,
    encode_vec,
};
use loopbook_virtual_bench::{DeviceConfig, MotorParams, VirtualBench};
use sim_core::ident::{StepData, StepFitOptions, find_step, fit_first_order};

fn identify_step(h: &Host) -> (f64, f64) {
    let (t, w, r) = host_velocity(&h.samples(), 979.62);
    let edge = find_step(&t, &r).unwrap();
    let data = StepData {
        t_s: &t[..edge.end],
        y: &w[..edge.end],
        t_step_s: edge.t_step_s,
        u_initial: edge.u_initial,
        u_final: edge.u_final,
    };
    let f = fit_first_order(&data, &StepFitOptions::default()).unwrap();
    (f.k, f.tau_s)
}

#[test]
fn hello_arrives_at_boot_with_the_rigs_numbers() {
    let mut h = Host::hexamotor();
    let (t, first) = h.events[0];
    assert_eq!(t, 0);
    let Event::Hello(hello) = first else { panic!("first frame {first:?}") };
    assert_eq!(h.rx.stats().frames, 1);
    assert_eq!(hello.protocol, codes::PROTOCOL_VERSION);
    assert_eq!(hello.board, loopbook_protocol::Board::Simulated);
    assert_eq!(hello.counts_per_rev, 979.62);
    assert_eq!((hello.supply_v, hello.v_max), (12.0, 12.0));
    assert_eq!((hello.rate_hz, hello.heartbeat_timeout_ms), (200, 500));
    assert!(hello.rates.contains(200) && hello.rates.contains(1000));
    // A version query is answered with the same hello.
    h.send(Command::Hello);
    assert_eq!(h.events.iter().filter(|(_, e)| matches!(e, Event::Hello(_))).count(), 2);
    // Status every 250 ms, disarmed, nothing streamed until asked.
    h.run_until(1_000_000);
    let st = h.statuses();
    assert_eq!(st.len(), 4, "{st:?}");
    assert!(st.iter().all(|(_, s)| !s.armed && s.disarm_reason == DisarmReason::None));
    assert!(h.samples().is_empty());
}

#[test]
fn boots_disarmed_and_refuses_motion() {
    let mut h = Host::hexamotor();
    h.stream();
    let (reason, field) = h.nack_of(open_loop(Signal::Constant { level: 6.0 }));
    assert_eq!((reason, field), (NackReason::NotArmed, codes::NO_FIELD));
    h.run_until(500_000);
    assert_eq!(h.bench.motor().bridge_v(), 0.0);
    assert!(h.samples().iter().all(|s| s.v_applied == 0.0 && s.setpoint == 0.0));
}

#[test]
fn arming_opens_one_session_and_disarming_ends_it() {
    let mut h = Host::hexamotor();
    assert_eq!(h.nack_of(Command::Arm { nonce: 0 }), (NackReason::OutOfRange, 0));
    h.arm();
    assert!(h.bench.device().armed());
    assert!(h.statuses().last().unwrap().1.armed, "a Status follows the change");
    assert_eq!(h.statuses().last().unwrap().1.session_nonce, NONCE);
    // The same nonce again changes nothing; another is a stale tab and is refused.
    h.ack(Command::Arm { nonce: NONCE });
    assert_eq!(h.nack_of(Command::Arm { nonce: 99 }), (NackReason::AlreadyArmed, 0));
    assert_eq!(h.nack_of(Command::Heartbeat { nonce: 99 }), (NackReason::WrongSession, 0));
    assert_eq!(h.nack_of(Command::ZeroEncoder), (NackReason::NotDisarmed, codes::NO_FIELD));
    // Arming selects 0 V: motion needs a SetMode.
    h.run_until(300_000);
    assert_eq!(h.bench.motor().bridge_v(), 0.0);
    h.ack(open_loop(Signal::Constant { level: 6.0 }));
    h.run_until(600_000);
    assert!(h.bench.motor().speed_rad_s() > 5.0);
    // Stop halts but stays armed.
    h.ack(Command::Stop);
    assert!(h.bench.device().armed());
    assert_eq!(h.bench.motor().bridge_v(), 0.0);
    h.ack(open_loop(Signal::Constant { level: 6.0 }));
    h.run_until(700_000);
    // Disarm cuts the bridge at once and forgets the session.
    h.ack(Command::Disarm);
    assert!(!h.bench.device().armed());
    assert_eq!(h.bench.motor().bridge_v(), 0.0);
    let last = h.statuses().last().unwrap().1;
    assert!(!last.armed);
    assert_eq!((last.disarm_reason, last.session_nonce), (DisarmReason::Host, 0));
    // Nothing resumes: a SetMode now is refused, and the motor coasts to rest.
    assert_eq!(h.nack_of(open_loop(Signal::Constant { level: 6.0 })).0, NackReason::NotArmed);
    h.heartbeat = None;
    h.run_until(2_000_000);
    assert_eq!(h.bench.motor().speed_rad_s(), 0.0);
    // Heartbeats while disarmed are harmless.
    h.ack(Command::Heartbeat { nonce: NONCE });
    h.ack(Command::ZeroEncoder);
}

#[test]
fn a_zero_to_seven_volt_step_identifies_the_model_within_ten_percent() {
    let mut h = Host::hexamotor();
    h.stream();
    h.arm();
    h.ack(open_loop(Signal::Step { initial: 0.0, final_value: 7.0, t_step_s: 1.0 }));
    h.run_until(4_000_000);
    let samples = h.samples();
    assert!(samples.len() >= 790, "{}", samples.len());
    let (k, tau) = identify_step(&h);
    eprintln!("0 -> 7 V step: K = {k:.4} rad/s/V, tau = {tau:.4} s");
    // Coulomb friction takes 0.28 V of the 7 V, so the apparent gain is 2.42·6.72/7 ≈ 2.32.
    assert!((k - K).abs() < 0.10 * K, "K = {k}");
    assert!((tau - TAU).abs() < 0.10 * TAU, "τ = {tau}");
    assert!((k - K * 6.72 / 7.0).abs() < 0.02 * K, "K = {k}");
    // No frame was lost or damaged on the way.
    assert_eq!(h.rx.stats().errors(), 0);
    assert_eq!(h.rx.stats().seq_lost, 0);
}

#[test]
fn a_two_to_nine_volt_step_cancels_the_friction() {
    let mut h = Host::hexamotor();
    h.stream();
    h.arm();
    h.ack(open_loop(Signal::Step { initial: 2.0, final_value: 9.0, t_step_s: 1.0 }));
    h.run_until(3_500_000);
    let (k, tau) = identify_step(&h);
    eprintln!("2 -> 9 V step: K = {k:.4} rad/s/V, tau = {tau:.4} s");
    // Turning before and after the step, the friction is the same on both sides.
    assert!((k - K).abs() < 0.02 * K, "K = {k}");
    assert!((tau - TAU).abs() < 0.05 * TAU, "τ = {tau}");
}

#[test]
fn the_friction_feed_forward_restores_the_gain() {
    let mut h = Host::hexamotor();
    h.stream();
    let mut p = Params::boot_defaults(12.0);
    p.ff_pos_v = 0.28;
    p.ff_neg_v = 0.28;
    h.ack(Command::SetParams(p));
    h.arm();
    h.ack(open_loop(Signal::Step { initial: 0.0, final_value: 7.0, t_step_s: 0.5 }));
    h.run_until(3_000_000);
    let (k, tau) = identify_step(&h);
    eprintln!("0 -> 7 V step with 0.28 V feed-forward: K = {k:.4} rad/s/V, tau = {tau:.4} s");
    assert!((k - K).abs() < 0.02 * K, "K = {k}");
}

#[test]
fn p_velocity_control_settles_to_the_predicted_error() {
    // Kp = 1 on a 15 rad/s reference. With Coulomb friction v_c = 0.28 V the steady state of
    // ω = K·(Kp·(r − ω) − v_c) is ω = (K·Kp·r − K·v_c)/(1 + K·Kp) = 10.416 rad/s.
    let mut h = Host::hexamotor();
    h.stream();
    let mut p = Params::boot_defaults(12.0);
    p.kp = 1.0;
    h.ack(Command::SetParams(p));
    h.arm();
    h.ack(Command::SetMode(Mode {
        loop_kind: LoopKind::Velocity,
        signal: Signal::Constant { level: 15.0 },
    }));
    h.run_until(3_000_000);
    let s = h.samples();
    let tail = &s[s.len() - 200..];
    let mean_w = tail.iter().map(|s| f64::from(s.velocity)).sum::<f64>() / tail.len() as f64;
    let want = (K * 15.0 - K * 0.28) / (1.0 + K);
    assert!((mean_w - want).abs() < 0.02 * want, "ω = {mean_w}, predicted {want}");
    assert!(tail.iter().all(|s| s.setpoint == 15.0));
}

#[test]
fn pi_velocity_control_removes_the_error() {
    let mut h = Host::hexamotor();
    h.stream();
    let mut p = Params::boot_defaults(12.0);
    p.kp = 0.5;
    p.ki = 5.0;
    h.ack(Command::SetParams(p));
    h.arm();
    h.ack(Command::SetMode(Mode {
        loop_kind: LoopKind::Velocity,
        signal: Signal::Constant { level: 15.0 },
    }));
    h.run_until(4_000_000);
    let s = h.samples();
    let tail = &s[s.len() - 200..];
    let mean_w = tail.iter().map(|s| f64::from(s.velocity)).sum::<f64>() / tail.len() as f64;
    assert!((mean_w - 15.0).abs() < 0.2, "ω = {mean_w}");
}

#[test]
fn pi_gains_change_while_running_without_a_bump() {
    // Live tuning: Ki and then Kp change mid-run. The controller keeps its integral (the
    // firmware's `Pid::set_gains`), so the applied voltage moves by about Δkp·e at the change and
    // not by the whole integral, which a restart from rest would throw away (≈ 6.5 V here).
    let mut h = Host::hexamotor();
    h.stream();
    let mut p = Params::boot_defaults(12.0);
    p.kp = 0.5;
    p.ki = 5.0;
    h.ack(Command::SetParams(p));
    h.arm();
    h.ack(Command::SetMode(Mode {
        loop_kind: LoopKind::Velocity,
        signal: Signal::Constant { level: 15.0 },
    }));
    h.run_until(3_000_000);
    let settled = h.samples();
    let last = settled.last().map(|s| (f64::from(s.v_applied), f64::from(s.velocity))).unwrap();
    assert!(last.0 > 5.0, "the integral should hold the voltage, u = {}", last.0);
    let n_before = settled.len();
    p.ki = 25.0;
    h.ack(Command::SetParams(p));
    h.run_until(3_100_000);
    p.kp = 1.5;
    h.ack(Command::SetParams(p));
    h.run_until(5_000_000);
    let s = h.samples();
    let worst = s[n_before - 1..]
        .windows(2)
        .map(|w| (f64::from(w[1].v_applied) - f64::from(w[0].v_applied)).abs())
        .fold(0.0, f64::max);
    // Ripple and the velocity estimate move u a little from sample to sample; the kp change
    // adds Δkp·e with |e| < 0.5 rad/s once settled.
    assert!(worst < 0.8, "largest sample-to-sample voltage change after retuning: {worst} V");
    let tail = &s[s.len() - 200..];
    let mean_w = tail.iter().map(|s| f64::from(s.velocity)).sum::<f64>() / tail.len() as f64;
    assert!((mean_w - 15.0).abs() < 0.2, "ω = {mean_w} after retuning");
}

#[test]
fn the_watchdog_disarms_within_its_timeout() {
    let mut h = Host::hexamotor();
    h.stream();
    h.arm();
    h.ack(open_loop(Signal::Constant { level: 6.0 }));
    h.run_until(1_000_000);
    assert!(h.bench.motor().bridge_v() > 5.9);
    // The host goes silent after its last heartbeat.
    let last_beat = h.last_beat_us;
    h.heartbeat = None;
    h.run_until(last_beat + 499_000);
    assert!(h.bench.device().armed(), "not before the timeout");
    h.run_until(last_beat + 500_000);
    assert!(!h.bench.device().armed(), "at the timeout");
    assert_eq!(h.bench.motor().bridge_v(), 0.0);
    let (t, s) = *h.statuses().last().unwrap();
    assert_eq!(t, last_beat + 500_000);
    assert_eq!((s.armed, s.disarm_reason, s.watchdog_trips), (false, DisarmReason::Watchdog, 1));
    // The stream shows 0 V from the disarm on, and a new heartbeat does not re-arm.
    h.run_until(2_000_000);
    let late: Vec<_> =
        h.samples().into_iter().filter(|s| u64::from(s.t_us) > last_beat + 500_000).collect();
    assert!(!late.is_empty() && late.iter().all(|s| s.v_applied == 0.0));
    h.ack(Command::Heartbeat { nonce: NONCE });
    assert!(!h.bench.device().armed());
}

#[test]
fn a_stalled_rotor_is_disarmed_after_one_second() {
    let mut h = Host::hexamotor();
    h.arm();
    h.bench.set_rotor_locked(true);
    h.ack(open_loop(Signal::Constant { level: 6.0 }));
    let start = h.bench.now_us();
    h.run_until(start + 900_000);
    assert!(h.bench.device().armed());
    h.run_until(start + 1_200_000);
    let s = h.statuses().last().unwrap().1;
    assert_eq!((s.armed, s.disarm_reason, s.stall_trips), (false, DisarmReason::Stall, 1));
}

#[test]
fn out_of_range_and_non_finite_commands_are_refused() {
    let mut h = Host::hexamotor();
    let boot = Params::boot_defaults(12.0);
    assert_eq!(
        h.nack_of(Command::SetParams(Params { kp: f32::NAN, ..boot })),
        (NackReason::NotFinite, 0)
    );
    assert_eq!(
        h.nack_of(Command::SetParams(Params { vel_filter_s: f32::INFINITY, ..boot })),
        (NackReason::NotFinite, 6)
    );
    assert_eq!(
        h.nack_of(Command::SetParams(Params { kp: -1.0, ..boot })),
        (NackReason::OutOfRange, 0)
    );
    assert_eq!(
        h.nack_of(Command::SetParams(Params { ki: 501.0, ..boot })),
        (NackReason::OutOfRange, 1)
    );
    assert_eq!(
        h.nack_of(Command::SetParams(Params { v_limit: 20.0, ..boot })),
        (NackReason::OutOfRange, 7)
    );
    assert_eq!(
        h.nack_of(Command::SetParams(Params { v_limit: 0.0, ..boot })),
        (NackReason::OutOfRange, 7)
    );
    assert_eq!(
        h.nack_of(Command::SetParams(Params { heartbeat_timeout_ms: 50, ..boot })),
        (NackReason::OutOfRange, 8)
    );
    let rate = |rate_hz, samples_per_batch, stream_divider| {
        Command::SetRate(RateConfig { rate_hz, samples_per_batch, stream_divider })
    };
    assert_eq!(h.nack_of(rate(300, 2, 1)), (NackReason::UnsupportedRate, 0));
    assert_eq!(h.nack_of(rate(200, 13, 1)), (NackReason::OutOfRange, 1));
    assert_eq!(h.nack_of(rate(200, 0, 1)), (NackReason::OutOfRange, 1));
    h.arm();
    assert_eq!(h.nack_of(rate(1000, 10, 1)), (NackReason::NotDisarmed, 0));
    let step =
        |initial, final_value, t_step_s| open_loop(Signal::Step { initial, final_value, t_step_s });
    assert_eq!(h.nack_of(step(0.0, f32::NAN, 1.0)), (NackReason::NotFinite, 3));
    assert_eq!(h.nack_of(step(0.0, 13.0, 1.0)), (NackReason::OutOfRange, 3));
    assert_eq!(h.nack_of(step(-12.5, 7.0, 1.0)), (NackReason::OutOfRange, 2));
    assert_eq!(h.nack_of(step(0.0, 7.0, -1.0)), (NackReason::OutOfRange, 4));
    let sine = open_loop(Signal::Sine { amplitude: 2.0, w_rad_s: 700.0, offset: 5.0 });
    assert_eq!(h.nack_of(sine), (NackReason::OutOfRange, 3));
    let fast_ref = Command::SetMode(Mode {
        loop_kind: LoopKind::Velocity,
        signal: Signal::Constant { level: 41.0 },
    });
    assert_eq!(h.nack_of(fast_ref), (NackReason::OutOfRange, 2));
    // Nothing of that moved the motor, and the counters say so.
    h.run_until(500_000);
    assert_eq!(h.bench.motor().bridge_v(), 0.0);
    h.send(Command::GetStatus);
    assert_eq!(h.statuses().last().unwrap().1.nacks_sent, 17);
}

#[test]
fn every_malformed_frame_class_is_counted_and_survived() {
    // The golden malformed frames of tests/vectors/protocol/malformed.txt.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/vectors/protocol/malformed.txt");
    let text = std::fs::read_to_string(path).unwrap();
    let hex = |s: &str| -> Vec<u8> {
        (0..s.len()).step_by(2).map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap()).collect()
    };
    let lines: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().collect())
        .collect();
    let recover = hex(lines.iter().find(|l| l[0] == "recover").unwrap()[1]);
    let mut checked = 0;
    for l in lines.iter().filter(|l| l[0] != "recover") {
        let mut h = Host::hexamotor();
        let before = h.events.len();
        h.bench.write(&hex(l[1]));
        h.pump();
        let answers: Vec<Event> = h.events[before..].iter().map(|(_, e)| *e).collect();
        match l.get(3).and_then(|s| s.strip_prefix("nack=")) {
            Some(code) => {
                let Event::Nack(n) = answers[0] else { panic!("{}: {answers:?}", l[0]) };
                assert_eq!(n.reason.code().to_string(), code, "{}", l[0]);
                assert_eq!(n.seq, 0x0102, "{}", l[0]);
                let field: u8 = l[4].strip_prefix("field=").unwrap().parse().unwrap();
                assert_eq!(n.field, field, "{}", l[0]);
            }
            None => assert!(answers.is_empty(), "{}: {answers:?}", l[0]),
        }
        let s = h.bench.device().status(h.bench.now_us());
        let counted = match l[2] {
            "crc" => s.rx_crc_errors,
            "cobs" | "too_short" => s.rx_framing_errors,
            "oversize" => s.rx_oversize,
            _ => s.nacks_sent,
        };
        assert_eq!(counted, 1, "{}: {s:?}", l[0]);
        // The next valid frame is accepted.
        h.bench.write(&recover);
        h.pump();
        assert!(h.bench.device().armed(), "{} then recover", l[0]);
        checked += 1;
    }
    assert!(checked >= 13, "{checked}");
}

#[test]
fn host_frames_lost_on_the_way_are_counted() {
    let mut h = Host::hexamotor();
    h.send(Command::GetStatus);
    h.seq = h.seq.wrapping_add(3); // three frames "lost"
    h.send(Command::GetStatus);
    assert_eq!(h.statuses().last().unwrap().1.rx_seq_gaps, 3);
}

#[test]
fn the_same_calls_give_the_same_bytes() {
    let run = || {
        let mut b = VirtualBench::hexamotor();
        b.write(&encode_vec(&Command::SetRate(RateConfig::recommended(200, 1)), 1).unwrap());
        b.write(&encode_vec(&Command::Arm { nonce: 5 }, 2).unwrap());
        b.write(
            &encode_vec(&open_loop(Signal::Sine { amplitude: 3.0, w_rad_s: 12.0, offset: 6.0 }), 3)
                .unwrap(),
        );
        let mut out = Vec::new();
        for k in 1..=30 {
            b.advance_to(k * 13_333);
            b.write(&encode_vec(&Command::Heartbeat { nonce: 5 }, 3 + k as u16).unwrap());
            out.extend(b.read());
        }
        out
    };
    let a = run();
    assert!(a.len() > 2_000, "{}", a.len());
    assert_eq!(a, run());
}

#[test]
fn timestamps_wrap_like_micros_and_the_host_follows() {
    let cfg = DeviceConfig { micros_at_boot: u32::MAX - 400_000, ..DeviceConfig::hexamotor() };
    let mut h = Host::new(VirtualBench::new(cfg, MotorParams::hexamotor()));
    h.stream();
    h.arm();
    h.ack(open_loop(Signal::Constant { level: 7.0 }));
    h.run_until(1_500_000);
    let s = h.samples();
    assert!(s.iter().any(|s| s.t_us < 1_000_000) && s.iter().any(|s| s.t_us > u32::MAX - 1000));
    let (t, w, _) = host_velocity(&s, 979.62);
    assert!(t.windows(2).all(|p| p[1] > p[0]), "host time is monotonic across the wrap");
    let tail = &w[w.len() - 100..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!((mean - K * (7.0118 - 0.28)).abs() < 0.3, "{mean}");
}

#[test]
fn batches_follow_the_rate_configuration() {
    let mut h = Host::hexamotor();
    h.ack(Command::SetRate(RateConfig { rate_hz: 1000, samples_per_batch: 10, stream_divider: 2 }));
    h.run_until(1_000_000);
    let batches: Vec<_> = h
        .events
        .iter()
        .filter_map(|(_, e)| match e {
            Event::Samples(b) => Some(*b),
            _ => None,
        })
        .collect();
    // 1000 Hz, every 2nd tick, 10 per batch: 50 batches a second, consecutive batch_seq.
    assert!((49..=51).contains(&batches.len()), "{}", batches.len());
    assert!(batches.iter().all(|b| b.len() == 10));
    assert!(batches.windows(2).all(|w| w[1].batch_seq == w[0].batch_seq.wrapping_add(1)));
    let s = h.samples();
    assert!(s.windows(2).all(|w| w[1].t_us - w[0].t_us == 2000));
}

#[test]
fn the_rig_numbers_agree_with_the_firmware_config() {
    // firmware/loopbook/config.h is the firmware's copy of the HexaMotor's numbers; the Rust
    // side has one copy, loopbook_virtual_bench::hexamotor. They must say the same.
    use loopbook_virtual_bench::hexamotor as h;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../firmware/loopbook/config.h");
    let text = std::fs::read_to_string(path).unwrap();
    let define = |name: &str| -> f64 {
        let line = text
            .lines()
            .find(|l| l.split_whitespace().take(2).eq(["#define", name]))
            .unwrap_or_else(|| panic!("{name} is not defined in config.h"));
        let value = line.split_whitespace().nth(2).unwrap();
        value.trim_end_matches("UL").trim_end_matches('f').parse().unwrap()
    };
    for (name, rust) in [
        ("LOOPBOOK_COUNTS_PER_REV", h::COUNTS_PER_REV),
        ("LOOPBOOK_SUPPLY_V", h::SUPPLY_V),
        ("LOOPBOOK_V_MAX", h::V_MAX),
        ("LOOPBOOK_KP_MAX", h::KP_MAX),
        ("LOOPBOOK_KI_MAX", h::KI_MAX),
        ("LOOPBOOK_KD_MAX", h::KD_MAX),
        ("LOOPBOOK_VEL_REF_MAX_RAD_S", h::VEL_REF_MAX_RAD_S),
        ("LOOPBOOK_POS_REF_MAX_RAD", h::POS_REF_MAX_RAD),
        ("LOOPBOOK_STALL_V", h::STALL_V),
    ] {
        assert_eq!(define(name), rust, "{name}");
    }
}

#[test]
fn the_virtual_device_announces_the_firmware_it_follows() {
    // firmware/loopbook/src/core/version.h is the firmware's version; the virtual device follows
    // that firmware and says so, so a page asks it the same questions as a real board.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../firmware/loopbook/src/core/version.h");
    let text = std::fs::read_to_string(path).unwrap();
    let part = |name: &str| -> u8 {
        let line = text.lines().find(|l| l.starts_with(&format!("#define {name} "))).unwrap();
        line.split_whitespace().nth(2).unwrap().parse().unwrap()
    };
    let fw = loopbook_protocol::FirmwareVersion::new(
        part("LOOPBOOK_FW_MAJOR"),
        part("LOOPBOOK_FW_MINOR"),
        part("LOOPBOOK_FW_PATCH"),
    );
    assert_eq!(loopbook_virtual_bench::FIRMWARE, fw);
    let h = Host::hexamotor();
    let Event::Hello(hello) = h.events[0].1 else { panic!("{:?}", h.events[0]) };
    assert_eq!(hello.firmware, fw);
    assert!(loopbook_protocol::SignalKind::ALL.iter().all(|k| hello.supports_signal(*k)));
}

#[test]
fn a_ramp_is_generated_and_checked_like_the_firmware() {
    let mut h = Host::hexamotor();
    h.stream();
    h.arm();
    let ramp = |start, rate_per_s, t_start_s, end| {
        open_loop(Signal::Ramp { start, rate_per_s, t_start_s, end })
    };
    assert_eq!(h.nack_of(ramp(0.0, 0.0, 0.5, 1.0)), (NackReason::OutOfRange, 3));
    assert_eq!(h.nack_of(ramp(0.0, 1.0, 0.5, -1.0)), (NackReason::OutOfRange, 5));
    assert_eq!(h.nack_of(ramp(0.0, 1.0, 0.5, 12.5)), (NackReason::OutOfRange, 5));
    // Down from 2 V after 0.5 s at 4 V/s to -6 V: the setpoints are the formula, tick by tick.
    let from = h.samples().len();
    h.ack(ramp(2.0, -4.0, 0.5, -6.0));
    h.run_until(h.bench.now_us() + 3_000_000);
    let s = &h.samples()[from..];
    let t0 = s[0].t_us;
    for x in s {
        let t = f64::from(x.t_us - t0) * 1e-6;
        let want = (2.0 - 4.0 * (t - 0.5).max(0.0)).max(-6.0);
        // The first sample may be the tick before the Ack; each is within one tick of time.
        assert!((f64::from(x.setpoint) - want).abs() <= 4.0 * 0.005 + 1e-6, "{t}: {x:?}");
    }
    assert_eq!(s.last().unwrap().setpoint, -6.0);
    assert!(h.bench.motor().speed_rad_s() < -10.0);
}
