//! The codes and field indices of this crate are the firmware's: every `kField…` and message
//! code in `firmware/loopbook/src/core/protocol.h` has the same value here.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use loopbook_protocol::codes;

fn header() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../firmware/loopbook/src/core/protocol.h");
    std::fs::read_to_string(path).unwrap()
}

/// The value of `name` in the header, from `name = value` in an enum or
/// `name = value;` in a constant.
fn value(text: &str, name: &str) -> u64 {
    let at = text.find(&format!("{name} =")).unwrap_or_else(|| panic!("{name} not in protocol.h"));
    let rest = &text[at + name.len() + 2..];
    let digits: String =
        rest.trim_start().chars().take_while(|c| c.is_ascii_hexdigit() || *c == 'x').collect();
    match digits.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16).unwrap(),
        None => digits.parse().unwrap(),
    }
}

#[test]
fn nack_field_indices_match_the_firmware() {
    let h = header();
    for (name, rust) in [
        ("kFieldLoop", codes::set_mode_field::LOOP),
        ("kFieldSignal", codes::set_mode_field::SIGNAL),
        ("kFieldP0", codes::set_mode_field::P0),
        ("kFieldP1", codes::set_mode_field::P1),
        ("kFieldP2", codes::set_mode_field::P2),
        ("kFieldP3", codes::set_mode_field::P3),
        ("kFieldKp", codes::set_params_field::KP),
        ("kFieldKi", codes::set_params_field::KI),
        ("kFieldKd", codes::set_params_field::KD),
        ("kFieldTf", codes::set_params_field::TF),
        ("kFieldFfPos", codes::set_params_field::FF_POS),
        ("kFieldFfNeg", codes::set_params_field::FF_NEG),
        ("kFieldVelFilter", codes::set_params_field::VEL_FILTER),
        ("kFieldVLimit", codes::set_params_field::V_LIMIT),
        ("kFieldHeartbeat", codes::set_params_field::HEARTBEAT),
        ("kFieldRate", codes::set_rate_field::RATE),
        ("kFieldBatch", codes::set_rate_field::BATCH),
        ("kFieldDivider", codes::set_rate_field::DIVIDER),
        ("kFieldNonce", codes::NONCE_FIELD),
        ("kNoField", codes::NO_FIELD),
    ] {
        assert_eq!(value(&h, name), u64::from(rust), "{name}");
    }
}

#[test]
fn message_codes_match_the_firmware() {
    let h = header();
    for (name, rust) in [
        ("kSamples", codes::SAMPLES),
        ("kStatus", codes::STATUS),
        ("kAck", codes::ACK),
        ("kNack", codes::NACK),
        ("kHello", codes::HELLO),
        ("kArm", codes::ARM),
        ("kDisarm", codes::DISARM),
        ("kStop", codes::STOP),
        ("kHeartbeat", codes::HEARTBEAT),
        ("kSetMode", codes::SET_MODE),
        ("kSetParams", codes::SET_PARAMS),
        ("kSetRate", codes::SET_RATE),
        ("kZeroEncoder", codes::ZERO_ENCODER),
        ("kGetStatus", codes::GET_STATUS),
    ] {
        assert_eq!(value(&h, name), u64::from(rust), "{name}");
    }
}

#[test]
fn signal_codes_match_the_firmware() {
    use loopbook_protocol::SignalKind;
    let h = header();
    for (name, kind) in [
        ("kSignalConstant", SignalKind::Constant),
        ("kSignalStep", SignalKind::Step),
        ("kSignalSine", SignalKind::Sine),
        ("kSignalSquare", SignalKind::Square),
        ("kSignalChirp", SignalKind::Chirp),
        ("kSignalRamp", SignalKind::Ramp),
    ] {
        assert_eq!(value(&h, name), u64::from(kind.code()), "{name}");
    }
    // The firmware knows exactly the signals this crate does.
    assert_eq!(value(&h, "kSignalCount"), SignalKind::ALL.len() as u64);
}

#[test]
fn the_firmware_version_is_new_enough_for_every_signal() {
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
    for kind in loopbook_protocol::SignalKind::ALL {
        assert!(kind.since_firmware() <= fw, "{kind:?} needs {} > {fw}", kind.since_firmware());
    }
}
