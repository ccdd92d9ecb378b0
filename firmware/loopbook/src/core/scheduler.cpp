#include "scheduler.h"

namespace loopbook {

static uint16_t sat16(uint32_t x) { return x > 0xFFFFu ? static_cast<uint16_t>(0xFFFFu) : static_cast<uint16_t>(x); }

Scheduler::Scheduler()
    : period_us_(5000), next_us_(0), last_start_us_(0), has_last_(false), overruns_(0), jitter_max_us_(0),
      exec_max_us_(0) {}

void Scheduler::start(uint32_t now_us, uint32_t period_us) {
  period_us_ = period_us == 0 ? 1 : period_us;
  next_us_ = now_us;
  has_last_ = false;
}

bool Scheduler::due(uint32_t now_us) {
  const uint32_t late = now_us - next_us_;  // wrapping
  if (late >= 0x80000000u) return false;     // the deadline is still ahead
  if (late > period_us_) {
    // Started more than one period late: count it, and skip the deadlines already missed.
    ++overruns_;
    next_us_ += (late / period_us_) * period_us_;
  }
  next_us_ += period_us_;
  if (has_last_) {
    const uint32_t spacing = now_us - last_start_us_;
    const uint32_t dev = spacing > period_us_ ? spacing - period_us_ : period_us_ - spacing;
    const uint16_t j = sat16(dev);
    if (j > jitter_max_us_) jitter_max_us_ = j;
  }
  last_start_us_ = now_us;
  has_last_ = true;
  return true;
}

void Scheduler::finished(uint32_t now_us) {
  const uint16_t e = sat16(now_us - last_start_us_);
  if (e > exec_max_us_) exec_max_us_ = e;
}

}  // namespace loopbook
