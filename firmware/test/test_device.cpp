// The device against docs/protocol.md sections 2.4, 3, 5 and 6, with a fake board and clock.
#include <cmath>
#include <random>

#include "check.h"
#include "rig.h"

using namespace loopbook;
using namespace loopbook::proto;
using t::Host;

TEST(device_boots_disarmed_and_says_hello) {
  Host h;
  CHECK(!h.board.enabled);
  CHECK_EQ(h.board.v, 0.0f);
  h.run_until(1000);
  CHECK_EQ(h.count(kDeviceHello), 1u);
  const t::Frame* f = h.last(kDeviceHello);
  CHECK_EQ(f->seq, 0);  // the first frame after boot
  CHECK_EQ(f->body.size(), kLenDeviceHello);
  const DeviceHelloMsg m = read_device_hello(f->body.data());
  CHECK_EQ(m.protocol, 1);
  CHECK_EQ(m.counts_per_rev, 979.62f);
  CHECK_EQ(m.supply_v, 12.0f);
  CHECK_EQ(m.rate_hz, 200);
  CHECK_EQ(m.heartbeat_timeout_ms, 500);
  CHECK_EQ(m.max_batch, 12);
  CHECK(!h.dev.armed());
  // A Hello is answered with DeviceHello.
  h.send(kHello);
  h.pump();
  CHECK_EQ(h.count(kDeviceHello), 2u);
  // Status arrives every 250 ms.
  h.run_until(1001000);
  CHECK(h.count(kStatus) >= 4);
}

TEST(device_motion_needs_arm_then_set_mode) {
  Host h;
  h.run_until(1000);
  h.set_mode(kLoopOpen, kSignalConstant, 3.0f);
  CHECK_EQ(h.nack_reason(), kNotArmed);
  h.arm(0x1234);
  CHECK(h.acked());
  CHECK(h.dev.armed());
  h.run_until(50000);
  CHECK_EQ(h.board.v, 0.0f);  // arming selects open-loop 0 V
  h.set_mode(kLoopOpen, kSignalConstant, 3.0f);
  CHECK(h.acked());
  h.heartbeat(0x1234);
  h.run_until(60000);
  CHECK_NEAR(h.board.v, 3.0, 1e-6);
  CHECK(h.board.enabled);
  // Stop: 0 V, still armed; the next SetMode starts at once.
  h.send(kStop);
  CHECK(h.acked());
  h.run_until(70000);
  CHECK_EQ(h.board.v, 0.0f);
  CHECK(h.dev.armed());
  h.set_mode(kLoopOpen, kSignalConstant, -2.0f);
  CHECK(h.acked());
  h.heartbeat(0x1234);
  h.run_until(80000);
  CHECK_NEAR(h.board.v, -2.0, 1e-6);
  // Disarm: 0 V, bridge off, session over.
  h.send(kDisarm);
  CHECK(h.acked());
  CHECK(!h.board.enabled);
  CHECK_EQ(h.board.v, 0.0f);
  const StatusMsg s = h.status();
  CHECK_EQ(s.armed, 0);
  CHECK_EQ(s.disarm_reason, kDisarmHost);
  CHECK_EQ(s.session_nonce, 0u);
}

TEST(device_sessions) {
  Host h;
  h.run_until(1000);
  h.arm(0);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  CHECK_EQ(h.nack_field(), 0);
  h.arm(77);
  CHECK(h.acked());
  h.arm(77);  // same nonce: acknowledged, changes nothing
  CHECK(h.acked());
  h.arm(78);  // another tab cannot take over
  CHECK_EQ(h.nack_reason(), kAlreadyArmed);
  h.heartbeat(78);  // nor keep the motor alive
  CHECK_EQ(h.nack_reason(), kWrongSession);
  h.heartbeat(77);
  CHECK(h.acked());
  h.send(kZeroEncoder);
  CHECK_EQ(h.nack_reason(), kNotDisarmed);
  h.send(kDisarm);
  CHECK(h.acked());
  h.heartbeat(5);  // disarmed: acknowledged, does nothing
  CHECK(h.acked());
  CHECK(!h.dev.armed());
  h.board.count = 12345;
  h.send(kZeroEncoder);
  CHECK(h.acked());
  h.set_rate(200, 1, 1);
  CHECK(h.acked());
  h.run_until(20000);
  const std::vector<SampleMsg> s = h.samples();
  CHECK(!s.empty() && s.back().count == 0);
}

TEST(device_heartbeat_watchdog_timing) {
  // Trips when now - last heartbeat >= 500 ms, not a tick earlier, and then stays disarmed.
  Host h;
  h.run_until(1000);
  h.arm(9);
  h.set_mode(kLoopOpen, kSignalConstant, 2.5f);  // below the stall threshold: no motor here
  CHECK(h.acked());
  uint32_t last_hb = 0;
  for (uint32_t t = 2000; t < 1000000; t += 100000) {
    h.run_until(t);
    h.heartbeat(9);
    last_hb = h.board.now;
  }
  CHECK(h.dev.armed());
  h.run_until(last_hb + 499900, 100);
  CHECK(h.dev.armed());
  CHECK_NEAR(h.board.v, 2.5, 1e-6);
  h.run_until(last_hb + 500000, 100);
  CHECK(!h.dev.armed());
  CHECK(!h.board.enabled);
  CHECK_EQ(h.board.v, 0.0f);
  StatusMsg s = h.status();
  CHECK_EQ(s.watchdog_trips, 1u);
  CHECK_EQ(s.disarm_reason, kDisarmWatchdog);
  // A reconnect never resumes motion: heartbeats alone do nothing, and a new Arm gives 0 V.
  h.heartbeat(9);
  h.run_until(last_hb + 700000);
  CHECK_EQ(h.board.v, 0.0f);
  h.arm(10);
  CHECK(h.acked());
  h.heartbeat(10);
  CHECK(h.acked());
  h.run_until(last_hb + 800000);
  CHECK(h.dev.armed());
  CHECK_EQ(h.board.v, 0.0f);
  CHECK_EQ(h.dev.loop(), kLoopOpen);
  // The timeout is settable (100..2000 ms).
  loopbook::SetParamsMsg p = t::default_params();
  p.heartbeat_timeout_ms = 150;
  h.set_params(p);
  CHECK(h.acked());
  h.heartbeat(10);
  const uint32_t t0 = h.board.now;
  h.run_until(t0 + 149000, 100);
  CHECK(h.dev.armed());
  h.run_until(t0 + 150100, 100);
  CHECK(!h.dev.armed());
  p.heartbeat_timeout_ms = 99;
  h.set_params(p);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  CHECK_EQ(h.nack_field(), kFieldHeartbeat);
}

TEST(device_stall_protection) {
  // 6 V with the encoder frozen: disarms once more than 1 s has passed without a count.
  Host h;
  h.run_until(1000);
  h.arm(1);
  h.set_mode(kLoopOpen, kSignalConstant, 6.0f);
  CHECK(h.acked());
  uint32_t first_high = 0;
  for (uint32_t t = 2000; t < 3000000 && h.dev.armed(); t += 1000) {
    if (t % 100000 == 0) h.heartbeat(1);
    h.run_until(t, 100);
    if (first_high == 0 && h.board.v > 5.0f) first_high = h.board.now;
  }
  CHECK(!h.dev.armed());
  const StatusMsg s = h.status();
  CHECK_EQ(s.stall_trips, 1u);
  CHECK_EQ(s.disarm_reason, kDisarmStall);
  // Tripped between 1.0 s and 1.0 s + one tick after the voltage went high.
  CHECK(h.board.now - first_high >= 1000000);
  CHECK(h.board.now - first_high <= 1000000 + 6000);

  // The same voltage on a turning motor never trips; nor does a low voltage on a blocked one.
  Host m;
  t::Motor motor;
  m.run_until(1000);
  m.arm(2);
  m.set_mode(kLoopOpen, kSignalConstant, 6.0f);
  for (uint32_t t = 100000; t <= 3000000; t += 100000) {
    m.run_until(t, 100, &motor);
    m.heartbeat(2);
  }
  CHECK(m.dev.armed());
  CHECK(motor.w > 10.0);
  m.set_mode(kLoopOpen, kSignalConstant, 2.9f);  // below the 3 V threshold
  for (uint32_t t = 3100000; t <= 6000000; t += 100000) {
    m.run_until(t, 100);  // no motor: the count is frozen
    m.heartbeat(2);
  }
  CHECK(m.dev.armed());
}

TEST(device_clamping_and_feed_forward) {
  Host h;
  h.run_until(1000);
  h.arm(3);
  loopbook::SetParamsMsg p = t::default_params();
  p.ff_pos_v = 0.5f;
  p.ff_neg_v = 0.25f;
  p.v_limit = 6.0f;
  h.set_params(p);
  CHECK(h.acked());
  h.set_rate(200, 1, 1);
  CHECK(h.acked());
  // Open loop within the limit: u + ff.
  h.set_mode(kLoopOpen, kSignalConstant, 2.0f);
  CHECK(h.acked());
  h.run_until(20000);
  CHECK_NEAR(h.board.v, 2.5, 1e-6);
  h.set_mode(kLoopOpen, kSignalConstant, -2.0f);
  h.run_until(40000);
  CHECK_NEAR(h.board.v, -2.25, 1e-6);
  // At the limit, the feed-forward is clamped away and the batch says so.
  h.set_mode(kLoopOpen, kSignalConstant, 6.0f);
  h.heartbeat(3);
  h.run_until(60000);
  CHECK_NEAR(h.board.v, 6.0, 1e-6);
  const t::Frame* f = h.last(kSamples);
  CHECK(f != nullptr && (f->body[3] & kFlagClamped) != 0 && (f->body[3] & kFlagArmed) != 0);
  // Beyond the limit the mode is refused, whatever the supply.
  h.set_mode(kLoopOpen, kSignalConstant, 6.5f);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  CHECK_EQ(h.nack_field(), kFieldP0);
  // Zero command means zero volts: no feed-forward at u == 0.
  h.set_mode(kLoopOpen, kSignalConstant, 0.0f);
  h.run_until(80000);
  CHECK_EQ(h.board.v, 0.0f);
  // A velocity loop saturates at v_limit and the integral does not wind up (docs/pid.md).
  p.kp = 5.0f;
  p.ki = 50.0f;
  h.set_params(p);
  h.set_mode(kLoopVelocity, kSignalConstant, 30.0f);  // unreachable at 6 V
  CHECK(h.acked());
  for (uint32_t t = 100000; t < 1000000; t += 100000) {
    h.run_until(t);
    h.heartbeat(3);
  }
  CHECK_NEAR(h.board.v, 6.0, 1e-6);
}

TEST(device_range_checks) {
  Host h;
  h.run_until(1000);
  h.arm(4);
  loopbook::SetParamsMsg p = t::default_params();
  // NaN and Inf anywhere: NotFinite, with the field.
  const float bad[] = {NAN, INFINITY, -INFINITY};
  for (float b : bad) {
    for (int field = 0; field < 8; ++field) {
      loopbook::SetParamsMsg q = p;
      float* f[] = {&q.kp, &q.ki, &q.kd, &q.tf_s, &q.ff_pos_v, &q.ff_neg_v, &q.vel_filter_s, &q.v_limit};
      *f[field] = b;
      h.set_params(q);
      CHECK_EQ(h.nack_reason(), kNotFinite);
      CHECK_EQ(h.nack_field(), field);
    }
  }
  // Negative gains are refused.
  p.kp = -1.0f;
  h.set_params(p);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  CHECK_EQ(h.nack_field(), kFieldKp);
  p = t::default_params();
  p.ki = -0.1f;
  h.set_params(p);
  CHECK_EQ(h.nack_field(), kFieldKi);
  // Gains above the announced bounds.
  p = t::default_params();
  p.kp = 50.5f;
  h.set_params(p);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  // |V| above the supply.
  p = t::default_params();
  p.v_limit = 12.5f;
  h.set_params(p);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  CHECK_EQ(h.nack_field(), kFieldVLimit);
  p.v_limit = 0.0f;
  h.set_params(p);
  CHECK_EQ(h.nack_field(), kFieldVLimit);
  // A refused SetParams changed nothing.
  CHECK_EQ(h.dev.params().kp, 0.0f);
  CHECK_EQ(h.dev.params().v_limit, 12.0f);
  // SetMode: enums, NaN, bounds.
  h.set_mode(3, kSignalConstant, 0.0f);
  CHECK_EQ(h.nack_reason(), kBadEnum);
  CHECK_EQ(h.nack_field(), kFieldLoop);
  h.set_mode(kLoopOpen, kSignalCount, 0.0f);  // 6, the first undefined code (5 is the ramp)
  CHECK_EQ(h.nack_reason(), kBadEnum);
  CHECK_EQ(h.nack_field(), kFieldSignal);
  h.set_mode(kLoopOpen, kSignalSine, 1.0f, NAN, 0.0f);
  CHECK_EQ(h.nack_reason(), kNotFinite);
  CHECK_EQ(h.nack_field(), kFieldP1);
  h.set_mode(kLoopOpen, kSignalConstant, 12.01f);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  h.set_mode(kLoopVelocity, kSignalConstant, 41.0f);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  h.set_mode(kLoopPosition, kSignalConstant, -101.0f);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  h.set_mode(kLoopVelocity, kSignalConstant, 39.0f);
  CHECK(h.acked());
  // Range checks come before the state rules (section 6): NaN while disarmed is NotFinite.
  h.send(kDisarm);
  h.set_mode(kLoopOpen, kSignalConstant, NAN);
  CHECK_EQ(h.nack_reason(), kNotFinite);
  // SetRate.
  h.set_rate(300, 2, 1);
  CHECK_EQ(h.nack_reason(), kUnsupportedRate);
  h.set_rate(200, 13, 1);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  CHECK_EQ(h.nack_field(), kFieldBatch);
  h.set_rate(200, 0, 1);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
  h.set_rate(1000, 2, 1);  // 40*1000*52 > 3*115200*2: does not fit 115200 baud
  CHECK_EQ(h.nack_reason(), kLinkBudget);
  h.set_rate(1000, 2, 4);  // fits with divider 4 (section 9)
  CHECK(h.acked());
  h.arm(4);
  h.set_rate(200, 2, 1);  // a rate change needs the disarmed state
  CHECK_EQ(h.nack_reason(), kNotDisarmed);
  h.set_rate(1000, 5, 4);  // batch and divider may change while armed
  CHECK(h.acked());
  const StatusMsg s = h.status();
  CHECK(s.nacks_sent >= 30);
  CHECK(h.dev.armed());  // none of this disarmed or moved anything
  CHECK_EQ(h.board.v, 0.0f);
}

TEST(device_structural_checks) {
  // Checks 5, 7, 8 answer with a Nack quoting type and seq; 1-4 are only counted.
  Host h;
  h.run_until(1000);
  h.feed(h.frame_bytes(kHello, {}, 2));  // wrong version
  CHECK_EQ(h.nack_reason(), kUnsupportedVersion);
  h.send(0x0B);  // undefined type
  CHECK_EQ(h.nack_reason(), kUnknownType);
  h.send(kStatus);  // a device -> host type
  CHECK_EQ(h.nack_reason(), kUnknownType);
  h.send(kArm, {1, 2, 3});  // short body
  CHECK_EQ(h.nack_reason(), kBadLength);
  h.send(kHello, {0});
  CHECK_EQ(h.nack_reason(), kBadLength);
  h.send(kSetMode, std::vector<uint8_t>(200, 1));  // longer than the device stores
  CHECK_EQ(h.nack_reason(), kBadLength);
  const size_t frames_before = h.frames.size();
  std::vector<uint8_t> crc_bad = h.frame_bytes(kHello, {});
  crc_bad[2] ^= 0x02;  // the type byte: 0x01 -> 0x03
  h.feed(crc_bad);
  h.feed({0x03, 0x01, 0x01, 0x00});  // 2 decoded bytes: too short
  h.feed({0x09, 1, 1, 0x00});        // a code byte pointing past the end
  h.feed(std::vector<uint8_t>(400, 0x33));
  h.feed({0x00});
  h.pump();
  CHECK_EQ(h.frames.size(), frames_before);  // none of those was answered
  const StatusMsg s = h.status();
  CHECK_EQ(s.rx_crc_errors, 1u);
  CHECK_EQ(s.rx_framing_errors, 2u);
  CHECK_EQ(s.rx_oversize, 1u);
  CHECK_EQ(s.nacks_sent, 6u);
}

TEST(device_sequence_gaps) {
  Host h;
  h.run_until(1000);
  h.send(kGetStatus);  // first frame: sets `last`
  h.seq += 4;          // four frames "lost"
  h.send(kGetStatus);
  h.seq = 3;  // a host restart: a sequence reset, not a gap
  h.send(kGetStatus);
  h.pump();
  const StatusMsg s = loopbook::read_status(h.last(kStatus)->body.data());
  CHECK_EQ(s.rx_seq_gaps, 4u);
}

TEST(device_garbage_is_counted_and_survived) {
  // Random garbage between commands never moves the motor, never disarms a live session by
  // itself, and every command sent after a lone 0x00 is answered.
  Host h;
  std::mt19937 rng(5);
  h.run_until(1000);
  h.arm(11);
  h.set_mode(kLoopOpen, kSignalConstant, 4.0f);
  CHECK(h.acked());
  for (int i = 0; i < 300; ++i) {
    std::vector<uint8_t> g(rng() % 300);
    for (auto& x : g) x = static_cast<uint8_t>(rng());
    h.feed(g);
    h.feed({0x00});
    h.heartbeat(11);
    CHECK(h.acked());
    h.run_until(h.board.now + 1000);
  }
  CHECK(h.dev.armed());
  CHECK_NEAR(h.board.v, 4.0, 1e-6);
  const StatusMsg s = h.status();
  CHECK(s.rx_crc_errors + s.rx_framing_errors + s.rx_oversize > 200);
}

TEST(device_samples_stream) {
  Host h;
  h.run_until(1000);
  h.set_rate(200, 5, 1);
  CHECK(h.acked());
  h.run_until(1000000 + 1000);
  const std::vector<SampleMsg> s = h.samples();
  CHECK(s.size() >= 195 && s.size() <= 201);
  bool spacing_ok = true;
  for (size_t i = 1; i < s.size(); ++i) spacing_ok &= s[i].t_us - s[i - 1].t_us == 5000;
  CHECK(spacing_ok);
  // batch_seq counts frames without a gap; n = 5.
  uint16_t expect = 0;
  bool seq_ok = true;
  for (const t::Frame& f : h.frames) {
    if (f.type != kSamples) continue;
    seq_ok &= (f.body[0] | (f.body[1] << 8)) == expect++;
    seq_ok &= f.body[2] == 5 && f.body.size() == 4u + 100u;
  }
  CHECK(seq_ok);
  // Device frame sequence numbers are contiguous from 0 (section 2.3).
  bool dev_seq_ok = true;
  for (size_t i = 0; i < h.frames.size(); ++i) dev_seq_ok &= h.frames[i].seq == i;
  CHECK(dev_seq_ok);
  CHECK_EQ(h.bad_frames, 0);
}

TEST(device_tx_overrun_drops_whole_batches) {
  // A host that does not drain: the second batch is dropped (counted, flagged), never
  // interleaved with the first.
  Host h;
  h.run_until(1000);
  h.set_rate(200, 1, 1);
  h.pump();
  for (int i = 0; i < 10; ++i) {
    h.board.now += 5000;
    h.dev.service();  // no pump: the first batch stays in the buffer
  }
  StatusMsg s = h.dev.status();
  CHECK(s.tx_overruns >= 8u);
  h.pump();
  h.board.now += 5000;
  h.dev.service();
  h.pump();
  const t::Frame* f = h.last(kSamples);
  CHECK(f != nullptr && (f->body[3] & kFlagDropped) != 0);
  CHECK_EQ(h.bad_frames, 0);
}

TEST(device_velocity_loop_on_model) {
  // P velocity control (Kp = 1, r = 15 rad/s) on the first-order model with Coulomb friction:
  // steady state w = K (Kp e - Vc) with e = r - w, so e = (r + K Vc) / (1 + K Kp).
  Host h;
  t::Motor motor;
  h.run_until(1000);
  h.arm(12);
  loopbook::SetParamsMsg p = t::default_params();
  p.kp = 1.0f;
  h.set_params(p);
  h.set_mode(kLoopVelocity, kSignalConstant, 15.0f);
  CHECK(h.acked());
  for (uint32_t t = 100000; t <= 2000000; t += 100000) {
    h.run_until(t, 50, &motor);
    h.heartbeat(12);
  }
  const double e_pred = (15.0 + 2.42 * 0.28) / (1.0 + 2.42);
  CHECK_NEAR(15.0 - motor.w, e_pred, 0.05);
}

TEST(device_text_mode) {
  Host h;
  h.run_until(1000);
  h.feed({'h', '\r', '\n'});
  h.pump();
  CHECK(h.text.find("loopbook protocol=1 firmware=0.2.0 board=test cpr=979.62 supply=12.00\r\n") != std::string::npos);
  h.feed({'s', '\n'});
  h.pump();
  CHECK(h.text.find("armed=0 loop=0 signal=0 wd=0 crc=0") != std::string::npos);
  h.feed({'q', 'u', 'i', 't', '\n'});
  h.pump();
  CHECK(h.text.find("? h s d x\r\n") != std::string::npos);
  // Text can stop the motor but never arm it.
  h.arm(13);
  h.set_mode(kLoopOpen, kSignalConstant, 3.0f);
  h.run_until(20000);
  CHECK(h.board.v > 2.0f);
  h.feed({'x', '\n'});
  h.run_until(30000);
  CHECK_EQ(h.board.v, 0.0f);
  CHECK(h.dev.armed());
  h.feed({'d', '\n'});
  CHECK(!h.dev.armed());
  // The text replies are not frames: a binary host drops them with the frame they run into;
  // here the host side starts afresh, as after sending its lone 0x00.
  h.pump();
  h.reader.reset();
  h.bad_frames = 0;
  // A binary frame with 0x0A inside is never taken for text.
  const size_t before = h.count(kAck);
  std::vector<uint8_t> body(4);
  write_nonce(0x0A0A0A0Au, body.data());
  h.seq = 0x0A0A;
  h.send(kHeartbeat, body);
  h.pump();
  CHECK_EQ(h.count(kAck), before + 1);
  CHECK_EQ(h.bad_frames, 0);
}

TEST(device_position_loop_on_model) {
  // Position PD (kp = 5 V/rad, kd = 0.2 V s/rad) to pi rad on the motor model: it gets there
  // and stops within the friction dead band, |e| <= (stiction) / kp = 0.064 rad.
  Host h;
  t::Motor motor;
  h.run_until(1000);
  h.arm(21);
  loopbook::SetParamsMsg p = t::default_params();
  p.kp = 5.0f;
  p.kd = 0.2f;
  p.tf_s = 0.01f;
  h.set_params(p);
  h.set_mode(kLoopPosition, kSignalStep, 0.0f, 3.14159265f, 0.1f);
  CHECK(h.acked());
  for (uint32_t t = 100000; t <= 3000000; t += 100000) {
    h.run_until(t, 50, &motor);
    h.heartbeat(21);
  }
  const double theta = motor.theta_counts * 2 * M_PI / 979.62;
  CHECK(std::fabs(theta - M_PI) <= 0.32 / 5.0 + 0.01);
  CHECK(std::fabs(motor.w) < 0.05);
  // The position reference is bounded by the announced limit (100 rad here).
  h.set_mode(kLoopPosition, kSignalSine, 60.0f, 1.0f, 50.0f);
  CHECK_EQ(h.nack_reason(), kOutOfRange);
}

TEST(device_rate_change) {
  // 500 Hz, every 2nd tick streamed (every tick would not fit 115200 baud): samples 4 ms apart,
  // and the announced rate follows.
  Host h;
  h.run_until(1000);
  h.set_rate(500, 5, 1);
  CHECK_EQ(h.nack_reason(), kLinkBudget);
  h.set_rate(500, 5, 2);
  CHECK(h.acked());
  CHECK_EQ(h.dev.rate_hz(), 500);
  h.run_until(h.board.now + 200000);
  const std::vector<SampleMsg> s = h.samples();
  CHECK(s.size() >= 45);
  bool ok = true;
  for (size_t i = 1; i < s.size(); ++i) ok &= s[i].t_us - s[i - 1].t_us == 4000;
  CHECK(ok);
  h.send(kHello);
  h.pump();
  CHECK_EQ(read_device_hello(h.last(kDeviceHello)->body.data()).rate_hz, 500);
}

TEST(device_ramp_finds_the_dead_zone) {
  // The dead-zone experiment on the test rig's motor (stiction 0.32 V, no PWM quantisation): a
  // slow open-loop ramp, 0.05 V/s from 0 V after 0.5 s, up to 0.4 V. The rotor breaks away at
  // the first tick whose voltage exceeds the stiction; the samples show it when the count first
  // moves.
  Host h;
  t::Motor motor;
  h.run_until(1000);
  h.set_rate(200, 2, 1);
  h.arm(21);
  h.set_mode(kLoopOpen, kSignalRamp, 0.0f, 0.05f, 0.5f, 0.4f);
  CHECK(h.acked());
  CHECK_EQ(h.status().signal, kSignalRamp);
  for (uint32_t t = 100000; t <= 9000000; t += 100000) {
    h.run_until(t, 50, &motor);
    h.heartbeat(21);
  }
  const std::vector<SampleMsg> s = h.samples();
  size_t k = 1;
  while (k < s.size() && s[k].count == s[0].count) ++k;
  if (!CHECK(k < s.size())) return;
  const float v_break = s[k - 1].v_applied;
  std::printf("  ramp: the count first moves at %.4f V (stiction 0.32 V)\n", v_break);
  // Past the stiction, by what the ramp adds while a creeping rotor turns its first count (about
  // 0.1 s from breakaway, 0.005 V).
  CHECK(v_break > 0.32f);
  CHECK(v_break < 0.33f);
  // The setpoint is the ramp, and it holds its end.
  CHECK_EQ(s.back().setpoint, 0.4f);
  CHECK_EQ(s.back().v_applied, 0.4f);
  CHECK(motor.w > 0.0);
}
