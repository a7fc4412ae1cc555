#include "test_support.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

namespace moladis {
namespace frame_spec {
namespace test {

std::string specPath(const std::string& relative) { return std::string(MOLADIS_SPEC_DIR) + "/" + relative; }

bool readFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

bool loadJson(const std::string& path, host::Json* out) {
  std::string text;
  if (!readFile(path, &text)) {
    ADD_FAILURE() << "missing file: " << path;
    return false;
  }
  std::string why;
  if (!host::jsonParse(text, out, &why)) {
    ADD_FAILURE() << path << ": " << why;
    return false;
  }
  return true;
}

bool loadVectorNames(std::vector<std::string>* out, std::string* error) {
  out->clear();
  const std::string path = specPath("vectors/index.json");
  std::string text, why;
  host::Json index;
  if (!readFile(path, &text)) return *error = "missing vector index " + path, false;
  if (!host::jsonParse(text, &index, &why)) return *error = path + ": " + why, false;
  const host::Json* names = index.find("vectors");
  if (names == nullptr || names->kind != host::Json::Kind::Array) return *error = path + ": no \"vectors\" array", false;
  for (const host::Json& n : names->items) out->push_back(n.text);
  return true;
}

bool loadVector(const std::string& name, Vector* v, std::string* error) {
  const std::string path = specPath("vectors/" + name + ".json");
  std::string text, why;
  host::Json j;
  if (!readFile(path, &text)) return *error = "missing vector file " + path, false;
  if (!host::jsonParse(text, &j, &why)) return *error = path + ": " + why, false;
  const host::Json* kind = j.find("kind");
  const host::Json* hex = j.find("hex");
  const host::Json* line = j.find("expect_line");
  const host::Json* expect = j.find("expect");
  const host::Json* roundtrip = j.find("roundtrip");
  if (!kind || !hex || !line || !expect || !roundtrip) {
    return *error = path + ": needs kind, hex, expect_line, expect, roundtrip", false;
  }
  v->name = name;
  v->kind = kind->text;
  v->hex = hex->text;
  v->expect_line = line->text;
  v->expect = *expect;
  v->roundtrip = roundtrip->boolean;
  return true;
}

bool loadVectors(std::vector<Vector>* out, std::string* error) {
  out->clear();
  std::vector<std::string> names;
  if (!loadVectorNames(&names, error)) return false;
  for (const std::string& name : names) {
    Vector v;
    if (!loadVector(name, &v, error)) return false;
    out->push_back(std::move(v));
  }
  return true;
}

host::Session makeSession(uint32_t samples, bool mag, uint8_t stride, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> count(-32768, 32767);
  std::uniform_int_distribution<int> jitter(-30, 30);
  host::Session s;
  SessionHeader& h = s.header;
  h.spec_version = kSpecVersion;
  h.sensor_model = static_cast<uint8_t>(SensorModel::Lsm9ds1);
  const uint8_t id[6] = {0xc0, 0xff, 0xee, 0x12, 0x34, 0x56};
  for (int i = 0; i < 6; ++i) h.device_id[i] = id[i];
  h.firmware[0] = 1;
  h.flags = mag ? kFlagHasMag : 0;
  h.capture_id = 7;
  h.sample_count = samples;
  h.odr_mhz = 476000;
  h.accel_range_g = 16;
  h.gyro_range_dps = 2000;
  h.mag_range_uT = mag ? 400 : 0;
  h.accel_scale_ng = 732000;
  h.gyro_scale_udps = 70000;
  h.mag_scale_pT = mag ? 14000 : 0;
  h.start_unix_ms = 1781000000000ull;
  h.start_uptime_ms = 123456;
  h.raw_per_frame = mag ? 12 : 17;
  h.traj_per_frame = 17;
  h.traj_stride = stride;
  h.calibration.id = 3;
  h.calibration.accel_bias[0] = -12;
  h.calibration.mag_soft_iron_ppm[0] = h.calibration.mag_soft_iron_ppm[4] = h.calibration.mag_soft_iron_ppm[8] = 1000000;
  for (uint32_t i = 0; i < samples; ++i) {
    RawSample r{};
    r.dt_us = i == 0 ? 0 : static_cast<uint32_t>(2100 + jitter(rng));
    for (int k = 0; k < 3; ++k) {
      r.accel[k] = static_cast<int16_t>(count(rng));
      r.gyro[k] = static_cast<int16_t>(count(rng));
      r.mag[k] = mag ? static_cast<int16_t>(count(rng)) : int16_t{0};
    }
    s.raw.push_back(r);
  }
  for (uint32_t i = 0; i < trajectoryCount(h); ++i) {
    TrajectorySample t{};
    for (int k = 0; k < 3; ++k) {
      t.position_mm[k] = static_cast<int16_t>(count(rng));
      t.velocity_mmps[k] = static_cast<int16_t>(count(rng));
    }
    t.speed_mmps = static_cast<uint16_t>(count(rng) + 32768);
    s.trajectory.push_back(t);
  }
  return s;
}

}  // namespace test
}  // namespace frame_spec
}  // namespace moladis
