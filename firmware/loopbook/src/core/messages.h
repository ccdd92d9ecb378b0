// Message bodies of docs/protocol.md section 5, as plain structs with explicit little-endian
// (de)serialisation. write_*() fill exactly the layout's bytes; read_*() take a body whose length
// the caller has already checked against proto::body_len().
#ifndef LOOPBOOK_CORE_MESSAGES_H
#define LOOPBOOK_CORE_MESSAGES_H

#include <stdint.h>

#include "protocol.h"

namespace loopbook {

struct SetModeMsg {
  uint8_t loop;
  uint8_t signal;
  float p[4];
};

struct SetParamsMsg {
  float kp, ki, kd, tf_s, ff_pos_v, ff_neg_v, vel_filter_s, v_limit;
  uint16_t heartbeat_timeout_ms;
};

struct SetRateMsg {
  uint16_t rate_hz;
  uint8_t samples_per_batch;
  uint8_t stream_divider;
};

struct DeviceHelloMsg {
  uint8_t protocol, board, fw_major, fw_minor, fw_patch, max_batch;
  uint16_t rates;
  float counts_per_rev, supply_v, v_max, kp_max, ki_max, kd_max, vel_ref_max_rad_s, pos_ref_max_rad;
  uint32_t baud;
  uint16_t rate_hz;
  uint16_t heartbeat_timeout_ms;
};

struct SampleMsg {
  uint32_t t_us;
  float v_applied;
  int32_t count;
  float velocity;
  float setpoint;
};

struct SamplesHeaderMsg {
  uint16_t batch_seq;
  uint8_t n;
  uint8_t flags;
};

struct StatusMsg {
  uint8_t armed, loop, signal, disarm_reason;
  uint32_t session_nonce, uptime_ms;
  uint16_t rate_hz;
  uint8_t samples_per_batch, stream_divider;
  uint32_t watchdog_trips, stall_trips, rx_frames, rx_crc_errors, rx_framing_errors, rx_oversize,
      rx_seq_gaps, nacks_sent, tx_overruns, loop_overruns;
  uint16_t jitter_max_us, exec_max_us;
};

struct AckMsg {
  uint16_t seq;
  uint8_t type;
};

struct NackMsg {
  uint16_t seq;
  uint8_t type;
  uint8_t reason;
  uint8_t field;
};

void write_nonce(uint32_t nonce, uint8_t* body);
uint32_t read_nonce(const uint8_t* body);
void write_set_mode(const SetModeMsg& m, uint8_t* body);
SetModeMsg read_set_mode(const uint8_t* body);
void write_set_params(const SetParamsMsg& m, uint8_t* body);
SetParamsMsg read_set_params(const uint8_t* body);
void write_set_rate(const SetRateMsg& m, uint8_t* body);
SetRateMsg read_set_rate(const uint8_t* body);
void write_device_hello(const DeviceHelloMsg& m, uint8_t* body);
DeviceHelloMsg read_device_hello(const uint8_t* body);
void write_samples_header(const SamplesHeaderMsg& m, uint8_t* body);
SamplesHeaderMsg read_samples_header(const uint8_t* body);
void write_sample(const SampleMsg& s, uint8_t* at);
SampleMsg read_sample(const uint8_t* at);
void write_status(const StatusMsg& m, uint8_t* body);
StatusMsg read_status(const uint8_t* body);
void write_ack(const AckMsg& m, uint8_t* body);
AckMsg read_ack(const uint8_t* body);
void write_nack(const NackMsg& m, uint8_t* body);
NackMsg read_nack(const uint8_t* body);

}  // namespace loopbook

#endif
