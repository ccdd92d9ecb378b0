// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0; check 0x29B1), the
// frame check of docs/protocol.md section 2.1. Not avr-libc's _crc_ccitt_update (that one is the
// reflected CRC-16/KERMIT).
#ifndef LOOPBOOK_CORE_CRC16_H
#define LOOPBOOK_CORE_CRC16_H

#include <stddef.h>
#include <stdint.h>
#if defined(__AVR__)
#include <avr/pgmspace.h>
#define LOOPBOOK_FLASH PROGMEM
#define LOOPBOOK_FLASH_U16(p) pgm_read_word(p)
#else
#define LOOPBOOK_FLASH
#define LOOPBOOK_FLASH_U16(p) (*(p))
#endif

namespace loopbook {

static const uint16_t kCrcInit = 0xFFFF;

// Table-driven, one lookup per byte. On AVR the table lives in flash (avr-libc's pgmspace, not an
// Arduino header): the device encodes every frame it sends with this, on an 8-bit CPU.
extern const uint16_t kCrcTable[256] LOOPBOOK_FLASH;

inline uint16_t crc16_update(uint16_t crc, uint8_t b) {
  const uint8_t i = static_cast<uint8_t>((crc >> 8) ^ b);
  return static_cast<uint16_t>((crc << 8) ^ LOOPBOOK_FLASH_U16(&kCrcTable[i]));
}

// The bitwise definition of docs/protocol.md section 2.1, kept as the reference the table is
// tested against.
inline uint16_t crc16_update_bitwise(uint16_t crc, uint8_t b) {
  crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(b) << 8));
  for (uint8_t i = 0; i < 8; ++i) {
    crc = (crc & 0x8000u) ? static_cast<uint16_t>((crc << 1) ^ 0x1021u) : static_cast<uint16_t>(crc << 1);
  }
  return crc;
}

uint16_t crc16(const uint8_t* data, size_t len);

}  // namespace loopbook

#endif
