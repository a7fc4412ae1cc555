// Seeded random control writes, reconnects at random MTUs and a full BLE stack, thrown at a
// device holding one capture (under ASan + UBSan): every answer is a SPEC 7 result, no
// notification is ever cut, and the capture stays held, byte-identical, until the one ACK
// with its CRC. A phone that misbehaves must not cost the athlete a throw.
#include <gtest/gtest.h>

#include <random>

#include "moladis/core/device.h"
#include "moladis/frame_spec/control_command.h"
#include "moladis/frame_spec/status.h"
#include "test_support.h"

namespace moladis {
namespace {

using core::CommandResult;
using core::DeviceState;
using testing::Bytes;

constexpr uint32_t kSeed = 20261213;
constexpr int kSteps = 4000;
// Total command lengths for ops 1..6 (SPEC 6), to hit well-formed commands often.
constexpr size_t kCommandLength[] = {0, 1, 3, 7, 7, 9, 1};

TEST(DeviceFuzz, RandomCommandsAndReconnectsNeverLoseAHeldCapture) {
  fakes::DeviceRig rig(core::kLsm9ds1_16g);
  rig.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
  ASSERT_EQ(rig.device.state(), DeviceState::Ready);
  const uint16_t id = rig.store->newestHeld()->header.capture_id;
  const uint32_t crc = rig.store->findHeld(id)->crc32;

  std::mt19937 rng(kSeed);  // raw draws only: std distributions differ between libraries
  uint16_t mtu = 247;
  rig.connect(mtu);
  uint32_t commands = 0, transfers_started = 0;
  for (int step = 0; step < kSteps; ++step) {
    const uint32_t action = rng() % 10;
    if (action < 6) {
      uint8_t op = static_cast<uint8_t>(rng() % 9);  // 0 and 7, 8 are unknown ops
      if (op == 1) op = 6;  // no new capture: this test is about the one held
      uint8_t bytes[12];
      for (uint8_t& b : bytes) b = static_cast<uint8_t>(rng());
      bytes[0] = op;
      size_t len = (op >= 1 && op <= 6 && rng() % 4 != 0) ? kCommandLength[op] : rng() % sizeof bytes;
      if (len >= 3 && rng() % 2 == 0) {  // aim at the held capture (or "oldest")
        const uint16_t target = rng() % 2 == 0 ? id : 0xFFFF;
        bytes[1] = static_cast<uint8_t>(target);
        bytes[2] = static_cast<uint8_t>(target >> 8);
      }
      if (op == 4 && len == 7) {  // ACK: op, u16 capture_id, u32 crc32
        uint32_t wrong = static_cast<uint32_t>(bytes[3] | bytes[4] << 8 | bytes[5] << 16) |
                         static_cast<uint32_t>(bytes[6]) << 24;
        if (wrong == crc) wrong ^= 1u;  // every ACK here carries a wrong CRC
        for (int k = 0; k < 4; ++k) bytes[3 + k] = static_cast<uint8_t>(wrong >> (8 * k));
      }
      const CommandResult r = rig.device.onControlWrite(len == 0 ? nullptr : bytes, len);
      ASSERT_LE(static_cast<uint8_t>(r), static_cast<uint8_t>(CommandResult::BadRange)) << step;
      if (op == 2 && r == CommandResult::Ok) ++transfers_started;
      ++commands;
    } else if (action < 8) {
      for (uint32_t polls = rng() % 300; polls > 0; --polls) {
        rig.clock.now_ms += 1;
        rig.device.poll();
      }
    } else if (action == 8) {
      rig.disconnect();
      const uint32_t pick = rng() % 8;
      mtu = pick == 0 ? 517 : static_cast<uint16_t>(23 + rng() % (247 - 23 + 1));
      rig.connect(mtu);
    } else {
      rig.ble.refuse_next = rng() % 6;
    }
    ASSERT_NE(rig.store->findHeld(id), nullptr) << "capture freed at step " << step;
    ASSERT_EQ(rig.store->findHeld(id)->crc32, crc) << step;
    ASSERT_EQ(rig.ble.truncated, 0u) << "a notification was cut at step " << step;
    frame_spec::DeviceStatus st = {};
    ASSERT_TRUE(frame_spec::statusDecode(rig.ble.status.data(), rig.ble.status.size(), &st).ok()) << step;
  }
  // The random walk must have reached the transfer paths, or it tested nothing.
  EXPECT_GT(commands, 1000u);
  EXPECT_GT(transfers_started, 10u);

  // Afterwards a well-behaved app still gets the whole capture and frees it with the ACK.
  rig.ble.refuse_next = 0;
  rig.disconnect();
  rig.connect(247);
  const uint8_t abort_cmd[] = {0x06};
  rig.device.onControlWrite(abort_cmd, sizeof abort_cmd);
  rig.ble.notifications.clear();
  ASSERT_EQ(rig.startTransfer(id), CommandResult::Ok);
  rig.drain();
  const auto d = testing::decodeLog(testing::logOf(rig.ble.notifications));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->raw.size(), core::kCaptureSamples);
  EXPECT_EQ(d->end.crc32, crc);
  EXPECT_EQ(rig.ack(id, crc), CommandResult::Ok);
  EXPECT_EQ(rig.store->findHeld(id), nullptr);
}

}  // namespace
}  // namespace moladis
