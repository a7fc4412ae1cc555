// The core's sensor table is what every session header the device sends carries, so it must
// be spec.json's `sensor_scales` (SPEC 4.1): a scale that drifts from the spec makes the server
// read every count wrong (the BMI270 gyro once sat at 2000/32768 instead of 1/16.4 dps).
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "moladis/core/sensor.h"

namespace moladis {
namespace {

std::string specJson() {
  std::ifstream in(std::string(MOLADIS_REPO_ROOT) + "/shared/frame_spec/spec.json");
  EXPECT_TRUE(in) << "expected shared/frame_spec/spec.json, found nothing";
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The object text of `"key": {...}` (no nested braces) inside `within`, or "" when absent.
std::string objectOf(const std::string& within, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(within, m, std::regex("\"" + key + "\"\\s*:\\s*\\{[^}]*\\}"))) return "";
  return m.str();
}

// The integer of `"key": N` inside `within`, or -1 when absent.
long long numberOf(const std::string& within, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(within, m, std::regex("\"" + key + "\"\\s*:\\s*(\\d+)"))) return -1;
  return std::stoll(m[1]);
}

// A model's entry of `sensor_scales`: from its key to the end of its mag_scale_pT field.
std::string modelEntry(const std::string& spec, const char* model) {
  const size_t scales = spec.find("\"sensor_scales\"");
  if (scales == std::string::npos) return "";
  std::smatch m;
  const std::string tail = spec.substr(scales);
  if (!std::regex_search(tail, m, std::regex(std::string("\"") + model +
                                             "\"\\s*:\\s*\\{[\\s\\S]*?\"mag_scale_pT\"\\s*:\\s*\\d+"))) {
    return "";
  }
  return m.str();
}

TEST(SensorScales, EveryCoreSensorConfigIsSpecJsonsScaleForItsRange) {
  const std::string spec = specJson();
  ASSERT_GT(core::kSensorConfigCount, 0u);
  for (uint32_t i = 0; i < core::kSensorConfigCount; ++i) {
    const core::SensorConfig& c = *core::kSensorConfigs[i];
    const char* model = frame_spec::sensorModelName(static_cast<uint8_t>(c.model));
    ASSERT_NE(model, nullptr) << c.name;
    const std::string entry = modelEntry(spec, model);
    ASSERT_FALSE(entry.empty()) << c.name << ": expected sensor_scales." << model << " in spec.json";
    EXPECT_EQ(numberOf(objectOf(entry, "accel_scale_ng"), std::to_string(c.accel_range_g)),
              static_cast<long long>(c.accel_scale_ng))
        << c.name << ": accel_scale_ng at " << c.accel_range_g << " g";
    EXPECT_EQ(numberOf(objectOf(entry, "gyro_scale_udps"), std::to_string(c.gyro_range_dps)),
              static_cast<long long>(c.gyro_scale_udps))
        << c.name << ": gyro_scale_udps at " << c.gyro_range_dps << " dps";
    EXPECT_EQ(numberOf(entry, "mag_range_uT"), static_cast<long long>(c.has_mag ? c.mag_range_uT : 0))
        << c.name;
    EXPECT_EQ(numberOf(entry, "mag_scale_pT"), static_cast<long long>(c.has_mag ? c.mag_scale_pT : 0))
        << c.name;
  }
}

}  // namespace
}  // namespace moladis
