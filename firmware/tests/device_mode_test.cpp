// set_mode, delete_throw and list_held on the device (SPEC 6, ops 0x11-0x13), and status version 3.
#include <gtest/gtest.h>

#include <vector>

#include "device_rig.h"
#include "moladis/frame_spec/status.h"
#include "moladis/frame_spec/throw_summary.h"
#include "test_support.h"

namespace moladis {
namespace {

using core::CommandResult;
using core::DeviceState;
using fakes::DeviceRig;

// The wire ops (SPEC 6); 0x10 is set_secret (signed captures), released before these.
constexpr uint8_t kSetMode = frame_spec::spec::kOpSetMode;
constexpr uint8_t kDeleteThrow = frame_spec::spec::kOpDeleteThrow;
constexpr uint8_t kListHeld = frame_spec::spec::kOpListHeld;
static_assert(kSetMode == 0x11 && kDeleteThrow == 0x12 && kListHeld == 0x13, "SPEC 6 op table");

frame_spec::DeviceStatus statusOf(const DeviceRig& rig) {
  frame_spec::DeviceStatus st = {};
  const frame_spec::FrameError e = frame_spec::statusDecode(rig.ble.status.data(), rig.ble.status.size(), &st);
  EXPECT_TRUE(e.ok()) << frame_spec::frameResultName(e.result);
  return st;
}

CommandResult write(DeviceRig& rig, std::vector<uint8_t> bytes) {
  return rig.device.onControlWrite(bytes.data(), bytes.size());
}

class DeviceModeTest : public ::testing::Test {
 protected:
  DeviceRig rig{core::kLsm9ds1_16g};
  std::vector<core::ImuReading> readings = testing::syntheticThrow(core::kLsm9ds1_16g);
  uint16_t captureOne() {
    rig.capture(readings);
    EXPECT_EQ(rig.device.state(), DeviceState::Ready);
    return rig.store->newestHeld()->header.capture_id;
  }
};

TEST_F(DeviceModeTest, SetModeIsReportedInStatusVersion3AndBadValuesAreRefused) {
  rig.device.poll();
  ASSERT_EQ(rig.ble.status.size(), 20u) << "status version 3 fits one notification at MTU 23";
  EXPECT_EQ(statusOf(rig).vault_flags & frame_spec::spec::kVaultFlagContinuous, 0);
  EXPECT_EQ(write(rig, {kSetMode, 0x01}), CommandResult::BadRange) << "no session vault: nothing could keep a throw";
  EXPECT_EQ(rig.device.mode(), frame_spec::DeviceMode::Button);
  rig.attachSessionVault();
  EXPECT_EQ(write(rig, {kSetMode, 0x01}), CommandResult::Ok);
  rig.device.poll();
  EXPECT_EQ(rig.device.mode(), frame_spec::DeviceMode::Continuous);
  EXPECT_NE(statusOf(rig).vault_flags & frame_spec::spec::kVaultFlagContinuous, 0);
  EXPECT_EQ(write(rig, {kSetMode, 0x02}), CommandResult::BadRange);
  EXPECT_EQ(rig.device.mode(), frame_spec::DeviceMode::Continuous) << "a refused value changes nothing";
  EXPECT_EQ(write(rig, {kSetMode}), CommandResult::BadLength);
  EXPECT_EQ(rig.device.state(), DeviceState::Idle);
  EXPECT_EQ(statusOf(rig).vault_capacity, core::kSessionVaultRegions) << "continuous: the session vault's capacity";
  rig.device.pressLeft();
  EXPECT_EQ(rig.device.state(), DeviceState::Idle) << "continuous: the button takes no capture";
  EXPECT_EQ(rig.device.lastResult(), CommandResult::Busy);
  EXPECT_EQ(write(rig, {kSetMode, 0x00}), CommandResult::Ok);
  EXPECT_EQ(rig.device.mode(), frame_spec::DeviceMode::Button);
  EXPECT_EQ(rig.device.sampler(), nullptr);
  rig.device.poll();
  EXPECT_EQ(statusOf(rig).vault_capacity, core::kCaptureSlots) << "button: the RAM slots, as before";
}

TEST_F(DeviceModeTest, ContinuousModeIsRefusedWhileButtonCapturesAreHeld) {
  rig.attachSessionVault();
  const uint16_t first = captureOne();
  EXPECT_EQ(write(rig, {kSetMode, 0x01}), CommandResult::Busy) << "the held capture's slot would become the ring";
  EXPECT_EQ(rig.device.mode(), frame_spec::DeviceMode::Button);
  EXPECT_EQ(write(rig, {kDeleteThrow, static_cast<uint8_t>(first & 0xFF), static_cast<uint8_t>(first >> 8)}),
            CommandResult::Ok);
  EXPECT_EQ(write(rig, {kSetMode, 0x01}), CommandResult::Ok);
  EXPECT_NE(rig.device.sampler(), nullptr);
}

TEST_F(DeviceModeTest, ListHeldSendsOneSummaryPerHeldCaptureOldestFirstAndFullIsReported) {
  const uint16_t first = captureOne();
  const uint16_t second = captureOne();
  rig.device.poll();
  const frame_spec::DeviceStatus st = statusOf(rig);
  EXPECT_EQ(st.captures_held, 2);
  EXPECT_NE(st.vault_flags & frame_spec::spec::kVaultFlagFull, 0) << "both slots held: a new throw would not be kept";
  EXPECT_EQ(st.vault_capacity, core::kCaptureSlots);
  rig.ble.throws.clear();
  EXPECT_EQ(write(rig, {kListHeld}), CommandResult::Ok);
  ASSERT_EQ(rig.ble.throws.size(), 2u);
  frame_spec::ThrowSummary a = {}, b = {};
  ASSERT_TRUE(frame_spec::throwSummaryDecode(rig.ble.throws[0].data(), rig.ble.throws[0].size(), &a).ok());
  ASSERT_TRUE(frame_spec::throwSummaryDecode(rig.ble.throws[1].data(), rig.ble.throws[1].size(), &b).ok());
  EXPECT_EQ(a.throw_id, first);
  EXPECT_EQ(b.throw_id, second);
  EXPECT_FALSE(a.detected) << "button captures";
  EXPECT_EQ(a.sample_count, core::kCaptureSamples);
  EXPECT_EQ(a.peak_speed_cmps, rig.device.lastPeakSpeedCmps());
}

TEST_F(DeviceModeTest, DeleteThrowForgetsOneHeldCaptureWithoutItsCrc) {
  const uint16_t first = captureOne();
  const uint16_t second = captureOne();
  EXPECT_EQ(write(rig, {kDeleteThrow, static_cast<uint8_t>(first & 0xFF), static_cast<uint8_t>(first >> 8)}), CommandResult::Ok);
  EXPECT_EQ(rig.store->heldCount(), 1);
  EXPECT_EQ(rig.store->oldestHeld()->header.capture_id, second);
  EXPECT_EQ(write(rig, {kDeleteThrow, static_cast<uint8_t>(first & 0xFF), static_cast<uint8_t>(first >> 8)}),
            CommandResult::NoSuchCapture);
  rig.device.poll();
  EXPECT_EQ(statusOf(rig).vault_flags & frame_spec::spec::kVaultFlagFull, 0);
}

}  // namespace
}  // namespace moladis
