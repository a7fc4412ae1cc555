// Port of server/moladis/kinematics/interval_calibration.py; the constants are that module's
// CALIBRATION table, in the same order (a server test reads this file and compares).
#include "moladis/core/interval_calibration.h"

#include <algorithm>

namespace moladis {
namespace core {

// clang-format off
const IntervalClassCalibration kIntervalCalibration[4][2][4] = {
  {  // a closing still
    // IMU alone: 0, 1, 2, 3 clipped axes
    {{1.0f, 1.0f, 0.0194f, 0.0213f}, {1.25f, 2.5f, 0.0276f, 0.0276f}, {1.0f, 1.0f, 0.2214f, 0.2214f}, {1.0f, 1.0f, 0.3433f, 0.3433f}},
    // high-g add-on fused: 0, 1, 2, 3 clipped axes
    {{1.0f, 1.0f, 0.0194f, 0.0213f}, {1.0f, 1.0f, 0.0163f, 0.0181f}, {1.0f, 1.0f, 0.0163f, 0.0181f}, {1.0f, 1.0f, 0.0163f, 0.0181f}},
  },
  {  // no closing still, the peak <= 1.5 s after the anchoring still
    // IMU alone: 0, 1, 2, 3 clipped axes
    {{1.0f, 1.0f, 0.025f, 0.0256f}, {1.0f, 3.0f, 0.1651f, 0.2101f}, {1.0f, 4.0f, 0.2214f, 0.3524f}, {1.0f, 1.0f, 0.3433f, 0.3433f}},
    // high-g add-on fused: 0, 1, 2, 3 clipped axes
    {{1.0f, 1.0f, 0.025f, 0.0256f}, {1.0f, 1.0f, 0.0331f, 0.0313f}, {1.0f, 1.0f, 0.0331f, 0.0313f}, {1.0f, 1.0f, 0.0331f, 0.0313f}},
  },
  {  // no closing still, the peak later
    // IMU alone: 0, 1, 2, 3 clipped axes
    {{1.0f, 1.0f, 0.055f, 0.08f}, {1.0f, 2.5f, 0.2876f, 0.3976f}, {1.0f, 2.5f, 0.2214f, 0.4843f}, {1.0f, 1.0f, 0.3433f, 0.6316f}},
    // high-g add-on fused: 0, 1, 2, 3 clipped axes
    {{1.0f, 1.0f, 0.055f, 0.08f}, {1.0f, 1.0f, 0.0556f, 0.055f}, {1.0f, 1.0f, 0.0556f, 0.055f}, {1.0f, 1.0f, 0.0556f, 0.055f}},
  },
  {  // no still at either end: the speed is not identifiable (the long_open rows, floors at least 0.7515 / 0.3783)
    // IMU alone: 0, 1, 2, 3 clipped axes
    {{1.0f, 1.0f, 0.7515f, 0.3783f}, {1.0f, 2.5f, 0.7515f, 0.3976f}, {1.0f, 2.5f, 0.7515f, 0.4843f}, {1.0f, 1.0f, 0.7515f, 0.6316f}},
    // high-g add-on fused: 0, 1, 2, 3 clipped axes
    {{1.0f, 1.0f, 0.7515f, 0.3783f}, {1.0f, 1.0f, 0.7515f, 0.3783f}, {1.0f, 1.0f, 0.7515f, 0.3783f}, {1.0f, 1.0f, 0.7515f, 0.3783f}},
  },
};
// clang-format on

uint32_t intervalClippedAxes(const float level_g[3][2]) {
  uint32_t axes = 0;
  for (int a = 0; a < 3; ++a) axes += (level_g[a][0] > 0.0f || level_g[a][1] > 0.0f) ? 1u : 0u;
  return axes;
}

IntervalEnds intervalEnds(bool has_closing_still, float anchor_to_peak_s, bool has_opening_still) {
  if (has_closing_still) return IntervalEnds::Closed;
  if (!has_opening_still) return IntervalEnds::Unanchored;
  return anchor_to_peak_s <= kIntervalShortOpenMaxS ? IntervalEnds::ShortOpen : IntervalEnds::LongOpen;
}

void intervalCalibrate(float peak_mps, uint32_t clipped_axes, bool highg_fused, IntervalEnds ends, float* low_mps,
                       float* high_mps) {
  const IntervalClassCalibration& c =
      kIntervalCalibration[static_cast<uint8_t>(ends)][highg_fused ? 1 : 0][std::min<uint32_t>(clipped_axes, 3u)];
  const float down = std::max(c.scale_down * std::max(peak_mps - *low_mps, 0.0f), c.floor_down * peak_mps);
  const float up = std::max(c.scale_up * std::max(*high_mps - peak_mps, 0.0f), c.floor_up * peak_mps);
  *low_mps = std::max(0.0f, peak_mps - down);
  *high_mps = peak_mps + up;
}

}  // namespace core
}  // namespace moladis
