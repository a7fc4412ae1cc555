#include "moladis/core/sensor.h"

#include <string.h>

namespace moladis {
namespace core {

using frame_spec::SensorModel;

const SensorConfig kLsm9ds1_16g = {
    "lsm9ds1_16g", SensorModel::Lsm9ds1, 476000u, 16, 2000, 400,
    732000u, 70000u, 14000u, true,
    27322,  // 20 g / 0.732 mg
};

const SensorConfig kLsm9ds1_8g = {
    "lsm9ds1_8g", SensorModel::Lsm9ds1, 476000u, 8, 2000, 400,
    244000u, 70000u, 14000u, true,
    32767,
};

const SensorConfig kBmi270Bmm150 = {
    "bmi270", SensorModel::Bmi270Bmm150, 476000u, 16, 2000, 1300,
    488281u, 60976u, 312500u, true,  // gyro: the datasheet's 16.4 LSB per dps (SPEC 4.1)
    32767,
};

const SensorConfig* const kSensorConfigs[] = {&kLsm9ds1_16g, &kLsm9ds1_8g, &kBmi270Bmm150};
const uint32_t kSensorConfigCount = sizeof(kSensorConfigs) / sizeof(kSensorConfigs[0]);

const SensorConfig* sensorConfigByName(const char* name) {
  if (name == nullptr) return nullptr;
  for (uint32_t i = 0; i < kSensorConfigCount; ++i) {
    if (strcmp(kSensorConfigs[i]->name, name) == 0) return kSensorConfigs[i];
  }
  return nullptr;
}

}  // namespace core
}  // namespace moladis
