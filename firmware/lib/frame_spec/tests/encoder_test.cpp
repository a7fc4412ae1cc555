// SessionEncoder: arithmetic layout, on-demand notifications for RESEND, CRC, refusals.
#include <gtest/gtest.h>

#include <algorithm>

#include "test_support.h"

namespace moladis {
namespace frame_spec {
namespace test {
namespace {

using host::Bytes;

class SessionSource : public SampleSource {
 public:
  explicit SessionSource(const host::Session& s) : s_(s) {}
  bool rawSample(uint32_t i, RawSample* out) const override {
    if (i >= s_.raw.size()) return false;
    *out = s_.raw[i];
    return true;
  }
  bool trajectorySample(uint32_t i, TrajectorySample* out) const override {
    if (i >= s_.trajectory.size()) return false;
    *out = s_.trajectory[i];
    return true;
  }

 private:
  const host::Session& s_;
};

struct Case {
  uint32_t samples;
  bool mag;
  uint8_t stride;
  uint16_t mtu;
};

class EncoderCases : public ::testing::TestWithParam<Case> {};

// A 6 s capture at 476 Hz and small edge shapes, at MTU 23, 100 and 247.
INSTANTIATE_TEST_SUITE_P(Shapes, EncoderCases,
                         ::testing::Values(Case{2856, false, 4, 23}, Case{2856, false, 4, 247}, Case{2856, true, 1, 247},
                                           Case{1, false, 0, 23}, Case{1, true, 1, 247}, Case{17, false, 17, 100},
                                           Case{18, true, 255, 23}, Case{300, true, 3, 50}));

TEST_P(EncoderCases, NotificationsDecodeToTheSessionAndRegenerateIdentically) {
  const Case c = GetParam();
  const host::Session in = makeSession(c.samples, c.mag, c.stride, 42 + c.samples);
  SessionSource source(in);
  const uint8_t chunk = chunkBytesForMtu(c.mtu);
  SessionEncoder enc(in.header, source, chunk);
  ASSERT_TRUE(enc.begin().ok());
  const SessionLayout layout = sessionLayout(in.header);
  ASSERT_EQ(enc.streamBytes(), layout.stream_bytes);
  ASSERT_EQ(enc.notificationCount(), (enc.streamBytes() + chunk - 1) / chunk);

  // In order, as the first transfer sends them.
  Bytes log, stream;
  std::vector<Bytes> values;
  uint8_t buf[kNotificationBytesMax];
  for (uint32_t k = 0; k < enc.notificationCount(); ++k) {
    const size_t n = enc.notification(k, buf, sizeof buf);
    ASSERT_GT(n, 2u);
    ASSERT_EQ(readU16(buf), k);
    if (k + 1 < enc.notificationCount()) {
      ASSERT_EQ(n, chunk + 2u) << "only the last notification may be short";
    }
    ASSERT_LE(n, c.mtu - 3u) << "ArduinoBLE would truncate this notification";
    values.emplace_back(buf, buf + n);
    stream.insert(stream.end(), buf + 2, buf + n);
    log.push_back(static_cast<uint8_t>(n));
    log.push_back(static_cast<uint8_t>(n >> 8));
    log.insert(log.end(), buf, buf + n);
  }
  ASSERT_EQ(stream.size(), enc.streamBytes());
  EXPECT_EQ(readU32(stream.data() + stream.size() - 4), enc.crc32());
  EXPECT_EQ(crc32(stream.data(), stream.size() - 4), enc.crc32());

  // RESEND in any order gives the same bytes, without the encoder holding the stream.
  std::vector<uint32_t> order(enc.notificationCount());
  for (uint32_t k = 0; k < order.size(); ++k) order[k] = static_cast<uint32_t>(order.size() - 1 - k);
  for (uint32_t k : order) {
    const size_t n = enc.notification(k, buf, sizeof buf);
    ASSERT_EQ(Bytes(buf, buf + n), values[k]) << "notification " << k;
  }
  // Arbitrary stream windows agree with the concatenation.
  for (uint32_t pos = 0; pos < stream.size(); pos += 97) {
    uint8_t window[61];
    const size_t n = enc.readStream(pos, window, sizeof window);
    ASSERT_EQ(n, std::min<size_t>(sizeof window, stream.size() - pos));
    ASSERT_TRUE(std::equal(window, window + n, stream.begin() + pos)) << "window at " << pos;
  }

  host::Session out;
  ASSERT_TRUE(host::decodeLog(log, &out).ok());
  EXPECT_EQ(out.notifications, enc.notificationCount());
  EXPECT_EQ(out.chunk_bytes, std::min<uint32_t>(chunk, enc.streamBytes())) << "a one-notification log carries its whole stream";
  EXPECT_EQ(out.end.crc32, enc.crc32());
  ASSERT_EQ(out.raw.size(), in.raw.size());
  for (size_t i = 0; i < in.raw.size(); ++i) {
    ASSERT_EQ(out.raw[i].dt_us, in.raw[i].dt_us) << i;
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(out.raw[i].accel[k], in.raw[i].accel[k]) << i;
      ASSERT_EQ(out.raw[i].gyro[k], in.raw[i].gyro[k]) << i;
      ASSERT_EQ(out.raw[i].mag[k], in.raw[i].mag[k]) << i;
    }
  }
  ASSERT_EQ(out.trajectory.size(), in.trajectory.size());
  for (size_t i = 0; i < in.trajectory.size(); ++i) {
    ASSERT_EQ(out.trajectory[i].speed_mmps, in.trajectory[i].speed_mmps) << i;
    ASSERT_EQ(out.trajectory[i].position_mm[2], in.trajectory[i].position_mm[2]) << i;
  }
}

TEST(SessionEncoder, SixSecondCaptureSizesMatchTheLayoutArithmetic) {
  // 2856 samples, no magnetometer, 17 per frame, trajectory every 4th sample.
  const host::Session s = makeSession(2856, false, 4, 1);
  const SessionLayout l = sessionLayout(s.header);
  EXPECT_EQ(l.raw_frames, 168u);
  EXPECT_EQ(l.traj_count, 714u);
  EXPECT_EQ(l.traj_frames, 42u);
  EXPECT_EQ(l.stream_bytes, 141u + 168u * 8 + 2856u * 14 + 42u * 8 + 714u * 14 + 15u);
}

TEST(SessionEncoder, RefusesWhatTheDecoderWouldRejectOrCannotCarry) {
  host::Session s = makeSession(5, false, 0, 3);
  SessionSource source(s);
  {
    s.raw[3].dt_us = 65536;
    SessionEncoder enc(s.header, source, 18);
    const FrameError e = enc.begin();
    EXPECT_EQ(e.result, FrameResult::ValueOutOfRange);
    EXPECT_EQ(e.offset, 3u) << "the offset names the sample";
    EXPECT_FALSE(enc.ready());
    uint8_t buf[kNotificationBytesMax];
    EXPECT_EQ(enc.notification(0, buf, sizeof buf), 0u) << "nothing is sent before begin() succeeds";
    s.raw[3].dt_us = 65535;
    SessionEncoder ok(s.header, source, 18);
    EXPECT_TRUE(ok.begin().ok()) << "65535 us is the largest step";
  }
  for (uint8_t chunk : {uint8_t{0}, uint8_t{243}}) {
    SessionEncoder enc(s.header, source, chunk);
    EXPECT_EQ(enc.begin().result, FrameResult::ValueOutOfRange) << int{chunk};
  }
  {
    SessionHeader h = s.header;
    h.spec_version = 2;
    SessionEncoder enc(h, source, 18);
    EXPECT_EQ(enc.begin().result, FrameResult::ValueOutOfRange);
  }
  {
    SessionHeader h = s.header;
    h.raw_per_frame = 0;
    SessionEncoder enc(h, source, 18);
    EXPECT_EQ(enc.begin().result, FrameResult::ValueOutOfRange);
  }
  {
    SessionHeader h = s.header;
    h.sample_count = 6;  // one more than the source holds
    SessionEncoder enc(h, source, 18);
    const FrameError e = enc.begin();
    EXPECT_EQ(e.result, FrameResult::BadField);
    EXPECT_EQ(e.offset, 5u);
  }
  {
    // 65536 notifications of one byte is the most a u16 seq can number.
    SessionHeader h = s.header;
    h.sample_count = 5000;
    SessionEncoder enc(h, source, 1);
    EXPECT_EQ(enc.begin().result, FrameResult::ValueOutOfRange);
  }
}

TEST(SessionEncoder, BeginWithKnownCrcSendsTheSameBytes) {
  const host::Session s = makeSession(100, false, 2, 21);
  SessionSource source(s);
  SessionEncoder first(s.header, source, 95);
  ASSERT_TRUE(first.begin().ok());
  SessionEncoder again(s.header, source, 95);
  ASSERT_TRUE(again.begin(first.crc32()).ok());
  ASSERT_EQ(again.notificationCount(), first.notificationCount());
  uint8_t a[kNotificationBytesMax], b[kNotificationBytesMax];
  for (uint32_t k = 0; k < first.notificationCount(); ++k) {
    const size_t n = first.notification(k, a, sizeof a);
    ASSERT_EQ(again.notification(k, b, sizeof b), n);
    ASSERT_TRUE(std::equal(a, a + n, b)) << k;
  }
  SessionEncoder bad(s.header, source, 0);
  EXPECT_EQ(bad.begin(first.crc32()).result, FrameResult::ValueOutOfRange) << "shape checks still apply";
}

TEST(SessionEncoder, NotificationBoundsAndCapacity) {
  const host::Session s = makeSession(40, true, 2, 9);
  SessionSource source(s);
  SessionEncoder enc(s.header, source, 18);
  ASSERT_TRUE(enc.begin().ok());
  uint8_t buf[kNotificationBytesMax];
  EXPECT_EQ(enc.notification(enc.notificationCount(), buf, sizeof buf), 0u);
  EXPECT_EQ(enc.notification(0, buf, 19), 0u) << "a buffer one byte short is refused, not overrun";
  EXPECT_EQ(enc.notification(0, buf, 20), 20u);
}

TEST(SessionEncoder, ChunkBytesFollowTheMtu) {
  EXPECT_EQ(chunkBytesForMtu(23), 18);
  EXPECT_EQ(chunkBytesForMtu(247), 242);
  EXPECT_EQ(chunkBytesForMtu(517), 242);
  EXPECT_EQ(chunkBytesForMtu(100), 95);
  EXPECT_EQ(chunkBytesForMtu(0), 18);
}

}  // namespace
}  // namespace test
}  // namespace frame_spec
}  // namespace moladis
