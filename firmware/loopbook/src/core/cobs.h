// Framing of docs/protocol.md section 2: COBS(header | body | crc16_le) | 0x00.
//
// FrameWriter builds a complete wire frame (COBS bytes and the delimiter) in one pass, computing
// the CRC as it goes. FrameReader is the streaming receiver of section 2.4: it decodes COBS byte
// by byte, keeps only the first `capacity` decoded bytes (a device only needs its largest command),
// and classifies each frame at its delimiter exactly as the checks 0-4 of section 2.4 do. It never
// reads or writes outside its buffers, whatever bytes arrive.
#ifndef LOOPBOOK_CORE_COBS_H
#define LOOPBOOK_CORE_COBS_H

#include <stddef.h>
#include <stdint.h>

namespace loopbook {

class FrameWriter {
 public:
  // Writes into out[0..cap). Call begin(), put() for every header and body byte, then finish().
  FrameWriter(uint8_t* out, size_t cap);
  // Writes into a ring buffer: byte i of the frame goes to ring[(start + i) mod ring_size], for
  // i < cap (cap <= ring_size, start < ring_size).
  FrameWriter(uint8_t* ring, size_t ring_size, size_t start, size_t cap);
  void begin(uint8_t version, uint8_t type, uint16_t seq);
  void put(uint8_t b);
  void put_bytes(const uint8_t* p, size_t n);
  // Appends the CRC, closes the last COBS group and writes the 0x00 delimiter. Returns the wire
  // length, or 0 if the buffer was too small (nothing usable was written).
  size_t finish();

 private:
  void raw(uint8_t b);
  void patch(size_t at, uint8_t b);
  void encode(uint8_t b);
  uint8_t* out_;
  size_t size_;
  size_t start_;
  size_t cap_;
  size_t w_;
  size_t code_pos_;
  uint8_t code_;
  bool open_;
  bool overflow_;
  uint16_t crc_;
};

// Encodes one complete frame; returns the wire length (with the delimiter) or 0 if cap is too small.
size_t encode_frame(uint8_t version, uint8_t type, uint16_t seq, const uint8_t* body, size_t body_len,
                    uint8_t* out, size_t cap);

// Plain COBS of section 2 step 4 (no CRC, no delimiter), for tests and tools. Returns the encoded
// length or 0 if cap is too small.
size_t cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap);

enum FrameStatus : uint8_t {
  kFrameNone = 0,      // no frame completed by this byte (or an empty frame: two 0x00 in a row)
  kFrameOk = 1,        // a frame with a valid CRC: read version(), type(), seq(), body()
  kFrameOversize = 2,  // check 1: more than 258 bytes before the delimiter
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
