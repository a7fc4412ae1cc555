// integration.py: gravity removal in the earth frame (earth_accel_mps2), zupt_velocity,
// integrate_position, and pipeline.py's release_metrics, writing the session's trajectory.
#pragma once

#include <stdint.h>

#include "moladis/core/capture_store.h"
#include "moladis/core/pipeline/capture.h"
#include "moladis/core/pipeline/orientation.h"

namespace moladis {
namespace core {
namespace pipeline {

// Gravity removal, zupt_velocity, integrate_position and release_metrics on scratch.vec
// (the accelerometer, g, sensor frame; the velocity, m/s, on return), writing the slot's
// trajectory (zeroed first).
struct PeakMetrics {
  float peak;
  uint32_t index;
  float height_m;
  float time_s;
};

// scratch.vec: the accelerometer (g, sensor frame) in, the velocity (m/s, earth frame) out;
// the slot's trajectory buffer zeroed and then written (every `stride`-th sample).
PeakMetrics integrateTrajectory(Capture& c, CaptureSlot& slot, OrientationTrack& track, uint32_t stride);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
