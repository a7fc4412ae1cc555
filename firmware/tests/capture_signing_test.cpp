// Signed captures on the device (issue 24 row 11, SPEC 13): set_secret, then every capture the
// core sends carries a Signature whose HMAC covers exactly the stream before it, at any MTU and
// through resends; the ACK's CRC covers the Signature; key 0 stops signing.
#include <gtest/gtest.h>

#include <string.h>

#include "moladis/core/device.h"
#include "moladis/frame_spec/signature.h"
#include "test_support.h"

namespace moladis {
namespace {

using core::CommandResult;
using fakes::DeviceRig;
using testing::Bytes;

struct SignedDecoded : testing::Decoded {
  void onSignature(const frame_spec::Signature& s, const frame_spec::StreamBytes& stream, uint32_t n) override {
    signature = s;
    has_signature = true;
    signed_bytes.resize(n);
    stream.read(0, signed_bytes.data(), n);
  }
  bool has_signature = false;
  frame_spec::Signature signature{};
  Bytes signed_bytes;
};

std::unique_ptr<SignedDecoded> decodeSigned(const Bytes& log) {
  auto d = std::make_unique<SignedDecoded>();
  static std::vector<uint32_t> slots(frame_spec::kSeqSlotsFull);
  frame_spec::LogDecoder decoder(slots.data(), static_cast<uint32_t>(slots.size()));
  d->result = decoder.decode(log.data(), log.size(), *d);
  return d;
}

class SigningTest : public ::testing::Test {
 protected:
  DeviceRig rig{core::kLsm9ds1_16g};
  std::vector<core::ImuReading> readings = testing::syntheticThrow(core::kLsm9ds1_16g);
  uint8_t secret[32];

  void SetUp() override {
    for (int i = 0; i < 32; ++i) secret[i] = static_cast<uint8_t>(0xA0 + i);
  }

  CommandResult setSecret(uint32_t key_id) {
    frame_spec::ControlCommand c = {};
    c.op = frame_spec::CommandOp::SetSecret;
    c.key_id = key_id;
    memcpy(c.secret, secret, 32);
    return rig.command(c);
  }

  std::vector<Bytes> captureAndSend(uint16_t mtu, uint16_t* id) {
    rig.capture(readings);
    *id = rig.store->newestHeld()->header.capture_id;
    rig.connect(mtu);
    rig.ble.notifications.clear();
    EXPECT_EQ(rig.startTransfer(*id), CommandResult::Ok);
    rig.drain();
    return rig.ble.notifications;
  }

  bool verifies(const SignedDecoded& d) const {
    uint8_t mac[frame_spec::kHmacBytes];
    frame_spec::hmacSha256(secret, 32, d.signed_bytes.data(), d.signed_bytes.size(), mac);
    return frame_spec::hmacEqual(mac, d.signature.hmac);
  }
};

TEST_F(SigningTest, WithoutASecretCapturesAreUnsigned) {
  uint16_t id = 0;
  const auto d = decodeSigned(testing::logOf(captureAndSend(247, &id)));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_FALSE(d->has_signature);
  EXPECT_FALSE(d->header.isSigned());
}

TEST_F(SigningTest, AfterSetSecretEveryCaptureIsSignedAndVerifiesAtAnyMtu) {
  ASSERT_EQ(setSecret(7), CommandResult::Ok);
  EXPECT_EQ(rig.device.signingKeyId(), 7u);
  for (uint16_t mtu : {23, 247}) {
    uint16_t id = 0;
    const std::vector<Bytes> sent = captureAndSend(mtu, &id);
    const auto d = decodeSigned(testing::logOf(sent));
    ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result) << " at MTU " << mtu;
    ASSERT_TRUE(d->has_signature) << mtu;
    EXPECT_TRUE(d->header.isSigned());
    EXPECT_EQ(d->signature.key_id, 7u);
    EXPECT_TRUE(verifies(*d)) << mtu;
    // the ACK repeats the CRC the SessionEnd carries, which covers the Signature
    EXPECT_EQ(rig.ack(id, d->end.crc32), CommandResult::Ok);
    secret[0] ^= 1;
    EXPECT_FALSE(verifies(*d)) << "another secret must not verify";
    secret[0] ^= 1;
  }
}

TEST_F(SigningTest, AResendOfTheSignatureIsByteIdentical) {
  ASSERT_EQ(setSecret(3), CommandResult::Ok);
  uint16_t id = 0;
  const std::vector<Bytes> sent = captureAndSend(23, &id);
  const uint16_t last = static_cast<uint16_t>(sent.size() - 1);
  rig.ble.notifications.clear();
  ASSERT_EQ(rig.resend(id, static_cast<uint16_t>(last - 3), last), CommandResult::Ok);
  rig.drain();
  ASSERT_EQ(rig.ble.notifications.size(), 4u);
  for (size_t k = 0; k < 4; ++k) EXPECT_EQ(rig.ble.notifications[k], sent[last - 3 + k]) << k;
}

TEST_F(SigningTest, KeyZeroStopsSigning) {
  ASSERT_EQ(setSecret(5), CommandResult::Ok);
  ASSERT_EQ(setSecret(0), CommandResult::Ok);
  EXPECT_EQ(rig.device.signingKeyId(), 0u);
  uint16_t id = 0;
  const auto d = decodeSigned(testing::logOf(captureAndSend(247, &id)));
  ASSERT_TRUE(d->result.error.ok());
  EXPECT_FALSE(d->has_signature);
}

TEST_F(SigningTest, AShortSetSecretIsBadLengthAndChangesNothing) {
  ASSERT_EQ(setSecret(9), CommandResult::Ok);
  uint8_t bytes[36] = {frame_spec::kSetSecretOp, 1, 0, 0, 0};
  EXPECT_EQ(rig.device.onControlWrite(bytes, sizeof bytes), CommandResult::BadLength);
  EXPECT_EQ(rig.device.signingKeyId(), 9u);
}

}  // namespace
}  // namespace moladis
