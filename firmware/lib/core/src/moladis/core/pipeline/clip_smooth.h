// clip_smooth.py (moladis-1.7): every motion run a still closes refitted at once: on each
// clipped axis of each of its stretches the missing excess is |w|^2 (measured, normalised by
// the median over clipped rows) times cubic B-splines (25 ms knots, <= 24 per axis), the one
// whose force is least curved over the stretch +- 50 ms, weighted against the velocity the
// closing still says the excess must supply (empirical Bayes over the weight), samples whose
// excess came out negative pinned. The basis is evaluated on the fly (<= 4 non-zero splines a
// row); nothing per row is stored.
#pragma once

#include <stdint.h>

#include "moladis/core/capture_store.h"
#include "moladis/core/pipeline/capture.h"
#include "moladis/core/pipeline/clipping.h"
#include "moladis/core/pipeline/orientation.h"
#include "moladis/core/pipeline/solver.h"

namespace moladis {
namespace core {
namespace pipeline {

struct StretchRecords;  // pipeline/memory.h

constexpr int kMaxCoefficients = 24;        // MAX_COEFFICIENTS
static_assert(kMaxCoefficients <= kMaxSpdSize, "solveSpd4 sizes its scaling for the coefficients");
constexpr uint32_t kMaxSmoothFits = kMaxStretches * 3;  // one per clipped axis of a stretch
constexpr int kCoefTriangle = kMaxCoefficients * (kMaxCoefficients + 1) / 2;

// SmoothRefit, after moladis-1.6's reconstruction and interval: when some stretch lies
// in a motion run a still closes (with an axis clipped on >= 2 samples), scratch.vec (the
// velocity by then) is rewritten to 1.6's reconstruction from `records`, then every such run
// refitted; the records' bytes and the slot's trajectory buffer are borrowed
// (pipeline/memory.h: records.count is 0 on return). Returns whether it ran (scratch.vec then
// holds the accelerometer, g, to integrate again); *refitted: how many runs were refitted.
bool smoothRefit(Capture& c, const ClipLevels& levels, OrientationTrack& track, CaptureSlot& slot,
                 StretchRecords& records, uint32_t* refitted);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
