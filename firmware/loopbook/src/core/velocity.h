// Velocity from encoder counts through a filtered derivative.
//
// The estimate is the backward-Euler discretisation of s/(T*s + 1) applied to the shaft angle
// theta = counts * 2*pi / counts_per_rev (rad):
//
//   w[k] = (T * w[k-1] + (theta[k] - theta[k-1])) / (T + Ts)        [rad/s]
//
// the same form as the PID's derivative term. T = 0 gives the plain difference quotient. The
// difference of counts is taken in 32-bit wrapping arithmetic, so the estimate survives the
// counter rolling over. The default T = 0.05 s is the HexaMotor rig's.
#ifndef LOOPBOOK_CORE_VELOCITY_H
#define LOOPBOOK_CORE_VELOCITY_H

#include <stdint.h>

namespace loopbook {

class VelocityEstimator {
 public:
  VelocityEstimator();
  // counts_per_rev > 0, filter_s >= 0, ts_s > 0 (the caller validates).
  void configure(float counts_per_rev, float filter_s, float ts_s);
  // Forgets the history: the next update sets the reference count and returns 0.
  void reset();
  // One sample of the raw count; returns the estimate in rad/s.
  float update(int32_t count);
  float value() const { return w_; }
  float filter_s() const { return filter_s_; }

 private:
  float rad_per_count_;
  float filter_s_;
  float inv_sum_;  // 1 / (T + Ts), so that the tick multiplies instead of dividing
  float ts_s_;
  float w_;
  int32_t prev_;
  bool has_prev_;
};

}  // namespace loopbook

#endif
