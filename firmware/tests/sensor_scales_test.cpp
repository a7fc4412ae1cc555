// The core's sensor table is what every session header the device sends carries, so it must
// be spec.json's `sensor_scales` (SPEC 4.1): a scale that drifts from the spec makes the server
// read every count wrong (the BMI270 gyro once sat at 2000/32768 instead of 1/16.4 dps).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "moladis/core/sensor.h"
#include "moladis/frame_spec/host/json.h"

namespace moladis {
namespace {

using frame_spec::host::Json;

Json specJson() {
  std::ifstream in(std::string(MOLADIS_REPO_ROOT) + "/shared/frame_spec/spec.json");
  EXPECT_TRUE(in) << "expected shared/frame_spec/spec.json, found nothing";
  std::stringstream text;
  text << in.rdbuf();
  Json spec;
  std::string error;
  EXPECT_TRUE(frame_spec::host::jsonParse(text.str(), &spec, &error)) << "spec.json: " << error;
  return spec;
}

// The integer at `object[key]`, or -1 when absent or not an integer.
long long intAt(const Json* object, const std::string& key) {
  const Json* value = object != nullptr ? object->find(key) : nullptr;
  int64_t out = -1;
  if (value == nullptr || !value->toInt64(0, INT64_MAX, &out)) return -1;
  return out;
}

TEST(SensorScales, EveryCoreSensorConfigIsSpecJsonsScaleForItsRange) {
  const Json spec = specJson();
  const Json* scales = spec.find("sensor_scales");
  ASSERT_NE(scales, nullptr) << "expected sensor_scales in spec.json";
  ASSERT_GT(core::kSensorConfigCount, 0u);
  for (uint32_t i = 0; i < core::kSensorConfigCount; ++i) {
    const core::SensorConfig& c = *core::kSensorConfigs[i];
    const char* model = frame_spec::sensorModelName(static_cast<uint8_t>(c.model));
    ASSERT_NE(model, nullptr) << c.name;
    const Json* entry = scales->find(model);
    ASSERT_NE(entry, nullptr) << c.name << ": expected sensor_scales." << model << " in spec.json";
    EXPECT_EQ(intAt(entry->find("accel_scale_ng"), std::to_string(c.accel_range_g)),
              static_cast<long long>(c.accel_scale_ng))
        << c.name << ": accel_scale_ng at " << c.accel_range_g << " g";
    EXPECT_EQ(intAt(entry->find("gyro_scale_udps"), std::to_string(c.gyro_range_dps)),
              static_cast<long long>(c.gyro_scale_udps))
        << c.name << ": gyro_scale_udps at " << c.gyro_range_dps << " dps";
    EXPECT_EQ(intAt(entry, "mag_range_uT"), static_cast<long long>(c.has_mag ? c.mag_range_uT : 0))
        << c.name;
    EXPECT_EQ(intAt(entry, "mag_scale_pT"), static_cast<long long>(c.has_mag ? c.mag_scale_pT : 0))
        << c.name;
  }
}

}  // namespace
}  // namespace moladis
