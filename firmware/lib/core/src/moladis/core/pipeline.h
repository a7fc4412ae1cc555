// The on-device kinematics pipeline: a port of the server's `moladis` method, version
// moladis-1.7 (server/moladis/kinematics/ALGORITHM.md) to float, fixed buffers and a few
// sequential passes, so it fits the nRF52840. It turns a held capture's counts into the
// trajectory the session carries and the peak speed the OLED shows right after the throw.
//
// The stages, as in the server: calibration; clipping detection; stationary detection;
// gyroscope bias from the opening still period; with the high-g add-on, its window aligned to
// the IMU and fused (highg.py: where it measured the clip, nothing is reconstructed; tilt and
// heading then come from the fused force); tilt and heading from the opening still period; orientation by gyroscope
// integration, re-levelled at every still period (a smoother, not a causal AHRS);
// reconstruction of clipped accelerometer samples: five lever-arm models x two fit windows,
// each fitted with the velocity the closing still implies weighted into its least squares
// (clip_constrained.py), the one that best predicts held-out unclipped samples next to the
// stretch written, and where no still closes the motion the unconstrained fit
// (clipping.py); gravity removal in the earth frame; zero-velocity updates with linear drift
// removal; position; peak speed and release metrics; the peak-speed interval from the other
// candidates, the chosen one with its constraint moved, fitted on one side, or with its
// held-out residual as timing (or, unconstrained, as a bias), the velocity the fit still
// leaves at the closing still, and the sensor noise; then (moladis-1.7, clip_smooth.py) every
// motion run a still closes refitted at once: each clipped axis's excess the least-curved
// |w|^2-scaled cubic B-spline (<= 24 per axis) meeting the closing still under an
// empirical-Bayes weight, negative samples pinned; its peak is the number, and the interval
// is widened to include it.
//
// Where it differs: float instead of double (the least-squares fits of the lever arm stay in
// double, in 6 KB of accumulators that borrow the slot's trajectory buffer until the position
// pass writes it; the smooth refit's 24 x 24 solves are double too, in the stretch records'
// bytes once the interval is computed, its solutions and pins in the trajectory buffer again,
// which the position pass then rewrites); orientation is recomputed in each pass instead of
// stored (saves 45 KB), so the fits and the interval cost a few passes over each clipped
// stretch. Tolerance: peak speed and both interval ends within 1 % of `moladis process` on
// simulated throws (firmware/tests/pipeline_crosscheck_test.cpp runs both on the same captures).
//
// The code: one file a stage, named after the Python module it mirrors (lib/core/src/
// pipeline_*.cpp, headers in moladis/core/pipeline/), run in order by pipeline.cpp; every
// buffer that holds more than one thing in turn is named in moladis/core/pipeline/memory.h.
#pragma once

#include <stdint.h>

#include "moladis/core/capture_store.h"

namespace moladis {
namespace core {

// Quality flags; names as the server's (server/moladis/kinematics/types.py).
enum PipelineFlag : uint16_t {
  kFlagAccelClipped = 1u << 0,     // accel_clipped
  kFlagClipFitPoor = 1u << 1,      // clip_fit_poor
  kFlagGyroOverRange = 1u << 2,    // gyro_over_range
  kFlagNoStillStart = 1u << 3,     // no_still_start
  kFlagNoStillEnd = 1u << 4,       // no_still_end
  kFlagMagDisturbed = 1u << 5,     // mag_disturbed
  kFlagCaptureTooShort = 1u << 6,  // capture_too_short
  kFlagHighgMisaligned = 1u << 7,  // highg_misaligned: the add-on's mounting moved, the IMU alone
};

// The server's flag names for the bits set in `flags`, in the server's order; returns how
// many were written (at most `capacity`).
uint32_t pipelineFlagNames(uint16_t flags, const char** out, uint32_t capacity);

constexpr uint32_t kMaxStillRuns = 20;   // a still run lasts >= 0.1 s and motion between two
                                         // runs >= 0.3 s (the margins), so 6 s holds <= 16
constexpr uint32_t kBitBytes = (kCaptureSamples + 7) / 8;

struct StillRun {
  uint16_t start;
  uint16_t end;                   // inclusive
  float delta[3];                 // tilt correction revealed at this run (earth frame, rad)
  float turned_prev_end;          // angle turned (rad) at the end of the previous run
  float span;                     // angle turned between the previous run and this one
  float correction[4];            // accumulated correction from this run on (w, x, y, z)
};

// Working memory for one capture, reused for every capture (one is processed at a time).
// `vec` is rewritten in place stage by stage: calibrated acceleration (g, sensor frame) ->
// clipped stretches reconstructed -> earth-frame acceleration (m/s^2) -> velocity (m/s).
struct PipelineScratch {
  float vec[kCaptureSamples][3];
  uint8_t still[kBitBytes];
  uint8_t clipped[3][kBitBytes];
  // `moving` is detectStationary's temporary and dead before collectRuns writes `runs`: they
  // share their bytes (357 B of issue 10's RAM headroom).
  union {
    uint8_t moving[kBitBytes];
    StillRun runs[kMaxStillRuns];
  };
  uint32_t run_count;
};

// Processes `slot` (its header, samples and calibration) and writes its trajectory
// (every header.traj_stride-th sample), traj_count and summary. Returns false when the
// capture is too short to analyse (fewer than 16 samples: trajectory zero, flag set).
bool pipelineRun(CaptureSlot& slot, PipelineScratch& scratch);

}  // namespace core
}  // namespace moladis
