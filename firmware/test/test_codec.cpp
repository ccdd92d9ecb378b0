// CRC, COBS and the streaming frame reader against every malformed-frame class of
// docs/protocol.md section 2.4.
#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

#include "../loopbook/src/core/cobs.h"
#include "../loopbook/src/core/crc16.h"
#include "../loopbook/src/core/protocol.h"
#include "check.h"

using namespace loopbook;
using Bytes = std::vector<uint8_t>;

namespace {

Bytes cobs(const Bytes& in) {
  Bytes out(in.size() + 8);
  const size_t n = cobs_encode(in.data(), in.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

Bytes frame(uint8_t type, uint16_t seq, const Bytes& body, uint8_t version = 1) {
  Bytes out(300);
  out.resize(encode_frame(version, type, seq, body.data(), body.size(), out.data(), out.size()));
  return out;
}

struct Reader {
  uint8_t buf[proto::kMaxFrame];
  FrameReader r{buf, sizeof buf};
  std::vector<FrameStatus> results;  // every non-None result
  void feed(const Bytes& b) {
    for (uint8_t x : b) {
      const FrameStatus s = r.push(x);
      if (s != kFrameNone) results.push_back(s);
    }
  }
  size_t n(FrameStatus s) const {
    size_t k = 0;
    for (FrameStatus x : results) k += x == s;
    return k;
  }
};

}  // namespace

TEST(crc_check_value) {
  // The catalogue check value of CRC-16/CCITT-FALSE (IBM-3740): "123456789" -> 0x29B1.
  const char* s = "123456789";
  CHECK_EQ(crc16(reinterpret_cast<const uint8_t*>(s), 9), 0x29B1);
  CHECK_EQ(crc16(nullptr, 0), 0xFFFF);
  // The table-driven update equals the bitwise definition for every register and byte value
  // that matters (every byte from a spread of registers).
  bool same = true;
  for (uint32_t c = 0; c < 0x10000; c += 257)
    for (uint32_t b = 0; b < 256; ++b)
      same &= crc16_update(static_cast<uint16_t>(c), static_cast<uint8_t>(b)) ==
              crc16_update_bitwise(static_cast<uint16_t>(c), static_cast<uint8_t>(b));
  CHECK(same);
}

TEST(cobs_published_examples) {
  // The examples of Cheshire & Baker's COBS as listed on Wikipedia ("Consistent Overhead Byte
  // Stuffing", encoding examples 1-9, without the trailing delimiter).
  CHECK(cobs({0x00}) == Bytes({0x01, 0x01}));
  CHECK(cobs({0x00, 0x00}) == Bytes({0x01, 0x01, 0x01}));
  CHECK(cobs({0x00, 0x11, 0x00}) == Bytes({0x01, 0x02, 0x11, 0x01}));
  CHECK(cobs({0x11, 0x22, 0x00, 0x33}) == Bytes({0x03, 0x11, 0x22, 0x02, 0x33}));
  CHECK(cobs({0x11, 0x22, 0x33, 0x44}) == Bytes({0x05, 0x11, 0x22, 0x33, 0x44}));
  CHECK(cobs({0x11, 0x00, 0x00, 0x00}) == Bytes({0x02, 0x11, 0x01, 0x01, 0x01}));
  Bytes b254;  // 01..FE
  for (int i = 1; i <= 254; ++i) b254.push_back(static_cast<uint8_t>(i));
  Bytes e = {0xFF};
  e.insert(e.end(), b254.begin(), b254.end());
  CHECK(cobs(b254) == e);  // n + 1 for n <= 254: no trailing empty group
  Bytes b255 = {0x00};  // 00..FE
  b255.insert(b255.end(), b254.begin(), b254.end());
  Bytes e255 = {0x01, 0xFF};
  e255.insert(e255.end(), b254.begin(), b254.end());
  CHECK(cobs(b255) == e255);
  Bytes b255b = b254;  // 01..FF
  b255b.push_back(0xFF);
  Bytes e255b = e;
  e255b.push_back(0x02);
  e255b.push_back(0xFF);
  CHECK(cobs(b255b) == e255b);
  CHECK(cobs({}) == Bytes({0x01}));
}

TEST(frame_roundtrip_all_lengths) {
  // Every body length 0..250 with random contents (zeros included) decodes to itself, and the
  // wire length is decoded + 2 up to 254 decoded bytes, + 3 beyond (section 2).
  std::mt19937 rng(7);
  for (size_t len = 0; len <= proto::kMaxBody; ++len) {
    Bytes body(len);
    for (auto& x : body) x = static_cast<uint8_t>(rng() % 4 == 0 ? 0 : rng());
    const Bytes w = frame(0x82, static_cast<uint16_t>(len * 257), body);
    const size_t decoded = len + 6;
    // COBS adds one code byte per group: exactly one for n <= 254, at most two up to 256.
    if (decoded <= 254) {
      CHECK_EQ(w.size(), decoded + 2u);
    } else {
      CHECK(w.size() <= decoded + 3u);
    }
    CHECK_EQ(std::count(w.begin(), w.end() - 1, 0), 0);
    CHECK_EQ(w.back(), 0);
    Reader r;
    r.feed(w);
    if (!CHECK(r.results.size() == 1 && r.results[0] == kFrameOk)) continue;
    CHECK_EQ(r.r.version(), 1);
    CHECK_EQ(r.r.type(), 0x82);
    CHECK_EQ(r.r.seq(), static_cast<uint16_t>(len * 257));
    CHECK_EQ(r.r.body_len(), len);
    CHECK(len == 0 || std::memcmp(r.r.body(), body.data(), len) == 0);
  }
}

TEST(frame_garbage_then_resync) {
  // Random garbage, then a lone 0x00 and a valid frame: the garbage costs at most one counted
  // error per delimiter it contains, and the frame is received intact.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    Bytes g(rng() % 600);
    for (auto& x : g) x = static_cast<uint8_t>(rng());
    Reader r;
    r.feed(g);
    const size_t errors_before = r.results.size();
    r.feed({0x00});
    r.feed(frame(0x05, 42, {1, 2, 3, 4}));
    CHECK(!r.results.empty() && r.results.back() == kFrameOk);
    CHECK_EQ(r.r.seq(), 42);
    CHECK(r.results.size() - errors_before <= 2);
    // Every delimiter in the garbage produced at most one classification.
    CHECK(static_cast<long>(errors_before) <= std::count(g.begin(), g.end(), 0));
  }
}

TEST(frame_truncation) {
  // Every proper prefix of a frame, ended by a delimiter, is refused (COBS, short or CRC) and
  // never delivered; the next frame then arrives.
  const Bytes w = frame(0x07, 9, Bytes(34, 0x41));
  for (size_t cut = 1; cut + 1 < w.size(); ++cut) {
    Reader r;
    Bytes part(w.begin(), w.begin() + static_cast<long>(cut));
    part.push_back(0);
    r.feed(part);
    CHECK(r.results.size() == 1 && r.results[0] != kFrameOk);
    r.feed(w);
    CHECK(r.results.size() == 2 && r.results[1] == kFrameOk);
  }
  // The short class exactly: a frame of 5 decoded bytes.
  Reader r;
  r.feed({0x06, 1, 2, 3, 4, 5, 0x00});
  CHECK(r.results.size() == 1 && r.results[0] == kFrameShort);
  // The COBS class exactly: a code byte pointing past the end.
  Reader c;
  c.feed({0x09, 1, 2, 3, 0x00});
  CHECK(c.results.size() == 1 && c.results[0] == kFrameCobs);
}

TEST(frame_every_bit_flip) {
  // Flipping any single bit of a frame is never delivered as valid. A flip that creates a 0x00
  // splits the frame in two, each refused on its own.
  const Bytes w = frame(0x06, 513, {0, 3, 0, 0, 0x80, 0x3F, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes f = w;
      f[i] = static_cast<uint8_t>(f[i] ^ (1 << bit));
      Reader r;
      r.feed(f);
      CHECK(r.n(kFrameOk) == 0);
      CHECK(!r.results.empty());
    }
  }
}

TEST(frame_oversize) {
  // More than 258 bytes before the delimiter: counted once, the rest up to the 0x00 discarded,
  // and the next frame received.
  Reader r;
  r.feed(Bytes(1000, 0x55));
  CHECK(r.results.empty());
  r.feed({0x00});
  CHECK(r.results.size() == 1 && r.results[0] == kFrameOversize);
  r.feed(frame(0x01, 1, {}));
  CHECK(r.results.size() == 2 && r.results[1] == kFrameOk);
  // Exactly 258 encoded bytes is still a frame (here a valid 256-byte decoded frame).
  Bytes body(250, 0x11);
  const Bytes w = frame(0x82, 0x0101, body);  // no zero among the first 254 decoded bytes
  CHECK_EQ(w.size(), 259u);
  Reader ok;
  ok.feed(w);
  CHECK(ok.results.size() == 1 && ok.results[0] == kFrameOk);
  // 259 bytes before the delimiter is oversize.
  Bytes big(259, 0x01);
  big.push_back(0);
  Reader over;
  over.feed(big);
  CHECK(over.results.size() == 1 && over.results[0] == kFrameOversize);
}

TEST(frame_small_buffer_keeps_classification) {
  // The device keeps only 40 decoded bytes; longer frames are still classified exactly (the CRC
  // covers all of them) and their true body length is reported.
  uint8_t buf[40];
  FrameReader r(buf, sizeof buf);
  Bytes body(200, 0x22);
  const Bytes w = frame(0x06, 77, body);
  FrameStatus last = kFrameNone;
  for (uint8_t x : w) last = r.push(x);
  CHECK(last == kFrameOk);
  CHECK_EQ(r.body_len(), 200);
  CHECK(!r.body_stored());
  CHECK_EQ(r.type(), 0x06);
  CHECK_EQ(r.seq(), 77);
  Bytes bad = w;
  bad[100] ^= 0x10;
  for (uint8_t x : bad) last = r.push(x);
  CHECK(last == kFrameCrc);
}

TEST(frame_random_streams_never_misbehave) {
  // Random byte streams (run under AddressSanitizer and UBSan): no out-of-bounds access, and a
  // valid frame is recognised only if its CRC matches.
  std::mt19937 rng(3);
  uint8_t buf[40];
  FrameReader r(buf, sizeof buf);
  long ok = 0;
  for (int i = 0; i < 2000000; ++i) {
    const uint8_t b = static_cast<uint8_t>(rng() % 8 == 0 ? 0 : rng());
    if (r.push(b) == kFrameOk) ++ok;
  }
  // A random frame passes a 16-bit CRC with probability 2^-16: a handful at most.
  CHECK(ok < 20);
}
