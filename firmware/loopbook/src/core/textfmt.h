// A tiny bounded text builder for the serial-monitor text mode (no printf: avr-libc's has no %f).
#ifndef LOOPBOOK_CORE_TEXTFMT_H
#define LOOPBOOK_CORE_TEXTFMT_H

#include <stdint.h>

namespace loopbook {

class TextBuf {
 public:
  TextBuf() : n_(0) { s_[0] = 0; }
  void chr(char c) {
    if (static_cast<unsigned>(n_) + 1u < sizeof s_) {
      s_[n_++] = c;
      s_[n_] = 0;
    }
  }
  void str(const char* p) {
    while (p != 0 && *p != 0) chr(*p++);
  }
  void u32(uint32_t v) {
    char d[10];
    uint8_t k = 0;
    do {
      d[k++] = static_cast<char>('0' + v % 10u);
      v /= 10u;
    } while (v != 0 && k < sizeof d);
    while (k > 0) chr(d[--k]);
  }
  // x with `decimals` digits after the point, rounded; values beyond 4e9 print as "big".
  void fixed(float x, uint8_t decimals) {
    if (!(x == x)) {
      str("nan");
      return;
    }
    if (x < 0.0f) {
      chr('-');
      x = -x;
    }
    uint32_t scale = 1;
    for (uint8_t i = 0; i < decimals; ++i) scale *= 10u;
    if (x * static_cast<float>(scale) > 4.0e9f) {
      str("big");
      return;
    }
    const uint32_t v = static_cast<uint32_t>(x * static_cast<float>(scale) + 0.5f);
    u32(v / scale);
    if (decimals == 0) return;
    chr('.');
    uint32_t frac = v % scale;
    for (uint32_t div = scale / 10u; div > 0; div /= 10u) {
      chr(static_cast<char>('0' + (frac / div) % 10u));
    }
  }
  const char* c_str() const { return s_; }

 private:
  char s_[96];
  uint8_t n_;
};

}  // namespace loopbook

#endif
