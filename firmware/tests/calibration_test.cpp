// Calibration: the SPEC 4.1 formulas, and the procedure's arithmetic recovering known errors.
#include <gtest/gtest.h>

#include "moladis/core/calibration.h"

namespace moladis {
namespace {

using core::CalibratedSample;

TEST(Calibration, IdentityIsTheSensorScale) {
  const auto applier = core::calibrationApplier(core::calibrationIdentity(), core::kLsm9ds1_16g);
  const int16_t accel[3] = {1366, -1366, 0}, gyro[3] = {100, 0, -100}, mag[3] = {1000, 0, 0};
  CalibratedSample out;
  core::calibrationApply(applier, accel, gyro, mag, &out);
  EXPECT_NEAR(out.accel_g[0], 1366 * 0.000732, 1e-6);
  EXPECT_NEAR(out.accel_g[1], -1366 * 0.000732, 1e-6);
  EXPECT_NEAR(out.gyro_dps[2], -7.0, 1e-5);
  EXPECT_NEAR(out.mag_uT[0], 14.0, 1e-5);
}

TEST(Calibration, AppliesBiasGainAndSoftIronAsTheSpecWritesThem) {
  frame_spec::Calibration c = core::calibrationIdentity();
  c.accel_bias[0] = 20;
  c.accel_gain_ppm[0] = -5000;
  c.gyro_bias[1] = -7;
  c.gyro_gain_ppm[1] = 12000;
  c.mag_hard_iron[2] = 300;
  c.mag_soft_iron_ppm[2 * 3 + 2] = 900000;
  c.mag_soft_iron_ppm[2 * 3 + 0] = 100000;
  const auto applier = core::calibrationApplier(c, core::kLsm9ds1_16g);
  const int16_t accel[3] = {1386, 0, 0}, gyro[3] = {0, 93, 0}, mag[3] = {500, 0, 1300};
  CalibratedSample out;
  core::calibrationApply(applier, accel, gyro, mag, &out);
  // accel_g = (count - bias) * scale * 1e-9 * (1 + ppm * 1e-6)
  EXPECT_NEAR(out.accel_g[0], (1386 - 20) * 732000e-9 * (1 - 0.005), 1e-6);
  EXPECT_NEAR(out.gyro_dps[1], (93 + 7) * 70000e-6 * 1.012, 1e-5);
  // mag_uT = S ((count - hard) * scale): row z = 0.1 * x + 0.9 * z
  EXPECT_NEAR(out.mag_uT[2], 0.1 * 500 * 0.014 + 0.9 * 1000 * 0.014, 1e-5);
}

TEST(Calibration, SixFacesRecoverBiasAndGain) {
  // A sensor reading 1 g as 1400 counts (true: 1366.12) with +30 counts of bias on x.
  const float up[3] = {1430.0f, 1400.0f, 1390.0f};
  const float down[3] = {-1370.0f, -1400.0f, -1350.0f};
  frame_spec::Calibration c = core::calibrationIdentity();
  ASSERT_TRUE(core::calibrateAccelSixFace(up, down, 732000, &c));
  EXPECT_EQ(c.accel_bias[0], 30);
  EXPECT_EQ(c.accel_bias[2], 20);
  const auto applier = core::calibrationApplier(c, core::kLsm9ds1_16g);
  for (int axis = 0; axis < 3; ++axis) {
    int16_t counts[3] = {0, 0, 0};
    counts[axis] = static_cast<int16_t>(up[axis]);
    const int16_t zero[3] = {0, 0, 0};
    CalibratedSample out;
    core::calibrationApply(applier, counts, zero, zero, &out);
    EXPECT_NEAR(out.accel_g[axis], 1.0, 2e-3) << axis;
  }
}

TEST(Calibration, SixFacesRefuseAFaceThatWasNotDown) {
  const float up[3] = {1400.0f, 300.0f, 1390.0f};  // y never pointed up
  const float down[3] = {-1370.0f, -1400.0f, -1350.0f};
  frame_spec::Calibration c = core::calibrationIdentity();
  EXPECT_FALSE(core::calibrateAccelSixFace(up, down, 732000, &c));
  EXPECT_EQ(c.accel_bias[0], 0);  // untouched on failure
}

TEST(Calibration, GyroStillAndMagnetometerMinMax) {
  frame_spec::Calibration c = core::calibrationIdentity();
  const float mean[3] = {12.4f, -3.6f, 0.2f};
  core::calibrateGyroStill(mean, &c);
  EXPECT_EQ(c.gyro_bias[0], 12);
  EXPECT_EQ(c.gyro_bias[1], -4);
  const int16_t lo[3] = {-2000, -1000, -3200}, hi[3] = {3000, 3000, 800};
  ASSERT_TRUE(core::calibrateMagMinMax(lo, hi, &c));
  EXPECT_EQ(c.mag_hard_iron[0], 500);
  EXPECT_EQ(c.mag_hard_iron[1], 1000);
  EXPECT_EQ(c.mag_hard_iron[2], -1200);
  // Radii 2500, 2000, 2000 -> mean 2166.7: x shrinks, y and z grow.
  EXPECT_NEAR(c.mag_soft_iron_ppm[0], 866667, 2);
  EXPECT_NEAR(c.mag_soft_iron_ppm[4], 1083333, 2);
  EXPECT_EQ(c.mag_soft_iron_ppm[1], 0);
  const int16_t flat[3] = {100, -1000, -3200};
  EXPECT_FALSE(core::calibrateMagMinMax(flat, flat, &c));
}

}  // namespace
}  // namespace moladis
