// A small host stand-in for the parts of the Arduino core API that board_mkr.cpp uses, so that
// the MKR board file compiles and runs on the build machine (no SAMD21 core is packaged there).
// Signatures follow ArduinoCore-samd; behaviour is a recording fake driven by mkr_smoke.cpp.
#ifndef LOOPBOOK_SHIM_ARDUINO_H
#define LOOPBOOK_SHIM_ARDUINO_H

#include <stddef.h>
#include <stdint.h>

unsigned long millis();
unsigned long micros();
void delay(unsigned long ms);

// The USB CDC serial port of the MKR (SerialUSB, also named Serial).
class Serial_ {
 public:
  void begin(unsigned long baud);
  int available();
  int read();
  int availableForWrite();
  size_t write(uint8_t b);
  explicit operator bool() { return true; }
};
extern Serial_ Serial;

// Test controls (not part of the Arduino API).
namespace shim {
void set_time_us(uint64_t t);
void advance_us(uint64_t dt);
void host_send(const uint8_t* p, size_t n);  // bytes the host writes to the port
size_t host_receive(uint8_t* out, size_t cap);  // bytes the sketch wrote
}  // namespace shim

#endif
