// Host-only: the capture CSV of `moladis simulate` and its conversion to the int16 counts a
// sensor would have produced (SPEC 4.1 scale factors).
#pragma once

#include <stdint.h>

#include <string>
#include <vector>

#include "moladis/core/ports.h"
#include "moladis/core/sensor.h"

namespace moladis {
namespace tools {

struct CsvCapture {
  bool has_mag = false;
  bool has_highg = false;      // hx_g,hy_g,hz_g: the add-on's specific force, last in each row
  std::vector<double> time_s;
  std::vector<double> values;  // row-major: 6, 9 or 12 per row (accel g, gyro dps[, mag uT][, high-g g])
  size_t columns() const { return (has_mag ? 9 : 6) + (has_highg ? 3 : 0); }
  size_t highgColumn() const { return has_mag ? 9 : 6; }  // first high-g value in a row
  size_t rows() const { return time_s.size(); }
};

// Reads `path`; on failure returns false and sets `error` to a message naming the line and
// column, e.g. "capture.csv: line 7, column 3: expected a number, got 'x'".
bool readCaptureCsv(const std::string& path, CsvCapture* out, std::string* error);

// Counts as the sensor would report them: round(value / scale), saturated to int16, and the
// time stamps in microseconds. Returns the number of values that had to be saturated.
uint32_t captureToReadings(const CsvCapture& capture, const core::SensorConfig& sensor,
                           std::vector<core::ImuReading>* out);

}  // namespace tools
}  // namespace moladis
