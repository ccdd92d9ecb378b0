// Fixed-rate tick scheduling on a free-running microsecond clock (micros(), wrapping every
// 2^32 us).
//
// Deadlines are absolute: deadline[k+1] = deadline[k] + period, so the mean rate is exact however
// late a single tick starts. A tick that starts more than one period late is an overrun; the
// deadlines it missed are skipped (never run in a burst), keeping the original phase.
//
// Timing statistics, as docs/protocol.md section 5.7 defines them, are kept since the last
// take_stats(): the largest |(t_k - t_{k-1}) - Ts| between consecutive tick start times (the
// jitter) and the largest tick execution time.
#ifndef LOOPBOOK_CORE_SCHEDULER_H
#define LOOPBOOK_CORE_SCHEDULER_H

#include <stdint.h>

namespace loopbook {

class Scheduler {
 public:
  Scheduler();
  // The first tick is due at now_us.
  void start(uint32_t now_us, uint32_t period_us);
  uint32_t period_us() const { return period_us_; }
  // True when a tick is due at now_us; the caller then runs exactly one tick starting at now_us.
  bool due(uint32_t now_us);
  // Reports when the tick that due() announced finished.
  void finished(uint32_t now_us);

  uint32_t overruns() const { return overruns_; }
  uint16_t jitter_max_us() const { return jitter_max_us_; }
  uint16_t exec_max_us() const { return exec_max_us_; }
  void reset_stats() {
    jitter_max_us_ = 0;
    exec_max_us_ = 0;
  }

 private:
  uint32_t period_us_;
  uint32_t next_us_;
  uint32_t last_start_us_;
  bool has_last_;
  uint32_t overruns_;
  uint16_t jitter_max_us_;
  uint16_t exec_max_us_;
};

}  // namespace loopbook

#endif
