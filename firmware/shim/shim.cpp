// Recording fakes behind Arduino.h and ArduinoMotorCarrier.h.
#include <cstdio>
#include <cstdlib>
#include <deque>

#include "Arduino.h"
#include "ArduinoMotorCarrier.h"

namespace {
uint64_t g_us = 0;
std::deque<uint8_t> g_to_sketch, g_from_sketch;
int g_duty = 0;
long g_duty_calls = 0;
long g_pings = 0;
int g_encoder = 0;
unsigned long g_last_ping_ms = 0;
}  // namespace

unsigned long millis() { return static_cast<unsigned long>(g_us / 1000u); }
unsigned long micros() { return static_cast<unsigned long>(g_us & 0xFFFFFFFFu); }
void delay(unsigned long ms) { g_us += static_cast<uint64_t>(ms) * 1000u; }

Serial_ Serial;
void Serial_::begin(unsigned long baud) {
  if (baud == 1200) {  // would reboot a real SAMD board into its bootloader
    std::fprintf(stderr, "Serial.begin(1200) on a MKR\n");
    std::abort();
  }
}
int Serial_::available() { return static_cast<int>(g_to_sketch.size()); }
int Serial_::read() {
  if (g_to_sketch.empty()) return -1;
  const int b = g_to_sketch.front();
  g_to_sketch.pop_front();
  return b;
}
int Serial_::availableForWrite() { return 63; }
size_t Serial_::write(uint8_t b) {
  g_from_sketch.push_back(b);
  return 1;
}

mc::MotorController controller;
mc::DCMotor M1;
mc::Encoder encoder1;

void mc::DCMotor::setDuty(int duty) {
  if (duty < -100 || duty > 100) {
    std::fprintf(stderr, "M1.setDuty(%d) is outside -100..100\n", duty);
    std::abort();
  }
  g_duty = duty;
  ++g_duty_calls;
}
void mc::DCMotor::setFrequency(int) {}
int mc::Encoder::getRawCount() { return g_encoder; }
void mc::Encoder::resetCounter(long value) { g_encoder = static_cast<int>(value); }
int mc::MotorController::begin() { return 1; }
void mc::MotorController::ping() {
  ++g_pings;
  g_last_ping_ms = millis();
}
void mc::MotorController::reboot() {}

namespace shim {
void set_time_us(uint64_t t) { g_us = t; }
void advance_us(uint64_t dt) { g_us += dt; }
void host_send(const uint8_t* p, size_t n) {
  for (size_t i = 0; i < n; ++i) g_to_sketch.push_back(p[i]);
}
size_t host_receive(uint8_t* out, size_t cap) {
  size_t n = 0;
  while (n < cap && !g_from_sketch.empty()) {
    out[n++] = g_from_sketch.front();
    g_from_sketch.pop_front();
  }
  return n;
}
int m1_duty() { return g_duty; }
long m1_duty_calls() { return g_duty_calls; }
long pings() { return g_pings; }
void set_encoder(int raw) { g_encoder = raw; }
unsigned long last_ping_ms() { return g_last_ping_ms; }
}  // namespace shim
