#include "signal.h"

#include <math.h>

#include "numeric.h"
#include "protocol.h"

namespace loopbook {

static const float kTwoPi = 6.283185307179586f;
static const float kPi = 3.141592653589793f;

// Seconds to microseconds, saturating far beyond any lab's duration (about 146 000 years).
static uint64_t to_us(float t_s) {
  if (!(t_s > 0.0f)) return 0;
  if (t_s >= 4.6e12f) return static_cast<uint64_t>(1) << 62;
  return static_cast<uint64_t>(static_cast<double>(t_s) * 1.0e6 + 0.5);
}

static uint8_t used_params(uint8_t kind) {
  switch (kind) {
    case proto::kSignalConstant:
      return 1;
    case proto::kSignalStep:
    case proto::kSignalSine:
      return 3;
    default:
      return 4;
  }
}

float signal_peak(const SignalSpec& s) {
  switch (s.kind) {
    case proto::kSignalConstant:
      return abs_f(s.p[0]);
    case proto::kSignalStep: {
      const float i = abs_f(s.p[0]), f = abs_f(s.p[1]);
      return i > f ? i : f;
    }
    case proto::kSignalSine:
      return abs_f(s.p[2]) + abs_f(s.p[0]);
    case proto::kSignalRamp: {  // monotonic from start to end
      const float a = abs_f(s.p[0]), b = abs_f(s.p[3]);
      return a > b ? a : b;
    }
    default:  // square, chirp
      return abs_f(s.p[0]);
  }
}

static Verdict verdict(uint8_t reason, uint8_t param) {
  Verdict v = {reason, static_cast<uint8_t>(proto::kFieldP0 + param)};
  return v;
}

Verdict signal_check(const SignalSpec& s, float bound, uint16_t rate_hz) {
  const Verdict ok = {0, proto::kNoField};
  // Step 1: every parameter the signal uses is finite.
  const uint8_t n = used_params(s.kind);
  for (uint8_t i = 0; i < n; ++i) {
    if (!is_finite(s.p[i])) return verdict(proto::kNotFinite, i);
  }
  // Step 2: the ranges of section 5.2.
  switch (s.kind) {
    case proto::kSignalStep:
      if (s.p[2] < 0.0f) return verdict(proto::kOutOfRange, 2);
      break;
    case proto::kSignalSine:
      if (s.p[1] < 0.0f) return verdict(proto::kOutOfRange, 1);
      break;
    case proto::kSignalSquare:
      if (!(s.p[1] > 0.0f)) return verdict(proto::kOutOfRange, 1);
      if (s.p[2] < 0.0f || s.p[2] > s.p[1]) return verdict(proto::kOutOfRange, 2);
      if (s.p[3] < 0.0f) return verdict(proto::kOutOfRange, 3);
      break;
    case proto::kSignalChirp:
      if (s.p[1] < 0.0f) return verdict(proto::kOutOfRange, 1);
      if (s.p[2] < 0.0f) return verdict(proto::kOutOfRange, 2);
      if (!(s.p[3] > 0.0f)) return verdict(proto::kOutOfRange, 3);
      break;
    case proto::kSignalRamp:
      if (s.p[1] == 0.0f) return verdict(proto::kOutOfRange, 1);
      if (s.p[2] < 0.0f) return verdict(proto::kOutOfRange, 2);
      // The end lies in the ramp's direction (compared, not subtracted: no overflow).
      if ((s.p[1] > 0.0f && s.p[3] < s.p[0]) || (s.p[1] < 0.0f && s.p[3] > s.p[0])) {
        return verdict(proto::kOutOfRange, 3);
      }
      break;
    default:
      break;
  }
  // Step 3: the peak against the loop's bound, blaming the parameter that makes it too large,
  // then the Nyquist frequency.
  if (!(signal_peak(s) <= bound)) {
    uint8_t blame = 0;
    if (s.kind == proto::kSignalStep && abs_f(s.p[1]) > abs_f(s.p[0])) blame = 1;
    if (s.kind == proto::kSignalSine && abs_f(s.p[2]) > bound) blame = 2;
    if (s.kind == proto::kSignalRamp && abs_f(s.p[3]) > abs_f(s.p[0])) blame = 3;
    return verdict(proto::kOutOfRange, blame);
  }
  const float rate = static_cast<float>(rate_hz);
  if (s.kind == proto::kSignalSine && !(s.p[1] < kPi * rate)) return verdict(proto::kOutOfRange, 1);
  if (s.kind == proto::kSignalChirp) {
    if (!(s.p[1] < 0.5f * rate)) return verdict(proto::kOutOfRange, 1);
    if (!(s.p[2] < 0.5f * rate)) return verdict(proto::kOutOfRange, 2);
  }
  // A ramp moves at most the whole bound per tick: faster is a step.
  if (s.kind == proto::kSignalRamp && !(abs_f(s.p[1]) <= bound * rate)) return verdict(proto::kOutOfRange, 1);
  return ok;
}

// A fraction of a turn in [0, 0.5] (Nyquist is checked) as a 32-bit phase step.
static uint32_t turns_to_phase(float turns) {
  if (!(turns > 0.0f)) return 0;
  if (turns >= 1.0f) return 0xFFFFFFFFu;
  return static_cast<uint32_t>(turns * 4294967296.0f);
}

// sin of a 32-bit phase, evaluated on [-pi, pi) where sinf is most accurate.
static float sin_phase(uint32_t phase) {
  return sinf(static_cast<float>(static_cast<int32_t>(phase)) * (kTwoPi / 4294967296.0f));
}

SignalGenerator::SignalGenerator() {
  SignalSpec zero = {proto::kSignalConstant, {0.0f, 0.0f, 0.0f, 0.0f}};
  start(zero, 5000);
}

void SignalGenerator::start(const SignalSpec& s, uint32_t ts_us) {
  s_ = s;
  ts_us_ = ts_us == 0 ? 1 : ts_us;
  ts_s_ = static_cast<float>(ts_us_) * 1.0e-6f;
  t_us_ = 0;
  delay_left_us_ = 0;
  a_us_ = b_us_ = 0;
  phase_ = 0;
  inc_ = 0;
  held_ = false;
  switch (s.kind) {
    case proto::kSignalStep:
      a_us_ = to_us(s.p[2]);
      break;
    case proto::kSignalSquare:
      a_us_ = to_us(s.p[1]);
      if (a_us_ == 0) a_us_ = 1;
      b_us_ = to_us(s.p[2]);
      delay_left_us_ = to_us(s.p[3]);
      break;
    case proto::kSignalChirp:
      a_us_ = to_us(s.p[3]);
      break;
    case proto::kSignalRamp:
      a_us_ = to_us(s.p[2]);
      break;
    case proto::kSignalSine:
      inc_ = turns_to_phase(s.p[1] * ts_s_ / kTwoPi);
      break;
    default:
      break;
  }
}

float SignalGenerator::next() {
  float y = 0.0f;
  switch (s_.kind) {
    case proto::kSignalConstant:
      y = s_.p[0];
      break;
    case proto::kSignalStep:
      if (t_us_ >= a_us_) {
        y = s_.p[1];
      } else {
        y = s_.p[0];
        t_us_ += ts_us_;  // stops counting once past the step
      }
      break;
    case proto::kSignalSine:
      y = s_.p[2] + s_.p[0] * sin_phase(phase_);
      phase_ += inc_;
      break;
    case proto::kSignalSquare:
      if (delay_left_us_ > 0) {
        y = 0.0f;
        if (delay_left_us_ > ts_us_) {
          delay_left_us_ -= ts_us_;
        } else {
          t_us_ = ts_us_ - delay_left_us_;  // the first tick past the delay is this far into it
          delay_left_us_ = 0;
        }
      } else {
        y = t_us_ < b_us_ ? s_.p[0] : 0.0f;
        t_us_ += ts_us_;
      }
      if (t_us_ >= a_us_) t_us_ = t_us_ - a_us_ < a_us_ ? t_us_ - a_us_ : t_us_ % a_us_;
      break;
    case proto::kSignalChirp: {
      if (t_us_ >= a_us_) {
        y = 0.0f;
        break;
      }
      y = s_.p[0] * sin_phase(phase_);
      // phi' = 2 pi f(t) with f linear in t: the midpoint rule integrates it exactly.
      const float tm = (static_cast<float>(t_us_) + 0.5f * static_cast<float>(ts_us_)) * 1.0e-6f;
      const float f = s_.p[1] + (s_.p[2] - s_.p[1]) * tm / s_.p[3];
      phase_ += turns_to_phase(f * ts_s_);
      t_us_ += ts_us_;
      break;
    }
    case proto::kSignalRamp: {
      // start + rate (t - t_start), with t - t_start counted in integer microseconds (exact for
      // as long as the lab runs) and converted once per tick; once it reaches the end it holds
      // the end exactly and the clock stops.
      if (held_) {
        y = s_.p[3];
        break;
      }
      y = s_.p[0];
      if (t_us_ >= a_us_) {
        y += s_.p[1] * (static_cast<float>(t_us_ - a_us_) * 1.0e-6f);
        if (s_.p[1] > 0.0f ? y >= s_.p[3] : y <= s_.p[3]) {
          y = s_.p[3];
          held_ = true;
        }
      }
      t_us_ += ts_us_;
      break;
    }
    default:
      break;
  }
  return y;
}

}  // namespace loopbook
