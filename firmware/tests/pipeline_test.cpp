// The on-device pipeline on captures whose answer is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "moladis/core/calibration.h"
#include "moladis/core/pipeline.h"

namespace moladis {
namespace {

constexpr double kG0 = 9.80665;

// A slot filled by `accel_mps2(t)` (earth = sensor frame, level, no rotation) at 476 Hz.
template <typename F>
std::unique_ptr<core::CaptureSlot> levelCapture(uint32_t samples, F accel_mps2) {
  std::unique_ptr<core::CaptureSlot> slot(new core::CaptureSlot());
  frame_spec::SessionHeader& h = slot->header;
  h.spec_version = 1;
  h.sensor_model = 1;
  h.flags = 0;
  h.sample_count = samples;
  h.odr_mhz = 476000;
  h.accel_range_g = 16;
  h.gyro_range_dps = 2000;
  h.accel_scale_ng = 100000;  // 0.1 mg per count: quantisation far below the tolerances
  h.gyro_scale_udps = 70000;
  h.traj_stride = core::kTrajStride;
  h.raw_per_frame = core::kRawPerFrame;
  h.traj_per_frame = core::kTrajPerFrame;
  h.calibration = core::calibrationIdentity();
  slot->sample_count = samples;
  uint64_t t_us = 0;
  for (uint32_t i = 0; i < samples; ++i) {
    const uint64_t next_us = (static_cast<uint64_t>(i) * 1000000u) / 476u;
    core::PackedSample& s = slot->raw[i];
    s.dt_us = static_cast<uint16_t>(i == 0 ? 0 : next_us - t_us);
    t_us = next_us;
    double a[3];
    accel_mps2(static_cast<double>(t_us) * 1e-6, a);
    const double f[3] = {a[0] / kG0, a[1] / kG0, 1.0 + a[2] / kG0};  // specific force, g
    for (int k = 0; k < 3; ++k) {
      s.accel[k] = static_cast<int16_t>(std::lround(f[k] / 1e-4));
      s.gyro[k] = 0;
      s.mag[k] = 0;
    }
  }
  return slot;
}

TEST(Pipeline, StillCaptureStaysAtRest) {
  auto slot = levelCapture(core::kCaptureSamples, [](double, double a[3]) { a[0] = a[1] = a[2] = 0; });
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  ASSERT_TRUE(core::pipelineRun(*slot, *scratch));
  EXPECT_EQ(slot->summary.peak_speed_mps, 0.0f);
  EXPECT_EQ(slot->summary.flags, 0);
  EXPECT_EQ(slot->traj_count, core::kTrajSamples);
  for (uint32_t i = 0; i < slot->traj_count; ++i) {
    ASSERT_EQ(slot->traj[i].speed_mmps, 0);
    ASSERT_EQ(slot->traj[i].position_mm[0], 0);
  }
}

// A lift: 2 s still, +2 m/s^2 up for 0.5 s, -2 m/s^2 for 0.5 s, still: peak 1 m/s at 2.5 s,
// 0.5 m higher at the end. (Vertical, because a level push below 0.4 g never leaves the
// stationary thresholds: the pipeline expects a throw's rotation or load.)
TEST(Pipeline, LiftGivesTheClosedFormSpeedAndHeight) {
  auto slot = levelCapture(core::kCaptureSamples, [](double t, double a[3]) {
    a[2] = (t >= 2.0 && t < 2.5) ? 2.0 : (t >= 2.5 && t < 3.0) ? -2.0 : 0.0;
    a[0] = a[1] = 0.0;
  });
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  ASSERT_TRUE(core::pipelineRun(*slot, *scratch));
  EXPECT_NEAR(slot->summary.peak_speed_mps, 1.0, 0.01);
  EXPECT_NEAR(slot->summary.peak_time_s, 2.5, 0.005);
  EXPECT_NEAR(slot->summary.release_height_m, 0.25, 0.005);
  EXPECT_EQ(slot->summary.flags, 0);
  const frame_spec::TrajectorySample& last = slot->traj[slot->traj_count - 1];
  EXPECT_NEAR(last.position_mm[2], 500, 5);
  EXPECT_NEAR(last.position_mm[0], 0, 2);
  EXPECT_EQ(last.speed_mmps, 0);  // zero-velocity update at the closing still period
}

TEST(Pipeline, ConstantBiasBetweenStillsIsRemovedAsDrift) {
  // A 0.05 m/s^2 bias during the push integrates to 0.05 m/s of drift by the end of the
  // motion; the linear drift removal takes it out, so the end speed is zero again.
  auto slot = levelCapture(core::kCaptureSamples, [](double t, double a[3]) {
    const bool moving = t >= 2.0 && t < 3.0;
    a[2] = (t >= 2.0 && t < 2.5 ? 2.0 : (t >= 2.5 && t < 3.0 ? -2.0 : 0.0)) + (moving ? 0.05 : 0.0);
    a[0] = a[1] = 0.0;
  });
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  ASSERT_TRUE(core::pipelineRun(*slot, *scratch));
  // Without the drift removal the peak would read 1.025 m/s.
  EXPECT_NEAR(slot->summary.peak_speed_mps, 1.0, 0.006);
  EXPECT_EQ(slot->traj[slot->traj_count - 1].speed_mmps, 0);
}

TEST(Pipeline, MotionFromTheFirstSampleIsFlagged) {
  auto slot = levelCapture(core::kCaptureSamples, [](double t, double a[3]) {
    a[2] = t < 1.0 ? 3.0 * std::sin(6.0 * t) : 0.0;
    a[0] = a[1] = 0.0;
  });
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  ASSERT_TRUE(core::pipelineRun(*slot, *scratch));
  EXPECT_NE(slot->summary.flags & core::kFlagNoStillStart, 0);
  const char* names[8];
  const uint32_t n = core::pipelineFlagNames(slot->summary.flags, names, 8);
  ASSERT_GE(n, 1u);
  EXPECT_STREQ(names[0], "no_still_start");
}

TEST(Pipeline, TooShortCaptureIsRefusedWithAFlag) {
  auto slot = levelCapture(10, [](double, double a[3]) { a[0] = a[1] = a[2] = 0; });
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  EXPECT_FALSE(core::pipelineRun(*slot, *scratch));
  EXPECT_EQ(slot->summary.flags, core::kFlagCaptureTooShort);
}

}  // namespace
}  // namespace moladis
