// Generic rig: Arduino Uno or Mega 2560, an H-bridge driven by one PWM pin and two direction
// pins, and a quadrature encoder on two interrupt pins. Pins are in config.h.
#if defined(ARDUINO_ARCH_AVR)

#include <Arduino.h>
#include <avr/wdt.h>

#include "board.h"
#include "config.h"
#include "src/core/device.h"

// After a watchdog reset WDRF keeps the watchdog running: clear MCUSR and disable it before
// anything else runs (.init3 runs before the C++ constructors and main).
// (avr-libc FAQ: r1 is already zero in .init3, and a naked function falls through to .init4.)
extern "C" void loopbook_wdt_off() __attribute__((naked, used, section(".init3")));
extern "C" void loopbook_wdt_off() {
  MCUSR = 0;
  wdt_disable();
}

namespace {

volatile int32_t g_count = 0;
volatile uint8_t g_state = 0;
volatile uint8_t* g_a_in;
volatile uint8_t* g_b_in;
uint8_t g_a_mask, g_b_mask;

// Quadrature decoding of all four edges: index = previous state << 2 | new state, state = A << 1 | B.
// A leading B counts up.
const int8_t kQuad[16] = {0, -1, 1, 0, 1, 0, 0, -1, -1, 0, 0, 1, 0, 1, -1, 0};

void encoder_isr() {
  const uint8_t s = static_cast<uint8_t>(((*g_a_in & g_a_mask) ? 2 : 0) | ((*g_b_in & g_b_mask) ? 1 : 0));
  const int8_t step = kQuad[(g_state << 2) | s];
  g_state = s;
#if LOOPBOOK_ENC_INVERT
  g_count -= step;
#else
  g_count += step;
#endif
}

class HBridgeBoard : public loopbook::Board {
 public:
  uint32_t micros() override { return static_cast<uint32_t>(::micros()); }
  int32_t encoder_count() override {
    noInterrupts();
    const int32_t c = g_count;
    interrupts();
    return c;
  }
  void drive(float v, bool enabled) override {
    if (!enabled || v == 0.0f) {
      analogWrite(LOOPBOOK_PIN_PWM, 0);
      digitalWrite(LOOPBOOK_PIN_IN1, LOW);
      digitalWrite(LOOPBOOK_PIN_IN2, LOW);
#if LOOPBOOK_PIN_STBY >= 0
      digitalWrite(LOOPBOOK_PIN_STBY, enabled ? HIGH : LOW);
#endif
      return;
    }
    const float mag = v > 0.0f ? v : -v;
    long duty = static_cast<long>(mag * (255.0f / LOOPBOOK_SUPPLY_V) + 0.5f);
    if (duty > 255) duty = 255;
    digitalWrite(LOOPBOOK_PIN_IN1, v > 0.0f ? HIGH : LOW);
    digitalWrite(LOOPBOOK_PIN_IN2, v > 0.0f ? LOW : HIGH);
#if LOOPBOOK_PIN_STBY >= 0
    digitalWrite(LOOPBOOK_PIN_STBY, HIGH);
#endif
    analogWrite(LOOPBOOK_PIN_PWM, static_cast<int>(duty));
  }
};

#if defined(LOOPBOOK_RIG_MEGA)
const uint8_t kBoardCode = loopbook::proto::kBoardMegaHBridge;
const char kBoardName[] = "mega-hbridge";
#else
const uint8_t kBoardCode = loopbook::proto::kBoardUnoHBridge;
const char kBoardName[] = "uno-hbridge";
#endif

const loopbook::DeviceConfig kConfig = {
    kBoardCode,
    kBoardName,
    LOOPBOOK_COUNTS_PER_REV,
    LOOPBOOK_SUPPLY_V,
    LOOPBOOK_V_MAX,
    LOOPBOOK_KP_MAX,
    LOOPBOOK_KI_MAX,
    LOOPBOOK_KD_MAX,
    LOOPBOOK_VEL_REF_MAX_RAD_S,
    LOOPBOOK_POS_REF_MAX_RAD,
    LOOPBOOK_STALL_V,
    LOOPBOOK_BAUD,
    LOOPBOOK_RATES_AVR,
    LOOPBOOK_MAX_BATCH,
};

HBridgeBoard g_board;
loopbook::Device g_device(kConfig, g_board);

}  // namespace

void loopbook_setup() {
  MCUSR = 0;  // again, in case a bootloader left it set
  wdt_disable();
  // Bridge off before anything else: PWM 0, both direction pins low, standby.
  pinMode(LOOPBOOK_PIN_PWM, OUTPUT);
  digitalWrite(LOOPBOOK_PIN_PWM, LOW);
  pinMode(LOOPBOOK_PIN_IN1, OUTPUT);
  digitalWrite(LOOPBOOK_PIN_IN1, LOW);
  pinMode(LOOPBOOK_PIN_IN2, OUTPUT);
  digitalWrite(LOOPBOOK_PIN_IN2, LOW);
#if LOOPBOOK_PIN_STBY >= 0
  pinMode(LOOPBOOK_PIN_STBY, OUTPUT);
  digitalWrite(LOOPBOOK_PIN_STBY, LOW);
#endif

  pinMode(LOOPBOOK_PIN_ENC_A, INPUT_PULLUP);
  pinMode(LOOPBOOK_PIN_ENC_B, INPUT_PULLUP);
  g_a_in = portInputRegister(digitalPinToPort(LOOPBOOK_PIN_ENC_A));
  g_b_in = portInputRegister(digitalPinToPort(LOOPBOOK_PIN_ENC_B));
  g_a_mask = digitalPinToBitMask(LOOPBOOK_PIN_ENC_A);
  g_b_mask = digitalPinToBitMask(LOOPBOOK_PIN_ENC_B);
  g_state = static_cast<uint8_t>(((*g_a_in & g_a_mask) ? 2 : 0) | ((*g_b_in & g_b_mask) ? 1 : 0));
  attachInterrupt(digitalPinToInterrupt(LOOPBOOK_PIN_ENC_A), encoder_isr, CHANGE);
  attachInterrupt(digitalPinToInterrupt(LOOPBOOK_PIN_ENC_B), encoder_isr, CHANGE);

  Serial.begin(LOOPBOOK_BAUD);
  g_device.begin();
}

void loopbook_loop() {
  while (Serial.available() > 0) g_device.receive(static_cast<uint8_t>(Serial.read()));
  g_device.service();
  // Never block on the UART: only hand over what its buffer can take now.
  int room = Serial.availableForWrite();
  while (room > 0 && g_device.tx_pending() > 0) {
    Serial.write(g_device.tx_pop());
    --room;
  }
}

#endif  // ARDUINO_ARCH_AVR
