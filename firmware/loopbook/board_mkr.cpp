// HexaMotor rig: Arduino MKR Zero on the MKR Motor Carrier (library "ArduinoMotorCarrier" in the
// IDE's Library Manager). Motor M1, encoder 1, 12 V supply. Numbers are in config.h.
#if defined(ARDUINO_ARCH_SAMD)

#include <Arduino.h>
#include <ArduinoMotorCarrier.h>

#include "board.h"
#include "config.h"
#include "src/core/device.h"

namespace {

class MotorCarrierBoard : public loopbook::Board {
 public:
  uint32_t micros() override { return static_cast<uint32_t>(::micros()); }
  int32_t encoder_count() override { return static_cast<int32_t>(encoder1.getRawCount()); }
  // The carrier takes a duty in percent, -100..100 (a resolution of 0.12 V at 12 V).
  void drive(float v, bool enabled) override {
    int duty = 0;
    if (enabled) {
      const float d = v / LOOPBOOK_SUPPLY_V * 100.0f;
      duty = static_cast<int>(d >= 0.0f ? d + 0.5f : d - 0.5f);
      if (duty > 100) duty = 100;
      if (duty < -100) duty = -100;
    }
    if (duty != last_duty_) {  // each call is an I2C transfer
      M1.setDuty(duty);
      last_duty_ = duty;
    }
  }
  void force_zero() {
    M1.setDuty(0);
    last_duty_ = 0;
  }

 private:
  int last_duty_ = 0;
};

const loopbook::DeviceConfig kConfig = {
    loopbook::proto::kBoardHexaMotor,
    "hexamotor",
    LOOPBOOK_COUNTS_PER_REV,
    LOOPBOOK_SUPPLY_V,
    LOOPBOOK_V_MAX,
    LOOPBOOK_KP_MAX,
    LOOPBOOK_KI_MAX,
    LOOPBOOK_KD_MAX,
    LOOPBOOK_VEL_REF_MAX_RAD_S,
    LOOPBOOK_POS_REF_MAX_RAD,
    LOOPBOOK_STALL_V,
    0,  // native USB: the baud setting is ignored
    LOOPBOOK_RATES_MKR,
    LOOPBOOK_MAX_BATCH,
};

MotorCarrierBoard g_board;
loopbook::Device g_device(kConfig, g_board);
uint32_t g_last_ping_ms = 0;

}  // namespace

void loopbook_setup() {
  Serial.begin(115200);  // native USB: any rate; never 1200, which reboots into the bootloader
  controller.begin();    // I2C to the carrier's SAMD11; it arms its own motors after a first ping
  controller.ping();
  g_board.force_zero();
  encoder1.resetCounter(0);
  g_last_ping_ms = static_cast<uint32_t>(millis());
  g_device.begin();
}

void loopbook_loop() {
  while (Serial.available() > 0) g_device.receive(static_cast<uint8_t>(Serial.read()));
  g_device.service();
  if (!Serial) {
    // No host has the port open (DTR low): a USB write would wait for one, so discard instead.
    while (g_device.tx_pending() > 0) g_device.tx_pop();
  }
  int room = Serial.availableForWrite();
  while (room > 0 && g_device.tx_pending() > 0) {
    Serial.write(g_device.tx_pop());
    --room;
  }
  const uint32_t now_ms = static_cast<uint32_t>(millis());
  if (now_ms - g_last_ping_ms >= LOOPBOOK_MKR_PING_MS) {
    g_last_ping_ms = now_ms;
    controller.ping();  // keeps the carrier's own 10 s timeout from stopping the motor
  }
}

#endif  // ARDUINO_ARCH_SAMD
