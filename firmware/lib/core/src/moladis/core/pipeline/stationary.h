// stationary.py: which samples are still (scratch.still), the still runs (scratch.runs), and
// whether the capture opens and closes still (pipeline.py's has_start / has_end).
#pragma once

#include <stdint.h>

#include "moladis/core/pipeline.h"
#include "moladis/core/pipeline/capture.h"

namespace moladis {
namespace core {
namespace pipeline {

// detect_stationary: writes scratch.still from scratch.vec (calibrated accelerometer, g) and
// the gyroscope; uses scratch.moving as its temporary (pipeline/memory.h).
void detectStationary(Capture& c);

// Still runs from scratch.still into scratch.runs (overwriting scratch.moving); false when
// there are more than kMaxStillRuns.
bool collectRuns(Capture& c);

struct StillEnds {
  bool has_start;  // the first still run opens the capture and lasts >= 0.3 s
  bool has_end;    // the last still run closes it and lasts >= 0.2 s
};
StillEnds stillEnds(const Capture& c);

// The motion run (not still) holding sample k: [*a, *b]; false if k is still.
bool motionRun(const PipelineScratch& s, uint32_t n, uint32_t k, uint32_t* a, uint32_t* b);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
