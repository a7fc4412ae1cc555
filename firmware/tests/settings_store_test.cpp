// The settings record (settings_store.h) and the mode it brings back after a reset: a Device
// rebooted on the same NOR flash comes up in the mode set_mode last chose, and a power cut at
// any step of a save leaves a valid mode (the old one or the new one).
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "device_rig.h"
#include "moladis/core/settings_store.h"
#include "moladis/frame_spec/status.h"

namespace moladis {
namespace {

using core::CommandResult;
using core::StoredSettings;
using frame_spec::DeviceMode;
using fakes::DeviceRig;
using fakes::NorFlash;

constexpr uint32_t kBlocks = core::kSettingsRegionBytes / core::kVaultBlockBytes;

NorFlash settingsFlash() {
  NorFlash flash(core::kSettingsRegions, core::kSettingsRegionBytes);
  for (auto& region : flash.mem) std::fill(region.begin(), region.end(), 0xFF);  // as shipped: erased
  return flash;
}

DeviceMode loaded(NorFlash& flash) {
  StoredSettings s = {DeviceMode::Button};
  EXPECT_TRUE(core::settingsLoad(flash, &s)) << "expected a valid record";
  return s.mode;
}

TEST(SettingsStore, NothingStoredReadsAsNoneAndEachSaveIsTheNewest) {
  NorFlash flash = settingsFlash();
  StoredSettings s = {DeviceMode::Continuous};
  EXPECT_FALSE(core::settingsLoad(flash, &s)) << "an erased store holds no settings";
  // Across both regions several times: 16 records a region, the other region erased when full.
  for (int i = 0; i < 5 * static_cast<int>(kBlocks); ++i) {
    const DeviceMode m = i % 3 == 0 ? DeviceMode::Button : DeviceMode::Continuous;
    ASSERT_TRUE(core::settingsSave(flash, StoredSettings{m})) << "save " << i;
    ASSERT_EQ(loaded(flash), m) << "after save " << i;
  }
  // One erase each time a region fills: 80 saves fill 5 regions in turn, the first one needs none.
  EXPECT_EQ(flash.erases, 4);
  EXPECT_EQ(flash.programs, 80);
}

TEST(SettingsStore, GarbageAndTornRecordsAreNotReadAndAreWrittenPast) {
  NorFlash flash = settingsFlash();
  ASSERT_TRUE(core::settingsSave(flash, StoredSettings{DeviceMode::Continuous}));
  // A torn program of the next record: half its bytes landed, the CRC cannot match.
  const std::vector<uint8_t> good(flash.mem[0].begin(), flash.mem[0].begin() + 16);
  for (int i = 0; i < 8; ++i) flash.mem[0][core::kVaultBlockBytes + i] = good[i];
  flash.mem[0][core::kVaultBlockBytes + 9] = 0x00;  // mode byte of a record saying "button", torn
  EXPECT_EQ(loaded(flash), DeviceMode::Continuous) << "the torn record is not read";
  ASSERT_TRUE(core::settingsSave(flash, StoredSettings{DeviceMode::Button}));
  EXPECT_EQ(loaded(flash), DeviceMode::Button);
  EXPECT_EQ(flash.mem[0][2 * core::kVaultBlockBytes], 'M') << "the new record went past the torn block";
  // A record with an unknown mode value (another firmware's layout) is no mode at all.
  NorFlash other = settingsFlash();
  ASSERT_TRUE(core::settingsSave(other, StoredSettings{DeviceMode::Continuous}));
  other.mem[0][9] = 7;
  StoredSettings s = {DeviceMode::Button};
  EXPECT_FALSE(core::settingsLoad(other, &s));
}

TEST(SettingsStore, APowerCutAtEveryStepOfASaveLeavesTheOldModeOrTheNew) {
  // Every step of every save over three region switches: the erase, the program.
  for (int saves_before = 0; saves_before < 3 * static_cast<int>(kBlocks) + 2; ++saves_before) {
    NorFlash base = settingsFlash();
    DeviceMode old_mode = DeviceMode::Button;
    for (int i = 0; i < saves_before; ++i) {
      old_mode = i % 2 == 0 ? DeviceMode::Continuous : DeviceMode::Button;
      ASSERT_TRUE(core::settingsSave(base, StoredSettings{old_mode}));
    }
    const DeviceMode new_mode = old_mode == DeviceMode::Button ? DeviceMode::Continuous : DeviceMode::Button;
    for (long cut = 0; cut < 3; ++cut) {
      NorFlash flash = base;
      flash.cut_at = flash.steps + cut;
      const bool saved = core::settingsSave(flash, StoredSettings{new_mode});
      flash.powerOn();
      StoredSettings s = {DeviceMode::Button};
      const bool found = core::settingsLoad(flash, &s);
      if (saves_before == 0 && !saved) {
        EXPECT_FALSE(found) << "nothing was ever saved, cut at step " << cut;
        continue;
      }
      ASSERT_TRUE(found) << saves_before << " saves, cut at step " << cut << ": no valid mode left";
      EXPECT_EQ(s.mode, saved ? new_mode : old_mode) << saves_before << " saves, cut at step " << cut;
    }
  }
}

// A wristband: the session vault's flash and the settings' flash, both kept across reboots.
struct Band {
  NorFlash session{core::kSessionVaultRegions, core::kSessionVaultRegionBytes};
  NorFlash settings = settingsFlash();
  // A power-on: a new Device (fresh RAM) on the same flash, booted as the sketch boots it.
  std::unique_ptr<DeviceRig> boot() {
    std::unique_ptr<DeviceRig> rig(new DeviceRig(core::kLsm9ds1_16g));
    rig->attachSessionVault(core::kSessionVaultRegions, &session);
    rig->device.attachSettingsFlash(&settings);
    EXPECT_EQ(rig->device.restoreMode(), CommandResult::Ok);
    rig->device.poll();
    return rig;
  }
};

bool statusSaysContinuous(const DeviceRig& rig) {
  frame_spec::DeviceStatus st = {};
  EXPECT_TRUE(frame_spec::statusDecode(rig.ble.status.data(), rig.ble.status.size(), &st).ok());
  return (st.vault_flags & frame_spec::spec::kVaultFlagContinuous) != 0;
}

TEST(DeviceSettings, ARebootedDeviceComesUpInTheModeSetModeLastChose) {
  Band band;
  {
    auto rig = band.boot();
    EXPECT_EQ(rig->device.mode(), DeviceMode::Button) << "nothing stored: button, as before";
    ASSERT_EQ(rig->setMode(DeviceMode::Continuous), CommandResult::Ok);
  }
  {
    auto rig = band.boot();
    EXPECT_EQ(rig->device.mode(), DeviceMode::Continuous);
    EXPECT_NE(rig->device.sampler(), nullptr) << "continuous mode runs, not only its flag";
    EXPECT_TRUE(statusSaysContinuous(*rig));
    const long programs = band.settings.programs;
    EXPECT_EQ(rig->setMode(DeviceMode::Continuous), CommandResult::Ok);
    EXPECT_EQ(band.settings.programs, programs) << "the same mode again (an app setting it on connecting) writes nothing";
    ASSERT_EQ(rig->setMode(DeviceMode::Button), CommandResult::Ok);
  }
  {
    auto rig = band.boot();
    EXPECT_EQ(rig->device.mode(), DeviceMode::Button);
    EXPECT_FALSE(statusSaysContinuous(*rig));
  }
  // Without the session flash (it failed at boot) the stored continuous mode cannot run.
  ASSERT_TRUE(core::settingsSave(band.settings, StoredSettings{DeviceMode::Continuous}));
  DeviceRig bare(core::kLsm9ds1_16g);
  bare.device.attachSettingsFlash(&band.settings);
  EXPECT_EQ(bare.device.restoreMode(), CommandResult::BadRange);
  EXPECT_EQ(bare.device.mode(), DeviceMode::Button);
}

TEST(DeviceSettings, APowerCutDuringSetModesSaveLeavesAValidModeAfterReboot) {
  for (int changes_before = 0; changes_before < 2 * static_cast<int>(kBlocks) + 2; ++changes_before) {
    for (long cut = 0; cut < 3; ++cut) {
      Band band;
      DeviceMode old_mode = DeviceMode::Button;
      {
        auto rig = band.boot();
        for (int i = 0; i < changes_before; ++i) {
          old_mode = old_mode == DeviceMode::Button ? DeviceMode::Continuous : DeviceMode::Button;
          ASSERT_EQ(rig->setMode(old_mode), CommandResult::Ok);
        }
        const DeviceMode new_mode = old_mode == DeviceMode::Button ? DeviceMode::Continuous : DeviceMode::Button;
        band.settings.cut_at = band.settings.steps + cut;
        EXPECT_EQ(rig->setMode(new_mode), CommandResult::Ok) << "the mode changes in RAM whatever the flash did";
        band.settings.powerOn();
      }
      auto rig = band.boot();
      const DeviceMode after = rig->device.mode();
      const DeviceMode new_mode = old_mode == DeviceMode::Button ? DeviceMode::Continuous : DeviceMode::Button;
      EXPECT_TRUE(after == old_mode || after == new_mode);
      StoredSettings s = {DeviceMode::Button};
      if (core::settingsLoad(band.settings, &s)) {
        EXPECT_EQ(after, s.mode) << changes_before << " changes, cut at step " << cut;
      } else {
        EXPECT_EQ(changes_before, 0) << "a valid record was lost: " << changes_before << " changes, cut " << cut;
        EXPECT_EQ(after, DeviceMode::Button);
      }
      if (changes_before > 0) {
        ASSERT_TRUE(core::settingsLoad(band.settings, &s)) << changes_before << " changes, cut " << cut;
      }
    }
  }
}

}  // namespace
}  // namespace moladis
