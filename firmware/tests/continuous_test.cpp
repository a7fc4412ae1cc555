// Continuous mode's pieces (continuous.h): the ring (also over two pieces of storage), the
// still-aware gyro bias, orientation, and the sampler around the real detector (detect.h): the
// windows it cuts are the standalone detector's, in ring indices, and a gap in the time stamps
// starts the detector over. The whole device path is device_continuous_test.cpp.
#include <gtest/gtest.h>
#include <math.h>

#include <vector>

#include "moladis/core/continuous.h"
#include "moladis/core/sensor.h"

namespace moladis {
namespace core {
namespace {

const SensorConfig& sensor() { return kLsm9ds1_16g; }

PackedSample still(int16_t gyro_bias_counts, uint32_t i) {
  PackedSample s = {};
  s.dt_us = 2101;
  s.accel[2] = static_cast<int16_t>(lround(1.0 / (sensor().accel_scale_ng * 1e-9)));
  s.gyro[0] = gyro_bias_counts;
  s.gyro[1] = static_cast<int16_t>(-gyro_bias_counts / 2);
  s.gyro[2] = static_cast<int16_t>(gyro_bias_counts + ((i % 3) == 0 ? 1 : 0));  // a little noise
  s.mag[0] = static_cast<int16_t>(i);  // tags the sample, so copies can be checked
  return s;
}

core::ImuReading readingOf(const PackedSample& s, uint32_t timestamp_us) {
  core::ImuReading r = {};
  r.timestamp_us = timestamp_us;
  for (int i = 0; i < 3; ++i) {
    r.accel[i] = s.accel[i];
    r.gyro[i] = s.gyro[i];
    r.mag[i] = s.mag[i];
  }
  return r;
}

// 2 s still, a 1.2 s turn about z peaking at 1500 dps with the hand 0.8 m out (|f| far above
// 7 g, clipped at 16 g as the LSM9DS1 would), 2 s still: one throw for the detector. The
// magnetometer's x tags each sample with its index in the stream.
std::vector<core::ImuReading> throwStream(uint32_t repeats = 1) {
  const double g_lsb = sensor().accel_scale_ng * 1e-9, w_lsb = sensor().gyro_scale_udps * 1e-6;
  std::vector<core::ImuReading> out;
  for (uint32_t k = 0; k < repeats; ++k) {
    for (uint32_t i = 0; i < static_cast<uint32_t>(5.2 * 476); ++i) {
      const double t = i / 476.0 - 2.0;
      const double u = t / 1.2;
      const double rate_dps = u <= 0 || u >= 1 ? 0.0 : 1500.0 * pow(sin(M_PI * u), 2.0);
      const double w = rate_dps * M_PI / 180.0;
      core::ImuReading r = {};
      r.timestamp_us = static_cast<uint32_t>(out.size()) * 2101u;
      r.accel[0] = static_cast<int16_t>(fmax(-sensor().accel_clip_counts, -0.8 * w * w / 9.80665 / g_lsb));
      r.accel[2] = static_cast<int16_t>(lround(1.0 / g_lsb));
      r.gyro[2] = static_cast<int16_t>(lround(rate_dps / w_lsb));
      r.mag[0] = static_cast<int16_t>(out.size());
      out.push_back(r);
    }
  }
  return out;
}

TEST(SampleRing, KeepsTheLastCapacitySamplesAndRefusesOverwrittenOnes) {
  std::vector<PackedSample> storage(100);
  SampleRing ring;
  ring.attach(storage.data(), 100);
  for (uint32_t i = 0; i < 250; ++i) ring.push(still(0, i));
  EXPECT_EQ(ring.oldestIndex(), 150u);
  std::vector<PackedSample> out(40);
  ASSERT_TRUE(ring.copy(180, 40, out.data()));
  for (uint32_t i = 0; i < 40; ++i) EXPECT_EQ(out[i].mag[0], static_cast<int16_t>(180 + i));
  EXPECT_FALSE(ring.copy(140, 20, out.data())) << "sample 140 was overwritten";
  EXPECT_FALSE(ring.copy(240, 20, out.data())) << "samples 250.. do not exist yet";
}

TEST(StillBias, LearnsTheBiasAfterASecondStillAndNotWhileMoving) {
  StillBias bias;
  bias.begin(sensor());
  // 0.9 s still: under a second, nothing is learnt.
  for (uint32_t i = 0; i < 428; ++i) bias.update(still(30, i).gyro, still(30, i).accel);
  EXPECT_EQ(bias.updates(), 0u);
  EXPECT_FALSE(bias.still());
  // Moving (a 300 dps swing) resets the count.
  PackedSample moving = still(30, 0);
  moving.gyro[2] = static_cast<int16_t>(300.0 / 0.07);
  bias.update(moving.gyro, moving.accel);
  for (uint32_t i = 0; i < 428; ++i) bias.update(still(30, i).gyro, still(30, i).accel);
  EXPECT_EQ(bias.updates(), 0u) << "the still has to last a second in a row";
  // 4 s more still: the bias converges to the offset (30, -15, ~30.3 counts).
  for (uint32_t i = 0; i < 4 * 476; ++i) bias.update(still(30, i).gyro, still(30, i).accel);
  EXPECT_TRUE(bias.still());
  EXPECT_NEAR(bias.biasCounts()[0], 30.0f, 1.0f);
  EXPECT_NEAR(bias.biasCounts()[1], -15.0f, 1.0f);
  EXPECT_NEAR(bias.biasCounts()[2], 30.33f, 1.0f);
  const float learnt = bias.biasCounts()[2];
  for (int k = 0; k < 200; ++k) bias.update(moving.gyro, moving.accel);
  EXPECT_EQ(bias.biasCounts()[2], learnt) << "no update while the wrist moves";
}

TEST(SampleRing, WrapsAcrossTwoPiecesOfStorage) {
  std::vector<PackedSample> first(60);
  std::vector<uint8_t> extra(40 * sizeof(PackedSample) + 3);  // odd bytes: no alignment assumed
  SampleRing ring;
  ring.attach(first.data(), 60, extra.data() + 1, 40);
  EXPECT_EQ(ring.capacity(), 100u);
  for (uint32_t i = 0; i < 250; ++i) ring.push(still(0, i));
  std::vector<PackedSample> out(100);
  ASSERT_TRUE(ring.copy(150, 100, out.data()));
  for (uint32_t i = 0; i < 100; ++i) ASSERT_EQ(out[i].mag[0], static_cast<int16_t>(150 + i)) << i;
  EXPECT_FALSE(ring.copy(149, 2, out.data()));
  EXPECT_EQ(first[0].mag[0], 200) << "sample 200 went to the first piece";
}

TEST(ContinuousSampler, TracksOrientationWithTheLearntBiasRemoved) {
  std::vector<PackedSample> storage(3000);
  ContinuousSampler sampler(sensor());
  sampler.attachRing(storage.data(), 3000, nullptr, 0);
  uint32_t t_us = 0;
  DetectWindow w;
  auto feed = [&](const PackedSample& s) {
    t_us += s.dt_us;
    sampler.onReading(readingOf(s, t_us), &w);
  };
  const int16_t bias = 40;  // 2.8 dps: uncorrected, 2 s of it would turn 5.6 degrees
  for (uint32_t i = 0; i < 5 * 476; ++i) feed(still(bias, i));
  // Heading is free: what drifted while the bias was still unknown (the first ~1.3 s) stays.
  const float* q0 = sampler.orientation().quaternion();
  const double yaw_before_deg = 2.0 * atan2(q0[3], q0[0]) * 180.0 / M_PI;
  EXPECT_GT(yaw_before_deg, 1.0) << "the test's bias is large enough to matter";
  // 2 s more still: with the bias learnt, no drift.
  for (uint32_t i = 0; i < 2 * 476; ++i) feed(still(bias, i));
  const double yaw_still_deg = 2.0 * atan2(q0[3], q0[0]) * 180.0 / M_PI;
  EXPECT_NEAR(yaw_still_deg, yaw_before_deg, 0.1) << "2 s still with the learnt bias removed";
  // Then 1 s at 90 dps about z (plus the bias): a quarter turn.
  for (uint32_t i = 0; i < 476; ++i) {
    PackedSample s = still(bias, i);
    s.gyro[2] = static_cast<int16_t>(lround(90.0 / 0.07) + bias);
    s.dt_us = 2101;
    feed(s);
  }
  const float* q = sampler.orientation().quaternion();
  const double yaw_deg = 2.0 * atan2(q[3], q[0]) * 180.0 / M_PI;
  EXPECT_NEAR(yaw_deg - yaw_before_deg, 90.0 * 476 * 2101e-6, 0.5) << "q = " << q[0] << " " << q[1] << " " << q[2] << " " << q[3];
  EXPECT_NEAR(q[1], 0.0, 0.02);
  EXPECT_NEAR(q[2], 0.0, 0.02);
}

TEST(ContinuousSampler, CutsTheDetectorsWindowsInRingIndicesAndCopiesThemOut) {
  const std::vector<core::ImuReading> stream = throwStream(2);
  // The standalone detector on the same readings: what the sampler must reproduce.
  ThrowDetector alone(kDefaultDetectSettings, sensor());
  std::vector<DetectWindow> want;
  DetectWindow w;
  for (const core::ImuReading& r : stream) {
    if (alone.push(r, &w)) want.push_back(w);
  }
  ASSERT_EQ(want.size(), 2u) << "the stream holds two throws";
  std::vector<PackedSample> first(2000);
  std::vector<uint8_t> extra(1200 * sizeof(PackedSample));
  ContinuousSampler sampler(sensor());
  sampler.attachRing(first.data(), 2000, extra.data(), 1200);
  std::vector<DetectWindow> got;
  std::vector<PackedSample> copy(kCaptureSamples);
  for (const core::ImuReading& r : stream) {
    if (!sampler.onReading(r, &w)) continue;
    got.push_back(w);
    ASSERT_TRUE(sampler.copyWindow(w, copy.data())) << "the ring still holds the window when it is cut";
    for (uint32_t i = 0; i <= w.end - w.start; ++i) {
      ASSERT_EQ(copy[i].mag[0], static_cast<int16_t>(w.start + i)) << i;
      ASSERT_EQ(copy[i].dt_us, i == 0 ? 0 : 2101) << i;
    }
    EXPECT_EQ(sampler.microsSince(w.start), (sampler.ring().total() - 1 - w.start) * 2101u);
  }
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].start, want[i].start);
    EXPECT_EQ(got[i].end, want[i].end);
    EXPECT_EQ(got[i].has_opening_still, want[i].has_opening_still);
  }
  EXPECT_EQ(sampler.gaps(), 0u);
}

TEST(ContinuousSampler, AGapInTheTimeStampsStartsTheDetectorOver) {
  auto windows = [](const std::vector<core::ImuReading>& stream, uint32_t* gaps) {
    std::vector<PackedSample> ring(3200);
    ContinuousSampler sampler(sensor());
    sampler.attachRing(ring.data(), 3200, nullptr, 0);
    std::vector<DetectWindow> got;
    DetectWindow w;
    for (const core::ImuReading& r : stream) {
      if (sampler.onReading(r, &w)) got.push_back(w);
    }
    *gaps = sampler.gaps();
    return got;
  };
  std::vector<core::ImuReading> stream = throwStream(2);
  uint32_t gaps = 0;
  const std::vector<DetectWindow> whole = windows(stream, &gaps);
  ASSERT_EQ(whole.size(), 2u);
  EXPECT_EQ(gaps, 0u);
  // 0.2 s lost in the middle of the first turn (the FIFO overflowed): from there on every time
  // stamp is later. No window may span the gap; the second throw is cut as without it, at the
  // same ring indices (the ring counts samples, not time).
  const uint32_t turn_mid = static_cast<uint32_t>(2.6 * 476);
  for (size_t i = turn_mid; i < stream.size(); ++i) stream[i].timestamp_us += 200000u;
  const std::vector<DetectWindow> cut = windows(stream, &gaps);
  EXPECT_EQ(gaps, 1u);
  ASSERT_FALSE(cut.empty());
  for (const DetectWindow& w : cut) EXPECT_GE(w.start, turn_mid) << "a window across the gap";
  EXPECT_EQ(cut.back().start, whole.back().start);
  EXPECT_EQ(cut.back().end, whole.back().end);
}

}  // namespace
}  // namespace core
}  // namespace moladis
