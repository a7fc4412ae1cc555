#include "moladis/core/calibration.h"

#include <math.h>

namespace moladis {
namespace core {

namespace {

int16_t roundToI16(float value) {
  if (value > 32767.0f) return 32767;
  if (value < -32768.0f) return -32768;
  return static_cast<int16_t>(lroundf(value));
}

int32_t roundToI32(float value) { return static_cast<int32_t>(lroundf(value)); }

}  // namespace

Calibration calibrationIdentity() {
  Calibration c = {};
  for (int i = 0; i < 3; ++i) c.mag_soft_iron_ppm[i * 4] = 1000000;
  return c;
}

CalibrationApplier calibrationApplier(const Calibration& calibration, uint32_t accel_scale_ng,
                                      uint32_t gyro_scale_udps, uint32_t mag_scale_pT) {
  CalibrationApplier a = {};
  // The products are formed in float: every factor is exact to float precision (7 digits)
  // and the device has no double-precision FPU.
  const float accel_g_per_count = static_cast<float>(accel_scale_ng) * 1e-9f;
  const float gyro_dps_per_count = static_cast<float>(gyro_scale_udps) * 1e-6f;
  for (int i = 0; i < 3; ++i) {
    a.accel_bias[i] = static_cast<float>(calibration.accel_bias[i]);
    a.accel_factor[i] =
        accel_g_per_count * (1.0f + static_cast<float>(calibration.accel_gain_ppm[i]) * 1e-6f);
    a.gyro_bias[i] = static_cast<float>(calibration.gyro_bias[i]);
    a.gyro_factor[i] =
        gyro_dps_per_count * (1.0f + static_cast<float>(calibration.gyro_gain_ppm[i]) * 1e-6f);
    a.mag_hard_iron[i] = static_cast<float>(calibration.mag_hard_iron[i]);
  }
  a.mag_factor = static_cast<float>(mag_scale_pT) * 1e-6f;
  for (int i = 0; i < 9; ++i) {
    a.mag_soft_iron[i] = static_cast<float>(calibration.mag_soft_iron_ppm[i]) * 1e-6f;
  }
  return a;
}

CalibrationApplier calibrationApplier(const Calibration& calibration, const SensorConfig& sensor) {
  return calibrationApplier(calibration, sensor.accel_scale_ng, sensor.gyro_scale_udps,
                            sensor.mag_scale_pT);
}

void calibrationApply(const CalibrationApplier& a, const int16_t accel[3], const int16_t gyro[3],
                      const int16_t mag[3], CalibratedSample* out) {
  float m[3];
  for (int i = 0; i < 3; ++i) {
    out->accel_g[i] = (static_cast<float>(accel[i]) - a.accel_bias[i]) * a.accel_factor[i];
    out->gyro_dps[i] = (static_cast<float>(gyro[i]) - a.gyro_bias[i]) * a.gyro_factor[i];
    m[i] = (static_cast<float>(mag[i]) - a.mag_hard_iron[i]) * a.mag_factor;
  }
  for (int r = 0; r < 3; ++r) {
    out->mag_uT[r] = a.mag_soft_iron[r * 3 + 0] * m[0] + a.mag_soft_iron[r * 3 + 1] * m[1] +
                     a.mag_soft_iron[r * 3 + 2] * m[2];
  }
}

bool calibrateAccelSixFace(const float face_plus_counts[3], const float face_minus_counts[3],
                           uint32_t accel_scale_ng, Calibration* calibration) {
  const float g_per_count = static_cast<float>(accel_scale_ng) * 1e-9f;
  int16_t bias[3];
  int32_t gain_ppm[3];
  for (int i = 0; i < 3; ++i) {
    const float up_g = face_plus_counts[i] * g_per_count;
    const float down_g = face_minus_counts[i] * g_per_count;
    if (up_g < 0.5f || up_g > 1.5f || down_g > -0.5f || down_g < -1.5f) return false;
    bias[i] = roundToI16((face_plus_counts[i] + face_minus_counts[i]) * 0.5f);
    const float half_span_g = (face_plus_counts[i] - face_minus_counts[i]) * 0.5f * g_per_count;
    gain_ppm[i] = roundToI32((1.0f / half_span_g - 1.0f) * 1e6f);
  }
  for (int i = 0; i < 3; ++i) {
    calibration->accel_bias[i] = bias[i];
    calibration->accel_gain_ppm[i] = gain_ppm[i];
  }
  return true;
}

void calibrateGyroStill(const float mean_counts[3], Calibration* calibration) {
  for (int i = 0; i < 3; ++i) calibration->gyro_bias[i] = roundToI16(mean_counts[i]);
}

bool calibrateMagMinMax(const int16_t min_counts[3], const int16_t max_counts[3],
                        Calibration* calibration) {
  float radius[3];
  float mean_radius = 0.0f;
  for (int i = 0; i < 3; ++i) {
    radius[i] = (static_cast<float>(max_counts[i]) - static_cast<float>(min_counts[i])) * 0.5f;
    if (radius[i] < 1.0f) return false;
    mean_radius += radius[i] / 3.0f;
  }
  for (int i = 0; i < 3; ++i) {
    calibration->mag_hard_iron[i] = roundToI16(
        (static_cast<float>(max_counts[i]) + static_cast<float>(min_counts[i])) * 0.5f);
    for (int j = 0; j < 3; ++j) {
      calibration->mag_soft_iron_ppm[i * 3 + j] =
          i == j ? roundToI32(mean_radius / radius[i] * 1e6f) : 0;
    }
  }
  return true;
}

}  // namespace core
}  // namespace moladis
