// Signal generators of docs/protocol.md section 5.2: the open-loop voltage or the closed-loop
// reference r(t), sampled once per control tick at t = k * Ts, k = 0, 1, 2, ... counted from the
// tick at which the mode was accepted.
//
//   0 constant  r = level                                         p0 = level
//   1 step      r = initial for t < t_step, else final            p0 = initial, p1 = final, p2 = t_step_s
//   2 sine      r = offset + amplitude * sin(w t)                 p0 = amplitude, p1 = w_rad_s, p2 = offset
//   3 square    r = amplitude if t >= delay and                   p0 = amplitude, p1 = period_s,
//                   (t - delay) mod period < width, else 0        p2 = width_s, p3 = delay_s
//   4 chirp     r = amplitude * sin(2 pi (f0 t + (f1 - f0) t^2 / (2 duration))) for t < duration,
//               else 0                                            p0 = amplitude, p1 = f0_hz, p2 = f1_hz,
//                                                                 p3 = duration_s
//   5 ramp      r = start for t < t_start, then start + rate (t - t_start) until it reaches end,
//               then end                                          p0 = start, p1 = rate_per_s (!= 0),
//                                                                 p2 = t_start_s, p3 = end
//
// Time is counted in 64-bit integer microseconds and the sine and chirp phases in a 32-bit
// fixed-point fraction of a turn (a numerically controlled oscillator: wrapping is exact and free),
// so a generator running for hours loses no resolution, as a float "seconds since start" or a
// float phase accumulator would.
#ifndef LOOPBOOK_CORE_SIGNAL_H
#define LOOPBOOK_CORE_SIGNAL_H

#include <stdint.h>

namespace loopbook {

struct SignalSpec {
  uint8_t kind;  // proto::Signal
  float p[4];
};

// The result of a check: reason 0 = accepted, else a proto::Reason and the SetMode field index
// to quote in the Nack.
struct Verdict {
  uint8_t reason;
  uint8_t field;
};

// Checks of docs/protocol.md section 6, steps 1-3, for a spec (the kind must already be a valid
// proto::Signal): the used parameters are finite, in range, the peak of r(t) is <= bound, and the
// frequencies are below Nyquist for the given loop rate.
Verdict signal_check(const SignalSpec& s, float bound, uint16_t rate_hz);

// The largest |r(t)| the spec can produce (section 6 step 3).
float signal_peak(const SignalSpec& s);

class SignalGenerator {
 public:
  SignalGenerator();
  // Starts the spec at t = 0 with tick period ts_us (> 0). The spec must have passed signal_check.
  void start(const SignalSpec& s, uint32_t ts_us);
  // r at the current tick, then advances one tick.
  float next();
  const SignalSpec& spec() const { return s_; }

 private:
  SignalSpec s_;
  uint32_t ts_us_;
  float ts_s_;
  uint64_t t_us_;  // time since start; for square, (t - delay) mod period once past the delay
  uint64_t delay_left_us_;
  uint64_t a_us_, b_us_;  // step: t_step; square: period, width; chirp: duration; ramp: t_start
  uint32_t phase_;        // sine and chirp: the phase in units of 2^-32 turn
  uint32_t inc_;          // sine: the phase step per tick
  bool held_;             // ramp: the end was reached, r holds it
};

}  // namespace loopbook

#endif
