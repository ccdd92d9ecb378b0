#include "messages.h"

#include "wire.h"

namespace loopbook {

void write_nonce(uint32_t nonce, uint8_t* b) { put_u32(b, nonce); }
uint32_t read_nonce(const uint8_t* b) { return get_u32(b); }

void write_set_mode(const SetModeMsg& m, uint8_t* b) {
  b[0] = m.loop;
  b[1] = m.signal;
  for (uint8_t i = 0; i < 4; ++i) put_f32(b + 2 + 4 * i, m.p[i]);
}
SetModeMsg read_set_mode(const uint8_t* b) {
  SetModeMsg m;
  m.loop = b[0];
  m.signal = b[1];
  for (uint8_t i = 0; i < 4; ++i) m.p[i] = get_f32(b + 2 + 4 * i);
  return m;
}

void write_set_params(const SetParamsMsg& m, uint8_t* b) {
  put_f32(b + 0, m.kp);
  put_f32(b + 4, m.ki);
  put_f32(b + 8, m.kd);
  put_f32(b + 12, m.tf_s);
  put_f32(b + 16, m.ff_pos_v);
  put_f32(b + 20, m.ff_neg_v);
  put_f32(b + 24, m.vel_filter_s);
  put_f32(b + 28, m.v_limit);
  put_u16(b + 32, m.heartbeat_timeout_ms);
}
SetParamsMsg read_set_params(const uint8_t* b) {
  SetParamsMsg m;
  m.kp = get_f32(b + 0);
  m.ki = get_f32(b + 4);
  m.kd = get_f32(b + 8);
  m.tf_s = get_f32(b + 12);
  m.ff_pos_v = get_f32(b + 16);
  m.ff_neg_v = get_f32(b + 20);
  m.vel_filter_s = get_f32(b + 24);
  m.v_limit = get_f32(b + 28);
  m.heartbeat_timeout_ms = get_u16(b + 32);
  return m;
}

void write_set_rate(const SetRateMsg& m, uint8_t* b) {
  put_u16(b, m.rate_hz);
  b[2] = m.samples_per_batch;
  b[3] = m.stream_divider;
}
SetRateMsg read_set_rate(const uint8_t* b) {
  SetRateMsg m;
  m.rate_hz = get_u16(b);
  m.samples_per_batch = b[2];
  m.stream_divider = b[3];
  return m;
}

void write_device_hello(const DeviceHelloMsg& m, uint8_t* b) {
  b[0] = m.protocol;
  b[1] = m.board;
  b[2] = m.fw_major;
  b[3] = m.fw_minor;
  b[4] = m.fw_patch;
  b[5] = m.max_batch;
  put_u16(b + 6, m.rates);
  put_f32(b + 8, m.counts_per_rev);
  put_f32(b + 12, m.supply_v);
  put_f32(b + 16, m.v_max);
  put_f32(b + 20, m.kp_max);
  put_f32(b + 24, m.ki_max);
  put_f32(b + 28, m.kd_max);
  put_f32(b + 32, m.vel_ref_max_rad_s);
  put_f32(b + 36, m.pos_ref_max_rad);
  put_u32(b + 40, m.baud);
  put_u16(b + 44, m.rate_hz);
  put_u16(b + 46, m.heartbeat_timeout_ms);
}
DeviceHelloMsg read_device_hello(const uint8_t* b) {
  DeviceHelloMsg m;
  m.protocol = b[0];
  m.board = b[1];
  m.fw_major = b[2];
  m.fw_minor = b[3];
  m.fw_patch = b[4];
  m.max_batch = b[5];
  m.rates = get_u16(b + 6);
  m.counts_per_rev = get_f32(b + 8);
  m.supply_v = get_f32(b + 12);
  m.v_max = get_f32(b + 16);
  m.kp_max = get_f32(b + 20);
  m.ki_max = get_f32(b + 24);
  m.kd_max = get_f32(b + 28);
  m.vel_ref_max_rad_s = get_f32(b + 32);
  m.pos_ref_max_rad = get_f32(b + 36);
  m.baud = get_u32(b + 40);
  m.rate_hz = get_u16(b + 44);
  m.heartbeat_timeout_ms = get_u16(b + 46);
  return m;
}

void write_samples_header(const SamplesHeaderMsg& m, uint8_t* b) {
  put_u16(b, m.batch_seq);
  b[2] = m.n;
  b[3] = m.flags;
}
SamplesHeaderMsg read_samples_header(const uint8_t* b) {
  SamplesHeaderMsg m;
  m.batch_seq = get_u16(b);
  m.n = b[2];
  m.flags = b[3];
  return m;
}

void write_sample(const SampleMsg& s, uint8_t* b) {
  put_u32(b + 0, s.t_us);
  put_f32(b + 4, s.v_applied);
  put_i32(b + 8, s.count);
  put_f32(b + 12, s.velocity);
  put_f32(b + 16, s.setpoint);
}
SampleMsg read_sample(const uint8_t* b) {
  SampleMsg s;
  s.t_us = get_u32(b + 0);
  s.v_applied = get_f32(b + 4);
  s.count = get_i32(b + 8);
  s.velocity = get_f32(b + 12);
  s.setpoint = get_f32(b + 16);
  return s;
}

void write_status(const StatusMsg& m, uint8_t* b) {
  b[0] = m.armed;
  b[1] = m.loop;
  b[2] = m.signal;
  b[3] = m.disarm_reason;
  put_u32(b + 4, m.session_nonce);
  put_u32(b + 8, m.uptime_ms);
  put_u16(b + 12, m.rate_hz);
  b[14] = m.samples_per_batch;
  b[15] = m.stream_divider;
  put_u32(b + 16, m.watchdog_trips);
  put_u32(b + 20, m.stall_trips);
  put_u32(b + 24, m.rx_frames);
  put_u32(b + 28, m.rx_crc_errors);
  put_u32(b + 32, m.rx_framing_errors);
  put_u32(b + 36, m.rx_oversize);
  put_u32(b + 40, m.rx_seq_gaps);
  put_u32(b + 44, m.nacks_sent);
  put_u32(b + 48, m.tx_overruns);
  put_u32(b + 52, m.loop_overruns);
  put_u16(b + 56, m.jitter_max_us);
  put_u16(b + 58, m.exec_max_us);
}
StatusMsg read_status(const uint8_t* b) {
  StatusMsg m;
  m.armed = b[0];
  m.loop = b[1];
  m.signal = b[2];
  m.disarm_reason = b[3];
  m.session_nonce = get_u32(b + 4);
  m.uptime_ms = get_u32(b + 8);
  m.rate_hz = get_u16(b + 12);
  m.samples_per_batch = b[14];
  m.stream_divider = b[15];
  m.watchdog_trips = get_u32(b + 16);
  m.stall_trips = get_u32(b + 20);
  m.rx_frames = get_u32(b + 24);
  m.rx_crc_errors = get_u32(b + 28);
  m.rx_framing_errors = get_u32(b + 32);
  m.rx_oversize = get_u32(b + 36);
  m.rx_seq_gaps = get_u32(b + 40);
  m.nacks_sent = get_u32(b + 44);
  m.tx_overruns = get_u32(b + 48);
  m.loop_overruns = get_u32(b + 52);
  m.jitter_max_us = get_u16(b + 56);
  m.exec_max_us = get_u16(b + 58);
  return m;
}

void write_ack(const AckMsg& m, uint8_t* b) {
  put_u16(b, m.seq);
  b[2] = m.type;
}
AckMsg read_ack(const uint8_t* b) {
  AckMsg m;
  m.seq = get_u16(b);
  m.type = b[2];
  return m;
}

void write_nack(const NackMsg& m, uint8_t* b) {
  put_u16(b, m.seq);
  b[2] = m.type;
  b[3] = m.reason;
  b[4] = m.field;
}
NackMsg read_nack(const uint8_t* b) {
  NackMsg m;
  m.seq = get_u16(b);
  m.type = b[2];
  m.reason = b[3];
  m.field = b[4];
  return m;
}

}  // namespace loopbook
