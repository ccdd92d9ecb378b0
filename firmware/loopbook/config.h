// The one place for the rig: pins, encoder resolution, supply and limits.
//
// The board picked in the Arduino IDE selects the rig:
//   Arduino MKR Zero (SAMD21)          -> HexaMotor: MKR Motor Carrier, motor M1, encoder 1
//   Arduino Uno / Mega 2560 (AVR)      -> generic rig: an H-bridge (L298N, TB6612FNG or L293D)
//                                         and a quadrature encoder on two interrupt pins
// Edit the numbers below to match your own rig. Plain preprocessor only: this header is also read
// by the C firmware-in-the-loop harness in firmware/sim/.
#ifndef LOOPBOOK_CONFIG_H
#define LOOPBOOK_CONFIG_H

#if defined(ARDUINO_ARCH_SAMD)
#define LOOPBOOK_RIG_HEXAMOTOR 1
#elif defined(__AVR_ATmega2560__)
#define LOOPBOOK_RIG_MEGA 1
#elif defined(__AVR_ATmega328P__)
#define LOOPBOOK_RIG_UNO 1
#endif

// ---- Motor and encoder ------------------------------------------------------------------------
// Pololu 25D 12 V gearmotor, 20.4:1 gearbox, 48 CPR encoder on the motor shaft (both edges of
// both channels), so 48 * 20.4 = 979.62 counts per output-shaft revolution. The generic rig
// counts the same four edges per cycle in its interrupt handler.
#define LOOPBOOK_COUNTS_PER_REV 979.62f
#define LOOPBOOK_SUPPLY_V 12.0f   // motor supply (V)
#define LOOPBOOK_V_MAX 12.0f      // hard limit of |applied V|, <= supply

// ---- Limits announced in DeviceHello and enforced on every command ---------------------------
#define LOOPBOOK_KP_MAX 50.0f            // V per rad/s (velocity loop) or V per rad (position loop)
#define LOOPBOOK_KI_MAX 500.0f           // V per rad (velocity loop)
#define LOOPBOOK_KD_MAX 5.0f             // V s per rad (position loop)
#define LOOPBOOK_VEL_REF_MAX_RAD_S 40.0f // |reference| of the velocity loop (no-load speed ~29 rad/s)
#define LOOPBOOK_POS_REF_MAX_RAD 100.0f  // |reference| of the position loop (about 16 turns)
#define LOOPBOOK_STALL_V 3.0f            // |V| above this with no encoder count for 1 s disarms

// ---- Serial link ------------------------------------------------------------------------------
// The page opens the port at this rate. 115200 carries a 200 Hz stream (docs/protocol.md
// section 9); 500000 or 1000000 (0 % error on a 16 MHz AVR) carry 1 kHz. The MKR's native USB
// ignores the setting and announces baud 0.
#define LOOPBOOK_BAUD 115200UL

// ---- Generic rig (Uno, Mega): H-bridge and encoder pins --------------------------------------
// PWM goes to ENA (L298N), PWMA (TB6612FNG) or 1,2EN (L293D); IN1/IN2 to IN1/IN2, AIN1/AIN2 or
// 1A/2A. STBY is the TB6612FNG's standby pin (-1 if not wired; tie it high then). The encoder
// channels must be on interrupt pins: 2 and 3 on both the Uno and the Mega.
#define LOOPBOOK_PIN_PWM 9
#define LOOPBOOK_PIN_IN1 7
#define LOOPBOOK_PIN_IN2 8
#define LOOPBOOK_PIN_STBY 10
#define LOOPBOOK_PIN_ENC_A 2
#define LOOPBOOK_PIN_ENC_B 3
// 1 reverses the count direction, if positive volts make the count go down on your rig (or
// swap the encoder's A and B wires).
#define LOOPBOOK_ENC_INVERT 0

// ---- HexaMotor (MKR Motor Carrier) -----------------------------------------------------------
// Motor M1 and encoder 1 of the carrier. The carrier stops its motors by itself 10 s after the
// last controller.ping(); the sketch pings every LOOPBOOK_MKR_PING_MS and still runs its own
// 500 ms heartbeat watchdog.
#define LOOPBOOK_MKR_PING_MS 100

// Loop rates each board offers (bits of docs/protocol.md section 4: bit 0 = 50 Hz, then 100, 200,
// 250, 500, 1000 Hz). The 16 MHz AVR runs a velocity PI tick in about 0.4 ms, 0.65 ms with the
// sample batch it encodes every few ticks (measured on the simulated Uno, see firmware/README.md),
// so it sustains 1 kHz. On the MKR every tick reads the encoder and sets the duty over the
// carrier's I2C bus (about 1 ms at 100 kHz), so it stops at 500 Hz.
#define LOOPBOOK_RATES_AVR 0x3F
#define LOOPBOOK_RATES_MKR 0x1F
#define LOOPBOOK_MAX_BATCH 12

#endif
