// Test rig for the Device: a fake board with a settable clock and encoder, and a host side that
// encodes commands and decodes every frame the device sends.
#ifndef LOOPBOOK_TEST_RIG_H
#define LOOPBOOK_TEST_RIG_H

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "../loopbook/src/core/cobs.h"
#include "../loopbook/src/core/device.h"
#include "../loopbook/src/core/messages.h"
#include "../loopbook/src/core/protocol.h"

namespace t {

struct FakeBoard : loopbook::Board {
  uint32_t now = 0;
  int32_t count = 0;
  float v = 0.0f;
  bool enabled = false;
  long drives = 0;
  uint32_t micros() override { return now; }
  int32_t encoder_count() override { return count; }
  void drive(float v_applied, bool en) override {
    v = v_applied;
    enabled = en;
    ++drives;
  }
};

struct Frame {
  uint8_t version, type;
  uint16_t seq;
  std::vector<uint8_t> body;
};

inline loopbook::DeviceConfig test_config() {
  loopbook::DeviceConfig c = {loopbook::proto::kBoardSimulated, "test", 979.62f, 12.0f, 12.0f, 50.0f, 500.0f, 5.0f,
                              40.0f, 100.0f, 3.0f, 115200, 0x3F, 12};
  return c;
}

// A first-order motor with Coulomb friction, integrated exactly between control ticks (the
// applied voltage is constant between them), feeding the fake encoder.
struct Motor {
  double k = 2.42, tau = 0.0705, coulomb = 0.28, stiction = 0.32, cpr = 979.62;
  double w = 0.0, theta_counts = 0.0;
  void step(double v, double dt) {
    if (w == 0.0 && std::fabs(v) <= stiction) return;
    const double dir = w != 0.0 ? (w > 0 ? 1.0 : -1.0) : (v > 0 ? 1.0 : -1.0);
    const double w_ss = k * (v - coulomb * dir);
    const double a = std::exp(-dt / tau);
    double w_next = w_ss + (w - w_ss) * a;
    if (w_next * dir < 0.0) w_next = 0.0;  // friction stops it; it does not reverse it
    theta_counts += 0.5 * (w + w_next) * dt * cpr / (2.0 * M_PI);
    w = w_next;
  }
  int32_t count() const { return static_cast<int32_t>(std::floor(theta_counts)); }
};

struct Host {
  loopbook::DeviceConfig cfg = test_config();
  FakeBoard board;
  loopbook::Device dev{cfg, board};
  uint8_t rx_buf[loopbook::proto::kMaxFrame];
  loopbook::FrameReader reader{rx_buf, sizeof rx_buf};
  std::vector<Frame> frames;  // everything decoded so far
  std::string text;           // non-frame bytes, for the text mode
  long bad_frames = 0;
  uint16_t seq = 100;

  Host() { dev.begin(); }

  void feed(const std::vector<uint8_t>& bytes) {
    for (uint8_t b : bytes) dev.receive(b);
  }
  std::vector<uint8_t> frame_bytes(uint8_t type, const std::vector<uint8_t>& body, uint8_t version = 1) {
    std::vector<uint8_t> out(300);
    const size_t n = loopbook::encode_frame(version, type, seq++, body.data(), body.size(), out.data(), out.size());
    out.resize(n);
    return out;
  }
  void send(uint8_t type, const std::vector<uint8_t>& body = {}) { feed(frame_bytes(type, body)); }

  // Drains the device's output and decodes it.
  void pump() {
    while (dev.tx_pending() > 0) {
      const uint8_t b = dev.tx_pop();
      if (b >= 0x20 && b <= 0x7E) text.push_back(static_cast<char>(b));
      if (b == '\r' || b == '\n') text.push_back(static_cast<char>(b));
      const loopbook::FrameStatus st = reader.push(b);
      if (st == loopbook::kFrameOk) {
        Frame f;
        f.version = reader.version();
        f.type = reader.type();
        f.seq = reader.seq();
        f.body.assign(reader.body(), reader.body() + reader.body_len());
        frames.push_back(f);
      } else if (st != loopbook::kFrameNone) {
        ++bad_frames;
      }
    }
  }
  // Runs the main loop every step_us until the clock reaches t_us (optionally moving a motor).
  void run_until(uint32_t t_us, uint32_t step_us = 100, Motor* m = nullptr) {
    while (static_cast<int32_t>(t_us - board.now) > 0) {
      dev.service();
      pump();
      if (m != nullptr) {
        m->step(board.enabled ? board.v : 0.0, step_us * 1e-6);
        board.count = m->count();
      }
      board.now += step_us;
    }
    dev.service();
    pump();
  }
  // The last frame of a type (nullptr if none), and how many of that type arrived.
  const Frame* last(uint8_t type) const {
    for (auto it = frames.rbegin(); it != frames.rend(); ++it)
      if (it->type == type) return &*it;
    return nullptr;
  }
  size_t count(uint8_t type) const {
    size_t n = 0;
    for (const Frame& f : frames) n += f.type == type;
    return n;
  }
  // The reply to the last command sent (the Ack/Nack quoting seq - 1).
  const Frame* reply() const {
    const uint16_t want = static_cast<uint16_t>(seq - 1);
    for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
      if ((it->type == loopbook::proto::kAck || it->type == loopbook::proto::kNack) && it->body.size() >= 2 &&
          (it->body[0] | (it->body[1] << 8)) == want)
        return &*it;
    }
    return nullptr;
  }
  bool acked() {
    pump();
    const Frame* f = reply();
    return f != nullptr && f->type == loopbook::proto::kAck;
  }
  // The Nack reason of the last command, 0 if it was acked or unanswered.
  uint8_t nack_reason() {
    pump();
    const Frame* f = reply();
    return f != nullptr && f->type == loopbook::proto::kNack ? f->body[3] : 0;
  }
  uint8_t nack_field() {
    pump();
    const Frame* f = reply();
    return f != nullptr && f->type == loopbook::proto::kNack ? f->body[4] : 0;
  }
  loopbook::StatusMsg status() {
    send(loopbook::proto::kGetStatus);
    pump();
    const Frame* f = last(loopbook::proto::kStatus);
    return loopbook::read_status(f->body.data());
  }
  std::vector<loopbook::SampleMsg> samples() const {
    std::vector<loopbook::SampleMsg> out;
    for (const Frame& f : frames) {
      if (f.type != loopbook::proto::kSamples) continue;
      const uint8_t n = f.body[2];
      for (uint8_t i = 0; i < n; ++i) out.push_back(loopbook::read_sample(f.body.data() + 4 + 20 * i));
    }
    return out;
  }

  // Command helpers.
  void arm(uint32_t nonce) {
    std::vector<uint8_t> b(4);
    loopbook::write_nonce(nonce, b.data());
    send(loopbook::proto::kArm, b);
  }
  void heartbeat(uint32_t nonce) {
    std::vector<uint8_t> b(4);
    loopbook::write_nonce(nonce, b.data());
    send(loopbook::proto::kHeartbeat, b);
  }
  void set_mode(uint8_t loop, uint8_t signal, float p0, float p1 = 0, float p2 = 0, float p3 = 0) {
    loopbook::SetModeMsg m = {loop, signal, {p0, p1, p2, p3}};
    std::vector<uint8_t> b(loopbook::proto::kLenSetMode);
    loopbook::write_set_mode(m, b.data());
    send(loopbook::proto::kSetMode, b);
  }
  void set_params(const loopbook::SetParamsMsg& m) {
    std::vector<uint8_t> b(loopbook::proto::kLenSetParams);
    loopbook::write_set_params(m, b.data());
    send(loopbook::proto::kSetParams, b);
  }
  void set_rate(uint16_t rate, uint8_t batch, uint8_t divider) {
    loopbook::SetRateMsg m = {rate, batch, divider};
    std::vector<uint8_t> b(loopbook::proto::kLenSetRate);
    loopbook::write_set_rate(m, b.data());
    send(loopbook::proto::kSetRate, b);
  }
};

inline loopbook::SetParamsMsg default_params() {
  loopbook::SetParamsMsg p = {0, 0, 0, 0, 0, 0, 0.05f, 12.0f, 500};
  return p;
}

}  // namespace t

#endif
