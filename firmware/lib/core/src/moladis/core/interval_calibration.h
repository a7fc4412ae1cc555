// The peak-speed interval calibrated by class of throw: port of
// server/moladis/kinematics/interval_calibration.py (issue 22; no closing still: round 4). The
// pipeline's own interval (the reconstruction alternatives' spread and sensor noise) misses the
// pipeline's own error; per class (the capture's ends, accelerometer axes clipped, high-g add-on
// fused) each side becomes
//   down = max(scale_down * (peak - low), floor_down * peak), up likewise,
// with the constants `moladis bench interval` chose (bench/interval.md). The table below and
// the Python one are compared by server/tests/kinematics/test_interval_calibration.py.
#pragma once

#include <stdint.h>

namespace moladis {
namespace core {

struct IntervalClassCalibration {
  float scale_down;  // times the pipeline's own spread below the peak
  float scale_up;
  float floor_down;  // fraction of the peak speed, at least
  float floor_up;
};

// The ends of the capture, as interval_calibration.ENDS: a closing still, or none with the
// peak at most kIntervalShortOpenMaxS after the anchoring still (an end-anchored detected
// window, run backwards: only the follow-through integrated) or later (a forward window cut in
// the follow-through: the wind-up and the turn integrated without a still to remove the drift),
// or no still at either end (Unanchored, issue 20 round 14: the speed is not identifiable).
enum class IntervalEnds : uint8_t { Closed = 0, ShortOpen = 1, LongOpen = 2, Unanchored = 3 };
constexpr float kIntervalShortOpenMaxS = 1.5f;  // s, interval_calibration.SHORT_OPEN_MAX_S

// Indexed [ends][highg_fused][clipped_axes 0..3].
extern const IntervalClassCalibration kIntervalCalibration[4][2][4];

// Axes with a clip level on either side (ClipLevels::level_g, 0 = that side never clipped).
uint32_t intervalClippedAxes(const float level_g[3][2]);

// interval_calibration.interval_ends: from what the pipeline knows at run time.
IntervalEnds intervalEnds(bool has_closing_still, float anchor_to_peak_s, bool has_opening_still = true);

// Widens [*low_mps, *high_mps] around `peak_mps` by its class's calibration, in place.
void intervalCalibrate(float peak_mps, uint32_t clipped_axes, bool highg_fused, IntervalEnds ends, float* low_mps,
                       float* high_mps);

}  // namespace core
}  // namespace moladis
