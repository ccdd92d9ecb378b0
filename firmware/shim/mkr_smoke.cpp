// Runs the MKR Zero + Motor Carrier board file (board_mkr.cpp, compiled with ARDUINO_ARCH_SAMD)
// against the shim: boot, hello, arm, a 6 V open-loop command, the watchdog, the carrier ping.
#include <cstdio>
#include <vector>

#include "Arduino.h"
#include "ArduinoMotorCarrier.h"
#include "board.h"
#include "src/core/cobs.h"
#include "src/core/messages.h"
#include "src/core/protocol.h"

using namespace loopbook;

namespace {
int g_fail = 0;
#define EXPECT(c)                                                     \
  do {                                                                \
    if (!(c)) {                                                       \
      std::printf("  FAIL %s:%d: %s\n", __FILE__, __LINE__, #c);     \
      ++g_fail;                                                       \
    }                                                                 \
  } while (0)

uint16_t g_seq = 1;
void send(uint8_t type, const uint8_t* body, size_t len) {
  uint8_t out[64];
  const size_t n = encode_frame(proto::kVersion, type, g_seq++, body, len, out, sizeof out);
  shim::host_send(out, n);
}

struct Rx {
  uint8_t buf[proto::kMaxFrame];
  FrameReader r{buf, sizeof buf};
  std::vector<uint8_t> types;
  DeviceHelloMsg hello{};
  void drain() {
    uint8_t b[512];
    size_t n;
    while ((n = shim::host_receive(b, sizeof b)) > 0) {
      for (size_t i = 0; i < n; ++i) {
        if (r.push(b[i]) != kFrameOk) continue;
        types.push_back(r.type());
        if (r.type() == proto::kDeviceHello) hello = read_device_hello(r.body());
      }
    }
  }
  size_t count(uint8_t t) const {
    size_t k = 0;
    for (uint8_t x : types) k += x == t;
    return k;
  }
};

void run_ms(unsigned ms, Rx& rx) {
  for (unsigned i = 0; i < ms * 10; ++i) {
    loopbook_loop();
    shim::advance_us(100);
  }
  rx.drain();
}
}  // namespace

int main() {
  Rx rx;
  shim::set_time_us(1000);
  loopbook_setup();
  EXPECT(shim::m1_duty() == 0);
  run_ms(10, rx);
  EXPECT(rx.count(proto::kDeviceHello) == 1);
  EXPECT(rx.hello.board == proto::kBoardHexaMotor);
  EXPECT(rx.hello.baud == 0);
  EXPECT(rx.hello.counts_per_rev == 979.62f);

  uint8_t nonce[4];
  write_nonce(42, nonce);
  send(proto::kArm, nonce, 4);
  SetModeMsg m = {proto::kLoopOpen, proto::kSignalConstant, {6.0f, 0, 0, 0}};
  uint8_t body[proto::kLenSetMode];
  write_set_mode(m, body);
  send(proto::kSetMode, body, sizeof body);
  for (int i = 0; i < 5; ++i) {
    run_ms(100, rx);
    send(proto::kHeartbeat, nonce, 4);
  }
  run_ms(10, rx);
  EXPECT(shim::m1_duty() == 50);  // 6 V of 12 V
  EXPECT(rx.count(proto::kAck) == 7);
  // Silence: the sketch's own 500 ms watchdog stops the motor (the carrier's is 10 s).
  run_ms(480, rx);  // 490 ms since the last heartbeat
  EXPECT(shim::m1_duty() == 50);
  run_ms(11, rx);  // 501 ms
  EXPECT(shim::m1_duty() == 0);
  // The carrier is pinged every 100 ms throughout.
  EXPECT(shim::pings() >= 10);
  EXPECT(millis() - shim::last_ping_ms() <= 100);
  // setDuty is only sent on a change (each call is an I2C transfer).
  EXPECT(shim::m1_duty_calls() <= 4);
  std::printf("mkr board file against the shim: %s (duty calls %ld, pings %ld)\n", g_fail == 0 ? "ok" : "FAILED",
              shim::m1_duty_calls(), shim::pings());
  return g_fail == 0 ? 0 : 1;
}
