// clip_constrained.py (moladis-1.6): each lever-arm candidate fitted with the velocity the
// closing still implies weighted into its least squares, for every stretch inside a motion
// run that a still closes.
#pragma once

#include "moladis/core/pipeline/capture.h"
#include "moladis/core/pipeline/clipping.h"
#include "moladis/core/pipeline/orientation.h"

namespace moladis {
namespace core {
namespace pipeline {

// clip_constrained.ConstrainedFit for one stretch (one of its passes): every
// candidate x window fitted under the velocity the closing still implies, the chosen one
// written into scratch.vec, the others and the chosen's variants kept for the interval.
// False (nothing written) without a closing still or a fit.
bool reconstructConstrained(Capture& c, const ClipLevels& levels, OrientationTrack& track, FitWork& fit,
                            StretchFitC& f);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
