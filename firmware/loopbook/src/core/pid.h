// The discrete PID of docs/pid.md: parallel form, backward-Euler filtered derivative,
// forward-Euler integral, output saturation and anti-windup by conditional integration.
//
// Units are whatever the caller uses (on the bench: volts out, rad/s or rad in). The arithmetic is
// `float`, which is what the 8-bit boards have; the shared vectors in tests/vectors/ are replayed
// against this exact code by the host tests.
#ifndef LOOPBOOK_CORE_PID_H
#define LOOPBOOK_CORE_PID_H

namespace loopbook {

struct PidGains {
  float kp;     // proportional gain, output/error
  float ki;     // integral gain, output/(error*s)
  float kd;     // derivative gain, output*s/error
  float tf;     // derivative filter time constant, s (>= 0)
  float ts;     // sample time, s (> 0)
  float u_min;  // lower output limit (may be -inf)
  float u_max;  // upper output limit (may be +inf), u_min < u_max
};

// True when the gains satisfy the constraints of docs/pid.md: kp, ki, kd finite, tf finite and
// >= 0, ts finite and > 0, limits not NaN and u_min < u_max.
bool pid_gains_valid(const PidGains& g);

class Pid {
 public:
  Pid();
  // Installs new gains. The state is kept (bumpless retuning while running); call reset() for a
  // fresh start. The caller validates with pid_gains_valid() first.
  void set_gains(const PidGains& g);
  const PidGains& gains() const { return g_; }
  // i = 0, d = 0, e_prev unset.
  void reset();
  // One update with reference r and measurement y; returns the saturated output u.
  float update(float r, float y);

  float integral() const { return i_; }
  // True when the last update's unsaturated output lay outside [u_min, u_max].
  bool saturated() const { return saturated_; }
  float derivative() const { return d_; }

 private:
  PidGains g_;
  float i_;
  float d_;
  float e_prev_;
  bool has_prev_;
  bool saturated_;
};

}  // namespace loopbook

#endif
