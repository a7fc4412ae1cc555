// Where the pipeline's instructions go, stage by stage: scopes that the measuring image
// (firmware/cross/baremetal_pipeline.cpp, built with -DMOLADIS_PIPELINE_PROFILE) counts under
// QEMU. In every other build a scope is an empty object: the firmware and the host tests carry
// no profiling code, no static RAM and no extra instruction.
#pragma once

#include <stdint.h>

namespace moladis {
namespace core {
namespace pipeline {

// Exclusive: a stage's count leaves out the scopes opened inside it (a seek inside an
// accumulate counts as the seek's).
enum class Stage : uint8_t {
  kPrepare,          // median period, accelerometer step, calibration, gyro range
  kClipping,         // detectClipping
  kStationary,       // still samples and runs
  kOrientation,      // opening still, corrections, noise width
  kHighg,            // the add-on fused
  kStretches,        // reconstruct's own loop (findStretches, the level restored)
  kVelocityLeft,     // velocity_left_at_closing_still
  kConstraint,       // clip_constrained: the velocity constraint (its rows, the clip-level active set), written rows
  kAccumulate,       // the lever-arm normal equations (every row set)
  kConstrainedSolve, // clip_constrained: weighted systems and solves
  kUnconstrained,    // LeverArmFit: solves, arm bound, write
  kTrackSeek,        // OrientationTrack::seek (the track integrated again up to a sample)
  kIntegration,      // integrateTrajectory (both passes)
  kInterval,         // peakInterval (every alternative's peak)
  kSmoothSystem,     // clip_smooth: the least-curvature normal equations
  kSmoothSolve,      // clip_smooth: solveSpd4, the weight, the 3 x 3 solves
  kSmoothOther,      // clip_smooth: set-up, rewrite of 1.6's reconstruction, write-back
  kFinalise,         // interval calibration, summary
  kCount
};

#if defined(MOLADIS_PIPELINE_PROFILE)
void profileEnter(Stage stage);  // defined by the measuring image
void profileLeave();
void profileSwitch(Stage stage);  // the innermost scope counts as `stage` from here on
inline void stageNext(Stage stage) { profileSwitch(stage); }
class StageScope {
 public:
  explicit StageScope(Stage stage) { profileEnter(stage); }
  ~StageScope() { profileLeave(); }
  StageScope(const StageScope&) = delete;
  StageScope& operator=(const StageScope&) = delete;
};
#else
class StageScope {
 public:
  explicit StageScope(Stage) {}
};
inline void stageNext(Stage) {}
#endif

}  // namespace pipeline
}  // namespace core
}  // namespace moladis

#define MOLADIS_PIPELINE_CONCAT2(a, b) a##b
#define MOLADIS_PIPELINE_CONCAT(a, b) MOLADIS_PIPELINE_CONCAT2(a, b)
// Counts the rest of the enclosing block as `stage` (exclusive of scopes opened inside it).
#define MOLADIS_STAGE(stage)                                                              \
  const ::moladis::core::pipeline::StageScope MOLADIS_PIPELINE_CONCAT(stage_scope_, __LINE__) \
      __attribute__((unused))(::moladis::core::pipeline::Stage::stage)
// The innermost open scope counts as `stage` from here on (stages one after the other).
#define MOLADIS_STAGE_NEXT(stage) ::moladis::core::pipeline::stageNext(::moladis::core::pipeline::Stage::stage)
