// Signed captures (SPEC 13): SHA-256 against FIPS 180-4's examples, HMAC-SHA256 against every
// test case of RFC 4231 (published values, not computed by this code), and a device-style
// signing through the streaming encoder read back by the decoder.
#include <gtest/gtest.h>

#include <string>

#include "test_support.h"

namespace moladis {
namespace frame_spec {
namespace test {
namespace {

using host::Bytes;

std::string hexOf(const uint8_t* p, size_t n) { return host::hexEncode(Bytes(p, p + n)); }

Bytes text(const std::string& s) { return Bytes(s.begin(), s.end()); }

std::string sha256Hex(const Bytes& m) {
  Sha256 h;
  h.update(m.data(), m.size());
  uint8_t out[32];
  h.finish(out);
  return hexOf(out, 32);
}

TEST(Sha256, Fips180Examples) {
  EXPECT_EQ(sha256Hex(text("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex(Bytes()), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex(text("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(Bytes(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, UpdatesInPiecesEqualOneUpdate) {
  Bytes m(1000);
  for (size_t i = 0; i < m.size(); ++i) m[i] = static_cast<uint8_t>(i * 7 + 3);
  const std::string whole = sha256Hex(m);
  for (size_t piece : {1u, 3u, 55u, 56u, 63u, 64u, 65u, 127u}) {
    Sha256 h;
    for (size_t i = 0; i < m.size(); i += piece) h.update(m.data() + i, i + piece > m.size() ? m.size() - i : piece);
    uint8_t out[32];
    h.finish(out);
    EXPECT_EQ(hexOf(out, 32), whole) << "pieces of " << piece;
  }
}

struct Rfc4231Case {
  Bytes key;
  Bytes data;
  std::string mac;  // hex; case 5 is truncated to 128 bits in the RFC
};

TEST(HmacSha256, Rfc4231TestCases) {
  Bytes key4;
  for (int i = 1; i <= 25; ++i) key4.push_back(static_cast<uint8_t>(i));
  const Rfc4231Case cases[] = {
      {Bytes(20, 0x0b), text("Hi There"), "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7"},
      {text("Jefe"), text("what do ya want for nothing?"),
       "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"},
      {Bytes(20, 0xaa), Bytes(50, 0xdd), "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe"},
      {key4, Bytes(50, 0xcd), "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b"},
      {Bytes(20, 0x0c), text("Test With Truncation"), "a3b6167473100ee06e0c796c2955552b"},
      {Bytes(131, 0xaa), text("Test Using Larger Than Block-Size Key - Hash Key First"),
       "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54"},
      {Bytes(131, 0xaa),
       text("This is a test using a larger than block-size key and a larger than block-size data. The key needs to "
            "be hashed before being used by the HMAC algorithm."),
       "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2"},
  };
  int n = 0;
  for (const Rfc4231Case& c : cases) {
    uint8_t out[kHmacBytes];
    hmacSha256(c.key.data(), c.key.size(), c.data.data(), c.data.size(), out);
    EXPECT_EQ(hexOf(out, kHmacBytes).substr(0, c.mac.size()), c.mac) << "RFC 4231 test case " << ++n;
  }
}

TEST(HmacSha256, EqualIsExact) {
  uint8_t a[kHmacBytes] = {};
  uint8_t b[kHmacBytes] = {};
  EXPECT_TRUE(hmacEqual(a, b));
  for (uint32_t i = 0; i < kHmacBytes; ++i) {
    b[i] = 1;
    EXPECT_FALSE(hmacEqual(a, b)) << i;
    b[i] = 0;
  }
}

// What the device does (SPEC 13.2-13.3): flag the header, sign the stream before begin(),
// then send; the decoder hands back exactly the signed bytes.
TEST(SignedCapture, DeviceSigningDecodesAndVerifies) {
  host::Session s = makeSession(300, true, 6, 7);
  s.header.flags = static_cast<uint8_t>(s.header.flags | kFlagSigned);
  uint8_t secret[kDeviceSecretBytes];
  for (uint32_t i = 0; i < kDeviceSecretBytes; ++i) secret[i] = static_cast<uint8_t>(i);
  s.has_signature = true;
  s.signature.key_id = 42;
  Bytes log;
  // Sign with a streaming encoder (no Signature yet), as the device does.
  struct Source final : SampleSource {
    explicit Source(const host::Session& s) : s_(s) {}
    bool rawSample(uint32_t i, RawSample* out) const override { return i < s_.raw.size() && (*out = s_.raw[i], true); }
    bool trajectorySample(uint32_t i, TrajectorySample* out) const override {
      return i < s_.trajectory.size() && (*out = s_.trajectory[i], true);
    }
    const host::Session& s_;
  } source(s);
  SessionEncoder signer(s.header, source, 18);
  EXPECT_FALSE(signer.begin().ok()) << "a signed header without its Signature must be refused";
  ASSERT_TRUE(signEncoderStream(signer, secret, s.signature.hmac));
  ASSERT_TRUE(host::encodeLog(s, 18, &log).ok());

  host::Session d;
  ASSERT_TRUE(host::decodeLog(log, &d).ok());
  ASSERT_TRUE(d.has_signature);
  EXPECT_EQ(d.signature.key_id, 42u);
  EXPECT_EQ(d.signed_message.size(), signer.signedBytes());
  uint8_t mac[kHmacBytes];
  hmacSha256(secret, kDeviceSecretBytes, d.signed_message.data(), d.signed_message.size(), mac);
  EXPECT_TRUE(hmacEqual(mac, d.signature.hmac));
  const std::string answer = host::testeeAnswer("verify:" + hexOf(secret, 32) + host::hexEncode(log));
  EXPECT_NE(answer.find("\"verdict\":\"valid\""), std::string::npos) << answer;
  secret[0] ^= 1;
  const std::string other = host::testeeAnswer("verify:" + hexOf(secret, 32) + host::hexEncode(log));
  EXPECT_NE(other.find("\"verdict\":\"invalid\""), std::string::npos) << other;
}

TEST(SignedCapture, SetSecretRoundTrips) {
  ControlCommand c{};
  c.op = CommandOp::SetSecret;
  c.key_id = 0xDEADBEEF;
  for (uint32_t i = 0; i < kDeviceSecretBytes; ++i) c.secret[i] = static_cast<uint8_t>(255 - i);
  uint8_t out[kCommandBytesMax];
  ASSERT_EQ(commandEncode(c, out, sizeof out), 37u);
  ControlCommand back{};
  ASSERT_TRUE(commandDecode(out, 37, &back).ok());
  EXPECT_EQ(back.key_id, c.key_id);
  EXPECT_EQ(hexOf(back.secret, 32), hexOf(c.secret, 32));
  EXPECT_EQ(commandDecode(out, 36, &back).result, FrameResult::BadLength);
}

}  // namespace
}  // namespace test
}  // namespace frame_spec
}  // namespace moladis
