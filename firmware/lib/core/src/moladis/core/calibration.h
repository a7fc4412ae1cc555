// Calibration in the integer form of SPEC 4.1 (biases in counts, gains in ppm, soft iron in
// 1e-6 units), its application to one sample, and the arithmetic of the calibration procedure
// (six-face accelerometer, still gyroscope, rotating magnetometer) so the firmware's
// calibration mode and the host tests share it.
#pragma once

#include <stdint.h>

#include "moladis/core/sensor.h"
#include "moladis/frame_spec/session.h"

namespace moladis {
namespace core {

using frame_spec::Calibration;

// No correction: biases 0, gains 0 ppm, soft iron = identity. id 0 means "none".
Calibration calibrationIdentity();

// One sample in calibrated units, sensor frame.
struct CalibratedSample {
  float accel_g[3];
  float gyro_dps[3];
  float mag_uT[3];
};

// Precomputed per-axis factors, so applying a calibration costs one subtraction and one
// multiplication per axis (the pipeline applies it to every sample).
struct CalibrationApplier {
  float accel_bias[3];
  float accel_factor[3];          // g per count, gain included
  float gyro_bias[3];
  float gyro_factor[3];           // deg/s per count, gain included
  float mag_hard_iron[3];
  float mag_factor;               // uT per count
  float mag_soft_iron[9];         // row-major, unitless
};

CalibrationApplier calibrationApplier(const Calibration& calibration, const SensorConfig& sensor);
CalibrationApplier calibrationApplier(const Calibration& calibration, uint32_t accel_scale_ng,
                                      uint32_t gyro_scale_udps, uint32_t mag_scale_pT);

void calibrationApply(const CalibrationApplier& applier, const int16_t accel[3],
                      const int16_t gyro[3], const int16_t mag[3], CalibratedSample* out);

// Accelerometer from six still faces: mean counts with each axis pointing up and down
// (face_plus[i] is the mean of axis i while it points up, reading about +1 g).
// bias = (up + down) / 2, gain so that (up - down) / 2 reads exactly 1 g.
// Returns false when a face reads below 0.5 g or above 1.5 g (the board was not on that face).
bool calibrateAccelSixFace(const float face_plus_counts[3], const float face_minus_counts[3],
                           uint32_t accel_scale_ng, Calibration* calibration);

// Gyroscope bias from the mean counts of a still period; gains are left unchanged.
void calibrateGyroStill(const float mean_counts[3], Calibration* calibration);

// Magnetometer hard iron from the extremes seen while turning the device on every axis
// (the thesis's min/max method); soft iron as a diagonal that equalises the three radii.
// Returns false when an axis range is degenerate (the device was not turned about it).
bool calibrateMagMinMax(const int16_t min_counts[3], const int16_t max_counts[3],
                        Calibration* calibration);

}  // namespace core
}  // namespace moladis
