// The on-device pipeline, stage by stage as server/moladis/kinematics/pipeline.py runs it
// (ALGORITHM.md). Each stage is its own file, named after the Python module it mirrors:
//   pipeline_stationary.cpp       stationary.py           still samples and runs
//   pipeline_highg.cpp            highg.py                the add-on aligned and fused (policy rule 1)
//   pipeline_orientation.cpp      orientation.py          opening still, orientation track
//   pipeline_clipping.cpp         clipping.py             detection, lever-arm fits (1.5)
//   pipeline_clip_constrained.cpp clip_constrained.py     velocity-constrained fits (1.6)
//   pipeline_interval.cpp         interval.py             the peak-speed interval
//   pipeline_clip_smooth.cpp      clip_smooth.py          the smoothest excess (1.7)
//   pipeline_integration.cpp      integration.py          velocity, position, peak
//   pipeline_solver.cpp           (the dense solvers of clipping, clip_constrained, clip_smooth)
// moladis/core/pipeline/memory.h names every buffer the stages share and reuse.
#include "moladis/core/pipeline.h"

#include <math.h>
#include <string.h>

#include <algorithm>

#include "moladis/core/calibration.h"
#include "moladis/core/interval_calibration.h"  // issue 22 (i22): the interval calibration
#include "moladis/core/pipeline/capture.h"
#include "moladis/core/pipeline/clip_constrained.h"
#include "moladis/core/pipeline/clip_smooth.h"
#include "moladis/core/pipeline/clipping.h"
#include "moladis/core/pipeline/highg.h"
#include "moladis/core/pipeline/integration.h"
#include "moladis/core/pipeline/interval.h"
#include "moladis/core/pipeline/memory.h"
#include "moladis/core/pipeline/orientation.h"
#include "moladis/core/pipeline/profile.h"
#include "moladis/core/pipeline/stationary.h"

namespace moladis {
namespace core {

namespace {

using namespace pipeline;

constexpr uint32_t kMinSamples = 16;     // MIN_SAMPLES
constexpr float kGyroOverRange = 0.995f;  // GYRO_OVER_RANGE: fraction of the nominal range
constexpr float kPoorWidth = 0.08f;       // POOR_WIDTH: a range wider than 8 % of the peak

// The stretch records (memory.h, overlay 4): one capture is processed at a time.
StretchRecords g_records;

// Median step (np.median of dt with dt[0] = dt[1]), s; vec holds the steps meanwhile.
float medianPeriodS(const Capture& c, PipelineScratch& s) {
  const uint32_t n = c.n();
  uint16_t* tmp = stepsIn(s);
  for (uint32_t k = 0; k < n; ++k) tmp[k] = static_cast<uint16_t>(c.dtUs(k));
  std::nth_element(tmp, tmp + n / 2, tmp + n);
  float median = static_cast<float>(tmp[n / 2]);
  if (n % 2 == 0) {
    const uint16_t below = *std::max_element(tmp, tmp + n / 2);
    median = 0.5f * (median + static_cast<float>(below));
  }
  return median * 1e-6f;
}

// Smallest step between distinct readings per accelerometer axis, g: one count, scaled,
// unless the capture never moved that axis by exactly one count. vec is the temporary.
void accelLsbG(const CaptureSlot& slot, PipelineScratch& s, float lsb_g[3]) {
  const frame_spec::SessionHeader& h = slot.header;
  const uint32_t n = slot.sample_count;
  int16_t* tmp = axisCountsIn(s);
  CalibratedSample one, zero;
  const int16_t counts_one[3] = {1, 1, 1}, counts_zero[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    for (uint32_t k = 0; k < n; ++k) tmp[k] = slot.raw[k].accel[a];
    std::sort(tmp, tmp + n);
    int32_t step = 0;
    for (uint32_t k = 1; k < n; ++k) {
      const int32_t d = static_cast<int32_t>(tmp[k]) - static_cast<int32_t>(tmp[k - 1]);
      if (d > 0 && (step == 0 || d < step)) step = d;
    }
    lsb_g[a] = static_cast<float>(step);
  }
  const CalibrationApplier applier = calibrationApplier(
      h.calibration, h.accel_scale_ng, h.gyro_scale_udps, h.mag_scale_pT);
  calibrationApply(applier, counts_one, counts_zero, counts_zero, &one);
  calibrationApply(applier, counts_zero, counts_zero, counts_zero, &zero);
  for (int a = 0; a < 3; ++a) {
    const float g_per_count = fabsf(one.accel_g[a] - zero.accel_g[a]);
    // No two distinct readings: no step, and the ">= 1000 LSB" rule can never hold.
    lsb_g[a] = lsb_g[a] > 0.0f ? lsb_g[a] * g_per_count : 1e30f;
  }
}

// pipeline.py's reconstruction: clip_constrained on the stretches a still closes (every
// stretch twice over when there are several, so each sees the others' fits), then
// LeverArmFit on the rest. Returns the worst written held-out residual (g).
float reconstruct(Capture& c, const ClipLevels& levels, OrientationTrack& track, FitWork& fit,
                  StretchRecords& records, bool* fell_back) {
  MOLADIS_STAGE(kStretches);
  PipelineScratch& s = c.s();
  *fell_back = false;
  const uint32_t merged = findStretches(c, records.fit, &records.count, fell_back);
  const int passes = merged > 1 ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    for (uint32_t si = 0; si < records.count; ++si) {
      StretchFitC& f = records.fit[si];
      const bool had_fit = f.winner >= 0;
      if (!reconstructConstrained(c, levels, track, fit, f) && had_fit) {
        // (see reconstructConstrained) back to the level, for the unconstrained fit
        for (uint32_t k = f.start; k <= f.end; ++k) {
          float raw[3];
          rawAccel(c, k, raw);
          for (int a = 0; a < 3; ++a) s.vec[k][a] = raw[a];
        }
        f.winner = -1;
      }
    }
  }
  float worst = 0.0f;
  for (uint32_t si = 0; si < records.count; ++si) {
    StretchFitC& f = records.fit[si];
    if (f.winner < 0 && !reconstructUnconstrained(c, levels, track, fit, f)) *fell_back = true;
    if (f.winner >= 0) worst = std::max(worst, f.heldout_rms);
  }
  return worst;
}

}  // namespace

uint32_t pipelineFlagNames(uint16_t flags, const char** out, uint32_t capacity) {
  // The server's order of appending: gyro range, still start/end, mag, clipping.
  static const struct {
    uint16_t bit;
    const char* name;
  } kNames[] = {
      {kFlagCaptureTooShort, "capture_too_short"}, {kFlagGyroOverRange, "gyro_over_range"},
      {kFlagNoStillStart, "no_still_start"},       {kFlagNoStillEnd, "no_still_end"},
      {kFlagMagDisturbed, "mag_disturbed"},        {kFlagHighgMisaligned, "highg_misaligned"},
      {kFlagAccelClipped, "accel_clipped"},
      {kFlagClipFitPoor, "clip_fit_poor"},
  };
  uint32_t count = 0;
  for (const auto& entry : kNames) {
    if ((flags & entry.bit) != 0 && count < capacity) out[count++] = entry.name;
  }
  return count;
}

bool pipelineRun(CaptureSlot& slot, PipelineScratch& scratch) {
  slot.summary = CaptureSummary{};
  const frame_spec::SessionHeader& h = slot.header;
  const uint32_t n = slot.sample_count;
  const uint32_t stride = h.traj_stride == 0 ? 1 : h.traj_stride;
  slot.traj_count = h.traj_stride == 0 ? 0 : (n + stride - 1) / stride;
  if (slot.traj_count > kTrajSamples) slot.traj_count = kTrajSamples;
  memset(slot.traj, 0, sizeof slot.traj);
  if (n < kMinSamples) {
    slot.summary.flags = kFlagCaptureTooShort;
    return false;
  }
  MOLADIS_STAGE(kPrepare);
  Capture c(slot, scratch);
  PipelineScratch& s = scratch;
  uint16_t flags = 0;

  c.period_s = medianPeriodS(c, s);
  float lsb_g[3];
  accelLsbG(slot, s, lsb_g);

  // Calibrated acceleration; gyroscope over range.
  const float gyro_limit = kGyroOverRange * static_cast<float>(h.gyro_range_dps);
  for (uint32_t i = 0; i < n; ++i) {
    CalibratedSample cs;
    c.calibrated(i, &cs);
    for (int a = 0; a < 3; ++a) {
      s.vec[i][a] = cs.accel_g[a];
      if (fabsf(cs.gyro_dps[a]) >= gyro_limit) flags |= kFlagGyroOverRange;
    }
  }
  MOLADIS_STAGE_NEXT(kClipping);
  const ClipLevels clip = detectClipping(c, static_cast<float>(h.accel_range_g), lsb_g);

  MOLADIS_STAGE_NEXT(kStationary);
  detectStationary(c);
  if (!collectRuns(c)) s.run_count = 0;  // cannot happen in 6 s (see kMaxStillRuns)
  const StillEnds ends = stillEnds(c);
  const bool has_start = ends.has_start;
  if (!has_start) flags |= kFlagNoStillStart;
  if (!ends.has_end) flags |= kFlagNoStillEnd;

  MOLADIS_STAGE_NEXT(kOrientation);
  bool mag_disturbed = false;
  uint32_t first_end = openingStill(c, has_start, &mag_disturbed);
  if (mag_disturbed) flags |= kFlagMagDisturbed;

  // policy.py rule 1: where the add-on measured through the clip nothing is left to reconstruct.
  HighgFit highg = {};
  if (h.hasHighG()) {
    MOLADIS_STAGE(kHighg);
    fuseHighg(c, slot, first_end, &highg);
    if (highg.misaligned) flags |= kFlagHighgMisaligned;
    // The tilt and heading from the fused force, as pipeline.py (the gyroscope bias is unchanged).
    if (highg.fused) first_end = openingStill(c, has_start, &mag_disturbed);
  }
  const bool reconstruct_clip = clip.any && !highg.fused;

  // Tilt corrections only from still runs when the capture opens still (as the server).
  const uint32_t smooth_runs = has_start ? s.run_count : 0;
  computeCorrections(c, s.vec, s.runs, smooth_runs);
  OrientationTrack track(c, s.runs, smooth_runs);
  const float noise_mps = noiseHalfWidthMps(c, first_end);

  float clipped_ms = 0.0f;
  bool fell_back = false;
  float worst = 0.0f;
  StretchRecords& records = g_records;
  records.count = 0;
  if (reconstruct_clip) {
    worst = reconstruct(c, clip, track, fitWorkIn(slot), records, &fell_back);
    memset(slot.traj, 0, sizeof slot.traj);  // the fit's accumulators are done with
    flags |= kFlagAccelClipped;
  }
  // The IMU's own clipping, even where the add-on measured through it (shown, not flagged).
  for (uint32_t i = 0; clip.any && i < n; ++i) {
    if (anyClipped(s, i)) clipped_ms += c.dtS(i) * 1e3f;
  }

  MOLADIS_STAGE_NEXT(kIntegration);
  PeakMetrics result = integrateTrajectory(c, slot, track, stride);
  MOLADIS_STAGE_NEXT(kInterval);
  IntervalParts parts = {};
  parts.lever_arm_peak_mps = result.peak;
  parts.noise_mps = highg.fused ? highg.noise_mps : noise_mps;
  parts.clipped_axes = intervalClippedAxes(clip.level_g);  // the class, counted once (interval_calibration.cpp)
  if (reconstruct_clip) peakInterval(c, clip, track, records, result.peak, &parts.down_mps, &parts.up_mps);
  // The add-on's sensitivity doubt where it alone measured (policy.py: after the number).
  if (highg.fused) highgScaleDoubt(c, slot, highg, track, result.peak, &parts.down_mps, &parts.up_mps);
  bool lever_arm_modelled = false;
  for (uint32_t si = 0; si < records.count; ++si) {
    lever_arm_modelled = lever_arm_modelled || records.fit[si].winner >= 0;
  }
  if (reconstruct_clip) {
    // moladis-1.7: the number is the smoothest excess's (clip_smooth); the range is 1.6's
    // widened to include it. The stretch records are done with after the rewrite.
    uint32_t refitted = 0;
    MOLADIS_STAGE_NEXT(kSmoothOther);
    if (smoothRefit(c, clip, track, slot, records, &refitted)) {
      MOLADIS_STAGE_NEXT(kIntegration);
      // The trajectory buffer was borrowed: integrated again (the same numbers if nothing was
      // refitted, as scratch.vec is 1.6's reconstruction again).
      result = integrateTrajectory(c, slot, track, stride);
      parts.smooth_refitted = refitted > 0;
      parts.smooth_peak_mps = result.peak;
    }
  }
  MOLADIS_STAGE_NEXT(kFinalise);
  const PeakRange range = finaliseInterval(parts);
  float low = range.low_mps, high = range.high_mps;
  const float peak = result.peak;
  // pipeline.py: nothing predicted the held-out samples, or the range is too wide to act on.
  if (reconstruct_clip && (fell_back || worst > kPoorFitRmsG || high - low > kPoorWidth * std::max(peak, 1e-9f))) {
    flags |= kFlagClipFitPoor;
  }
  // issue 22 (i22): interval by class, interval_calibration.cpp; its ends from the still after the peak (r4-cal).
  const IntervalEnds interval_ends = intervalEnds(ends.has_end, anchorToPeakS(c, first_end, result.index), has_start);
  intervalCalibrate(peak, parts.clipped_axes, highg.fused, interval_ends, &low, &high);
  slot.summary.peak_speed_low_mps = low;
  slot.summary.peak_speed_high_mps = high;
  slot.summary.peak_speed_reconstructed = peakReconstructed(parts, lever_arm_modelled);
  slot.summary.peak_speed_mps = peak;
  slot.summary.peak_index = result.index;
  slot.summary.peak_time_s = result.time_s;
  slot.summary.release_height_m = result.height_m;
  slot.summary.clipped_ms = clipped_ms;
  slot.summary.flags = flags;
  return true;
}

}  // namespace core
}  // namespace moladis
