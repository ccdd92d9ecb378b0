#include "protocol.h"

namespace loopbook {
namespace proto {

const uint16_t kRateHz[6] = {50, 100, 200, 250, 500, 1000};

int16_t body_len(uint8_t type) {
  switch (type) {
    case kHello:
    case kDisarm:
    case kStop:
    case kZeroEncoder:
    case kGetStatus:
      return kLenEmpty;
    case kArm:
    case kHeartbeat:
      return kLenNonce;
    case kSetMode:
      return kLenSetMode;
    case kSetParams:
      return kLenSetParams;
    case kSetRate:
      return kLenSetRate;
    case kDeviceHello:
      return kLenDeviceHello;
    case kSamples:
      return -2;
    case kStatus:
      return kLenStatus;
    case kAck:
      return kLenAck;
    case kNack:
      return kLenNack;
    default:
      return -1;
  }
}

bool is_command(uint8_t type) { return type >= kHello && type <= kGetStatus; }
bool is_event(uint8_t type) { return type >= kDeviceHello && type <= kNack; }

uint16_t rate_bit(uint16_t rate_hz) {
  for (uint8_t i = 0; i < kRateCount; ++i) {
    if (kRateHz[i] == rate_hz) return static_cast<uint16_t>(1u << i);
  }
  return 0;
}

}  // namespace proto
}  // namespace loopbook
