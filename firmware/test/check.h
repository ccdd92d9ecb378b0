// A minimal test harness: TEST(name) { ... CHECK(...); } registers a test; main() runs them all.
#ifndef LOOPBOOK_TEST_CHECK_H
#define LOOPBOOK_TEST_CHECK_H

#include <cmath>
#include <cstdio>
#include <string>

namespace t {

struct Case {
  const char* name;
  void (*fn)();
  Case* next;
};

Case*& registry();
int& failures();
const std::string& repo_root();

struct Register {
  Register(Case* c) {
    c->next = registry();
    registry() = c;
  }
};

inline bool report(bool ok, const char* file, int line, const std::string& what) {
  if (!ok) {
    ++failures();
    std::printf("  FAIL %s:%d: %s\n", file, line, what.c_str());
  }
  return ok;
}

}  // namespace t

#define TEST(name)                                     \
  static void name();                                  \
  static t::Case name##_case = {#name, name, nullptr}; \
  static t::Register name##_reg(&name##_case);         \
  static void name()

#define CHECK(cond) t::report((cond), __FILE__, __LINE__, #cond)

#define CHECK_EQ(a, b)                                                                              \
  do {                                                                                              \
    const auto va_ = (a);                                                                           \
    const auto vb_ = (b);                                                                           \
    if (!(va_ == vb_))                                                                              \
      t::report(false, __FILE__, __LINE__,                                                          \
                std::string(#a " == " #b "  (") + std::to_string(va_) + " vs " + std::to_string(vb_) + ")"); \
  } while (0)

#define CHECK_NEAR(a, b, tol)                                                                       \
  do {                                                                                              \
    const double va_ = (a);                                                                         \
    const double vb_ = (b);                                                                         \
    if (!(std::fabs(va_ - vb_) <= (tol)))                                                           \
      t::report(false, __FILE__, __LINE__,                                                          \
                std::string(#a " ~ " #b "  (") + std::to_string(va_) + " vs " + std::to_string(vb_) + ")"); \
  } while (0)

#endif
