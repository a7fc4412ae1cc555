// The calibration in effect on this unit (SPEC 4.1 integer form), as printed by the
// calibration mode (hold both buttons while switching on; see firmware/README.md).
// id 0 = uncalibrated: the session header says so and the server applies nothing.
#pragma once

#include "moladis/core/calibration.h"

namespace moladis {

inline frame_spec::Calibration deviceCalibration() {
  frame_spec::Calibration c = core::calibrationIdentity();
  c.id = 0;
  return c;
}

}  // namespace moladis
