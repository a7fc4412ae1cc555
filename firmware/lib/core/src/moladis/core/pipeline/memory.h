// Every memory overlay of the on-device pipeline, in one place: which buffer is reused for
// what, when, and its size. The pipeline has no heap and no per-sample arrays of its own beyond
// PipelineScratch (pipeline.h); to fit the nRF52840 next to two held captures, four buffers
// each hold several things in turn. The static_asserts below pin every size quoted here.
//
// 1. PipelineScratch::vec (pipeline.h), float[2856][3] = 34,272 B, in this order:
//    a. the time steps (u16, 5,712 B) for their median          pipeline.cpp medianPeriodS
//    b. one accelerometer axis's counts (i16, 5,712 B), sorted  pipeline.cpp accelLsbG
//    c. the calibrated accelerometer, g, sensor frame           pipeline.cpp, from then on
//    c'. ... fused with the add-on where it recorded, in place   highg fuseHighg (then no d/g:
//        (the alignment's sums are 71 doubles on its stack)      nothing is left to reconstruct)
//    d. ... with the clipped stretches reconstructed            clip_constrained, clipping
//    e. earth-frame specific force less gravity, m/s^2          integration (first pass)
//    f. velocity, m/s, earth frame (the interval reads it)      integration, interval
//    g. 1.6's reconstruction again, then 1.7's refit, g         clip_smooth smoothRefit
//    h. velocity again                                          integration (second pass)
// 2. PipelineScratch::moving / ::runs (a union in pipeline.h), 357 B / 20 x 40 = 800 B:
//    detectStationary's dilation input (moving bits), dead once collectRuns writes the still
//    runs (stationary).
// 3. CaptureSlot::traj (capture_store.h), 476 x 14 = 6,664 B, alignas(8), of the slot being
//    processed (nothing reads its trajectory while it is Filling):
//    a. FitWork, 6,084 B: the lever-arm fits' normal equations   clipping, clip_constrained
//       (fitWorkIn), from the first stretch's fit to the last; zeroed after
//    b. the trajectory (first pass)                              integration
//    c. SmoothWork (smoothWorkIn), in turn: the time steps (u16, 5,712 B) for their median,
//       the clipped rows' |w|^2 (float, up to 1,666 rows = 6,664 B) for theirs, then the
//       pins (3 x 357 B) and every axis fit's solutions (9 x 24 x 4 floats = 3,456 B)
//                                                                clip_smooth
//    d. the trajectory again (zeroed first)                      integration (second pass)
// 4. StretchRecords (static, pipeline.cpp), 2,400 B:
//    a. fit[3]: each merged stretch's written fit and its        clipping, clip_constrained,
//       alternatives, until the interval and the rewrite of      interval, clip_smooth
//       1.6's reconstruction have read them
//    b. smooth: one clipped axis's 24 x 24 normal equations      clip_smooth
//       (packed lower triangle, 300 doubles = 2,400 B); `count` is 0 from then on
#pragma once

#include <stdint.h>

#include <new>

#include "moladis/core/capture_store.h"
#include "moladis/core/pipeline.h"
#include "moladis/core/pipeline/clip_smooth.h"
#include "moladis/core/pipeline/clipping.h"

namespace moladis {
namespace core {
namespace pipeline {

// --- 1. PipelineScratch::vec
static_assert(sizeof(PipelineScratch::vec) == 34272, "vec: 2856 x 3 floats");
static_assert(sizeof(PipelineScratch::vec) >= kCaptureSamples * sizeof(uint16_t), "vec holds the u16 steps");
// 1a: the time steps, one u16 per sample, for their median.
inline uint16_t* stepsIn(PipelineScratch& s) { return reinterpret_cast<uint16_t*>(&s.vec[0][0]); }
// 1b: one accelerometer axis's counts, one i16 per sample, for the smallest step.
inline int16_t* axisCountsIn(PipelineScratch& s) { return reinterpret_cast<int16_t*>(&s.vec[0][0]); }

// --- 2. PipelineScratch::moving / runs
static_assert(sizeof(PipelineScratch::moving) == 357 && sizeof(StillRun) * kMaxStillRuns == 800,
              "moving: one bit per sample; runs: 20 still runs");

// --- 3. CaptureSlot::traj
static_assert(sizeof(CaptureSlot::traj) == 6664, "the trajectory buffer: 476 x 14 B");

// 3a. The accumulators of one stretch. Three row sets at a time, so a stretch takes up to three
// passes over its window: scoring (train[] and held), the final fits (every unclipped sample
// within each window, into the train[] slots) and, for the constrained fit, the chosen window's
// samples before / after the stretch's midpoint.
struct FitWork {
  NormalEq train[kWindowCount];  // pass 1: outside the held-out band, within the window beyond
                                 // it; pass 2: every unclipped sample within the window;
                                 // pass 3: the chosen window before / after the midpoint
  NormalEq held;                 // the held-out band and the stretch's unclipped axes
};
static_assert(sizeof(FitWork) == 3 * ((kTriangle + kSuper + 1) * sizeof(CompensatedSum) + sizeof(uint32_t)) &&
                  sizeof(FitWork) == 6084,
              "FitWork: three packed normal equations (train x 2 windows, held) and nothing else");
static_assert(sizeof(FitWork) <= sizeof(CaptureSlot::traj),
              "the fit accumulators must fit the trajectory buffer they borrow");
// CaptureSlot::traj is alignas(8) for the doubles. pipelineRun zeroes the buffer after the
// last fit and again before each trajectory is written.
inline FitWork& fitWorkIn(CaptureSlot& slot) { return *new (static_cast<void*>(slot.traj)) FitWork; }

// 3c. What clip_smooth borrows, one use after the other.
struct SmoothWork {
  union {
    uint16_t dt_us[kCaptureSamples];         // the steps, for their median (MARGIN_S in samples)
    float rate2[sizeof(CaptureSlot::traj) / (sizeof(float))];  // the clipped rows' |w|^2, for their median
    struct {
      uint8_t pinned[3][kBitBytes];          // per axis: a sample pinned to the level
      float solution[kMaxSmoothFits][kMaxCoefficients][4];  // x0, K[:, 0..2]
    } fit;
  };
};
static_assert(sizeof(SmoothWork::fit) == 3 * 357 + 3456 + 1, "pins + solutions (+ padding)");
static_assert(sizeof(SmoothWork) <= sizeof(CaptureSlot::traj), "clip_smooth's work must fit the trajectory buffer");
inline SmoothWork& smoothWorkIn(CaptureSlot& slot) { return *new (static_cast<void*>(slot.traj)) SmoothWork; }

// --- 4. The stretch records.
struct CoefNormal {
  double tri[kCoefTriangle];
};
struct StretchRecords {
  union {
    StretchFitC fit[kMaxStretches];  // 4a: until clip_smooth has rewritten 1.6's reconstruction
    CoefNormal smooth;               // 4b: clip_smooth's normal equations of one axis
  };
  uint32_t count;                    // records in fit[]; 0 once `smooth` holds the bytes
};
static_assert(sizeof(StretchFitC) * kMaxStretches == 2400 && sizeof(CoefNormal) == 2400,
              "3 stretch records of 800 B; 300 doubles");
static_assert(sizeof(CoefNormal) <= sizeof(StretchFitC) * kMaxStretches,
              "one axis's normal equations must fit the stretch records they borrow");
static_assert(alignof(StretchFitC) >= alignof(double), "the stretch records hold doubles");
inline double* smoothNormalIn(StretchRecords& records) { return records.smooth.tri; }

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
