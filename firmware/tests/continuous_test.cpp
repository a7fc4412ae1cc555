// Continuous mode's plumbing (continuous.h): the ring, the still-aware gyro bias, orientation,
// and windows handed out by a detector. The detector here is a TEST-ONLY trigger that fires at
// fixed sample indices: it exercises the plumbing and detects nothing.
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

// Fires once at each of `at`, with the window of the `length` samples ending there.
class FixedIndexTrigger final : public ThrowDetector {
 public:
  FixedIndexTrigger(std::vector<uint32_t> at, uint32_t length) : at_(std::move(at)), length_(length) {}
  bool onSample(const PackedSample&, uint32_t index, CaptureWindow* out) override {
    for (uint32_t a : at_) {
      if (a == index) {
        *out = CaptureWindow{index + 1 - length_, index, index - length_ / 2};
        return true;
      }
    }
    return false;
  }

 private:
  std::vector<uint32_t> at_;
  uint32_t length_;
};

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

TEST(ContinuousSampler, TracksOrientationWithTheLearntBiasRemoved) {
  std::vector<PackedSample> storage(3000);
  ContinuousSampler sampler;
  sampler.begin(sensor(), storage.data(), 3000, nullptr);
  const int16_t bias = 40;  // 2.8 dps: uncorrected, 2 s of it would turn 5.6 degrees
  for (uint32_t i = 0; i < 5 * 476; ++i) sampler.onSample(still(bias, i));
  // Heading is free: what drifted while the bias was still unknown (the first ~1.3 s) stays.
  const float* q0 = sampler.orientation().quaternion();
  const double yaw_before_deg = 2.0 * atan2(q0[3], q0[0]) * 180.0 / M_PI;
  EXPECT_GT(yaw_before_deg, 1.0) << "the test's bias is large enough to matter";
  // 2 s more still: with the bias learnt, no drift.
  for (uint32_t i = 0; i < 2 * 476; ++i) sampler.onSample(still(bias, i));
  const double yaw_still_deg = 2.0 * atan2(q0[3], q0[0]) * 180.0 / M_PI;
  EXPECT_NEAR(yaw_still_deg, yaw_before_deg, 0.1) << "2 s still with the learnt bias removed";
  // Then 1 s at 90 dps about z (plus the bias): a quarter turn.
  for (uint32_t i = 0; i < 476; ++i) {
    PackedSample s = still(bias, i);
    s.gyro[2] = static_cast<int16_t>(lround(90.0 / 0.07) + bias);
    s.dt_us = 2101;
    sampler.onSample(s);
  }
  const float* q = sampler.orientation().quaternion();
  const double yaw_deg = 2.0 * atan2(q[3], q[0]) * 180.0 / M_PI;
  EXPECT_NEAR(yaw_deg - yaw_before_deg, 90.0 * 476 * 2101e-6, 0.5) << "q = " << q[0] << " " << q[1] << " " << q[2] << " " << q[3];
  EXPECT_NEAR(q[1], 0.0, 0.02);
  EXPECT_NEAR(q[2], 0.0, 0.02);
}

TEST(ContinuousSampler, HandsOutTheDetectorsWindowsAndCountsOnesTheRingLost) {
  std::vector<PackedSample> storage(3000);
  FixedIndexTrigger trigger({2500, 2600, 9000}, 2142);
  ContinuousSampler sampler;
  sampler.begin(sensor(), storage.data(), 3000, &trigger);
  std::vector<PackedSample> window(2142);
  uint32_t count = 0;
  CaptureWindow w;
  for (uint32_t i = 0; i <= 2600; ++i) sampler.onSample(still(0, i));
  ASSERT_TRUE(sampler.takeWindow(window.data(), 2142, &count, &w));
  EXPECT_EQ(count, 2142u);
  EXPECT_EQ(w.first, 2500u - 2141u);
  for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(window[i].mag[0], static_cast<int16_t>(w.first + i));
  // The second window is not taken before its start leaves the ring: it is counted missed.
  for (uint32_t i = 2601; i < 7000; ++i) sampler.onSample(still(0, i));
  EXPECT_FALSE(sampler.takeWindow(window.data(), 2142, &count, &w));
  EXPECT_EQ(sampler.windowsMissed(), 1u);
}

}  // namespace
}  // namespace core
}  // namespace moladis
