#include "pid.h"

#include "numeric.h"

namespace loopbook {

bool pid_gains_valid(const PidGains& g) {
  if (!is_finite(g.kp) || !is_finite(g.ki) || !is_finite(g.kd)) return false;
  if (!is_finite(g.tf) || g.tf < 0.0f) return false;
  if (!is_finite(g.ts) || !(g.ts > 0.0f)) return false;
  if (is_nan(g.u_min) || is_nan(g.u_max)) return false;
  return g.u_min < g.u_max;
}

Pid::Pid() : g_{0.0f, 0.0f, 0.0f, 0.0f, 0.005f, -INFINITY, INFINITY} { reset(); }

void Pid::set_gains(const PidGains& g) { g_ = g; }

void Pid::reset() {
  i_ = 0.0f;
  d_ = 0.0f;
  e_prev_ = 0.0f;
  has_prev_ = false;
  saturated_ = false;
}

float Pid::update(float r, float y) {
  const float e = r - y;
  if (!has_prev_) {
    e_prev_ = e;  // no derivative kick on the first sample
    has_prev_ = true;
  }
  const float p = g_.kp * e;
  d_ = (g_.tf * d_ + g_.kd * (e - e_prev_)) / (g_.tf + g_.ts);
  const float v = p + i_ + d_;
  const float u = clamp(v, g_.u_min, g_.u_max);
  saturated_ = v > g_.u_max || v < g_.u_min;
  float i_next;
  if ((v > g_.u_max && g_.ki * e > 0.0f) || (v < g_.u_min && g_.ki * e < 0.0f)) {
    i_next = i_;
  } else {
    i_next = i_ + g_.ki * g_.ts * e;
  }
  i_ = clamp(i_next, g_.u_min, g_.u_max);
  e_prev_ = e;
  return u;
}

}  // namespace loopbook
