// Every code of the bench link, in one place: docs/protocol.md (protocol version 1) is the
// source of truth and the section numbers below point into it.
#ifndef LOOPBOOK_CORE_PROTOCOL_H
#define LOOPBOOK_CORE_PROTOCOL_H

#include <stdint.h>

namespace loopbook {
namespace proto {

// Section 1 and 2.
static const uint8_t kVersion = 1;
static const uint8_t kHeaderLen = 4;
static const uint8_t kCrcLen = 2;
static const uint16_t kMaxFrame = 256;    // largest decoded frame (header + body + crc)
static const uint16_t kMaxEncoded = 258;  // largest COBS-encoded frame, without the delimiter
static const uint8_t kMaxBody = 250;
static const uint8_t kDirectionBit = 0x80;  // set on device -> host types

// Section 4: message types.
enum Type : uint8_t {
  // host -> device (commands)
  kHello = 0x01,
  kArm = 0x02,
  kDisarm = 0x03,
  kStop = 0x04,
  kHeartbeat = 0x05,
  kSetMode = 0x06,
  kSetParams = 0x07,
  kSetRate = 0x08,
  kZeroEncoder = 0x09,
  kGetStatus = 0x0A,
  // device -> host (events)
  kDeviceHello = 0x81,
  kSamples = 0x82,
  kStatus = 0x83,
  kAck = 0x84,
  kNack = 0x85,
};

// Body lengths (section 4).
static const uint8_t kLenEmpty = 0;
static const uint8_t kLenNonce = 4;  // Arm, Heartbeat
static const uint8_t kLenSetMode = 18;
static const uint8_t kLenSetParams = 34;
static const uint8_t kLenSetRate = 4;
static const uint8_t kLenDeviceHello = 48;
static const uint8_t kSamplesHeaderLen = 4;
static const uint8_t kSampleLen = 20;
static const uint8_t kMaxSamplesPerBatch = 12;
static const uint8_t kLenStatus = 60;
static const uint8_t kLenAck = 3;
static const uint8_t kLenNack = 5;

// The body length a type must have; -1 for an undefined type, -2 for Samples (4 + 20 n).
int16_t body_len(uint8_t type);
// True for the types defined in the host -> device direction.
bool is_command(uint8_t type);
// True for the types defined in the device -> host direction.
bool is_event(uint8_t type);

// `loop` (SetMode, Status).
enum Loop : uint8_t { kLoopOpen = 0, kLoopVelocity = 1, kLoopPosition = 2, kLoopCount = 3 };
// `signal` (SetMode, Status).
enum Signal : uint8_t {
  kSignalConstant = 0,
  kSignalStep = 1,
  kSignalSine = 2,
  kSignalSquare = 3,
  kSignalChirp = 4,
  kSignalRamp = 5,  // since firmware 0.2.0 (docs/protocol.md section 4.1)
  kSignalCount = 6
};
// `board` (DeviceHello).
enum BoardCode : uint8_t {
  kBoardOther = 0,
  kBoardHexaMotor = 1,
  kBoardUnoHBridge = 2,
  kBoardMegaHBridge = 3,
  kBoardSimulated = 4,
  kBoardCount = 5
};
// `reason` (Nack).
enum Reason : uint8_t {
  kUnsupportedVersion = 1,
  kUnknownType = 2,
  kBadLength = 3,
  kBadEnum = 4,
  kNotFinite = 5,
  kOutOfRange = 6,
  kNotArmed = 7,
  kNotDisarmed = 8,
  kWrongSession = 9,
  kAlreadyArmed = 10,
  kUnsupportedRate = 11,
  kLinkBudget = 12,
};
static const uint8_t kNoField = 0xFF;
// `disarm_reason` (Status).
enum DisarmReason : uint8_t {
  kDisarmNone = 0,
  kDisarmHost = 1,
  kDisarmWatchdog = 2,
  kDisarmStall = 3,
  kDisarmFault = 4,
};
// Rate bits (DeviceHello.rates).
extern const uint16_t kRateHz[6];  // 50, 100, 200, 250, 500, 1000 Hz
static const uint8_t kRateCount = 6;
// The bit of a rate, or 0 if the rate has none.
uint16_t rate_bit(uint16_t rate_hz);

// Samples.flags
static const uint8_t kFlagArmed = 0x01;
static const uint8_t kFlagClamped = 0x02;
static const uint8_t kFlagDropped = 0x04;

// Field indices used in Nack.field (section 5.4: index in the body layout, 0 = first field).
enum SetModeField : uint8_t { kFieldLoop = 0, kFieldSignal = 1, kFieldP0 = 2, kFieldP1 = 3, kFieldP2 = 4, kFieldP3 = 5 };
enum SetParamsField : uint8_t {
  kFieldKp = 0,
  kFieldKi = 1,
  kFieldKd = 2,
  kFieldTf = 3,
  kFieldFfPos = 4,
  kFieldFfNeg = 5,
  kFieldVelFilter = 6,
  kFieldVLimit = 7,
  kFieldHeartbeat = 8,
};
enum SetRateField : uint8_t { kFieldRate = 0, kFieldBatch = 1, kFieldDivider = 2 };
// The only field of Arm and Heartbeat.
static const uint8_t kFieldNonce = 0;

// Timing defaults (section 3 and 5.3).
static const uint16_t kDefaultHeartbeatMs = 500;
static const uint16_t kMinHeartbeatMs = 100;
static const uint16_t kMaxHeartbeatMs = 2000;
static const uint16_t kDefaultRateHz = 200;
static const uint8_t kDefaultBatch = 2;
static const uint32_t kStatusPeriodUs = 250000;
static const uint32_t kStallTimeUs = 1000000;

}  // namespace proto
}  // namespace loopbook

#endif
