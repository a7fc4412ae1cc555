// Signed captures (SPEC section 13): SHA-256 and HMAC-SHA256, the Signature frame, and the
// signing of a SessionEncoder's stream. No heap, no tables beyond SHA-256's 64 constants.
//
// SHA-256 follows FIPS 180-4 and HMAC RFC 2104 / FIPS 198-1, written for this codec (mbed OS's
// mbedtls is not in the Arduino core's headers, and the host tests must run the very code the
// device runs). frame_spec_tests checks them against FIPS 180-4's examples and every test case
// of RFC 4231; the conformance run checks them against Python's hashlib (OpenSSL) and
// @noble/hashes on every signed vector and its mutations.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/frame_result.h"
#include "moladis/frame_spec/spec_constants.h"

namespace moladis {
namespace frame_spec {

// Signed captures' constants, generated from spec.json "signed_captures" (spec_constants.h).
constexpr uint8_t kSignatureFrameType = spec::kFrameTypeSignature;
constexpr uint32_t kSignatureBodyBytes = spec::kSignatureBodyBytes;  // u32 key_id + 32-byte HMAC
constexpr uint32_t kDeviceSecretBytes = spec::kDeviceSecretBytes;
constexpr uint32_t kHmacBytes = spec::kHmacBytes;
constexpr uint8_t kSetSecretOp = spec::kOpSetSecret;
constexpr uint8_t kFlagSigned = spec::kFlagSigned;  // SessionHeader flags bit 1
constexpr uint32_t kSignatureFrameBytes = 3 + kSignatureBodyBytes;

class Sha256 {
 public:
  Sha256() { reset(); }
  void reset();
  void update(const uint8_t* data, size_t len);
  void finish(uint8_t out[32]);

 private:
  void block(const uint8_t* p);
  uint32_t h_[8];
  uint8_t buf_[64];
  uint64_t total_ = 0;
  uint32_t used_ = 0;
};

// Streaming HMAC-SHA256 with a key of any length (the device's is kDeviceSecretBytes).
class HmacSha256 {
 public:
  HmacSha256(const uint8_t* key, size_t key_len);
  void update(const uint8_t* data, size_t len) { inner_.update(data, len); }
  void finish(uint8_t out[kHmacBytes]);

 private:
  Sha256 inner_;
  uint8_t opad_key_[64];
};

void hmacSha256(const uint8_t* key, size_t key_len, const uint8_t* data, size_t len, uint8_t out[kHmacBytes]);

// Constant-time comparison of two HMACs.
bool hmacEqual(const uint8_t a[kHmacBytes], const uint8_t b[kHmacBytes]);

struct Signature {
  uint32_t key_id;                // 1..2^32-1; 0 names no key
  uint8_t hmac[kHmacBytes];
};

// The 36-byte body; parse errors (SPEC 5.1 step 5.6): BadLength (len != 36), BadField (key_id 0).
void signatureBodyEncode(const Signature& sig, uint8_t out[kSignatureBodyBytes]);
FrameResult signatureBodyParse(const uint8_t* body, uint32_t len, Signature* sig);

class SessionEncoder;

// The HMAC of SPEC 13.3 over an encoder's stream, bytes [0, layout.signature_start): what a
// device computes before begin() (the signed bytes do not depend on the Signature or the CRC).
// False when the encoder's header is not signed (flags bit 1) or its source fails.
bool signEncoderStream(const SessionEncoder& encoder, const uint8_t secret[kDeviceSecretBytes], uint8_t out[kHmacBytes]);

}  // namespace frame_spec
}  // namespace moladis
