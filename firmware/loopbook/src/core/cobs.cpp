#include "cobs.h"

#include "crc16.h"
#include "protocol.h"

namespace loopbook {

FrameWriter::FrameWriter(uint8_t* out, size_t cap) : FrameWriter(out, cap, 0, cap) {}

FrameWriter::FrameWriter(uint8_t* ring, size_t ring_size, size_t start, size_t cap)
    : out_(ring), size_(ring_size), start_(start), cap_(cap < ring_size ? cap : ring_size), w_(0), code_pos_(0),
      code_(1), open_(false), overflow_(false), crc_(kCrcInit) {}

void FrameWriter::patch(size_t at, uint8_t b) {
  if (at >= cap_) {
    overflow_ = true;
    return;
  }
  size_t i = start_ + at;
  if (i >= size_) i -= size_;
  out_[i] = b;
}

void FrameWriter::raw(uint8_t b) {
  patch(w_, b);
  ++w_;
}

// COBS with lazy groups: a group closed by reaching 254 data bytes (code 0xFF) is only followed
// by a new group if more data comes, so the encoded length is n + 1 for n <= 254 (section 2).
void FrameWriter::encode(uint8_t b) {
  if (!open_) {
    code_pos_ = w_;
    raw(0);  // placeholder for the code byte
    code_ = 1;
    open_ = true;
  }
  if (b == 0) {
    patch(code_pos_, code_);
    // After a zero a group always follows, even if it stays empty.
    code_pos_ = w_;
    raw(0);
    code_ = 1;
    return;
  }
  raw(b);
  ++code_;
  if (code_ == 0xFF) {
    patch(code_pos_, code_);
    open_ = false;
  }
}

void FrameWriter::begin(uint8_t version, uint8_t type, uint16_t seq) {
  w_ = 0;
  overflow_ = false;
  crc_ = kCrcInit;
  // The first group is opened eagerly: an empty input encodes as 0x01.
  code_pos_ = 0;
  raw(0);
  code_ = 1;
  open_ = true;
  put(version);
  put(type);
  put(static_cast<uint8_t>(seq));
  put(static_cast<uint8_t>(seq >> 8));
}

void FrameWriter::put(uint8_t b) {
  crc_ = crc16_update(crc_, b);
  encode(b);
}

void FrameWriter::put_bytes(const uint8_t* p, size_t n) {
  for (size_t i = 0; i < n; ++i) put(p[i]);
}

size_t FrameWriter::finish() {
  const uint16_t crc = crc_;
  encode(static_cast<uint8_t>(crc));
  encode(static_cast<uint8_t>(crc >> 8));
  if (open_) patch(code_pos_, code_);
  open_ = false;
  raw(0);
  return overflow_ ? 0 : w_;
}

size_t encode_frame(uint8_t version, uint8_t type, uint16_t seq, const uint8_t* body, size_t body_len,
                    uint8_t* out, size_t cap) {
  FrameWriter w(out, cap);
  w.begin(version, type, seq);
  w.put_bytes(body, body_len);
  return w.finish();
}

size_t cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap) {
  // The same lazy-group algorithm as FrameWriter::encode, without CRC and delimiter.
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
