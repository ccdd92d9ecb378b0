#include "device.h"

#include "crc16.h"
#include "numeric.h"
#include "textfmt.h"
#include "version.h"
#include "wire.h"

namespace loopbook {

using namespace proto;

static const float kTwoPi = 6.283185307179586f;

static const uint8_t kTextMax = 64;  // longest text line (section 10)

Device::Device(const DeviceConfig& cfg, Board& board)
    : cfg_(cfg), board_(board), reader_(rx_buf_, sizeof rx_buf_), has_host_seq_(false), host_seq_(0),
      text_first_(0), text_len_(0), text_ok_(true), armed_(false), nonce_(0), disarm_reason_(kDisarmNone), loop_(kLoopOpen),
      vel_reset_(true), zero_offset_(0), rad_per_count_(kTwoPi / cfg.counts_per_rev), v_applied_(0.0f), rate_hz_(kDefaultRateHz), ts_us_(5000),
      started_(false), last_now_us_(0), uptime_ms_(0), uptime_rem_us_(0), last_status_us_(0), batch_size_(kDefaultBatch),
      divider_(0), divider_count_(0), batch_n_(0), batch_flags_(0), batch_seq_(0), dropped_(false),
      sample_end_(0), tx_head_(0), tx_len_(0), tx_pushed_(0), tx_popped_(0), tx_seq_(0), watchdog_trips_(0), stall_trips_(0),
      rx_frames_(0), rx_crc_(0), rx_framing_(0), rx_oversize_(0), rx_seq_gaps_(0), nacks_sent_(0),
      tx_overruns_(0), tx_dropped_(0) {
  // Boot defaults of section 5.3.
  params_.kp = params_.ki = params_.kd = params_.tf_s = 0.0f;
  params_.ff_pos_v = params_.ff_neg_v = 0.0f;
  params_.vel_filter_s = 0.05f;
  params_.v_limit = cfg_.v_max;
  params_.heartbeat_timeout_ms = kDefaultHeartbeatMs;
  select_idle();
}

void Device::begin() {
  board_.drive(0.0f, false);
  v_applied_ = 0.0f;
  rad_per_count_ = kTwoPi / cfg_.counts_per_rev;
  wd_.set_timeout_us(static_cast<uint32_t>(params_.heartbeat_timeout_ms) * 1000u);
  stall_.configure(cfg_.stall_threshold_v, kStallTimeUs);
  configure_rate();
}

// ---------------------------------------------------------------------------------------------
// Receiving

static bool is_letter(uint8_t c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

void Device::receive(uint8_t b) {
  // Text mode (section 10). A line is everything since the last frame boundary (a 0x00 or the end
  // of the previous text line). On a '\n' it is taken as text only if it starts with a letter,
  // holds only printable bytes and at most 64 of them; otherwise the '\n' (0x0A) is an ordinary
  // byte of a binary frame. A binary frame never qualifies: its second byte is the protocol
  // version, 0x01.
  if (b == '\n' && text_ok_ && text_len_ > 0 && text_len_ <= kTextMax && is_letter(text_first_)) {
    on_text();
    text_len_ = 0;
    reader_.reset();  // those bytes were text, not a frame
    return;
  }
  if (b == 0) {
    text_len_ = 0;
    text_ok_ = true;
  } else if (b != '\r') {
    if (b < 0x20 || b > 0x7E) text_ok_ = false;
    if (text_len_ == 0) text_first_ = b;
    if (text_len_ < 0xFF) ++text_len_;
  }

  switch (reader_.push(b)) {
    case kFrameNone:
      return;
    case kFrameOversize:
      ++rx_oversize_;
      return;
    case kFrameCobs:
    case kFrameShort:
      ++rx_framing_;
      return;
    case kFrameCrc:
      ++rx_crc_;
      return;
    case kFrameOk:
      ++rx_frames_;
      on_frame();
      return;
  }
}

void Device::on_frame() {
  const uint8_t type = reader_.type();
  const uint16_t seq = reader_.seq();
  // Check 5: version.
  if (reader_.version() != kVersion) {
    nack(type, seq, kUnsupportedVersion, kNoField);
    return;
  }
  // Check 6: the host's sequence numbers (section 2.3).
  if (has_host_seq_) {
    const uint16_t d = static_cast<uint16_t>(seq - host_seq_ - 1u);
    if (d >= 1 && d < 32768u) rx_seq_gaps_ += d;
  }
  has_host_seq_ = true;
  host_seq_ = seq;
  // Check 7: a command type.
  if (!is_command(type)) {
    nack(type, seq, kUnknownType, kNoField);
    return;
  }
  // Check 8: the body length of that type.
  if (reader_.body_len() != static_cast<uint16_t>(body_len(type)) || !reader_.body_stored()) {
    nack(type, seq, kBadLength, kNoField);
    return;
  }
  handle(type, seq, reader_.body());
}

void Device::handle(uint8_t type, uint16_t seq, const uint8_t* body) {
  switch (type) {
    case kHello:
      send_hello();
      return;
    case kGetStatus:
      send_status();
      return;
    case kArm:
      on_arm(seq, read_nonce(body));
      return;
    case kHeartbeat:
      on_heartbeat(seq, read_nonce(body));
      return;
    case kDisarm:
      ack(type, seq);
      if (armed_) disarm(kDisarmHost);
      return;
    case kStop:
      if (armed_) select_idle();
      ack(type, seq);
      return;
    case kZeroEncoder:
      if (armed_) {
        nack(type, seq, kNotDisarmed, kNoField);
        return;
      }
      zero_offset_ = board_.encoder_count();
      vel_reset_ = true;
      ack(type, seq);
      return;
    case kSetMode: {
      const SetModeMsg m = read_set_mode(body);
      // Check 9: enum codes.
      if (m.loop >= kLoopCount) {
        nack(type, seq, kBadEnum, kFieldLoop);
        return;
      }
      if (m.signal >= kSignalCount) {
        nack(type, seq, kBadEnum, kFieldSignal);
        return;
      }
      on_set_mode(seq, m);
      return;
    }
    case kSetParams:
      on_set_params(seq, read_set_params(body));
      return;
    case kSetRate:
      on_set_rate(seq, read_set_rate(body));
      return;
    default:
      nack(type, seq, kUnknownType, kNoField);
      return;
  }
}

void Device::on_arm(uint16_t seq, uint32_t nonce) {
  if (nonce == 0) {
    nack(kArm, seq, kOutOfRange, kFieldNonce);
    return;
  }
  if (armed_) {
    if (nonce == nonce_) {
      ack(kArm, seq);
    } else {
      nack(kArm, seq, kAlreadyArmed, kFieldNonce);
    }
    return;
  }
  armed_ = true;
  nonce_ = nonce;
  select_idle();  // arming selects open-loop 0 V; motion needs a SetMode
  vel_reset_ = true;
  stall_.reset();
  wd_.feed(board_.micros());
  ack(kArm, seq);
  send_status();
}

void Device::on_heartbeat(uint16_t seq, uint32_t nonce) {
  if (armed_) {
    if (nonce != nonce_) {
      nack(kHeartbeat, seq, kWrongSession, kFieldNonce);
      return;
    }
    wd_.feed(board_.micros());
  }
  ack(kHeartbeat, seq);
}

void Device::on_set_mode(uint16_t seq, const SetModeMsg& m) {
  SignalSpec s;
  s.kind = m.signal;
  for (uint8_t i = 0; i < 4; ++i) s.p[i] = m.p[i];
  const float bound = m.loop == kLoopOpen ? params_.v_limit
                      : m.loop == kLoopVelocity ? cfg_.vel_ref_max_rad_s
                                                : cfg_.pos_ref_max_rad;
  const Verdict v = signal_check(s, bound, rate_hz_);
  if (v.reason != 0) {
    nack(kSetMode, seq, v.reason, v.field);
    return;
  }
  if (!armed_) {
    nack(kSetMode, seq, kNotArmed, kNoField);
    return;
  }
  loop_ = m.loop;
  spec_ = s;
  gen_.start(spec_, ts_us_);
  pid_.reset();
  apply_gains();
  stall_.reset();
  ack(kSetMode, seq);
}

void Device::on_set_params(uint16_t seq, const SetParamsMsg& m) {
  const float f[8] = {m.kp, m.ki, m.kd, m.tf_s, m.ff_pos_v, m.ff_neg_v, m.vel_filter_s, m.v_limit};
  for (uint8_t i = 0; i < 8; ++i) {
    if (!is_finite(f[i])) {
      nack(kSetParams, seq, kNotFinite, i);
      return;
    }
  }
  // The feed-forwards are bounded by the v_limit of this message (all fields apply together).
  const float hi[8] = {cfg_.kp_max, cfg_.ki_max, cfg_.kd_max, 1.0f, m.v_limit, m.v_limit, 1.0f, cfg_.v_max};
  for (uint8_t i = 0; i < 8; ++i) {
    if (f[i] < 0.0f || f[i] > hi[i]) {
      nack(kSetParams, seq, kOutOfRange, i);
      return;
    }
  }
  if (!(m.v_limit > 0.0f)) {
    nack(kSetParams, seq, kOutOfRange, kFieldVLimit);
    return;
  }
  if (m.heartbeat_timeout_ms < kMinHeartbeatMs || m.heartbeat_timeout_ms > kMaxHeartbeatMs) {
    nack(kSetParams, seq, kOutOfRange, kFieldHeartbeat);
    return;
  }
  params_ = m;
  wd_.set_timeout_us(static_cast<uint32_t>(m.heartbeat_timeout_ms) * 1000u);
  vel_.configure(cfg_.counts_per_rev, params_.vel_filter_s, static_cast<float>(ts_us_) * 1.0e-6f);
  apply_gains();  // the controller state is kept
  ack(kSetParams, seq);
}

void Device::on_set_rate(uint16_t seq, const SetRateMsg& m) {
  if ((rate_bit(m.rate_hz) & cfg_.rates) == 0) {
    nack(kSetRate, seq, kUnsupportedRate, kFieldRate);
    return;
  }
  if (m.samples_per_batch < 1 || m.samples_per_batch > cfg_.max_batch) {
    nack(kSetRate, seq, kOutOfRange, kFieldBatch);
    return;
  }
  if (cfg_.baud != 0 && m.stream_divider != 0) {
    const uint64_t need = 40ull * m.rate_hz * (12ull + 20ull * m.samples_per_batch);
    const uint64_t have = 3ull * cfg_.baud * m.samples_per_batch * m.stream_divider;
    if (need > have) {
      nack(kSetRate, seq, kLinkBudget, kNoField);
      return;
    }
  }
  if (m.rate_hz != rate_hz_ && armed_) {
    nack(kSetRate, seq, kNotDisarmed, kFieldRate);
    return;
  }
  if (batch_n_ > 0) flush_batch();  // never drop the samples already taken
  batch_size_ = m.samples_per_batch;
  divider_ = m.stream_divider;
  divider_count_ = 0;
  if (m.rate_hz != rate_hz_) {
    rate_hz_ = m.rate_hz;
    configure_rate();
  }
  ack(kSetRate, seq);
}

// ---------------------------------------------------------------------------------------------
// Text mode

void Device::on_text() {
  // The action first, the reply in its own frame: the text buffer and a Status frame never share
  // the stack (2 KB of RAM on an Uno).
  const uint8_t c = text_len_ == 1 ? text_first_ : 0;
  if (c == 'd' && armed_) disarm(kDisarmHost);
  if (c == 'x' && armed_) select_idle();
  text_reply(c);
}

void Device::text_reply(uint8_t c) {
  TextBuf t;
  if (c == 'h') {
    t.str("loopbook protocol=");
    t.u32(kVersion);
    t.str(" firmware=");
    t.u32(LOOPBOOK_FW_MAJOR);
    t.chr('.');
    t.u32(LOOPBOOK_FW_MINOR);
    t.chr('.');
    t.u32(LOOPBOOK_FW_PATCH);
    t.str(" board=");
    t.str(cfg_.board_name);
    t.str(" cpr=");
    t.fixed(cfg_.counts_per_rev, 2);
    t.str(" supply=");
    t.fixed(cfg_.supply_v, 2);
  } else if (c == 's') {
    t.str("armed=");
    t.u32(armed_ ? 1 : 0);
    t.str(" loop=");
    t.u32(loop_);
    t.str(" signal=");
    t.u32(spec_.kind);
    t.str(" wd=");
    t.u32(watchdog_trips_);
    t.str(" crc=");
    t.u32(rx_crc_);
    t.str(" overruns=");
    t.u32(sched_.overruns());
    t.str(" jitter_us=");
    t.u32(sched_.jitter_max_us());
  } else if (c == 'd' || c == 'x') {
    t.str("ok");
  } else {
    t.str("? h s d x");
  }
  t.str("\r\n");
  text_out(t.c_str());
}

// ---------------------------------------------------------------------------------------------
// Control

void Device::select_idle() {
  loop_ = kLoopOpen;
  spec_.kind = kSignalConstant;
  spec_.p[0] = spec_.p[1] = spec_.p[2] = spec_.p[3] = 0.0f;
  gen_.start(spec_, ts_us_);
  pid_.reset();
  apply_gains();
  stall_.reset();
}

void Device::apply_gains() {
  PidGains g;
  g.kp = params_.kp;
  g.ki = loop_ == kLoopVelocity ? params_.ki : 0.0f;  // velocity: P/PI
  g.kd = loop_ == kLoopPosition ? params_.kd : 0.0f;  // position: P/PD
  g.tf = params_.tf_s;
  g.ts = static_cast<float>(ts_us_) * 1.0e-6f;
  g.u_min = -params_.v_limit;
  g.u_max = params_.v_limit;
  pid_.set_gains(g);
}

void Device::configure_rate() {
  ts_us_ = 1000000u / rate_hz_;
  vel_.configure(cfg_.counts_per_rev, params_.vel_filter_s, static_cast<float>(ts_us_) * 1.0e-6f);
  vel_reset_ = true;
  gen_.start(spec_, ts_us_);
  apply_gains();
  sched_.start(board_.micros(), ts_us_);
}

void Device::disarm(uint8_t reason) {
  board_.drive(0.0f, false);  // at once, before anything else
  v_applied_ = 0.0f;
  armed_ = false;
  nonce_ = 0;
  disarm_reason_ = reason;
  select_idle();
  send_status();
}

void Device::service() {
  const uint32_t now = board_.micros();
  if (!started_) {
    started_ = true;
    last_now_us_ = now;
    last_status_us_ = now;
    sched_.start(now, ts_us_);
    send_hello();  // once per boot, seq 0
  }
  // Uptime without 64-bit arithmetic: a loop pass takes far less than 1 ms, so this loop runs at
  // most once or twice.
  uptime_rem_us_ += now - last_now_us_;
  last_now_us_ = now;
  while (uptime_rem_us_ >= 1000u) {
    uptime_rem_us_ -= 1000u;
    ++uptime_ms_;
  }

  if (armed_ && wd_.expired(now)) {
    ++watchdog_trips_;
    disarm(kDisarmWatchdog);
  }
  if (sched_.due(now)) {
    tick(now);
    sched_.finished(board_.micros());
    // The periodic Status right after a tick, where it has the most time before the next one
    // (encoding it takes a few hundred microseconds on an 8-bit board).
    if (now - last_status_us_ >= kStatusPeriodUs) {
      last_status_us_ = now;
      send_status();
    }
  }
}

void Device::tick(uint32_t now_us) {
  const int32_t count =
      static_cast<int32_t>(static_cast<uint32_t>(board_.encoder_count()) - static_cast<uint32_t>(zero_offset_));
  if (vel_reset_) {
    vel_.reset();
    vel_reset_ = false;
  }
  const float w = vel_.update(count);
  float r = 0.0f, v = 0.0f;
  bool clamped = false;
  if (armed_) {
    r = gen_.next();
    float u;
    if (loop_ == kLoopVelocity) {
      u = pid_.update(r, w);
    } else if (loop_ == kLoopPosition) {
      u = pid_.update(r, static_cast<float>(count) * rad_per_count_);
    } else {
      u = r;
    }
    clamped = loop_ != kLoopOpen && pid_.saturated();
    // Coulomb friction feed-forward, then the limit (section 5.2).
    if (u > 0.0f) {
      v = u + params_.ff_pos_v;
    } else if (u < 0.0f) {
      v = u - params_.ff_neg_v;
    }
    const float lim = params_.v_limit;
    if (v > lim || v < -lim) {
      v = clamp(v, -lim, lim);
      clamped = true;
    }
    if (!is_finite(v)) {  // cannot happen with checked inputs; never drive a NaN
      disarm(kDisarmFault);
      v = 0.0f;
      r = 0.0f;
    } else if (stall_.update(now_us, v, count)) {
      ++stall_trips_;
      disarm(kDisarmStall);
      v = 0.0f;
      r = 0.0f;
    }
  }
  v_applied_ = v;
  board_.drive(v, armed_);
  if (divider_ != 0 && ++divider_count_ >= divider_) {
    divider_count_ = 0;
    add_sample(now_us, v, count, w, r, clamped);
  }
}

// ---------------------------------------------------------------------------------------------
// Streaming

void Device::add_sample(uint32_t t_us, float v, int32_t count, float w, float r, bool clamped) {
  SampleMsg s;
  s.t_us = t_us;
  s.v_applied = v;
  s.count = count;
  s.velocity = is_finite(w) ? w : 0.0f;
  s.setpoint = is_finite(r) ? r : 0.0f;
  write_sample(s, batch_body_ + kSamplesHeaderLen + kSampleLen * batch_n_);
  ++batch_n_;
  if (clamped) batch_flags_ |= kFlagClamped;
  if (armed_) {
    batch_flags_ |= kFlagArmed;
  } else {
    batch_flags_ &= static_cast<uint8_t>(~kFlagArmed);
  }
  if (batch_n_ >= batch_size_) flush_batch();
}

void Device::flush_batch() {
  if (batch_n_ == 0) return;
  SamplesHeaderMsg h;
  h.batch_seq = batch_seq_++;
  h.n = batch_n_;
  h.flags = batch_flags_;
  const uint8_t len = static_cast<uint8_t>(kSamplesHeaderLen + kSampleLen * batch_n_);
  batch_n_ = 0;
  batch_flags_ = 0;
  if (static_cast<int32_t>(sample_end_ - tx_popped_) > 0) {
    // The previous batch is still on its way: drop this one (section 9), say so in the next.
    ++tx_overruns_;
    dropped_ = true;
    return;
  }
  if (dropped_) h.flags |= kFlagDropped;
  write_samples_header(h, batch_body_);
  if (!send_frame(kSamples, batch_body_, len)) {
    ++tx_overruns_;  // no room behind the control traffic: the same as a busy link
    dropped_ = true;
    return;
  }
  dropped_ = false;
  sample_end_ = tx_pushed_;
}

// ---------------------------------------------------------------------------------------------
// Transmitting

bool Device::send_frame(uint8_t type, const uint8_t* body, uint8_t len) {
  uint16_t at = static_cast<uint16_t>(tx_head_ + tx_len_);
  if (at >= kTxRing) at = static_cast<uint16_t>(at - kTxRing);
  const size_t n = encode_frame_ring(tx_, kTxRing, at, static_cast<size_t>(kTxRing - tx_len_), kVersion, type,
                                     tx_seq_, body, len);
  if (n == 0) {  // no room: nothing was committed
    ++tx_dropped_;
    return false;
  }
  tx_len_ = static_cast<uint16_t>(tx_len_ + n);
  tx_pushed_ += static_cast<uint32_t>(n);
  ++tx_seq_;
  return true;
}

void Device::text_out(const char* s) {
  uint16_t n = 0;
  while (s[n] != 0 && n < 255) ++n;
  if (n > kTxRing - tx_len_) {
    ++tx_dropped_;
    return;
  }
  for (uint16_t i = 0; i < n; ++i) {
    uint16_t at = static_cast<uint16_t>(tx_head_ + tx_len_);
    if (at >= kTxRing) at = static_cast<uint16_t>(at - kTxRing);
    tx_[at] = static_cast<uint8_t>(s[i]);
    ++tx_len_;
  }
  tx_pushed_ += n;
}

void Device::ack(uint8_t type, uint16_t seq) {
  AckMsg a = {seq, type};
  uint8_t body[kLenAck];
  write_ack(a, body);
  send_frame(kAck, body, sizeof body);
}

void Device::nack(uint8_t type, uint16_t seq, uint8_t reason, uint8_t field) {
  ++nacks_sent_;
  NackMsg m = {seq, type, reason, field};
  uint8_t body[kLenNack];
  write_nack(m, body);
  send_frame(kNack, body, sizeof body);
}

void Device::send_hello() {
  DeviceHelloMsg h;
  h.protocol = kVersion;
  h.board = cfg_.board;
  h.fw_major = LOOPBOOK_FW_MAJOR;
  h.fw_minor = LOOPBOOK_FW_MINOR;
  h.fw_patch = LOOPBOOK_FW_PATCH;
  h.max_batch = cfg_.max_batch;
  h.rates = cfg_.rates;
  h.counts_per_rev = cfg_.counts_per_rev;
  h.supply_v = cfg_.supply_v;
  h.v_max = cfg_.v_max;
  h.kp_max = cfg_.kp_max;
  h.ki_max = cfg_.ki_max;
  h.kd_max = cfg_.kd_max;
  h.vel_ref_max_rad_s = cfg_.vel_ref_max_rad_s;
  h.pos_ref_max_rad = cfg_.pos_ref_max_rad;
  h.baud = cfg_.baud;
  h.rate_hz = rate_hz_;
  h.heartbeat_timeout_ms = params_.heartbeat_timeout_ms;
  uint8_t body[kLenDeviceHello];
  write_device_hello(h, body);
  send_frame(kDeviceHello, body, sizeof body);
}

StatusMsg Device::status() const {
  StatusMsg s;
  s.armed = armed_ ? 1 : 0;
  s.loop = loop_;
  s.signal = spec_.kind;
  s.disarm_reason = disarm_reason_;
  s.session_nonce = nonce_;
  s.uptime_ms = uptime_ms_;
  s.rate_hz = rate_hz_;
  s.samples_per_batch = batch_size_;
  s.stream_divider = divider_;
  s.watchdog_trips = watchdog_trips_;
  s.stall_trips = stall_trips_;
  s.rx_frames = rx_frames_;
  s.rx_crc_errors = rx_crc_;
  s.rx_framing_errors = rx_framing_;
  s.rx_oversize = rx_oversize_;
  s.rx_seq_gaps = rx_seq_gaps_;
  s.nacks_sent = nacks_sent_;
  s.tx_overruns = tx_overruns_;
  s.loop_overruns = sched_.overruns();
  s.jitter_max_us = sched_.jitter_max_us();
  s.exec_max_us = sched_.exec_max_us();
  return s;
}

void Device::send_status() {
  uint8_t body[kLenStatus];
  write_status(status(), body);
  send_frame(kStatus, body, sizeof body);
  sched_.reset_stats();
}

uint16_t Device::tx_pending() const { return tx_len_; }

uint8_t Device::tx_pop() {
  if (tx_len_ == 0) return 0;
  const uint8_t b = tx_[tx_head_];
  tx_head_ = static_cast<uint16_t>(tx_head_ + 1u >= kTxRing ? 0u : tx_head_ + 1u);
  --tx_len_;
  ++tx_popped_;
  return b;
}

}  // namespace loopbook
