// Host stand-in for the Arduino "ArduinoMotorCarrier" library (MKR Motor Carrier), limited to
// what board_mkr.cpp uses. Signatures follow the library's DCMotor.h, Encoder.h and
// MotorController.h (namespace mc, objects M1, encoder1, controller).
#ifndef LOOPBOOK_SHIM_ARDUINO_MOTOR_CARRIER_H
#define LOOPBOOK_SHIM_ARDUINO_MOTOR_CARRIER_H

#include "Arduino.h"

namespace mc {

class DCMotor {
 public:
  void setDuty(int duty);  // -100..100
  void setFrequency(int frequency);
};

class Encoder {
 public:
  int getRawCount();
  void resetCounter(long value);
};

class MotorController {
 public:
  int begin();
  void ping();
  void reboot();
};

}  // namespace mc

extern mc::MotorController controller;
extern mc::DCMotor M1;
extern mc::Encoder encoder1;

// Test controls (not part of the library).
namespace shim {
int m1_duty();              // the last duty set on M1
long m1_duty_calls();       // how many times setDuty was called
long pings();               // controller.ping() calls
void set_encoder(int raw);  // what getRawCount() returns
unsigned long last_ping_ms();
}  // namespace shim

#endif
