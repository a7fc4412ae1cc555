// clip_smooth.py SmoothRefit (moladis-1.7).
#include "moladis/core/pipeline/clip_smooth.h"

#include <math.h>

#include <algorithm>
#include <new>

#include "moladis/core/pipeline/memory.h"
#include "moladis/core/pipeline/profile.h"
#include "moladis/core/pipeline/stationary.h"

namespace moladis {
namespace core {
namespace pipeline {

namespace {

constexpr double kSmoothMarginS = 0.05;     // MARGIN_S
constexpr double kKnotS = 0.025;            // KNOT_S
constexpr double kSmoothDriftMps = 0.3;     // DRIFT_MPS
constexpr int kWeightCount = 41;
// WEIGHTS = numpy.logspace(-4, 6, 41), as numpy computes them (a table: libm's pow costs 3 KB
// of flash).
constexpr double kWeights[kWeightCount] = {
    0.0001, 0.00017782794100389227, 0.00031622776601683794, 0.0005623413251903491, 0.001,
    0.0017782794100389228, 0.0031622776601683794, 0.005623413251903491, 0.01, 0.01778279410038923,
    0.03162277660168379, 0.056234132519034905, 0.1, 0.1778279410038923, 0.31622776601683794,
    0.5623413251903491, 1.0, 1.7782794100389228, 3.1622776601683795, 5.62341325190349,
    10.0, 17.78279410038923, 31.622776601683793, 56.23413251903491, 100.0,
    177.82794100389228, 316.2277660168379, 562.341325190349, 1000.0, 1778.2794100389228,
    3162.2776601683795, 5623.413251903491, 10000.0, 17782.794100389227, 31622.776601683792,
    56234.13251903491, 100000.0, 177827.94100389228, 316227.7660168379, 562341.3251903491,
    1000000.0};
constexpr int kNonnegativeRounds = 6;       // NONNEGATIVE_ROUNDS
constexpr double kPinWeight = 100.0;        // PIN_WEIGHT
constexpr double kSmoothRidge = 1e-10;      // RIDGE
constexpr double kNegativeG = -1e-6;        // an excess below this is negative

// One clipped axis of one stretch (AxisFit without its arrays).
struct SmoothFit {
  uint32_t stretch;      // its index among the run's stretches
  uint32_t start, end;   // the stretch
  uint32_t lo, hi;       // the curvature's window (inclusive)
  uint32_t first;        // rows[0] - 1 (the first knot's sample)
  int axis;
  int m;                 // coefficients
  double step_us;        // knot spacing
  float inv_step_us;
  uint32_t first_from_lo_us;  // t[first] - t[lo]
};

// cubic_bspline: the uniform cubic B-spline centred at 0 (support [-2, 2]).
// In float, as every per-sample row of the port (the sums of their products are double).
float cubicBspline(float u) {
  const float a = fabsf(u);
  if (a < 1.0f) return (4.0f - 6.0f * a * a + 3.0f * a * a * a) * (1.0f / 6.0f);
  if (a < 2.0f) {
    const float r = 2.0f - a;
    return r * r * r * (1.0f / 6.0f);
  }
  return 0.0f;
}

// The |w|^2-scaled splines of the row `since_first_us` after t[first]: columns j0 .. j0 + 3
// (0 outside [0, m)); returns j0.
int basisAt(const SmoothFit& f, int32_t since_first_us, float rate2, float v[4]) {
  const float x = static_cast<float>(since_first_us) * f.inv_step_us;
  const int j0 = static_cast<int>(floorf(x)) - 1;
  for (int i = 0; i < 4; ++i) {
    const int j = j0 + i;
    v[i] = j >= 0 && j < f.m ? cubicBspline(x - static_cast<float>(j)) * rate2 : 0.0f;
  }
  return j0;
}

float rate2Of(const Capture& c, uint32_t k, float scale) {
  float w[3];
  c.gyroRps(k, w);
  return (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * scale;
}

// Calls visit(k, j0, basis) on every clipped row of `f`, its time since t[first] summed from
// the raw microsecond steps (as the fit's set-up does, so both see the same basis).
template <typename Visit>
void forEachClippedRow(const Capture& c, const SmoothFit& f, float rate2_scale, Visit visit) {
  const PipelineScratch& s = c.s();
  int32_t since_first_us = -static_cast<int32_t>(f.first_from_lo_us);
  for (uint32_t k = f.lo; k <= f.end; ++k) {
    if (k > f.lo) since_first_us += static_cast<int32_t>(c.dtUsRaw(k));
    if (k < f.start || !bitGet(s.clipped[f.axis], k)) continue;
    float b[4];
    const int j0 = basisAt(f, since_first_us, rate2Of(c, k, rate2_scale), b);
    visit(k, j0, b);
  }
}

// axis_fit's set-up: false if the axis clipped on fewer than two samples of the stretch.
bool smoothFitOf(const Capture& c, uint32_t start, uint32_t end, int axis, int margin, SmoothFit* f) {
  const PipelineScratch& s = c.s();
  uint32_t first_row = end + 1, last_row = 0, rows = 0;
  for (uint32_t k = start; k <= end; ++k) {
    if (!bitGet(s.clipped[axis], k)) continue;
    first_row = std::min(first_row, k);
    last_row = k;
    ++rows;
  }
  if (rows < 2) return false;
  f->start = start;
  f->end = end;
  f->axis = axis;
  f->first = first_row - 1;
  uint32_t span_us = 0;
  for (uint32_t k = first_row; k <= last_row + 1; ++k) span_us += c.dtUsRaw(k);
  const double span_s = static_cast<double>(span_us) * 1e-6;
  f->m = static_cast<int>(std::min<long>(kMaxCoefficients, std::max<long>(4, lrint(span_s / kKnotS) + 3)));
  f->step_us = static_cast<double>(span_us) / static_cast<double>(f->m - 1);
  f->inv_step_us = static_cast<float>(1.0 / f->step_us);
  const int32_t lo = static_cast<int32_t>(start) - 1 - margin;
  f->lo = lo < 0 ? 0 : static_cast<uint32_t>(lo);
  f->hi = std::min(end + 1 + static_cast<uint32_t>(margin), c.n() - 1);
  f->first_from_lo_us = 0;
  for (uint32_t k = f->lo + 1; k <= f->first; ++k) f->first_from_lo_us += c.dtUsRaw(k);
  return true;
}

// The axis's least-curvature normal equations (with its pins) into `tri` (lower triangle),
// rhs[:, 0] = the measured margins' pull, rhs[:, 1..3] = impulse^T; `impulse` (3 x m) as
// well. One pass over the window; `track` is at the stretch's start.
void smoothSystem(const Capture& c, const OrientationTrack& at_start, const SmoothFit& f, float rate2_scale,
                  const uint8_t* pinned, double* tri, double rhs[kMaxCoefficients][4],
                  double impulse[3][kMaxCoefficients]) {
  MOLADIS_STAGE(kSmoothSystem);
  const PipelineScratch& s = c.s();
  const int m = f.m;
  for (int i = 0; i < m * (m + 1) / 2; ++i) tri[i] = 0.0;
  for (int i = 0; i < m; ++i) rhs[i][0] = rhs[i][1] = rhs[i][2] = rhs[i][3] = 0.0;
  for (int r = 0; r < 3; ++r) {
    for (int j = 0; j < m; ++j) impulse[r][j] = 0.0;
  }
  struct Row {
    int j0;
    float v[4];  // sign x basis (0 where the axis is not clipped)
    float f0;
  } w[3];
  OrientationTrack track = at_start;
  int32_t since_first_us = -static_cast<int32_t>(f.first_from_lo_us);
  for (uint32_t k = f.lo; k <= f.hi; ++k) {
    if (k > f.lo) since_first_us += static_cast<int32_t>(c.dtUsRaw(k));
    Row& row = w[(k - f.lo) % 3];
    row.f0 = s.vec[k][f.axis];
    row.j0 = 0;
    row.v[0] = row.v[1] = row.v[2] = row.v[3] = 0.0f;
    if (k > f.start && k <= f.end) track.advance();
    if (k >= f.start && k <= f.end && bitGet(s.clipped[f.axis], k)) {
      const float sign = signOf(s.vec[k][f.axis]);
      float b[4];
      row.j0 = basisAt(f, since_first_us, rate2Of(c, k, rate2_scale), b);
      for (int i = 0; i < 4; ++i) row.v[i] = sign * b[i];
      // The velocity each coefficient adds (trapezoid weight (t[k+1] - t[k-1]) / 2).
      float rot[9];
      qMatrix(track.smoothed(), rot);
      const float w_s = 0.5f * static_cast<float>(c.dtUsRaw(k) + c.dtUsRaw(k + 1)) * 1e-6f;
      for (int r = 0; r < 3; ++r) {
        const float coef = kG0 * w_s * rot[r * 3 + f.axis];
        for (int i = 0; i < 4; ++i) {
          if (row.v[i] != 0.0f) impulse[r][row.j0 + i] += static_cast<double>(coef * row.v[i]);
        }
      }
    }
    if (k < f.lo + 2) continue;
    // Second difference centred on k - 1: rows k - 2, k - 1, k.
    const Row& a = w[(k - 2 - f.lo) % 3];
    const Row& b = w[(k - 1 - f.lo) % 3];
    const Row& cc = row;
    float d[kMaxCoefficients] = {};
    int lo_j = kMaxCoefficients, hi_j = -1;
    const Row* rows3[3] = {&a, &b, &cc};
    const float weights3[3] = {1.0f, -2.0f, 1.0f};
    for (int r = 0; r < 3; ++r) {
      for (int i = 0; i < 4; ++i) {
        if (rows3[r]->v[i] == 0.0f) continue;
        const int j = rows3[r]->j0 + i;
        d[j] += weights3[r] * rows3[r]->v[i];
        lo_j = std::min(lo_j, j);
        hi_j = std::max(hi_j, j);
      }
    }
    const double d2f0 = static_cast<double>(cc.f0 - 2.0f * b.f0 + a.f0);
    for (int p = lo_j; p <= hi_j; ++p) {
      if (d[p] == 0.0f) continue;
      const double dp = static_cast<double>(d[p]);
      rhs[p][0] -= dp * d2f0;
      double* lower = tri + p * (p + 1) / 2;
      for (int q = lo_j; q <= p; ++q) lower[q] += dp * static_cast<double>(d[q]);
    }
  }
  for (int r = 0; r < 3; ++r) {
    for (int j = 0; j < m; ++j) rhs[j][1 + r] = impulse[r][j];
  }
  // Pins: PIN_WEIGHT x the curvature's mean diagonal x basis^T basis over the pinned rows.
  double trace = 0.0;
  for (int j = 0; j < m; ++j) trace += tri[j * (j + 1) / 2 + j];
  const double pin = kPinWeight * trace / static_cast<double>(m);
  since_first_us = -static_cast<int32_t>(f.first_from_lo_us);
  for (uint32_t k = f.lo; k <= f.end; ++k) {
    if (k > f.lo) since_first_us += static_cast<int32_t>(c.dtUsRaw(k));
    if (k < f.start || !bitGet(pinned, k) || !bitGet(s.clipped[f.axis], k)) continue;
    float b[4];
    const int j0 = basisAt(f, since_first_us, rate2Of(c, k, rate2_scale), b);
    for (int i = 0; i < 4; ++i) {
      if (b[i] == 0.0f) continue;
      double* lower = tri + (j0 + i) * (j0 + i + 1) / 2;
      const double pin_i = pin * static_cast<double>(b[i]);
      for (int q = 0; q <= i; ++q) {
        if (b[q] != 0.0f) lower[j0 + q] += pin_i * static_cast<double>(b[q]);
      }
    }
  }
}


// choose_weight: the weight under which d0 ~ N(0, DRIFT^2 (I + w M)) is most probable.
double chooseWeight(const double coupling[3][3], const double d0[3]) {
  MOLADIS_STAGE(kSmoothSolve);
  double best = 0.0, best_ll = -INFINITY;
  for (int i = 0; i < kWeightCount; ++i) {
    const double w = kWeights[i];
    double cov[3][3], b[3] = {d0[0], d0[1], d0[2]}, x[3];
    for (int r = 0; r < 3; ++r) {
      for (int q = 0; q < 3; ++q) cov[r][q] = kSmoothDriftMps * kSmoothDriftMps * ((r == q ? 1.0 : 0.0) + w * coupling[r][q]);
    }
    const double logdet = solve3(cov, b, x);
    const double ll = -0.5 * logdet - 0.5 * (d0[0] * x[0] + d0[1] * x[1] + d0[2] * x[2]);
    if (ll > best_ll || i == 0) {
      best = w;
      best_ll = ll;
    }
  }
  return best;
}

// The excess x0 + K mu of a fit at one row.
double excessAt(const float (*sol)[4], int j0, const float b[4], const double mu[3], int m) {
  double v = 0.0;
  for (int i = 0; i < 4; ++i) {
    const int j = j0 + i;
    if (j < 0 || j >= m || b[i] == 0.0f) continue;
    const double coef = static_cast<double>(sol[j][0]) + static_cast<double>(sol[j][1]) * mu[0] +
                        static_cast<double>(sol[j][2]) * mu[1] + static_cast<double>(sol[j][3]) * mu[2];
    v += static_cast<double>(b[i]) * coef;
  }
  return v;
}

struct SmoothStretch {
  uint32_t start, end;
};

// fit_run + the write-back of SmoothRefit for the motion run [p, q] (a still at q + 1)
// and the stretches inside it; scratch.vec holds the accelerometer (g, sensor frame). False
// (nothing changed) when no axis of theirs can be fitted.
bool smoothRun(Capture& c, const ClipLevels& levels, OrientationTrack& track, SmoothWork& work, double* tri,
               const SmoothStretch* inside, uint32_t inside_count, uint32_t p, uint32_t q, int margin,
               float rate2_scale) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  SmoothFit fits[kMaxSmoothFits];
  uint32_t count = 0;
  for (uint32_t si = 0; si < inside_count; ++si) {
    if (inside[si].start < 1 || inside[si].end + 1 >= n) continue;
    for (int axis = 0; axis < 3; ++axis) {
      if (smoothFitOf(c, inside[si].start, inside[si].end, axis, margin, &fits[count])) {
        fits[count++].stretch = si;
      }
    }
  }
  if (count == 0) return false;
  // The level: every clipped entry of the run's stretches as read.
  for (uint32_t si = 0; si < inside_count; ++si) {
    for (uint32_t k = inside[si].start; k <= inside[si].end; ++k) {
      if (!anyClipped(s, k)) continue;
      float raw[3];
      rawAccel(c, k, raw);
      for (int a = 0; a < 3; ++a) {
        if (bitGet(s.clipped[a], k)) s.vec[k][a] = raw[a];
      }
    }
  }
  // The run must end at rest: the velocity the excess must supply. The orientation at each
  // stretch's start is kept from this pass (the rounds below start there, not from sample 0).
  double needed[3] = {0.0, 0.0, 0.0};
  alignas(OrientationTrack) unsigned char start_bytes[kMaxStretches][sizeof(OrientationTrack)];
  const OrientationTrack* at_start[kMaxStretches] = {};
  {
    const uint32_t a = p == 0 ? 0 : p - 1, b = q + 1;
    track.seek(a);
    float prev[3] = {0.0f, 0.0f, 0.0f};
    for (uint32_t k = a; k <= b; ++k) {
      if (k > a) track.advance();
      for (uint32_t si = 0; si < inside_count; ++si) {
        if (inside[si].start == k) at_start[si] = new (static_cast<void*>(start_bytes[si])) OrientationTrack(track);
      }
      float e[3];
      earth(track.smoothed(), s.vec[k], e);
      e[2] -= 1.0f;
      for (int x = 0; x < 3; ++x) {
        e[x] *= kG0;
        if (k > a) needed[x] -= 0.5 * static_cast<double>(e[x] + prev[x]) * static_cast<double>(c.dtS(k));
        prev[x] = e[x];
      }
    }
  }
  for (uint32_t fi = 0; fi < count; ++fi) {
    for (uint32_t k = fits[fi].start; k <= fits[fi].end; ++k) bitSet(work.fit.pinned[fits[fi].axis], k, false);
  }
  double mu[3] = {0.0, 0.0, 0.0};
  for (int round = 0; round < kNonnegativeRounds; ++round) {
    // solve_run: x0 and K per axis, the coupling summed over them.
    double coupling[3][3] = {}, d0[3] = {needed[0], needed[1], needed[2]};
    for (uint32_t fi = 0; fi < count; ++fi) {
      const SmoothFit& f = fits[fi];
      double rhs[kMaxCoefficients][4], impulse[3][kMaxCoefficients];
      smoothSystem(c, *at_start[f.stretch], f, rate2_scale, work.fit.pinned[f.axis], tri, rhs, impulse);
      {
        MOLADIS_STAGE(kSmoothSolve);
        solveSpd4(tri, f.m, rhs, kSmoothRidge);
      }
      for (int r = 0; r < 3; ++r) {
        for (int j = 0; j < f.m; ++j) {
          d0[r] -= impulse[r][j] * rhs[j][0];
          for (int col = 0; col < 3; ++col) coupling[r][col] += impulse[r][j] * rhs[j][1 + col];
        }
      }
      for (int j = 0; j < f.m; ++j) {
        for (int col = 0; col < 4; ++col) work.fit.solution[fi][j][col] = static_cast<float>(rhs[j][col]);
      }
    }
    const double weight = chooseWeight(coupling, d0);
    double a[3][3], b[3] = {d0[0], d0[1], d0[2]};
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) a[r][col] = (r == col ? 1.0 / weight : 0.0) + coupling[r][col];
    }
    solve3(a, b, mu);
    // Samples whose excess came out negative are pinned to the level (an active set that
    // only grows); none new: done.
    bool new_negative = false;
    for (uint32_t fi = 0; fi < count; ++fi) {
      const SmoothFit& f = fits[fi];
      forEachClippedRow(c, f, rate2_scale, [&](uint32_t k, int j0, const float bv[4]) {
        if (excessAt(work.fit.solution[fi], j0, bv, mu, f.m) < kNegativeG && !bitGet(work.fit.pinned[f.axis], k)) {
          new_negative = true;
          bitSet(work.fit.pinned[f.axis], k, true);
        }
      });
    }
    if (!new_negative) break;
  }
  // Written back, never below the clip level.
  for (uint32_t fi = 0; fi < count; ++fi) {
    const SmoothFit& f = fits[fi];
    forEachClippedRow(c, f, rate2_scale, [&](uint32_t k, int j0, const float bv[4]) {
      const float raw = s.vec[k][f.axis];  // the level
      const float sign = signOf(raw);
      const float value = sign * raw + static_cast<float>(excessAt(work.fit.solution[fi], j0, bv, mu, f.m));
      s.vec[k][f.axis] = sign * std::max(value, floorOf(levels, f.axis, sign));
    });
  }
  return true;
}

// The stretches a run refit would touch: some axis of a stretch inside a motion run that a
// still closes clipped on two samples or more.
bool smoothApplies(const Capture& c, const SmoothStretch* stretches, uint32_t count) {
  const PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  for (uint32_t si = 0; si < count; ++si) {
    const SmoothStretch& st = stretches[si];
    uint32_t a, b;
    if (st.start < 1 || st.end + 1 >= n || !motionRun(s, n, st.start, &a, &b) || b < st.end || b + 1 >= n) continue;
    for (int axis = 0; axis < 3; ++axis) {
      uint32_t rows = 0;
      for (uint32_t k = st.start; k <= st.end; ++k) rows += bitGet(s.clipped[axis], k) ? 1u : 0u;
      if (rows >= 2) return true;
    }
  }
  return false;
}

// scratch.vec back to moladis-1.6's reconstruction (the readings, each stretch's written fit
// on its clipped axes: the same sums as when it was written), after the velocity replaced it.
void rewriteReconstruction(Capture& c, const ClipLevels& levels, OrientationTrack& track,
                           const StretchRecords& records) {
  PipelineScratch& s = c.s();
  for (uint32_t i = 0; i < c.n(); ++i) rawAccel(c, i, s.vec[i]);
  for (uint32_t si = 0; si < records.count; ++si) {
    const StretchFitC& f = records.fit[si];
    if (f.winner < 0) continue;
    track.seek(f.start);
    const OrientationTrack at_start = track;
    forStretch(c, at_start, f, [&](uint32_t k, const Quat& q, float tau) {
      if (!anyClipped(s, k)) return;
      float raw[3], out[3];
      rawAccel(c, k, raw);
      writtenSample(c, levels, f, k, q, tau, raw, out);
      for (int a = 0; a < 3; ++a) {
        if (bitGet(s.clipped[a], k)) s.vec[k][a] = out[a];
      }
    });
  }
}

// SmoothRefit: scratch.vec (moladis-1.6's reconstruction) with every motion run that a
// still closes refitted; returns how many runs were. Borrows the slot's trajectory buffer and
// the stretch records (see SmoothWork).
uint32_t reconstructSmooth(Capture& c, const ClipLevels& levels, OrientationTrack& track, CaptureSlot& slot,
                           StretchRecords& records, const SmoothStretch* stretches, uint32_t stretch_count) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  SmoothWork& work = smoothWorkIn(slot);
  // MARGIN_S in samples: over np.median(np.diff(t)) (the pipeline's period repeats dt[1]).
  for (uint32_t k = 1; k < n; ++k) work.dt_us[k - 1] = static_cast<uint16_t>(c.dtUsRaw(k));
  const uint32_t steps = n - 1;
  std::nth_element(work.dt_us, work.dt_us + steps / 2, work.dt_us + steps);
  double median_step_us = work.dt_us[steps / 2];
  if (steps % 2 == 0) median_step_us = 0.5 * (median_step_us + *std::max_element(work.dt_us, work.dt_us + steps / 2));
  const int margin = static_cast<int>(lrint(kSmoothMarginS / (median_step_us * 1e-6)));
  // |w|^2 normalised by its median over the clipped rows (np.median: the mean of the two
  // middle values of an even count).
  uint32_t rows = 0;
  for (uint32_t k = 0; k < n; ++k) {
    if (!anyClipped(s, k)) continue;
    // More than 1,666 clipped rows (3.5 s of a 6 s capture): 1.6's reconstruction stays.
    if (rows == sizeof work.rate2 / sizeof work.rate2[0]) return 0;
    work.rate2[rows++] = rate2Of(c, k, 1.0f);
  }
  if (rows == 0) return 0;
  std::nth_element(work.rate2, work.rate2 + rows / 2, work.rate2 + rows);
  float median = work.rate2[rows / 2];
  if (rows % 2 == 0) median = 0.5f * (median + *std::max_element(work.rate2, work.rate2 + rows / 2));
  const float rate2_scale = 1.0f / std::max(median, 1e-9f);
  double* tri = smoothNormalIn(records);
  uint32_t refitted = 0;
  uint32_t i = 0;
  while (i < n) {
    if (bitGet(s.still, i)) {
      ++i;
      continue;
    }
    uint32_t q = i;
    while (q + 1 < n && !bitGet(s.still, q + 1)) ++q;
    const uint32_t p = i;
    i = q + 1;
    if (q + 1 >= n) continue;  // no closing still: 1.6's unconstrained fit stays
    SmoothStretch inside[kMaxStretches];
    uint32_t inside_count = 0;
    for (uint32_t si = 0; si < stretch_count; ++si) {
      if (p <= stretches[si].start && stretches[si].end <= q) inside[inside_count++] = stretches[si];
    }
    if (inside_count == 0) continue;
    if (smoothRun(c, levels, track, work, tri, inside, inside_count, p, q, margin, rate2_scale)) ++refitted;
  }
  return refitted;
}

}  // namespace

bool smoothRefit(Capture& c, const ClipLevels& levels, OrientationTrack& track, CaptureSlot& slot,
                 StretchRecords& records, uint32_t* refitted) {
  *refitted = 0;
  SmoothStretch stretches[kMaxStretches];
  const uint32_t stretch_count = records.count;
  for (uint32_t si = 0; si < stretch_count; ++si) stretches[si] = SmoothStretch{records.fit[si].start, records.fit[si].end};
  if (!smoothApplies(c, stretches, stretch_count)) return false;
  rewriteReconstruction(c, levels, track, records);
  records.count = 0;  // their bytes hold the smooth fit's normal equations from here
  *refitted = reconstructSmooth(c, levels, track, slot, records, stretches, stretch_count);
  return true;
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
