// Small float helpers that behave the same with avr-gcc, arm-none-eabi-gcc and host g++.
#ifndef LOOPBOOK_CORE_NUMERIC_H
#define LOOPBOOK_CORE_NUMERIC_H

#include <math.h>
#include <stdint.h>

namespace loopbook {

// Bit-level tests so that they stay correct even if a build enables -ffast-math.
inline uint32_t float_bits(float x) {
  union {
    float f;
    uint32_t u;
  } v;
  v.f = x;
  return v.u;
}
inline bool is_nan(float x) {
  const uint32_t b = float_bits(x);
  return (b & 0x7F800000u) == 0x7F800000u && (b & 0x007FFFFFu) != 0;
}
inline bool is_finite(float x) { return (float_bits(x) & 0x7F800000u) != 0x7F800000u; }

// min(max(x, lo), hi), in that order, as docs/pid.md writes it.
inline float clamp(float x, float lo, float hi) {
  const float m = x > lo ? x : lo;
  return m < hi ? m : hi;
}

inline float abs_f(float x) { return x < 0.0f ? -x : x; }

}  // namespace loopbook

#endif
