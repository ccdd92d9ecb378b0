// Signal generators, velocity estimator and scheduler against their closed-form definitions.
#include <cmath>

#include "../loopbook/src/core/protocol.h"
#include "../loopbook/src/core/scheduler.h"
#include "../loopbook/src/core/signal.h"
#include "../loopbook/src/core/velocity.h"
#include "check.h"

using namespace loopbook;

namespace {
SignalSpec spec(uint8_t kind, float p0, float p1 = 0, float p2 = 0, float p3 = 0) {
  SignalSpec s = {kind, {p0, p1, p2, p3}};
  return s;
}
}  // namespace

TEST(signal_step) {
  SignalGenerator g;
  g.start(spec(proto::kSignalStep, 0.0f, 7.0f, 1.0f), 5000);
  for (int k = 0; k < 400; ++k) {
    const double t = k * 0.005;
    CHECK_EQ(g.next(), t < 1.0 - 1e-9 ? 0.0f : 7.0f);
  }
}

TEST(signal_sine) {
  // offset + A sin(w t). The phase is a 32-bit fraction of a turn, so it wraps exactly; its step
  // is rounded once, a relative frequency error of about 1e-7 (a crystal is off by 1e-5..1e-4).
  SignalGenerator g;
  g.start(spec(proto::kSignalSine, 7.0f, 10.0f, 1.0f), 5000);
  double worst_10s = 0, worst = 0;
  for (int k = 0; k < 200000; ++k) {  // 1000 s
    const double t = k * 0.005;
    const double want = 1.0 + 7.0 * std::sin(10.0 * t);
    const double err = std::fabs(g.next() - want);
    if (t < 10.0) worst_10s = std::fmax(worst_10s, err);
    worst = std::fmax(worst, err);
  }
  std::printf("  sine: worst error %.2e V over the first 10 s, %.2e V over 1000 s\n", worst_10s, worst);
  CHECK(worst_10s < 1e-4 * 7.0);
  CHECK(worst < 7.0 * 10.0 * 1000.0 * 2e-7);  // A * w * t * (relative frequency error 2e-7)
}

TEST(signal_square_lab_pulse) {
  // The velocity lab's pulse generator: 15 rad/s, period 4 s, width 2 s, delay 1 s.
  SignalGenerator g;
  g.start(spec(proto::kSignalSquare, 15.0f, 4.0f, 2.0f, 1.0f), 5000);
  for (int k = 0; k < 4000; ++k) {  // 20 s
    const double t = k * 0.005;
    const bool high = t >= 1.0 && std::fmod(t - 1.0 + 1e-9, 4.0) < 2.0;
    CHECK_EQ(g.next(), high ? 15.0f : 0.0f);
  }
  // A delay and period that are not multiples of Ts: each tick is judged at its own time.
  g.start(spec(proto::kSignalSquare, 2.0f, 0.0123f, 0.005f, 0.0071f), 1000);
  for (int k = 0; k < 5000; ++k) {
    const long t_us = k * 1000L;
    const bool high = t_us >= 7100 && (t_us - 7100) % 12300 < 5000;
    CHECK_EQ(g.next(), high ? 2.0f : 0.0f);
  }
}

TEST(signal_chirp) {
  // r = A sin(2 pi (f0 t + (f1 - f0) t^2 / (2 D))) for t < D, then 0.
  SignalGenerator g;
  const double A = 3.0, f0 = 0.1, f1 = 20.0, D = 30.0;
  g.start(spec(proto::kSignalChirp, 3.0f, 0.1f, 20.0f, 30.0f), 1000);
  double worst = 0;
  for (int k = 0; k < 40000; ++k) {
    const double t = k * 0.001;
    const double want = t < D ? A * std::sin(2 * M_PI * (f0 * t + (f1 - f0) * t * t / (2 * D))) : 0.0;
    worst = std::fmax(worst, std::fabs(g.next() - want));
  }
  std::printf("  chirp: worst error = %.2e\n", worst);
  CHECK(worst < 2e-2);  // float phase over 300 cycles
}

TEST(signal_ramp) {
  // The dead-zone ramp: start for t < t_start, then start + rate (t - t_start) until end, then end.
  auto want = [](double start, double rate, double t0, double end, double t) {
    double r = start + rate * std::fmax(t - t0, 0.0);
    return rate > 0 ? std::fmin(r, end) : std::fmax(r, end);
  };
  SignalGenerator g;
  g.start(spec(proto::kSignalRamp, 0.0f, 0.05f, 1.0f, 1.0f), 5000);  // 0 -> 1 V over 20 s from 1 s
  double worst = 0;
  for (int k = 0; k < 6000; ++k) {  // 30 s: the hold, the ramp and the end
    const double t = k * 0.005;
    const float r = g.next();
    worst = std::fmax(worst, std::fabs(r - want(0.0, 0.05, 1.0, 1.0, t)));
    if (t <= 1.0) CHECK_EQ(r, 0.0f);
    if (t >= 21.0) CHECK_EQ(r, 1.0f);  // the end exactly, never past it
  }
  std::printf("  ramp up: worst error %.2e V\n", worst);
  CHECK(worst < 1e-6);
  // Down, from a level, with a start time and a rate that are not multiples of Ts.
  g.start(spec(proto::kSignalRamp, 0.5f, -0.37f, 0.0123f, -1.0f), 1000);
  worst = 0;
  float last = 1.0f;
  for (int k = 0; k < 6000; ++k) {
    const long t_us = k * 1000L;
    const float r = g.next();
    worst = std::fmax(worst, std::fabs(r - want(0.5, -0.37, 0.0123, -1.0, t_us * 1e-6)));
    CHECK(r <= last);  // monotonic
    last = r;
  }
  std::printf("  ramp down: worst error %.2e V\n", worst);
  CHECK(worst < 1e-6);
  CHECK_EQ(last, -1.0f);
  // Hours of holding before the ramp lose nothing: t - t_start is counted in integer us.
  g.start(spec(proto::kSignalRamp, 1.0f, 2.0f, 7200.0f, 3.0f), 5000);
  for (long k = 0; k <= 1440000; ++k) CHECK_EQ(g.next(), 1.0f);  // 2 h, t = 7200 s included
  CHECK_EQ(g.next(), 1.0f + 2.0f * 0.005f);
  CHECK_EQ(g.next(), 1.0f + 2.0f * 0.010f);
  // A ramp that starts at its end is a constant.
  g.start(spec(proto::kSignalRamp, -2.0f, 1.0f, 0.0f, -2.0f), 5000);
  for (int k = 0; k < 10; ++k) CHECK_EQ(g.next(), -2.0f);
}

TEST(signal_checks) {
  // Section 6: finite, ranges, peak against the bound, Nyquist; with the field of the culprit.
  Verdict v = signal_check(spec(proto::kSignalConstant, 12.5f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP0);
  v = signal_check(spec(proto::kSignalConstant, -12.0f), 12.0f, 200);
  CHECK_EQ(v.reason, 0);
  v = signal_check(spec(proto::kSignalConstant, NAN), 12.0f, 200);
  CHECK(v.reason == proto::kNotFinite && v.field == proto::kFieldP0);
  v = signal_check(spec(proto::kSignalConstant, 1.0f, NAN), 12.0f, 200);  // unused: not checked
  CHECK_EQ(v.reason, 0);
  v = signal_check(spec(proto::kSignalStep, 0.0f, INFINITY, 1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kNotFinite && v.field == proto::kFieldP1);
  v = signal_check(spec(proto::kSignalStep, 0.0f, 13.0f, 1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP1);
  v = signal_check(spec(proto::kSignalStep, 0.0f, 7.0f, -1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP2);
  v = signal_check(spec(proto::kSignalSine, 7.0f, 10.0f, 6.0f), 12.0f, 200);  // 6 + 7 > 12
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP0);
  v = signal_check(spec(proto::kSignalSine, 1.0f, 700.0f, 0.0f), 12.0f, 200);  // > pi * 200
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP1);
  v = signal_check(spec(proto::kSignalSine, 1.0f, -1.0f, 0.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP1);
  v = signal_check(spec(proto::kSignalSquare, 15.0f, 4.0f, 5.0f, 1.0f), 40.0f, 200);  // width > period
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP2);
  v = signal_check(spec(proto::kSignalSquare, 15.0f, 0.0f, 0.0f, 1.0f), 40.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP1);
  v = signal_check(spec(proto::kSignalChirp, 1.0f, 1.0f, 100.0f, 10.0f), 12.0f, 200);  // f1 = rate/2
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP2);
  v = signal_check(spec(proto::kSignalChirp, 1.0f, 1.0f, 99.0f, 0.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP3);
  // Ramp: all four used; rate != 0, t_start >= 0, end in the ramp's direction; both levels within
  // the bound (blaming the larger); at most the bound per tick.
  v = signal_check(spec(proto::kSignalRamp, 0.0f, 0.05f, 1.0f, 1.0f), 12.0f, 200);
  CHECK_EQ(v.reason, 0);
  v = signal_check(spec(proto::kSignalRamp, 0.5f, -0.05f, 0.0f, -1.0f), 12.0f, 200);
  CHECK_EQ(v.reason, 0);
  CHECK_EQ(signal_peak(spec(proto::kSignalRamp, 0.5f, -0.05f, 0.0f, -1.0f)), 1.0f);
  v = signal_check(spec(proto::kSignalRamp, 0.0f, 0.05f, 1.0f, NAN), 12.0f, 200);
  CHECK(v.reason == proto::kNotFinite && v.field == proto::kFieldP3);
  v = signal_check(spec(proto::kSignalRamp, 0.0f, 0.0f, 1.0f, 1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP1);
  v = signal_check(spec(proto::kSignalRamp, 0.0f, -0.0f, 1.0f, 1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP1);
  v = signal_check(spec(proto::kSignalRamp, 0.0f, 0.05f, -0.1f, 1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP2);
  v = signal_check(spec(proto::kSignalRamp, 0.0f, 0.05f, 1.0f, -1.0f), 12.0f, 200);  // end behind
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP3);
  v = signal_check(spec(proto::kSignalRamp, 0.5f, -0.05f, 0.0f, 1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP3);
  v = signal_check(spec(proto::kSignalRamp, -3.4e38f, 1.0f, 0.0f, 3.4e38f), 12.0f, 200);  // no overflow
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP0);
  v = signal_check(spec(proto::kSignalRamp, 0.0f, 0.05f, 1.0f, 12.5f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP3);
  v = signal_check(spec(proto::kSignalRamp, 13.0f, -0.05f, 0.0f, -1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP0);
  v = signal_check(spec(proto::kSignalRamp, 0.0f, 2400.0f, 1.0f, 1.0f), 12.0f, 200);  // 12 V per tick
  CHECK_EQ(v.reason, 0);
  v = signal_check(spec(proto::kSignalRamp, 0.5f, -2401.0f, 0.0f, -1.0f), 12.0f, 200);
  CHECK(v.reason == proto::kOutOfRange && v.field == proto::kFieldP1);
}

TEST(velocity_estimator) {
  // Constant speed: the estimate converges to it; the approach is geometric with ratio
  // T/(T+Ts) (backward Euler of s/(T s + 1)).
  VelocityEstimator v;
  const float cpr = 979.62f, T = 0.05f, Ts = 0.005f;
  v.configure(cpr, T, Ts);
  v.reset();
  const double w_true = 10.0;  // rad/s
  const double counts_per_tick = w_true * Ts * cpr / (2 * M_PI);
  double theta = 0;
  CHECK_NEAR(v.update(0), 0.0, 0.0);
  for (int k = 1; k <= 400; ++k) {
    theta += counts_per_tick;
    v.update(static_cast<int32_t>(std::floor(theta)));
  }
  CHECK_NEAR(v.value(), w_true, 0.15);  // quantisation: 1 count per tick is 1.28 rad/s raw
  // One step of dc counts from rest gives dc * 2pi/cpr / (T + Ts).
  v.reset();
  v.update(1000);
  CHECK_NEAR(v.update(1010), 10 * 2 * M_PI / cpr / (T + Ts), 1e-4);
  // The counter wrapping from INT32_MAX to INT32_MIN is a step of +1 count.
  v.configure(cpr, 0.0f, Ts);
  v.reset();
  v.update(INT32_MAX);
  CHECK_NEAR(v.update(INT32_MIN), 2 * M_PI / cpr / Ts, 1e-3);
}

TEST(scheduler_fixed_rate_and_jitter) {
  Scheduler s;
  s.start(1000, 5000);
  uint32_t now = 1000;
  int ticks = 0;
  // Poll every 37 us for one second: 200 ticks, each at most one poll interval late.
  while (now < 1000 + 1000000) {
    if (s.due(now)) {
      ++ticks;
      s.finished(now + 120);
    }
    now += 37;
  }
  CHECK_EQ(ticks, 200);
  CHECK(s.jitter_max_us() <= 37);
  CHECK_EQ(s.exec_max_us(), 120);
  CHECK_EQ(s.overruns(), 0u);
  // A tick that starts 12 ms late is one overrun; the missed deadlines are skipped, not run in a
  // burst, and the phase is kept.
  s.reset_stats();
  now = 3000000;
  s.start(now, 5000);
  CHECK(s.due(now));
  now += 17000;
  CHECK(s.due(now));
  CHECK_EQ(s.overruns(), 1u);
  CHECK(!s.due(now + 100));
  CHECK(!s.due(3000000 + 19999));
  CHECK(s.due(3000000 + 20000));
  CHECK_EQ(s.jitter_max_us(), 12000);
  // Across the 2^32 us wrap of micros().
  s.start(0xFFFFF000u, 5000);
  CHECK(s.due(0xFFFFF000u));
  CHECK(!s.due(0xFFFFF000u + 4999));
  CHECK(s.due(static_cast<uint32_t>(0xFFFFF000u + 5000)));
}
