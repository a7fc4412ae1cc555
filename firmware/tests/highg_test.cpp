// The high-g add-on in the core: detection at boot, the window a capture keeps, and a dual
// capture from the sampling loop to a spec_version 2 stream the device codec decodes.
#include "moladis/core/highg.h"

#include <gtest/gtest.h>
#include <math.h>

#include <map>
#include <utility>

#include "fake_flash_vault.h"
#include "moladis/core/device.h"
#include "test_support.h"

namespace moladis {
namespace {

using core::HighGKind;

class FakeBus final : public core::RegisterReader {
 public:
  std::map<std::pair<uint8_t, uint8_t>, uint8_t> regs;
  bool readRegister(uint8_t address, uint8_t reg, uint8_t* value) override {
    auto it = regs.find({address, reg});
    if (it == regs.end()) return false;
    *value = it->second;
    return true;
  }
};

TEST(HighGDetect, Adxl375AtEitherAddress) {
  for (uint8_t address : {0x53, 0x1D}) {
    FakeBus bus;
    bus.regs[{address, 0x00}] = 0xE5;
    const core::HighGDetection d = core::detectHighG(bus);
    EXPECT_EQ(d.kind, HighGKind::Adxl375);
    EXPECT_EQ(d.address, address);
  }
}

TEST(HighGDetect, H3lis331dlAtEitherAddress) {
  for (uint8_t address : {0x18, 0x19}) {
    FakeBus bus;
    bus.regs[{address, 0x0F}] = 0x32;
    const core::HighGDetection d = core::detectHighG(bus);
    EXPECT_EQ(d.kind, HighGKind::H3lis331dl);
    EXPECT_EQ(d.address, address);
    EXPECT_STREQ(core::highGKindName(d.kind), "H3LIS331DL");
  }
}

TEST(HighGDetect, AbsentOrOtherPartsAreNone) {
  FakeBus empty;
  EXPECT_EQ(core::detectHighG(empty).kind, HighGKind::None);
  FakeBus others;
  others.regs[{0x53, 0x00}] = 0xE6;  // ADXL345 class id, not the ADXL375
  others.regs[{0x19, 0x0F}] = 0x33;  // LIS3DH/LSM303 accelerometer
  EXPECT_EQ(core::detectHighG(others).kind, HighGKind::None);
  EXPECT_EQ(core::highGConfigFor(HighGKind::None), nullptr);
  EXPECT_STREQ(core::highGKindName(HighGKind::None), "none");
}

core::HighGReading at(uint32_t t_us, int16_t x) { return core::HighGReading{t_us, {x, 0, 0}}; }

TEST(HighGWindow, StoresTheMeanOfEach5msAt200HzForEitherPart) {
  // ADXL375 at 800 Hz: 4 readings a bin; H3LIS331DL at 1000 Hz: 5. Either way 200 Hz stored.
  for (const uint32_t period_us : {1250u, 1000u}) {
    std::unique_ptr<core::HighGWindow> w(new core::HighGWindow());
    w->reset();
    const uint32_t t0 = 7000, phase = 300;  // readings 300 us into each bin of raw sample 0's clock
    for (uint32_t i = 0; i < 400; ++i) {
      w->push(at(t0 + phase + i * period_us, static_cast<int16_t>(3 * i)), t0);
    }
    const uint32_t per_bin = 5000 / period_us;
    // The last bin is still open (a later reading closes it).
    EXPECT_EQ(w->count(), 400 / per_bin - 1) << period_us;
    frame_spec::HighGSample s;
    ASSERT_TRUE(w->sample(1, &s));
    // Bin 1 holds readings per_bin..2 per_bin - 1, values 3i: their mean.
    EXPECT_EQ(s.accel[0], static_cast<int16_t>(3 * (per_bin + (per_bin - 1) / 2.0) + 0.5)) << period_us;
    int32_t t = 0;
    ASSERT_TRUE(w->frameTime(0, &t));
    // The first sample's time: the mean of its readings' times.
    // (kept in 20 us units: the frame time's resolution)
    const double mean_us = phase + (per_bin - 1) * period_us / 2.0;
    EXPECT_EQ(t, static_cast<int32_t>(std::lround(mean_us / 20.0) * 20)) << period_us;
  }
}

TEST(HighGWindow, KeepsTheLastFourFramesOf4Point8Seconds) {
  std::unique_ptr<core::HighGWindow> w(new core::HighGWindow());
  w->reset();
  // 1001 bins of 4 readings at 800 Hz: 1000 stored (the last bin open) = frames 0..4, the last
  // holding 40; frame 0 was overwritten, 1..4 remain (4.8 s x 200 Hz = 960 samples at most).
  for (uint32_t i = 0; i < 4004; ++i) w->push(at(5000 + i * 1250, static_cast<int16_t>(i / 4)), 5000);
  EXPECT_EQ(w->frames(), 4u);
  EXPECT_EQ(w->count(), 760u);
  frame_spec::HighGSample s;
  ASSERT_TRUE(w->sample(0, &s));
  EXPECT_EQ(s.accel[0], 240);
  ASSERT_TRUE(w->sample(759, &s));
  EXPECT_EQ(s.accel[0], 999);
  EXPECT_FALSE(w->sample(760, &s));
  int32_t t = 0;
  ASSERT_TRUE(w->frameTime(0, &t));
  EXPECT_EQ(t, 240 * 5000 + 1880);  // bin 240's readings at +0, 1250, 2500, 3750 us: mean 1875, to 20 us
  ASSERT_TRUE(w->frameTime(3, &t));
  EXPECT_EQ(t, 960 * 5000 + 1880);
  EXPECT_FALSE(w->frameTime(4, &t));
}

TEST(HighGWindow, StopsOneAndAHalfSecondsAfterTheLastImuClip) {
  std::unique_ptr<core::HighGWindow> w(new core::HighGWindow());
  w->reset();
  for (uint32_t i = 0; i < 8000; ++i) {
    const uint32_t t = i * 1250;
    if (i >= 1600 && i < 1900) w->noteImuClip(t);  // clipped from 2.0 s to 2.375 s
    w->push(at(t, static_cast<int16_t>(i / 4)), 0);
  }
  EXPECT_TRUE(w->frozen());
  // Last clip at reading 1899 (2.37375 s); readings up to 1.5 s later are kept: 1899 + 1200 =
  // 3099, in bin 774 (its readings 3096..3099), the last stored.
  frame_spec::HighGSample last;
  ASSERT_TRUE(w->sample(w->count() - 1, &last));
  EXPECT_EQ(last.accel[0], 774);
  frame_spec::HighGSample first;
  ASSERT_TRUE(w->sample(0, &first));
  EXPECT_EQ(first.accel[0], 0);  // the window reaches back to the capture's start: the whole motion
  EXPECT_EQ(w->count(), 775u);
}

TEST(HighGWindow, HoldsAShortGapAndStartsAgainAfterALongOne) {
  std::unique_ptr<core::HighGWindow> w(new core::HighGWindow());
  w->reset();
  uint32_t t = 0;
  for (uint32_t i = 0; i < 8; ++i, t += 1250) w->push(at(t, 10), 0);   // bins 0, 1
  t += 3 * 5000;                                                       // bins 2..4 get nothing
  for (uint32_t i = 0; i < 8; ++i, t += 1250) w->push(at(t, 20), 0);   // bins 5, 6
  // Stored: 0, 1, three held copies of 1's mean, 5 (6 is open).
  ASSERT_EQ(w->count(), 6u);
  frame_spec::HighGSample s;
  ASSERT_TRUE(w->sample(4, &s));
  EXPECT_EQ(s.accel[0], 10);
  ASSERT_TRUE(w->sample(5, &s));
  EXPECT_EQ(s.accel[0], 20);
  t += (core::kHighGMaxHeldBins + 1) * 5000;  // longer than the window may hold over
  for (uint32_t i = 0; i < 8; ++i, t += 1250) w->push(at(t, 30), 0);
  // Bin 6 was stored, then the gap: the window starts again at the next bin.
  ASSERT_EQ(w->count(), 1u);
  ASSERT_TRUE(w->sample(0, &s));
  EXPECT_EQ(s.accel[0], 30);
}

// A throw whose centripetal acceleration reaches about 64 g (1600 dps, 0.8 m): the IMU (+-16 g, clips near 20 g) clips,
// the add-on does not.
double trueAccelG(double t_s, int axis) {
  const double w_dps = (t_s > 1.0 && t_s < 2.0) ? 1600.0 * sin(M_PI * (t_s - 1.0)) : 0.0;
  const double w = w_dps * M_PI / 180.0;
  if (axis == 0) return -w * w * 0.8 / 9.80665;
  return axis == 2 ? 1.0 : 0.0;
}

void captureDual(fakes::DeviceRig& rig, fakes::FakeHighG& highg) {
  rig.device.attachHighG(&highg);
  std::vector<core::ImuReading> readings = testing::syntheticThrow(core::kLsm9ds1_16g, core::kCaptureSamples, 1600.0f);
  rig.device.pressLeft();
  while (rig.device.state() == core::DeviceState::Stabilising) rig.advance(10);
  const uint32_t start_us = rig.clock.now_ms * 1000u;
  rig.imu.replay(readings, start_us);
  highg.replay(trueAccelG, start_us, 6.0);
  while (rig.device.state() == core::DeviceState::Capturing || rig.device.state() == core::DeviceState::Processing) {
    rig.advance(10);
  }
}

TEST(HighGDevice, DualCaptureIsSentAsSpecVersion2WithTheClippedSpanInside) {
  fakes::DeviceRig rig{core::kLsm9ds1_16g};
  fakes::FakeHighG highg(core::kAdxl375_800Hz, rig.clock);
  captureDual(rig, highg);
  ASSERT_EQ(rig.device.state(), core::DeviceState::Ready);
  rig.connect(247);
  ASSERT_EQ(rig.startTransfer(0xFFFF), core::CommandResult::Ok);
  rig.drain();
  const auto d = testing::decodeLog(testing::logOf(rig.ble.notifications));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->header.spec_version, frame_spec::kSpecVersionHighG);
  EXPECT_EQ(d->header.highg.part, static_cast<uint8_t>(frame_spec::HighGPart::Adxl375));
  EXPECT_EQ(d->header.highg.odr_mhz, core::kHighGStoredOdrMhz);  // 200 Hz: the window's 5 ms means
  EXPECT_EQ(d->header.highg.rotation_ppm[0], 1000000);
  // 200 Hz from the capture's first 5 ms to 1.5 s after the last clip: the whole motion.
  ASSERT_GT(d->highg.size(), 600u);
  EXPECT_LT(d->highg_t_us[0], 5000);
  ASSERT_EQ(d->highg_t_us.size(), (d->highg.size() + 239) / 240);
  // The window's samples are the add-on's, at the times the frames say: peak near 40 g inside.
  double peak_g = 0;
  for (size_t i = 0; i < d->highg.size(); ++i) {
    const double t_s = (d->highg_t_us[i / 240] + (i % 240) * 5000.0) * 1e-6;
    const double g = d->highg[i].accel[0] * 0.049;
    EXPECT_NEAR(g, trueAccelG(t_s, 0), 0.2) << "sample " << i;
    if (-g > peak_g) peak_g = -g;
  }
  EXPECT_GT(peak_g, 39.0);
  // The v1 part is untouched: the IMU's 2856 samples, clipped where the add-on is not.
  EXPECT_EQ(d->raw.size(), core::kCaptureSamples);
  // A RESEND regenerates notifications byte for byte, high-g frames included.
  const std::vector<testing::Bytes> first = rig.ble.notifications;
  rig.ble.notifications.clear();
  ASSERT_EQ(rig.resend(d->header.capture_id, 0, 0xFFFF), core::CommandResult::Ok);
  rig.drain();
  EXPECT_EQ(rig.ble.notifications, first);
  // The ACK must carry this stream's CRC.
  EXPECT_EQ(rig.ack(d->header.capture_id, d->end.crc32), core::CommandResult::Ok);
}

TEST(HighGDevice, AfterAResetTheFlashCopyGoesOutAsItsVersion1Capture) {
  testing::FakeFlashVault vault;
  std::vector<frame_spec::RawSample> raw_before;
  uint16_t id = 0;
  {
    fakes::DeviceRig rig{core::kLsm9ds1_16g};
    fakes::FakeHighG highg(core::kAdxl375_800Hz, rig.clock);
    rig.device.attachVault(&vault);
    captureDual(rig, highg);
    ASSERT_EQ(rig.device.state(), core::DeviceState::Ready);
    ASSERT_TRUE(rig.store->newestHeld()->header.hasHighG());
    id = rig.store->newestHeld()->header.capture_id;
    rig.connect(247);
    ASSERT_EQ(rig.startTransfer(id), core::CommandResult::Ok);
    rig.drain();
    raw_before = testing::decodeLog(testing::logOf(rig.ble.notifications))->raw;
  }  // reset: the high-g window was in RAM only
  fakes::DeviceRig after{core::kLsm9ds1_16g};
  after.device.attachVault(&vault);
  ASSERT_EQ(after.device.restoreFromVault(), 1u);
  after.connect(247);
  ASSERT_EQ(after.startTransfer(id), core::CommandResult::Ok);
  after.drain();
  const auto d = testing::decodeLog(testing::logOf(after.ble.notifications));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->header.spec_version, frame_spec::kSpecVersion);
  EXPECT_TRUE(d->highg.empty());
  ASSERT_EQ(d->raw.size(), raw_before.size());
  for (size_t i = 0; i < raw_before.size(); ++i) {  // field by field: the struct has padding
    ASSERT_EQ(d->raw[i].dt_us, raw_before[i].dt_us) << i;
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(d->raw[i].accel[k], raw_before[i].accel[k]) << i;
      ASSERT_EQ(d->raw[i].gyro[k], raw_before[i].gyro[k]) << i;
      ASSERT_EQ(d->raw[i].mag[k], raw_before[i].mag[k]) << i;
    }
  }
  // Its CRC was recomputed for the v1 stream: the ACK of what arrived frees it.
  EXPECT_EQ(after.ack(id, d->end.crc32), core::CommandResult::Ok);
}

TEST(HighGDevice, WithoutTheAddOnTheCaptureStaysVersion1) {
  fakes::DeviceRig rig{core::kLsm9ds1_16g};
  rig.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
  rig.connect(247);
  ASSERT_EQ(rig.startTransfer(0xFFFF), core::CommandResult::Ok);
  rig.drain();
  const auto d = testing::decodeLog(testing::logOf(rig.ble.notifications));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->header.spec_version, frame_spec::kSpecVersion);
  EXPECT_TRUE(d->highg.empty());
}

}  // namespace
}  // namespace moladis
