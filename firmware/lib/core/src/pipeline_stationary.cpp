// stationary.py detect_stationary and runs; pipeline.py's opening and closing still.
#include "moladis/core/pipeline/stationary.h"

#include <math.h>

#include <algorithm>

namespace moladis {
namespace core {
namespace pipeline {

namespace {

// stationary.py StationarySettings
constexpr float kStillGyroDps = 20.0f;
constexpr float kStillAccelG = 0.08f;
constexpr float kStillSmoothS = 0.02f;
constexpr float kStillMarginBeforeS = 0.10f;
constexpr float kStillMarginAfterS = 0.20f;
constexpr float kMinStillS = 0.10f;

// pipeline.py
constexpr float kMinStillStartS = 0.30f;
constexpr float kMinStillEndS = 0.20f;

}  // namespace

void detectStationary(Capture& c) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  const int32_t smooth_n = std::max<int32_t>(1, pyRound(kStillSmoothS / c.period_s) | 1);
  const int32_t half = smooth_n / 2;
  // moving: |gyro| above threshold or the smoothed |f| away from 1 g.
  for (uint32_t i = 0; i < n; ++i) {
    const int32_t lo = std::max<int32_t>(0, static_cast<int32_t>(i) - half);
    const int32_t hi = std::min<int32_t>(static_cast<int32_t>(n), static_cast<int32_t>(i) + half + 1);
    float sum = 0.0f;
    for (int32_t k = lo; k < hi; ++k) sum += norm3(s.vec[k]);
    const float accel_norm = sum / static_cast<float>(hi - lo);
    CalibratedSample cs;
    c.calibrated(i, &cs);
    const bool moving = norm3(cs.gyro_dps) > kStillGyroDps || fabsf(accel_norm - 1.0f) > kStillAccelG;
    bitSet(s.moving, i, moving);
  }
  // Dilate: motion starts before the thresholds see it and settles after.
  const int32_t before_n = pyRound(kStillMarginBeforeS / c.period_s);
  const int32_t after_n = pyRound(kStillMarginAfterS / c.period_s);
  int32_t count = 0;  // moving samples in [i - after_n, i + before_n]
  for (int32_t k = 0; k <= before_n && k < static_cast<int32_t>(n); ++k) count += bitGet(s.moving, k);
  for (int32_t i = 0; i < static_cast<int32_t>(n); ++i) {
    bitSet(s.still, i, count == 0);
    const int32_t enter = i + before_n + 1;
    const int32_t leave = i - after_n;
    if (enter < static_cast<int32_t>(n)) count += bitGet(s.moving, enter);
    if (leave >= 0) count -= bitGet(s.moving, leave);
  }
  // Short still runs are motion.
  const int32_t min_n = pyRound(kMinStillS / c.period_s);
  uint32_t i = 0;
  while (i < n) {
    if (!bitGet(s.still, i)) {
      ++i;
      continue;
    }
    uint32_t end = i;
    while (end + 1 < n && bitGet(s.still, end + 1)) ++end;
    if (static_cast<int32_t>(end - i + 1) < min_n) {
      for (uint32_t k = i; k <= end; ++k) bitSet(s.still, k, false);
    }
    i = end + 1;
  }
}

// Still runs from scratch.still; false when there are more than kMaxStillRuns.
bool collectRuns(Capture& c) {
  PipelineScratch& s = c.s();
  s.run_count = 0;
  uint32_t i = 0;
  while (i < c.n()) {
    if (!bitGet(s.still, i)) {
      ++i;
      continue;
    }
    uint32_t end = i;
    while (end + 1 < c.n() && bitGet(s.still, end + 1)) ++end;
    if (s.run_count == kMaxStillRuns) return false;
    StillRun& r = s.runs[s.run_count++];
    r = StillRun{};
    r.start = static_cast<uint16_t>(i);
    r.end = static_cast<uint16_t>(end);
    i = end + 1;
  }
  return true;
}

StillEnds stillEnds(const Capture& c) {
  const PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  const CaptureSlot& slot = c.slot();
  // Time from sample a to sample b, s.
  auto span_s = [&](uint32_t a, uint32_t b) {
    uint32_t us = 0;
    for (uint32_t k = a + 1; k <= b; ++k) us += slot.raw[k].dt_us;
    return static_cast<float>(us) * 1e-6f;
  };
  const bool has_start = s.run_count > 0 && s.runs[0].start == 0 &&
                         span_s(0, s.runs[0].end) >= kMinStillStartS;
  const bool has_end = s.run_count > 0 && s.runs[s.run_count - 1].end == n - 1 &&
                       span_s(s.runs[s.run_count - 1].start, n - 1) >= kMinStillEndS;
  return StillEnds{has_start, has_end};
}

// The motion run (not still) holding sample k: [*a, *b]; false if k is still.
bool motionRun(const PipelineScratch& s, uint32_t n, uint32_t k, uint32_t* a, uint32_t* b) {
  if (bitGet(s.still, k)) return false;
  *a = k;
  while (*a > 0 && !bitGet(s.still, *a - 1)) --*a;
  *b = k;
  while (*b + 1 < n && !bitGet(s.still, *b + 1)) ++*b;
  return true;
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
