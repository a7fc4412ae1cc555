// Captures survive a reset: a device writes each processed capture to its vault (internal
// flash on the board, a NOR-flash model here), a new device on the same vault - the state
// after a reset or power loss - holds it again byte-identical, and only the right ACK clears it.
#include "moladis/core/capture_vault.h"

#include <gtest/gtest.h>

#include <string.h>

#include <vector>

#include "device_rig.h"
#include "fake_flash_vault.h"
#include "test_support.h"

namespace moladis {
namespace {

using core::DeviceState;
using core::kVaultBlockBytes;
using testing::FakeFlashVault;

std::vector<testing::Bytes> sendAll(fakes::DeviceRig& rig, uint16_t capture_id) {
  rig.ble.notifications.clear();
  rig.connect(247);
  EXPECT_EQ(rig.startTransfer(capture_id), core::CommandResult::Ok);
  rig.drain();
  return rig.ble.notifications;
}

TEST(CaptureVault, HeldCaptureSurvivesAResetAndOnlyTheRightAckFreesIt) {
  FakeFlashVault vault;
  uint16_t id = 0;
  uint32_t crc = 0;
  std::vector<testing::Bytes> before;
  {
    fakes::DeviceRig rig(core::kLsm9ds1_16g);
    rig.device.attachVault(&vault);
    EXPECT_EQ(rig.device.restoreFromVault(), 0u);  // nothing stored yet
    rig.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
    ASSERT_EQ(rig.device.state(), DeviceState::Ready);
    id = rig.store->newestHeld()->header.capture_id;
    crc = rig.store->newestHeld()->crc32;
    before = sendAll(rig, id);
    ASSERT_GT(before.size(), 200u);
    EXPECT_EQ(rig.device.vaultFailures(), 0u);
  }  // reset: RAM is gone, the vault stays

  fakes::DeviceRig after(core::kLsm9ds1_16g);
  after.device.attachVault(&vault);
  ASSERT_EQ(after.device.restoreFromVault(), 1u);
  EXPECT_EQ(after.device.state(), DeviceState::Ready);
  const core::CaptureSlot* held = after.store->findHeld(id);
  ASSERT_NE(held, nullptr);
  EXPECT_EQ(held->crc32, crc);
  EXPECT_EQ(sendAll(after, id), before);  // byte-identical stream after the reset
  // A wrong ACK frees nothing, in RAM or in flash.
  EXPECT_EQ(after.ack(id, crc ^ 1u), core::CommandResult::CrcMismatch);
  {
    fakes::DeviceRig again(core::kLsm9ds1_16g);
    again.device.attachVault(&vault);
    EXPECT_EQ(again.device.restoreFromVault(), 1u);
  }
  EXPECT_EQ(after.ack(id, crc), core::CommandResult::Ok);
  fakes::DeviceRig last(core::kLsm9ds1_16g);
  last.device.attachVault(&vault);
  EXPECT_EQ(last.device.restoreFromVault(), 0u);
  // Capture numbers go on after the restored one, not back to 1.
  fakes::DeviceRig next(core::kLsm9ds1_16g);
  FakeFlashVault vault2;
  vault2.regions = vault.regions;
  next.device.attachVault(&vault2);
  next.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
  ASSERT_NE(next.store->newestHeld(), nullptr);
  fakes::DeviceRig next_after(core::kLsm9ds1_16g);
  next_after.device.attachVault(&vault2);
  ASSERT_EQ(next_after.device.restoreFromVault(), 1u);
  next_after.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
  EXPECT_EQ(next_after.store->newestHeld()->header.capture_id,
            static_cast<uint16_t>(next.store->newestHeld()->header.capture_id + 1));
}

TEST(CaptureVault, PowerLossDuringTheWriteLeavesNoRecordRatherThanAWrongOne) {
  int total = 0;  // programs of one whole record: the body's blocks, then the head
  {
    FakeFlashVault probe;
    fakes::DeviceRig rig(core::kLsm9ds1_16g);
    rig.device.attachVault(&probe);
    rig.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
    total = probe.programs;
  }
  ASSERT_GT(total, 100);
  for (int cut : {0, 1, total / 2, total - 1}) {  // total - 1: all but the head
    FakeFlashVault vault;
    vault.programs_until_power_loss = cut;
    {
      fakes::DeviceRig rig(core::kLsm9ds1_16g);
      rig.device.attachVault(&vault);
      rig.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
      EXPECT_EQ(rig.device.vaultFailures(), 1u) << "cut " << cut;
    }
    vault.dead = false;
    vault.programs_until_power_loss = -1;
    fakes::DeviceRig after(core::kLsm9ds1_16g);
    after.device.attachVault(&vault);
    EXPECT_EQ(after.device.restoreFromVault(), 0u) << "cut after " << cut << " programs";
    EXPECT_EQ(after.device.state(), DeviceState::Idle);
  }
}

TEST(CaptureVault, ACorruptedBodyIsNotLoaded) {
  FakeFlashVault vault;
  {
    fakes::DeviceRig rig(core::kLsm9ds1_16g);
    rig.device.attachVault(&vault);
    rig.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
  }
  const size_t slot = vault.regions[0][0] == 'M' ? 0 : 1;
  vault.regions[slot][kVaultBlockBytes + 1000] ^= 0x04;  // one flipped bit in a sample
  fakes::DeviceRig after(core::kLsm9ds1_16g);
  after.device.attachVault(&vault);
  EXPECT_EQ(after.device.restoreFromVault(), 0u);
}

}  // namespace
}  // namespace moladis
