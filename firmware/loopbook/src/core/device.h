// The bench device: everything the firmware does, with no Arduino include.
//
// A board file owns the hardware and calls, from its main loop:
//
//   while (a byte b arrived) device.receive(b);
//   device.service();                        // watchdog, control tick when due, status timer
//   while (the UART has room && device.tx_pending()) write(device.tx_pop());
//
// and implements the Board interface (clock, encoder, bridge). The protocol is docs/protocol.md;
// the controller docs/pid.md. Nothing here blocks, allocates, or trusts a byte from the wire.
#ifndef LOOPBOOK_CORE_DEVICE_H
#define LOOPBOOK_CORE_DEVICE_H

#include <stdint.h>

#include "cobs.h"
#include "messages.h"
#include "pid.h"
#include "protocol.h"
#include "safety.h"
#include "scheduler.h"
#include "signal.h"
#include "velocity.h"

namespace loopbook {

// What the rig is: the numbers a board file takes from config.h.
struct DeviceConfig {
  uint8_t board;             // proto::BoardCode
  const char* board_name;    // for the text mode, e.g. "uno-hbridge"
  float counts_per_rev;      // quadrature counts per output revolution
  float supply_v;            // motor supply
  float v_max;               // hard limit of |applied V|, <= supply_v
  float kp_max, ki_max, kd_max;
  float vel_ref_max_rad_s;   // largest |r| in the velocity loop
  float pos_ref_max_rad;     // largest |r| in the position loop
  float stall_threshold_v;   // |V| above this with no encoder motion for 1 s disarms
  uint32_t baud;             // UART baud, 0 for native USB
  uint16_t rates;            // supported loop rates (proto rate bits)
  uint8_t max_batch;         // 1..12
};

class Board {
 public:
  virtual uint32_t micros() = 0;
  virtual int32_t encoder_count() = 0;
  // Drives the bridge with v_applied volts (|v| <= v_max, sign = direction); enabled == false
  // means PWM 0 and the bridge disabled.
  virtual void drive(float v_applied, bool enabled) = 0;

 protected:
  ~Board() {}
};

class Device {
 public:
  Device(const DeviceConfig& cfg, Board& board);
  // Boot: disarmed, PWM 0, bridge disabled. Call once from setup().
  void begin();
  // One received byte (binary frames and the optional text lines of section 10).
  void receive(uint8_t b);
  // Call on every pass of the main loop.
  void service();
  // Outgoing bytes, in order.
  uint16_t tx_pending() const;
  uint8_t tx_pop();

  // Introspection, for tests and board files.
  bool armed() const { return armed_; }
  float v_applied() const { return v_applied_; }
  uint8_t loop() const { return loop_; }
  uint16_t rate_hz() const { return rate_hz_; }
  const SetParamsMsg& params() const { return params_; }
  StatusMsg status() const;

 private:
  void on_frame();
  void handle(uint8_t type, uint16_t seq, const uint8_t* body);
  void on_arm(uint16_t seq, uint32_t nonce);
  void on_heartbeat(uint16_t seq, uint32_t nonce);
  void on_set_mode(uint16_t seq, const SetModeMsg& m);
  void on_set_params(uint16_t seq, const SetParamsMsg& m);
  void on_set_rate(uint16_t seq, const SetRateMsg& m);
  void on_text();
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  void text_reply(uint8_t c);

  void tick(uint32_t now_us);
  void disarm(uint8_t reason);
  void select_idle();
  void apply_gains();
  void configure_rate();
  void add_sample(uint32_t t_us, float v, int32_t count, float w, float r, bool clamped);
  void flush_batch();

  void ack(uint8_t type, uint16_t seq);
  void nack(uint8_t type, uint16_t seq, uint8_t reason, uint8_t field);
  void send_hello();
  void send_status();
  bool send_frame(uint8_t type, const uint8_t* body, uint8_t len);
  void text_out(const char* s);

  const DeviceConfig& cfg_;
  Board& board_;

  // Receiving.
  uint8_t rx_buf_[proto::kHeaderLen + proto::kLenSetParams + proto::kCrcLen];
  FrameReader reader_;
  bool has_host_seq_;
  uint16_t host_seq_;
  uint8_t text_first_;  // first byte of the current line
  uint8_t text_len_;     // its length so far (saturating)
  bool text_ok_;

  // Session and mode.
  bool armed_;
  uint32_t nonce_;
  uint8_t disarm_reason_;
  uint8_t loop_;
  SignalSpec spec_;
  SignalGenerator gen_;
  Pid pid_;
  VelocityEstimator vel_;
  bool vel_reset_;
  SetParamsMsg params_;
  int32_t zero_offset_;
  float rad_per_count_;
  float v_applied_;

  // Timing.
  Scheduler sched_;
  HeartbeatWatchdog wd_;
  StallGuard stall_;
  uint16_t rate_hz_;
  uint32_t ts_us_;
  bool started_;
  uint32_t last_now_us_;
  uint32_t uptime_ms_;
  uint32_t uptime_rem_us_;
  uint32_t last_status_us_;

  // Streaming.
  uint8_t batch_size_;
  uint8_t divider_;
  uint8_t divider_count_;
  uint8_t batch_body_[proto::kSamplesHeaderLen + proto::kSampleLen * proto::kMaxSamplesPerBatch];
  uint8_t batch_n_;
  uint8_t batch_flags_;
  uint16_t batch_seq_;
  bool dropped_;
  uint32_t sample_end_;  // tx_pushed_ just after the last sample frame entered the ring

  // Transmitting: one FIFO of whole encoded frames (and text lines), in the order they were
  // made, so that the sequence numbers leave in order. It holds the largest Samples frame plus
  // the control traffic.
  static const uint16_t kTxRing = 400;
  uint8_t tx_[kTxRing];
  uint16_t tx_head_, tx_len_;
  uint32_t tx_pushed_, tx_popped_;  // bytes ever pushed and popped (wrapping)
  uint16_t tx_seq_;

  // Counters (Status).
  uint32_t watchdog_trips_, stall_trips_, rx_frames_, rx_crc_, rx_framing_, rx_oversize_, rx_seq_gaps_,
      nacks_sent_, tx_overruns_, tx_dropped_;
};

}  // namespace loopbook

#endif
