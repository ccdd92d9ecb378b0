// Framing of docs/protocol.md section 2: COBS(header | body | crc16_le) | 0x00.
//
// encode_frame*() build a complete wire frame (COBS bytes and the delimiter). FrameReader is the streaming receiver of section 2.4: it decodes COBS byte
// by byte, keeps only the first `capacity` decoded bytes (a device only needs its largest command),
// and classifies each frame at its delimiter exactly as the checks 0-4 of section 2.4 do. It never
// reads or writes outside its buffers, whatever bytes arrive.
#ifndef LOOPBOOK_CORE_COBS_H
#define LOOPBOOK_CORE_COBS_H

#include <stddef.h>
#include <stdint.h>

namespace loopbook {

// Encodes one complete frame, COBS(header | body | crc16_le) | 0x00, into a ring buffer: wire
// byte i goes to ring[(start + i) mod ring_size], for i < cap (start < ring_size,
// cap <= ring_size). Returns the wire length, or 0 if it does not fit in cap bytes (then the
// bytes written are meaningless and must not be committed). COBS groups are opened lazily: a group
// closed by reaching 254 data bytes is only followed by a new one if more data comes, so the
// encoded length is n + 1 for n <= 254 (section 2).
size_t encode_frame_ring(uint8_t* ring, size_t ring_size, size_t start, size_t cap, uint8_t version,
                         uint8_t type, uint16_t seq, const uint8_t* body, size_t body_len);

// Encodes one complete frame; returns the wire length (with the delimiter) or 0 if cap is too small.
size_t encode_frame(uint8_t version, uint8_t type, uint16_t seq, const uint8_t* body, size_t body_len,
                    uint8_t* out, size_t cap);

// Plain COBS of section 2 step 4 (no CRC, no delimiter), for tests and tools. Returns the encoded
// length or 0 if cap is too small.
size_t cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap);

enum FrameStatus : uint8_t {
  kFrameNone = 0,      // no frame completed by this byte (or an empty frame: two 0x00 in a row)
  kFrameOk = 1,        // a frame with a valid CRC: read version(), type(), seq(), body()
  kFrameOversize = 2,  // check 1: more than 258 bytes before the delimiter, or more than 256 decoded
  kFrameCobs = 3,      // check 2: a code byte pointed past the end of the frame
  kFrameShort = 4,     // check 3: fewer than 6 decoded bytes
  kFrameCrc = 5,       // check 4: CRC mismatch
};

class FrameReader {
 public:
  // buf holds the first `capacity` decoded bytes of each frame (header and body; the CRC bytes are
  // stored too when they fit).
  FrameReader(uint8_t* buf, uint16_t capacity);
  // Feeds one wire byte. Returns kFrameNone, or the classification of the frame this delimiter
  // ended. After kFrameOk the accessors describe that frame until the next push().
  FrameStatus push(uint8_t b);
  // Drops whatever partial frame is held, without classifying it.
  void reset();

  uint8_t version() const { return buf_[0]; }
  uint8_t type() const { return buf_[1]; }
  uint16_t seq() const { return static_cast<uint16_t>(buf_[2] | (buf_[3] << 8)); }
  // Body length as received (may exceed what was stored).
  uint16_t body_len() const { return static_cast<uint16_t>(frame_len_ - 6); }
  // True when the whole body was stored.
  bool body_stored() const { return frame_len_ - 2 <= cap_; }
  const uint8_t* body() const { return buf_ + 4; }
  // Bytes collected in the current partial frame.
  uint16_t pending() const { return enc_len_; }

 private:
  void emit(uint8_t b);
  uint8_t* buf_;
  uint16_t cap_;
  uint16_t enc_len_;
  uint16_t dec_len_;
  uint16_t frame_len_;
  uint8_t code_;
  uint8_t left_;
  bool have_code_;
  bool oversize_;
  uint8_t w0_, w1_;  // the last two decoded bytes (the CRC, once the frame ends)
  uint16_t crc_;
};

}  // namespace loopbook

#endif
