// moladis-devsim --continuous: the detector and the pipeline over a whole session stream.
#pragma once

#include <stdint.h>

#include "capture_csv.h"
#include "host_fakes.h"

namespace moladis {
namespace tools {

// The high-g add-on's readings of a capture CSV, queued into `part` at the part's own rate from
// `start_us` on the IMU's clock: its hx_g,hy_g,hz_g columns when it has them (`moladis simulate
// --sensor lsm9ds1_16g+adxl375`, the own session generator's "+adxl375" sensors), else its
// accelerometer (then clipped where the IMU clipped), interpolated linearly.
inline void replayHighG(const CsvCapture& csv, uint32_t start_us, fakes::FakeHighG* part) {
  const size_t n = csv.rows();
  const double t0 = n ? csv.time_s[0] : 0.0;
  const double seconds = n ? csv.time_s[n - 1] - t0 : 0.0;
  size_t j = 0;
  const size_t first = csv.has_highg ? csv.highgColumn() : 0;
  part->replay(
      [&](double t_s, int axis) {
        // Linear interpolation of those columns at t0 + t_s.
        const double t = t0 + t_s;
        while (j + 1 < n && csv.time_s[j + 1] < t) ++j;
        const size_t c = first + static_cast<size_t>(axis);
        if (j + 1 >= n) return csv.values[j * csv.columns() + c];
        const double f = (t - csv.time_s[j]) / (csv.time_s[j + 1] - csv.time_s[j]);
        return csv.values[j * csv.columns() + c] * (1 - f) + csv.values[(j + 1) * csv.columns() + c] * f;
      },
      start_us, seconds);
}

// argv as main's; returns the exit status.
int runContinuous(int argc, char** argv);

}  // namespace tools
}  // namespace moladis
