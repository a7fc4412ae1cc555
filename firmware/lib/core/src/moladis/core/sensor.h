// Sensor configurations the device can run with: full-scale ranges and the int16 scale
// factors of SPEC 4.1. One table, so the Arduino drivers, the session header and the device
// simulator agree on what a count means.
#pragma once

#include <stdint.h>

#include "moladis/frame_spec/session.h"

namespace moladis {
namespace core {

struct SensorConfig {
  const char* name;                 // "lsm9ds1_16g": the simulator's sensor model name
  frame_spec::SensorModel model;
  uint32_t odr_mhz;                 // accelerometer/gyroscope output data rate, milli-hertz
  uint16_t accel_range_g;
  uint16_t gyro_range_dps;
  uint16_t mag_range_uT;            // 0 without magnetometer
  uint32_t accel_scale_ng;          // nano-g per LSB
  uint32_t gyro_scale_udps;         // micro-deg/s per LSB
  uint32_t mag_scale_pT;            // pico-tesla per LSB
  bool has_mag;
  // Counts at which the accelerometer output really saturates. The LSM9DS1's "16 g" setting
  // keeps counting to about 20 g (27322 counts); other parts stop at their nominal range.
  int16_t accel_clip_counts;
};

// LSM9DS1 at +-16 g, +-2000 dps, magnetometer +-4 gauss: what the Nano 33 BLE runs.
extern const SensorConfig kLsm9ds1_16g;
// LSM9DS1 at +-8 g (the thesis setting).
extern const SensorConfig kLsm9ds1_8g;
// BMI270 at +-16 g, +-2000 dps with a BMM150 (Nano 33 BLE Rev2).
extern const SensorConfig kBmi270Bmm150;

// By simulator name ("lsm9ds1_16g", "lsm9ds1_8g", "bmi270"); nullptr when unknown.
const SensorConfig* sensorConfigByName(const char* name);

// Every configuration above, for error messages and tests.
extern const SensorConfig* const kSensorConfigs[];
extern const uint32_t kSensorConfigCount;

}  // namespace core
}  // namespace moladis
