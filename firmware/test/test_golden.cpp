// The golden frames of tests/vectors/protocol/ (produced by the Rust encoder of
// crates/protocol): every valid frame decodes, re-encodes to the same bytes and survives a
// message-level round trip; every malformed frame is counted in the right counter, answered
// with the right Nack, and the device accepts the next valid frame.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "check.h"
#include "rig.h"

using namespace loopbook;
using namespace loopbook::proto;
using Bytes = std::vector<uint8_t>;

namespace {

Bytes from_hex(const std::string& h) {
  Bytes out;
  for (size_t i = 0; i + 1 < h.size(); i += 2) out.push_back(static_cast<uint8_t>(std::stoul(h.substr(i, 2), nullptr, 16)));
  return out;
}

struct Line {
  std::string name;
  Bytes wire;
  std::vector<std::string> extra;
};

std::vector<Line> load(const std::string& file) {
  std::vector<Line> out;
  std::ifstream f(t::repo_root() + "/tests/vectors/protocol/" + file);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    Line l;
    std::string hex, x;
    in >> l.name >> hex;
    while (in >> x) l.extra.push_back(x);
    l.wire = from_hex(hex);
    out.push_back(l);
  }
  return out;
}

// Parses the body with the message struct of its type and writes it back.
Bytes reserialise(uint8_t type, const Bytes& body) {
  Bytes out(body.size());
  switch (type) {
    case kArm:
    case kHeartbeat:
      write_nonce(read_nonce(body.data()), out.data());
      break;
    case kSetMode:
      write_set_mode(read_set_mode(body.data()), out.data());
      break;
    case kSetParams:
      write_set_params(read_set_params(body.data()), out.data());
      break;
    case kSetRate:
      write_set_rate(read_set_rate(body.data()), out.data());
      break;
    case kDeviceHello:
      write_device_hello(read_device_hello(body.data()), out.data());
      break;
    case kSamples: {
      const SamplesHeaderMsg h = read_samples_header(body.data());
      write_samples_header(h, out.data());
      for (uint8_t i = 0; i < h.n && 4u + 20u * (i + 1u) <= body.size(); ++i)
        write_sample(read_sample(body.data() + 4 + 20 * i), out.data() + 4 + 20 * i);
      break;
    }
    case kStatus:
      write_status(read_status(body.data()), out.data());
      break;
    case kAck:
      write_ack(read_ack(body.data()), out.data());
      break;
    case kNack:
      write_nack(read_nack(body.data()), out.data());
      break;
    default:
      break;  // empty bodies
  }
  return out;
}

}  // namespace

TEST(golden_frames_roundtrip) {
  const std::vector<Line> lines = load("frames.txt");
  if (!CHECK(lines.size() >= 20)) return;
  for (const Line& l : lines) {
    uint8_t buf[kMaxFrame];
    FrameReader r(buf, sizeof buf);
    FrameStatus st = kFrameNone;
    int results = 0;
    for (uint8_t b : l.wire) {
      st = r.push(b);
      if (st != kFrameNone) ++results;
    }
    if (!CHECK(st == kFrameOk && results == 1)) {
      std::printf("  %s did not decode\n", l.name.c_str());
      continue;
    }
    const bool cmd = l.name.compare(0, 4, "cmd_") == 0;
    CHECK_EQ(r.version(), 1);
    CHECK(cmd ? is_command(r.type()) : is_event(r.type()));
    const int16_t want_len = body_len(r.type());
    const uint16_t len = r.body_len();
    CHECK(want_len == -2 ? (len >= 24 && (len - 4) % 20 == 0 && r.body()[2] == (len - 4) / 20)
                         : want_len == static_cast<int16_t>(len));
    const Bytes body(r.body(), r.body() + len);
    Bytes again(300);
    again.resize(encode_frame(r.version(), r.type(), r.seq(), body.data(), body.size(), again.data(), again.size()));
    if (!CHECK(again == l.wire)) std::printf("  %s re-encodes differently\n", l.name.c_str());
    if (!CHECK(reserialise(r.type(), body) == body)) std::printf("  %s: body round trip differs\n", l.name.c_str());
  }
}

TEST(golden_frames_values) {
  // Values from the comments of frames.txt, read back through the firmware's structs.
  std::vector<Line> lines = load("frames.txt");
  auto body_of = [&](const std::string& name, uint8_t* type) {
    for (const Line& l : lines) {
      if (l.name != name) continue;
      static uint8_t buf[kMaxFrame];
      FrameReader r(buf, sizeof buf);
      for (uint8_t b : l.wire) r.push(b);
      *type = r.type();
      return Bytes(r.body(), r.body() + r.body_len());
    }
    return Bytes();
  };
  uint8_t type = 0;
  Bytes b = body_of("cmd_arm", &type);
  CHECK(type == kArm && b.size() == 4 && read_nonce(b.data()) == 305419896u);
  b = body_of("cmd_mode_velocity_square", &type);
  if (CHECK(type == kSetMode && b.size() == kLenSetMode)) {
    const SetModeMsg m = read_set_mode(b.data());
    CHECK(m.loop == kLoopVelocity && m.signal == kSignalSquare);
    CHECK(m.p[0] == 15.0f && m.p[1] == 4.0f && m.p[2] == 2.0f && m.p[3] == 1.0f);
  }
  b = body_of("cmd_mode_open_loop_ramp", &type);
  if (CHECK(type == kSetMode && b.size() == kLenSetMode)) {
    const SetModeMsg m = read_set_mode(b.data());
    CHECK(m.loop == kLoopOpen && m.signal == kSignalRamp);
    CHECK(m.p[0] == 0.0f && m.p[1] == -0.05f && m.p[2] == 1.0f && m.p[3] == -1.0f);
  }
  b = body_of("cmd_set_params", &type);
  if (CHECK(type == kSetParams && b.size() == kLenSetParams)) {
    const SetParamsMsg p = read_set_params(b.data());
    CHECK(p.kp == 1.0f && p.ff_pos_v == 0.28f && p.vel_filter_s == 0.05f && p.v_limit == 12.0f);
    CHECK_EQ(p.heartbeat_timeout_ms, 500);
  }
  b = body_of("cmd_set_rate", &type);
  if (CHECK(type == kSetRate && b.size() == kLenSetRate)) {
    const SetRateMsg m = read_set_rate(b.data());
    CHECK(m.rate_hz == 1000 && m.samples_per_batch == 10 && m.stream_divider == 1);
  }
  b = body_of("evt_hello_hexamotor", &type);
  if (CHECK(type == kDeviceHello && b.size() == kLenDeviceHello)) {
    const DeviceHelloMsg h = read_device_hello(b.data());
    CHECK(h.protocol == 1 && h.board == kBoardHexaMotor && h.max_batch == 12 && h.rates == 63);
    CHECK(h.counts_per_rev == 979.62f && h.supply_v == 12.0f && h.kp_max == 50.0f);
  }
  b = body_of("evt_samples_wrap", &type);
  if (CHECK(type == kSamples && b.size() == 44)) {
    const SampleMsg s0 = read_sample(b.data() + 4), s1 = read_sample(b.data() + 24);
    CHECK(s0.t_us == 4294964796u && s0.count == 2147483647 && s0.v_applied == -12.0f);
    CHECK(s1.t_us == 2501u && s1.count == INT32_MIN);
  }
  b = body_of("evt_nack_not_finite", &type);
  if (CHECK(type == kNack && b.size() == kLenNack)) {
    const NackMsg n = read_nack(b.data());
    CHECK(n.seq == 2571 && n.type == kSetParams && n.reason == kNotFinite && n.field == 0);
  }
  // The device refuses the NaN kp with Nack(NotFinite, field 0), as the spec asks.
  t::Host h;
  h.run_until(1000);
  for (const Line& l : lines)
    if (l.name == "cmd_set_params_nan_kp") h.feed(l.wire);
  h.pump();
  const t::Frame* f = h.last(kNack);
  CHECK(f != nullptr && f->body[2] == kSetParams && f->body[3] == kNotFinite && f->body[4] == 0);
}

TEST(golden_malformed_frames) {
  const std::vector<Line> lines = load("malformed.txt");
  if (!CHECK(lines.size() >= 10)) return;
  const Line* recover = nullptr;
  for (const Line& l : lines)
    if (l.name == "recover") recover = &l;
  if (!CHECK(recover != nullptr)) return;
  for (const Line& l : lines) {
    if (&l == recover || l.extra.empty()) continue;
    t::Host h;
    h.run_until(1000);
    const StatusMsg before = h.status();
    const size_t nacks_before = h.count(kNack);
    h.feed(l.wire);
    h.pump();
    const StatusMsg after = h.status();
    const std::string& cls = l.extra[0];
    bool counted = false;
    if (cls == "crc") counted = after.rx_crc_errors == before.rx_crc_errors + 1;
    else if (cls == "cobs" || cls == "too_short") counted = after.rx_framing_errors == before.rx_framing_errors + 1;
    else if (cls == "oversize") counted = after.rx_oversize == before.rx_oversize + 1;
    else counted = after.nacks_sent == before.nacks_sent + 1;  // answered classes
    if (!CHECK(counted)) std::printf("  %s: not counted as %s\n", l.name.c_str(), cls.c_str());
    int want_reason = -1, want_field = -1;
    for (const std::string& x : l.extra) {
      if (x.compare(0, 5, "nack=") == 0) want_reason = static_cast<int>(std::strtol(x.c_str() + 5, nullptr, 10));
      if (x.compare(0, 6, "field=") == 0) want_field = static_cast<int>(std::strtol(x.c_str() + 6, nullptr, 10));
    }
    if (want_reason < 0) {
      if (!CHECK(h.count(kNack) == nacks_before)) std::printf("  %s was answered\n", l.name.c_str());
    } else {
      const t::Frame* n = h.last(kNack);
      const bool ok = n != nullptr && h.count(kNack) == nacks_before + 1 && (n->body[0] | (n->body[1] << 8)) == 0x0102 &&
                      n->body[3] == want_reason && n->body[4] == want_field;
      if (!CHECK(ok)) std::printf("  %s: wrong Nack\n", l.name.c_str());
    }
    // Whatever came before, the next valid frame (an Arm) is accepted.
    const size_t acks = h.count(kAck);
    h.feed(recover->wire);
    h.pump();
    if (!CHECK(h.count(kAck) == acks + 1 && h.dev.armed())) std::printf("  no recovery after %s\n", l.name.c_str());
  }
}
