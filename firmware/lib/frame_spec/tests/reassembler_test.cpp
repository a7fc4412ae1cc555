// LogReassembler: the receiving side of a transfer with loss, duplicates, reordering and
// RESEND, ending in a log that LogDecoder accepts.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "test_support.h"

namespace moladis {
namespace frame_spec {
namespace test {
namespace {

using host::Bytes;

std::vector<Bytes> notificationsOf(const host::Session& s, uint32_t chunk) {
  Bytes log;
  EXPECT_TRUE(host::encodeLog(s, chunk, &log).ok());
  std::vector<Bytes> out;
  for (size_t o = 0; o < log.size();) {
    const size_t n = readU16(&log[o]);
    out.emplace_back(log.begin() + static_cast<long>(o + 2), log.begin() + static_cast<long>(o + 2 + n));
    o += 2 + n;
  }
  return out;
}

struct Receiver {
  explicit Receiver(size_t capacity = 1 << 20)
      : buffer(new uint8_t[capacity]), slots(new uint32_t[kMaxNotifications]), r(buffer.get(), capacity, slots.get(), kMaxNotifications) {}
  PushResult push(const Bytes& v) { return r.push(v.data(), v.size()); }
  std::vector<SeqRange> missing() const {
    SeqRange ranges[64];
    const size_t n = r.missingRanges(ranges, 64);
    return std::vector<SeqRange>(ranges, ranges + std::min<size_t>(n, 64));
  }
  Bytes log() const { return Bytes(r.log(), r.log() + r.logBytes()); }
  std::unique_ptr<uint8_t[]> buffer;
  std::unique_ptr<uint32_t[]> slots;
  LogReassembler r;
};

TEST(LogReassembler, LossAndResendEndInADecodableLog) {
  const host::Session s = makeSession(200, true, 4, 31);
  const std::vector<Bytes> n = notificationsOf(s, 18);
  Receiver rx;
  EXPECT_EQ(rx.missing().size(), 1u);
  EXPECT_EQ(rx.missing()[0].from_seq, 0);
  for (size_t k = 0; k < n.size(); ++k) {
    // Lost: 9 (after the 8 notifications of the header), 40-41, and the tail.
    if (k == 9 || k == 40 || k == 41 || k + 1 == n.size()) continue;
    ASSERT_EQ(rx.push(n[k]), PushResult::New) << k;
  }
  EXPECT_TRUE(rx.r.headerKnown());
  EXPECT_EQ(rx.r.expectedNotifications(), n.size());
  EXPECT_FALSE(rx.r.complete());
  const std::vector<SeqRange> m = rx.missing();
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].from_seq, 9);
  EXPECT_EQ(m[0].to_seq, 9);
  EXPECT_EQ(m[1].from_seq, 40);
  EXPECT_EQ(m[1].to_seq, 41);
  EXPECT_EQ(m[2].from_seq, n.size() - 1);
  EXPECT_EQ(m[2].to_seq, kLastSeqOpen);

  // A RESEND of 40..last also repeats what already arrived: those are dropped as duplicates.
  for (size_t k = 40; k < n.size(); ++k) rx.push(n[k]);
  EXPECT_EQ(rx.r.duplicates(), n.size() - 40 - 3);
  EXPECT_FALSE(rx.r.complete()) << "seq 9 is still missing";
  EXPECT_EQ(rx.push(n[9]), PushResult::New);
  EXPECT_TRUE(rx.r.complete());
  EXPECT_TRUE(rx.missing().empty());

  host::Session out;
  ASSERT_TRUE(host::decodeLog(rx.log(), &out).ok());
  EXPECT_EQ(out.raw.size(), 200u);
  EXPECT_EQ(out.notifications, n.size());
}

TEST(LogReassembler, ShuffledArrivalCompletesAndDecodes) {
  const host::Session s = makeSession(120, false, 2, 8);
  std::vector<Bytes> n = notificationsOf(s, 242);
  std::mt19937 rng(1234);
  std::shuffle(n.begin(), n.end(), rng);
  Receiver rx;
  for (const Bytes& v : n) ASSERT_EQ(rx.push(v), PushResult::New);
  EXPECT_TRUE(rx.r.complete());
  host::Session out;
  EXPECT_TRUE(host::decodeLog(rx.log(), &out).ok());
}

TEST(LogReassembler, ConflictsInvalidAndFullAreDropped) {
  const host::Session s = makeSession(10, false, 0, 2);
  const std::vector<Bytes> n = notificationsOf(s, 18);
  Receiver rx;
  ASSERT_EQ(rx.push(n[0]), PushResult::New);
  Bytes changed = n[0];
  changed[5] ^= 1;
  EXPECT_EQ(rx.push(changed), PushResult::Conflict);
  EXPECT_EQ(rx.r.conflicts(), 1u);
  EXPECT_EQ(rx.push(Bytes{0, 0}), PushResult::Invalid);
  EXPECT_EQ(rx.push(Bytes(245, 0)), PushResult::Invalid);
  EXPECT_EQ(rx.r.logBytes(), 22u) << "only the first copy is in the log";

  Receiver tiny(30);
  EXPECT_EQ(tiny.push(n[0]), PushResult::New);
  EXPECT_EQ(tiny.push(n[1]), PushResult::Full);
  tiny.r.reset();
  EXPECT_EQ(tiny.r.logBytes(), 0u);
  EXPECT_EQ(tiny.push(n[1]), PushResult::New) << "reset forgets seqs and frees the buffer";
}

TEST(LogReassembler, HeaderSpanningNotificationsIsLearnedWhenContiguous) {
  const host::Session s = makeSession(3, false, 0, 4);
  const std::vector<Bytes> n = notificationsOf(s, 18);  // the 141-byte header spans 8 notifications
  Receiver rx;
  for (size_t k = 1; k < n.size(); ++k) rx.push(n[k]);
  EXPECT_FALSE(rx.r.headerKnown()) << "seq 0 is missing";
  rx.push(n[0]);
  EXPECT_TRUE(rx.r.headerKnown());
  EXPECT_EQ(rx.r.header().sample_count, 3u);
  EXPECT_TRUE(rx.r.complete());
}

}  // namespace
}  // namespace test
}  // namespace frame_spec
}  // namespace moladis
