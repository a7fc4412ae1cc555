#include "moladis/frame_spec/signature.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"
#include "moladis/frame_spec/session_encoder.h"

namespace moladis {
namespace frame_spec {
namespace {

// FIPS 180-4 section 4.2.2: the first 32 bits of the fractional parts of the cube roots of
// the first 64 primes.
constexpr uint32_t kK[64] = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2,
};

inline uint32_t rotr(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

inline uint32_t readBe32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

inline void writeBe32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}

}  // namespace

void Sha256::reset() {
  // FIPS 180-4 section 5.3.3: square roots of the first 8 primes.
  static const uint32_t kH0[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                  0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  memcpy(h_, kH0, sizeof h_);
  total_ = 0;
  used_ = 0;
}

void Sha256::block(const uint8_t* p) {
  uint32_t w[64];
  for (int t = 0; t < 16; ++t) w[t] = readBe32(p + 4 * t);
  for (int t = 16; t < 64; ++t) {
    const uint32_t s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
    const uint32_t s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
    w[t] = w[t - 16] + s0 + w[t - 7] + s1;
  }
  uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
  for (int t = 0; t < 64; ++t) {
    const uint32_t t1 = h + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + kK[t] + w[t];
    const uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
    h = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  h_[0] += a;
  h_[1] += b;
  h_[2] += c;
  h_[3] += d;
  h_[4] += e;
  h_[5] += f;
  h_[6] += g;
  h_[7] += h;
}

void Sha256::update(const uint8_t* data, size_t len) {
  total_ += len;
  while (len > 0) {
    const size_t take = len < 64 - used_ ? len : 64 - used_;
    memcpy(buf_ + used_, data, take);
    used_ += static_cast<uint32_t>(take);
    data += take;
    len -= take;
    if (used_ == 64) {
      block(buf_);
      used_ = 0;
    }
  }
}

void Sha256::finish(uint8_t out[32]) {
  const uint64_t bits = total_ * 8;
  const uint8_t one = 0x80;
  update(&one, 1);
  const uint8_t zero = 0;
  while (used_ != 56) update(&zero, 1);
  uint8_t length[8];
  for (int i = 0; i < 8; ++i) length[i] = static_cast<uint8_t>(bits >> (56 - 8 * i));
  update(length, 8);
  for (int i = 0; i < 8; ++i) writeBe32(out + 4 * i, h_[i]);
  reset();
}

HmacSha256::HmacSha256(const uint8_t* key, size_t key_len) {
  uint8_t k[64];
  memset(k, 0, sizeof k);
  if (key_len > 64) {
    Sha256 hk;
    hk.update(key, key_len);
    hk.finish(k);
  } else {
    memcpy(k, key, key_len);
  }
  uint8_t ipad[64];
  for (int i = 0; i < 64; ++i) {
    ipad[i] = static_cast<uint8_t>(k[i] ^ 0x36);
    opad_key_[i] = static_cast<uint8_t>(k[i] ^ 0x5c);
  }
  inner_.update(ipad, sizeof ipad);
  memset(k, 0, sizeof k);
  memset(ipad, 0, sizeof ipad);
}

void HmacSha256::finish(uint8_t out[kHmacBytes]) {
  uint8_t inner[32];
  inner_.finish(inner);
  Sha256 outer;
  outer.update(opad_key_, sizeof opad_key_);
  outer.update(inner, sizeof inner);
  outer.finish(out);
  memset(opad_key_, 0, sizeof opad_key_);
}

void hmacSha256(const uint8_t* key, size_t key_len, const uint8_t* data, size_t len, uint8_t out[kHmacBytes]) {
  HmacSha256 mac(key, key_len);
  mac.update(data, len);
  mac.finish(out);
}

bool hmacEqual(const uint8_t a[kHmacBytes], const uint8_t b[kHmacBytes]) {
  uint8_t diff = 0;
  for (uint32_t i = 0; i < kHmacBytes; ++i) diff = static_cast<uint8_t>(diff | (a[i] ^ b[i]));
  return diff == 0;
}

void signatureBodyEncode(const Signature& sig, uint8_t out[kSignatureBodyBytes]) {
  writeU32(out, sig.key_id);
  memcpy(out + 4, sig.hmac, kHmacBytes);
}

FrameResult signatureBodyParse(const uint8_t* body, uint32_t len, Signature* sig) {
  if (len != kSignatureBodyBytes) return FrameResult::BadLength;
  sig->key_id = readU32(body);
  memcpy(sig->hmac, body + 4, kHmacBytes);
  return sig->key_id == 0 ? FrameResult::BadField : FrameResult::Ok;
}

bool signEncoderStream(const SessionEncoder& encoder, const uint8_t secret[kDeviceSecretBytes], uint8_t out[kHmacBytes]) {
  if ((encoder.header().flags & kFlagSigned) == 0) return false;
  const uint32_t signed_bytes = encoder.signedBytes();
  HmacSha256 mac(secret, kDeviceSecretBytes);
  uint8_t block[64];
  for (uint32_t pos = 0; pos < signed_bytes;) {
    const size_t want = signed_bytes - pos < sizeof block ? signed_bytes - pos : sizeof block;
    if (encoder.readStream(pos, block, want) != want) return false;
    mac.update(block, want);
    pos += static_cast<uint32_t>(want);
  }
  mac.finish(out);
  return true;
}

}  // namespace frame_spec
}  // namespace moladis
