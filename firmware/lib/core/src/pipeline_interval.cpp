// interval.py: _peak_with, peak_interval, noise_half_width_mps; pipeline.py's combination.
#include "moladis/core/pipeline/interval.h"

#include <math.h>

#include <algorithm>

#include "moladis/core/pipeline/memory.h"
#include "moladis/core/pipeline/stationary.h"

namespace moladis {
namespace core {
namespace pipeline {

namespace {

constexpr float kResidualZ = 1.0f;     // interval.py, clip_constrained.py RESIDUAL_Z
constexpr float kNoiseZ = 2.0f;        // NOISE_Z
constexpr float kUnexplainedZ = 0.5f;  // UNEXPLAINED_Z

// What each alternative changes on a stretch's clipped axes at sample k, in the earth frame
// (m/s^2), against what was written there; one set of superset rows for all of them. The
// constrained fit's own result (alternative f.winner) is not one of its alternatives.
void altDeltas(const Capture& c, const ClipLevels& levels, const StretchFitC& f, uint32_t k, const Quat& q,
               float tau, float out[kMaxAlternatives][3]) {
  const PipelineScratch& s = c.s();
  for (uint32_t ai = 0; ai < f.alt_count; ++ai) out[ai][0] = out[ai][1] = out[ai][2] = 0.0f;
  if (!anyClipped(s, k)) return;
  float raw[3], fixed[3];
  rawAccel(c, k, raw);
  SuperRows rows;
  superRows(c, k, q, tau, &rows);
  writtenFromRows(s, levels, f, k, rows, raw, fixed);
  for (uint32_t ai = 0; ai < f.alt_count; ++ai) {
    const Alternative& alt = f.alts[ai];
    float value[3];
    switch (alt.kind) {
      case kAltModel:
      case kAltShift:
      case kAltSide:
        modelFromRows(s, levels, alt.trial / kWindowCount, solutionOf(f, alt), k, rows, raw, value);
        break;
      case kAltTimingUp:
      case kAltTimingDown: {
        // Outwards over the first half of the clipped entries, inwards after (or the reverse),
        // never below the reading.
        const float sign = alt.kind == kAltTimingUp ? 1.0f : -1.0f;
        const float bias = sign * kResidualZ * f.heldout_rms * (k < f.timing_split ? 1.0f : -1.0f);
        for (int a = 0; a < 3; ++a) {
          value[a] = fixed[a];
          if (!bitGet(s.clipped[a], k)) continue;
          const float moved = fixed[a] + bias * signOf(raw[a]);
          value[a] = signOf(raw[a]) * std::max(fabsf(moved), fabsf(raw[a]));
        }
        break;
      }
      default: {  // kAltResidualUp / Down: a free bias on the clipped axes
        const float sign = alt.kind == kAltResidualUp ? 1.0f : -1.0f;
        for (int a = 0; a < 3; ++a) {
          value[a] = fixed[a];
          if (bitGet(s.clipped[a], k)) value[a] += sign * signOf(raw[a]) * f.heldout_rms * kResidualZ;
        }
        break;
      }
    }
    float d[3];
    for (int a = 0; a < 3; ++a) d[a] = value[a] - fixed[a];
    earth(q, d, out[ai]);
    for (int a = 0; a < 3; ++a) out[ai][a] *= kG0;
  }
}

// One sample of a pass of peaksWith over the stretch (and the sample after it): every
// alternative's earth-frame difference at k (zero past the stretch's end), integrated by the
// trapezoid rule into `sum`. Both passes step the same way, so their velocities agree.
void stepAltDeltas(const Capture& c, const ClipLevels& levels, const StretchFitC& f, uint32_t k, OrientationTrack* track,
                   double* us, float e[][3], float prev[][3], float sum[][3]) {
  if (k > f.start) {
    track->advance();
    *us += c.dtUsRaw(k);
  }
  if (k <= f.end) {
    altDeltas(c, levels, f, k, track->smoothed(), static_cast<float>(f.tau_start + *us / f.half_us), e);
  } else {
    for (uint32_t ai = 0; ai < f.alt_count; ++ai) e[ai][0] = e[ai][1] = e[ai][2] = 0.0f;
  }
  for (uint32_t ai = 0; ai < f.alt_count; ++ai) {
    for (int x = 0; x < 3; ++x) {
      sum[ai][x] += 0.5f * (e[ai][x] + prev[ai][x]) * c.dtS(k);
      prev[ai][x] = e[ai][x];
    }
  }
}

// interval.py _peak_with for every alternative of a stretch at once: the peak speed when it
// replaces the stretch's samples (-1 where the stretch opens on a still sample). scratch.vec
// holds the velocity; each difference goes through the same zero-velocity update.
void peaksWith(Capture& c, const ClipLevels& levels, const OrientationTrack& at_start, const StretchFitC& f,
               float peaks[kMaxAlternatives]) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  const uint32_t count = f.alt_count;
  uint32_t a, b;
  for (uint32_t ai = 0; ai < count; ++ai) peaks[ai] = -1.0f;
  if (!motionRun(s, n, f.start, &a, &b)) return;
  const uint32_t anchor = a == 0 ? 0 : a - 1;
  const uint32_t stop = b + 1 < n ? b + 1 : n - 1;
  const bool drift = b + 1 < n;
  float outside = 0.0f;
  for (uint32_t k = 0; k < n; ++k) {
    if (k <= anchor || k > stop) outside = std::max(outside, norm3(s.vec[k]));
  }
  float e[kMaxAlternatives][3], prev[kMaxAlternatives][3] = {}, total[kMaxAlternatives][3] = {};
  // Pass 1: the whole change of velocity over the run.
  const uint32_t last = std::min(f.end + 1, stop);
  OrientationTrack track = at_start;
  double us = 0.0;  // t_k - t_start, for tau
  for (uint32_t k = f.start; k <= last; ++k) stepAltDeltas(c, levels, f, k, &track, &us, e, prev, total);
  // Pass 2: the speed at every sample of the run with the change and its drift removal.
  uint32_t span_us = 0;
  for (uint32_t k = anchor + 1; k <= stop; ++k) span_us += c.dtUsRaw(k);
  float dv[kMaxAlternatives][3] = {};
  for (uint32_t ai = 0; ai < count; ++ai) {
    prev[ai][0] = prev[ai][1] = prev[ai][2] = 0.0f;
    peaks[ai] = outside;
  }
  uint32_t t_us = 0;
  OrientationTrack again = at_start;
  us = 0.0;
  for (uint32_t k = anchor + 1; k <= stop; ++k) {
    t_us += c.dtUsRaw(k);
    if (k >= f.start && k <= last) stepAltDeltas(c, levels, f, k, &again, &us, e, prev, dv);
    if (drift && k == stop) continue;  // zero at the closing still
    const float frac = drift && span_us > 0 ? static_cast<float>(t_us) / static_cast<float>(span_us) : 0.0f;
    for (uint32_t ai = 0; ai < count; ++ai) {
      float v[3];
      for (int x = 0; x < 3; ++x) v[x] = s.vec[k][x] + dv[ai][x] - frac * total[ai][x];
      peaks[ai] = std::max(peaks[ai], norm3(v));
    }
  }
}

}  // namespace

float noiseHalfWidthMps(const Capture& c, uint32_t first_end) {
  const PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  float noise_sigma_g = 0.0f;
  if (first_end >= 3) {
    const uint32_t count = std::min(first_end, n);
    for (int a = 0; a < 3; ++a) {
      double sum = 0.0, sq = 0.0;
      for (uint32_t i = 0; i < count; ++i) {
        const double v = static_cast<double>(s.vec[i][a]);
        sum += v;
        sq += v * v;
      }
      const double mean = sum / count;
      noise_sigma_g += static_cast<float>(sqrt(std::max(0.0, sq / count - mean * mean))) / 3.0f;
    }
  }
  uint32_t moving_count = 0;
  for (uint32_t i = 0; i < n; ++i) moving_count += bitGet(s.still, i) ? 0 : 1;
  return kNoiseZ * noise_sigma_g * kG0 * sqrtf(static_cast<float>(moving_count) * c.period_s * c.period_s);
}

void peakInterval(Capture& c, const ClipLevels& levels, OrientationTrack& track, const StretchRecords& records,
                  float peak, float* down, float* up) {
  *down = *up = 0.0f;
  for (uint32_t si = 0; si < records.count; ++si) {
    const StretchFitC& f = records.fit[si];
    track.seek(f.start);
    const OrientationTrack at_start = track;
    float peaks[kMaxAlternatives];
    peaksWith(c, levels, at_start, f, peaks);
    float lo = INFINITY, hi = -INFINITY;
    for (uint32_t ai = 0; ai < f.alt_count; ++ai) {
      // The constrained fit's own result is not among its alternatives (LeverArmFit's is).
      if (f.constrained && static_cast<int>(ai) == f.winner) continue;
      if (peaks[ai] < 0.0f) continue;
      lo = std::min(lo, peaks[ai]);
      hi = std::max(hi, peaks[ai]);
    }
    if (hi < lo) continue;
    const float unexplained = kUnexplainedZ * f.unexplained_mps;
    *down += std::max(std::max(0.0f, peak - lo), unexplained);
    *up += std::max(std::max(0.0f, hi - peak), unexplained);
  }
}

PeakRange finaliseInterval(const IntervalParts& parts) {
  PeakRange range = {std::max(0.0f, parts.lever_arm_peak_mps - parts.down_mps - parts.noise_mps),
                     parts.lever_arm_peak_mps + parts.up_mps + parts.noise_mps};
  if (parts.smooth_refitted) {
    range.low_mps = std::min(range.low_mps, parts.smooth_peak_mps);
    range.high_mps = std::max(range.high_mps, parts.smooth_peak_mps);
  }
  // The place for issue 22's calibration of the interval by class (interval_calibration.h, by
  // parts.clipped_axes): applied to `range` here, the last step before the ends are read.
  return range;
}

bool peakReconstructed(const IntervalParts& parts, bool lever_arm_modelled) {
  // The server's `reconstructed = bool(refitted) or any(model != "none")` (policy.py).
  return parts.smooth_refitted || lever_arm_modelled;
}

float anchorToPeakS(const Capture& c, uint32_t first_end, uint32_t peak_index) {
  const uint32_t n = c.n();
  if (n == 0) return 0.0f;
  const uint32_t anchor = std::min(std::max<uint32_t>(first_end, 1u), n) - 1u;
  // Integer microseconds summed, then scaled once: the same instant differences as the server's
  // float seconds to well under a sample.
  uint64_t us = 0;
  const uint32_t lo = std::min(anchor, peak_index), hi = std::max(anchor, peak_index);
  for (uint32_t i = lo + 1; i <= hi && i < n; ++i) us += c.dtUsRaw(i);
  const float s = static_cast<float>(us) * 1e-6f;
  return peak_index >= anchor ? s : -s;
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
