// interval.py: where the true peak speed may lie. Velocity is linear in the acceleration, so
// each alternative of a stretch (clipping.h's records) costs one zero-velocity integration of
// its difference from what was written; plus the sensor noise on the opening still; then
// pipeline.py's combination with moladis-1.7's peak (finaliseInterval, the one place the
// ends are set).
#pragma once

#include <stdint.h>

#include "moladis/core/pipeline/capture.h"
#include "moladis/core/pipeline/clipping.h"
#include "moladis/core/pipeline/orientation.h"

namespace moladis {
namespace core {
namespace pipeline {

struct StretchRecords;  // pipeline/memory.h

// noise_half_width_mps: NOISE_Z x sigma x g0 x sqrt(T_moving x dt), sigma the mean over axes
// of the accelerometer's standard deviation on the opening still [0, first_end) (scratch.vec
// before any sample is reconstructed); 0 when the window has fewer than 3 samples.
float noiseHalfWidthMps(const Capture& c, uint32_t first_end);

// peak_interval without the noise term: how far below / above `peak` (moladis-1.6's, with
// scratch.vec holding its velocity) the alternatives of every stretch reach, and at least
// UNEXPLAINED_Z x the velocity a constrained fit still leaves at the closing still.
void peakInterval(Capture& c, const ClipLevels& levels, OrientationTrack& track, const StretchRecords& records,
                  float peak, float* down, float* up);

// What pipeline.py combines into the interval.
struct IntervalParts {
  float lever_arm_peak_mps;  // moladis-1.6's peak, the one the alternatives are measured from
  float down_mps, up_mps;    // peakInterval's spread (0 without clipping)
  float noise_mps;           // noiseHalfWidthMps
  bool smooth_refitted;      // moladis-1.7 refitted a motion run: its peak is the number
  float smooth_peak_mps;     //   and the range is widened to include it
  uint32_t clipped_axes;     // axes the IMU clipped on (0-3): the interval's class, for the
                             // calibration by class (issue 22) finaliseInterval applies
};

struct PeakRange {
  float low_mps, high_mps;
};

// The interval's ends, finalised: [max(0, peak - down - noise), peak + up + noise] around
// 1.6's peak, widened to include 1.7's. The one place the ends are set (the summary and the
// clip_fit_poor width test read what this returns).
PeakRange finaliseInterval(const IntervalParts& parts);

// pipeline.py's anchor_to_peak_s: t[peak_index] - t[first_end - 1] (first_end: the opening
// still's end, exclusive, as openingStill returns it), from the stored steps; negative if the
// peak lies inside the opening still. The interval class's ends (interval_calibration.h).
float anchorToPeakS(const Capture& c, uint32_t first_end, uint32_t peak_index);

// policy.py's peak_speed_reconstructed: the strategy that gave the number modelled samples:
// moladis-1.7's smooth refit rewrote a run (parts.smooth_refitted), or a lever-arm stretch of
// 1.5/1.6 used a model (`lever_arm_modelled`).
bool peakReconstructed(const IntervalParts& parts, bool lever_arm_modelled);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
