//! Example messages shared by the integration tests and the golden frames: at least one of
//! every type, with values taken from the HexaMotor rig and its lab handout (square reference
//! of 15 rad/s, period 4 s, width 2 s, delay 1 s; 0 → 7 V step at 1 s; 979.62 counts/rev; 12 V).
#![allow(dead_code)]

use loopbook_protocol::{
    Ack, BatchFlags, Board, Command, DeviceHello, DisarmReason, Event, FirmwareVersion, LoopKind,
    Mode, Nack, NackReason, Params, RateConfig, RateSet, Sample, SampleBatch, Signal, SignalKind,
    Status, codes,
};

pub fn commands() -> Vec<(&'static str, Command)> {
    vec![
        ("cmd_hello", Command::Hello),
        ("cmd_arm", Command::Arm { nonce: 0x1234_5678 }),
        ("cmd_disarm", Command::Disarm),
        ("cmd_stop", Command::Stop),
        ("cmd_heartbeat", Command::Heartbeat { nonce: 0x1234_5678 }),
        (
            "cmd_mode_open_loop_constant",
            Command::SetMode(Mode {
                loop_kind: LoopKind::OpenLoop,
                signal: Signal::Constant { level: -3.5 },
            }),
        ),
        (
            "cmd_mode_open_loop_step",
            Command::SetMode(Mode {
                loop_kind: LoopKind::OpenLoop,
                signal: Signal::Step { initial: 0.0, final_value: 7.0, t_step_s: 1.0 },
            }),
        ),
        (
            "cmd_mode_open_loop_sine",
            Command::SetMode(Mode {
                loop_kind: LoopKind::OpenLoop,
                signal: Signal::Sine { amplitude: 2.0, w_rad_s: 14.18, offset: 6.0 },
            }),
        ),
        (
            "cmd_mode_velocity_square",
            Command::SetMode(Mode {
                loop_kind: LoopKind::Velocity,
                signal: Signal::Square {
                    amplitude: 15.0,
                    period_s: 4.0,
                    width_s: 2.0,
                    delay_s: 1.0,
                },
            }),
        ),
        (
            "cmd_mode_open_loop_chirp",
            Command::SetMode(Mode {
                loop_kind: LoopKind::OpenLoop,
                signal: Signal::Chirp { amplitude: 3.0, f0_hz: 0.1, f1_hz: 20.0, duration_s: 30.0 },
            }),
        ),
        (
            // The dead-zone experiment: hold 0 V for 1 s, then ramp down slowly to -1 V.
            "cmd_mode_open_loop_ramp",
            Command::SetMode(Mode {
                loop_kind: LoopKind::OpenLoop,
                signal: Signal::Ramp { start: 0.0, rate_per_s: -0.05, t_start_s: 1.0, end: -1.0 },
            }),
        ),
        (
            "cmd_mode_position_step",
            Command::SetMode(Mode {
                loop_kind: LoopKind::Position,
                signal: Signal::Step {
                    initial: 0.0,
                    final_value: core::f32::consts::PI,
                    t_step_s: 0.5,
                },
            }),
        ),
        (
            "cmd_set_params",
            Command::SetParams(Params {
                kp: 1.0,
                ki: 0.0,
                kd: 0.0,
                tf_s: 0.0,
                ff_pos_v: 0.28,
                ff_neg_v: 0.28,
                vel_filter_s: 0.05,
                v_limit: 12.0,
                heartbeat_timeout_ms: 500,
            }),
        ),
        (
            // The device must answer Nack(NotFinite, field 0).
            "cmd_set_params_nan_kp",
            Command::SetParams(Params { kp: f32::NAN, ..Params::boot_defaults(12.0) }),
        ),
        (
            "cmd_set_rate",
            Command::SetRate(RateConfig {
                rate_hz: 1000,
                samples_per_batch: 10,
                stream_divider: 1,
            }),
        ),
        ("cmd_zero_encoder", Command::ZeroEncoder),
        ("cmd_get_status", Command::GetStatus),
    ]
}

pub fn hexamotor_hello() -> DeviceHello {
    DeviceHello {
        protocol: codes::PROTOCOL_VERSION,
        board: Board::HexaMotor,
        firmware: FirmwareVersion { major: 0, minor: 1, patch: 0 },
        max_batch: 12,
        rates: RateSet::from_rates(&[50, 100, 200, 250, 500, 1000]),
        counts_per_rev: 979.62,
        supply_v: 12.0,
        v_max: 12.0,
        kp_max: 50.0,
        ki_max: 500.0,
        kd_max: 5.0,
        vel_ref_max_rad_s: 40.0,
        pos_ref_max_rad: 1000.0,
        baud: 0,
        rate_hz: 200,
        heartbeat_timeout_ms: 500,
    }
}

pub fn sample(i: u32) -> Sample {
    // A plausible stream: 5 ms ticks, counts crossing zero, negative voltages.
    let k = i as i32;
    Sample {
        t_us: 1_000_000 + 5_000 * i,
        v_applied: 7.0 - 0.5 * k as f32,
        count: -40 + 37 * k,
        velocity: 23.7 + 0.1 * k as f32,
        setpoint: 7.0,
    }
}

pub fn events() -> Vec<(&'static str, Event)> {
    let one = SampleBatch::from_samples(0, BatchFlags(BatchFlags::ARMED), &[sample(0)]).unwrap();
    let full_samples: Vec<Sample> = (0..12).map(sample).collect();
    let full = SampleBatch::from_samples(
        0xFFFF,
        BatchFlags(BatchFlags::ARMED | BatchFlags::CLAMPED | BatchFlags::DROPPED_BEFORE),
        &full_samples,
    )
    .unwrap();
    let wrap = SampleBatch::from_samples(
        7,
        BatchFlags(0),
        &[
            Sample {
                t_us: u32::MAX - 2_499,
                v_applied: -12.0,
                count: i32::MAX,
                velocity: -1.5,
                setpoint: -12.0,
            },
            Sample {
                t_us: 2_501,
                v_applied: -12.0,
                count: i32::MIN,
                velocity: -1.25,
                setpoint: -12.0,
            },
        ],
    )
    .unwrap();
    vec![
        ("evt_hello_hexamotor", Event::Hello(hexamotor_hello())),
        (
            "evt_hello_uno",
            Event::Hello(DeviceHello {
                board: Board::Uno,
                rates: RateSet::from_rates(&[50, 100, 200, 250, 500]),
                baud: 115_200,
                ..hexamotor_hello()
            }),
        ),
        ("evt_samples_1", Event::Samples(one)),
        ("evt_samples_12", Event::Samples(full)),
        ("evt_samples_wrap", Event::Samples(wrap)),
        (
            "evt_status",
            Event::Status(Status {
                armed: true,
                loop_kind: LoopKind::Velocity,
                signal: SignalKind::Square,
                disarm_reason: DisarmReason::Watchdog,
                session_nonce: 0x1234_5678,
                uptime_ms: 123_456,
                rate_hz: 200,
                samples_per_batch: 2,
                stream_divider: 1,
                watchdog_trips: 1,
                stall_trips: 0,
                rx_frames: 4321,
                rx_crc_errors: 3,
                rx_framing_errors: 2,
                rx_oversize: 1,
                rx_seq_gaps: 5,
                nacks_sent: 4,
                tx_overruns: 0,
                loop_overruns: 0,
                jitter_max_us: 12,
                exec_max_us: 480,
            }),
        ),
        ("evt_ack", Event::Ack(Ack { seq: 0x0102, msg_type: codes::ARM })),
        (
            "evt_nack_not_finite",
            Event::Nack(Nack {
                seq: 0x0A0B,
                msg_type: codes::SET_PARAMS,
                reason: NackReason::NotFinite,
                field: 0,
            }),
        ),
        (
            "evt_nack_unsupported_version",
            Event::Nack(Nack {
                seq: 3,
                msg_type: codes::HELLO,
                reason: NackReason::UnsupportedVersion,
                field: codes::NO_FIELD,
            }),
        ),
    ]
}
