#include "cobs.h"

#include "crc16.h"
#include "protocol.h"

namespace loopbook {

size_t encode_frame_ring(uint8_t* ring, size_t ring_size, size_t start, size_t cap, uint8_t version,
                         uint8_t type, uint16_t seq, const uint8_t* body, size_t body_len) {
  if (ring_size == 0 || ring_size > 0xFFFF || start >= ring_size || body_len > proto::kMaxBody) return 0;
  if (cap > ring_size) cap = ring_size;
  // The decoded frame, header | body | crc, is visited as three pieces; the state lives in locals
  // (this runs for every frame the device sends, on an 8-bit CPU).
  const uint8_t hdr[4] = {version, type, static_cast<uint8_t>(seq), static_cast<uint8_t>(seq >> 8)};
  uint16_t crc = kCrcInit;
  for (uint8_t i = 0; i < 4; ++i) crc = crc16_update(crc, hdr[i]);
  for (size_t i = 0; i < body_len; ++i) crc = crc16_update(crc, body[i]);
  const uint8_t tail[2] = {static_cast<uint8_t>(crc), static_cast<uint8_t>(crc >> 8)};

  const uint16_t size = static_cast<uint16_t>(ring_size);
  uint16_t left = static_cast<uint16_t>(cap);
  uint16_t w = static_cast<uint16_t>(start);
  if (left < 2) return 0;
  uint16_t code_pos = w;  // the first group is opened eagerly: an empty input encodes as 0x01
  if (++w >= size) w = 0;
  --left;
  uint8_t code = 1;
  bool open = true;
  const uint8_t* piece[3] = {hdr, body, tail};
  const uint16_t piece_len[3] = {4, static_cast<uint16_t>(body_len), 2};
  for (uint8_t k = 0; k < 3; ++k) {
    const uint8_t* p = piece[k];
    for (uint16_t n = piece_len[k]; n > 0; --n) {
      const uint8_t b = *p++;
      if (!open) {  // a group closed at 254 bytes: open the next one only now that data follows
        if (left == 0) return 0;
        --left;
        code_pos = w;
        if (++w >= size) w = 0;
        code = 1;
        open = true;
      }
      if (left == 0) return 0;
      --left;
      if (b == 0) {
        ring[code_pos] = code;  // close the group; its code byte stands for this zero
        code_pos = w;           // after a zero a group always follows, even if it stays empty
        code = 1;
      } else {
        ring[w] = b;
        if (++code == 0xFF) {
          ring[code_pos] = 0xFF;
          open = false;
        }
      }
      if (++w >= size) w = 0;
    }
  }
  if (left == 0) return 0;
  if (open) ring[code_pos] = code;
  ring[w] = 0;  // the delimiter
  return cap - left + 1;
}

size_t encode_frame(uint8_t version, uint8_t type, uint16_t seq, const uint8_t* body, size_t body_len,
                    uint8_t* out, size_t cap) {
  if (cap == 0) return 0;
  return encode_frame_ring(out, cap, 0, cap, version, type, seq, body, body_len);
}

size_t cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap) {
  // The same lazy-group algorithm as encode_frame_ring, without CRC and delimiter.
  size_t w = 0, code_pos = 0;
  uint8_t code = 1;
  bool open = true;
  if (cap == 0) return 0;
  out[w++] = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint8_t b = in[i];
    if (!open) {
      if (w >= cap) return 0;
      code_pos = w;
      out[w++] = 0;
      code = 1;
      open = true;
    }
    if (b == 0) {
      out[code_pos] = code;
      if (w >= cap) return 0;
      code_pos = w;
      out[w++] = 0;
      code = 1;
      continue;
    }
    if (w >= cap) return 0;
    out[w++] = b;
    if (++code == 0xFF) {
      out[code_pos] = code;
      open = false;
    }
  }
  if (open) out[code_pos] = code;
  return w;
}

FrameReader::FrameReader(uint8_t* buf, uint16_t capacity) : buf_(buf), cap_(capacity) {
  for (uint16_t i = 0; i < cap_; ++i) buf_[i] = 0;
  frame_len_ = 6;
  reset();
}

void FrameReader::reset() {
  enc_len_ = 0;
  dec_len_ = 0;
  code_ = 0;
  left_ = 0;
  have_code_ = false;
  oversize_ = false;
  w0_ = w1_ = 0;
  crc_ = kCrcInit;
}

void FrameReader::emit(uint8_t b) {
  // The CRC covers every decoded byte but the last two; they are held back in w0_, w1_.
  if (dec_len_ >= 2) crc_ = crc16_update(crc_, w0_);
  w0_ = w1_;
  w1_ = b;
  if (dec_len_ < cap_) buf_[dec_len_] = b;
  ++dec_len_;
}

FrameStatus FrameReader::push(uint8_t b) {
  if (b != 0) {
    if (oversize_) return kFrameNone;
    if (enc_len_ >= proto::kMaxEncoded) {
      oversize_ = true;  // stop storing; discard up to the next delimiter
      return kFrameNone;
    }
    ++enc_len_;
    if (left_ == 0) {
      // A code byte. The previous group, unless it was a full 0xFF group, implied a zero.
      if (have_code_ && code_ != 0xFF) emit(0);
      code_ = b;
      left_ = static_cast<uint8_t>(b - 1);
      have_code_ = true;
    } else {
      emit(b);
      --left_;
    }
    return kFrameNone;
  }
  // The delimiter: classify (section 2.4, checks 0-4).
  FrameStatus st;
  if (enc_len_ == 0 && !oversize_) {
    st = kFrameNone;
  } else if (oversize_) {
    st = kFrameOversize;
  } else if (left_ != 0) {
    st = kFrameCobs;
  } else if (dec_len_ > proto::kMaxFrame) {
    st = kFrameOversize;  // 258 code bytes of empty groups decode to 257 bytes
  } else if (dec_len_ < proto::kHeaderLen + proto::kCrcLen) {
    st = kFrameShort;
  } else {
    const uint16_t got = static_cast<uint16_t>(w0_ | (w1_ << 8));
    st = got == crc_ ? kFrameOk : kFrameCrc;
    if (st == kFrameOk) frame_len_ = dec_len_;
  }
  reset();
  return st;
}

}  // namespace loopbook
