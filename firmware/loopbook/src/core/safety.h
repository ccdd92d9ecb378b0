// The two automatic disarms of docs/protocol.md section 3.
//
// HeartbeatWatchdog: trips when no heartbeat was fed for `timeout` microseconds. It is checked on
// every pass of the main loop, not only at ticks, so it fires within one loop pass of the timeout.
//
// StallGuard: trips when |applied V| stays above a threshold while the encoder count does not
// change for more than `window` microseconds (1 s): a blocked rotor or a disconnected encoder,
// either of which would otherwise leave full voltage on a motor that is not turning.
#ifndef LOOPBOOK_CORE_SAFETY_H
#define LOOPBOOK_CORE_SAFETY_H

#include <stdint.h>

namespace loopbook {

class HeartbeatWatchdog {
 public:
  HeartbeatWatchdog() : timeout_us_(500000), last_us_(0) {}
  void set_timeout_us(uint32_t t) { timeout_us_ = t; }
  uint32_t timeout_us() const { return timeout_us_; }
  void feed(uint32_t now_us) { last_us_ = now_us; }
  // True once now - last feed >= timeout (wrapping arithmetic; valid for gaps below 2^31 us).
  bool expired(uint32_t now_us) const { return now_us - last_us_ >= timeout_us_; }
  uint32_t last_feed_us() const { return last_us_; }

 private:
  uint32_t timeout_us_;
  uint32_t last_us_;
};

class StallGuard {
 public:
  StallGuard() : threshold_v_(3.0f), window_us_(1000000), since_us_(0), count_(0), watching_(false) {}
  void configure(float threshold_v, uint32_t window_us) {
    threshold_v_ = threshold_v;
    window_us_ = window_us;
  }
  void reset() { watching_ = false; }
  // One tick. Returns true when the motor has been stalled for longer than the window.
  bool update(uint32_t now_us, float v_applied, int32_t count);
  float threshold_v() const { return threshold_v_; }

 private:
  float threshold_v_;
  uint32_t window_us_;
  uint32_t since_us_;
  int32_t count_;
  bool watching_;
};

}  // namespace loopbook

#endif
