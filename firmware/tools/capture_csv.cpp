#include "capture_csv.h"

#include <math.h>

#include <fstream>
#include <sstream>

namespace moladis {
namespace tools {

namespace {

const char* const kColumns[] = {"time_s", "ax_g",   "ay_g",   "az_g",  "gx_dps",
                                "gy_dps", "gz_dps", "mx_uT", "my_uT", "mz_uT"};
// The high-g add-on's columns (`moladis simulate --sensor lsm9ds1_16g+adxl375`), last.
const char* const kHighGColumns[] = {"hx_g", "hy_g", "hz_g"};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

int16_t saturate(double counts, uint32_t* saturated) {
  const double r = nearbyint(counts);
  if (r > 32767.0) {
    ++*saturated;
    return 32767;
  }
  if (r < -32768.0) {
    ++*saturated;
    return -32768;
  }
  return static_cast<int16_t>(r);
}

}  // namespace

bool readCaptureCsv(const std::string& path, CsvCapture* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::string line;
  if (!std::getline(in, line) || trim(line).empty()) {
    *error = path + ": line 1: empty file, expected header time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps";
    return false;
  }
  if (line.size() >= 3 && static_cast<unsigned char>(line[0]) == 0xEF) line = line.substr(3);
  std::vector<std::string> header = split(line);
  // time + accel + gyro [+ mag] [+ high-g]: 7, 10, 10 (hx_g in column 8) or 13 columns.
  const bool highg = header.size() == 13 || (header.size() == 10 && trim(header[7]) == kHighGColumns[0]);
  if (header.size() != 7 && header.size() != 10 && header.size() != 13) {
    *error = path + ": line 1: expected 7, 10 or 13 columns (time, accel, gyro[, mag][, hx_g,hy_g,hz_g]), got " +
             std::to_string(header.size());
    return false;
  }
  const size_t imu_columns = highg ? header.size() - 3 : header.size();
  for (size_t i = 0; i < header.size(); ++i) {
    const char* want = i < imu_columns ? kColumns[i] : kHighGColumns[i - imu_columns];
    if (trim(header[i]) != want) {
      *error = path + ": line 1, column " + std::to_string(i + 1) + ": expected header '" + want +
               "', got '" + trim(header[i]) + "'";
      return false;
    }
  }
  out->has_mag = imu_columns == 10;
  out->has_highg = highg;
  out->time_s.clear();
  out->values.clear();
  size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim(line).empty()) continue;
    const std::vector<std::string> fields = split(line);
    if (fields.size() != header.size()) {
      *error = path + ": line " + std::to_string(lineno) + ": expected " +
               std::to_string(header.size()) + " columns, got " + std::to_string(fields.size());
      return false;
    }
    for (size_t i = 0; i < fields.size(); ++i) {
      const std::string f = trim(fields[i]);
      char* end = nullptr;
      const double v = f.empty() ? NAN : strtod(f.c_str(), &end);
      if (f.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
        *error = path + ": line " + std::to_string(lineno) + ", column " + std::to_string(i + 1) +
                 ": expected a number, got '" + f + "'";
        return false;
      }
      if (i == 0) {
        if (!out->time_s.empty() && v <= out->time_s.back()) {
          *error = path + ": line " + std::to_string(lineno) + ", column 1: expected time_s above " +
                   std::to_string(out->time_s.back()) + ", got " + f;
          return false;
        }
        out->time_s.push_back(v);
      } else {
        out->values.push_back(v);
      }
    }
  }
  if (out->time_s.empty()) {
    *error = path + ": no samples after the header";
    return false;
  }
  return true;
}

uint32_t captureToReadings(const CsvCapture& capture, const core::SensorConfig& sensor,
                           std::vector<core::ImuReading>* out) {
  const double accel_g_per_count = sensor.accel_scale_ng * 1e-9;
  const double gyro_dps_per_count = sensor.gyro_scale_udps * 1e-6;
  const double mag_ut_per_count = sensor.mag_scale_pT * 1e-6;
  uint32_t saturated = 0;
  out->clear();
  out->reserve(capture.rows());
  const double t0 = capture.time_s.front();
  for (size_t r = 0; r < capture.rows(); ++r) {
    const double* v = &capture.values[r * capture.columns()];
    core::ImuReading reading = {};
    reading.timestamp_us = static_cast<uint32_t>(llround((capture.time_s[r] - t0) * 1e6));
    for (int a = 0; a < 3; ++a) {
      reading.accel[a] = saturate(v[a] / accel_g_per_count, &saturated);
      reading.gyro[a] = saturate(v[3 + a] / gyro_dps_per_count, &saturated);
      reading.mag[a] = capture.has_mag && mag_ut_per_count > 0.0
                           ? saturate(v[6 + a] / mag_ut_per_count, &saturated)
                           : 0;
    }
    out->push_back(reading);
  }
  return saturated;
}

}  // namespace tools
}  // namespace moladis
