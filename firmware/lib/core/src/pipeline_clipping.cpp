// clipping.py: detect_clipping, the lever-arm candidates' rows and fits, the merged
// stretches, velocity_left_at_closing_still, and LeverArmFit (moladis-1.5).
#include "moladis/core/pipeline/clipping.h"

#include <math.h>
#include <string.h>

#include <algorithm>

#include "moladis/core/pipeline/memory.h"
#include "moladis/core/pipeline/profile.h"
#include "moladis/core/pipeline/stationary.h"

namespace moladis {
namespace core {
namespace pipeline {

namespace {

constexpr float kClipNearRange = 0.95f;
constexpr float kClipTolerance = 1e-4f;     // 2-3 LSB: saturated readings repeat one count
constexpr uint32_t kClipMinSamples = 3;
constexpr float kClipAnyRangeMinG = 2.0f;   // below this a side never clipped
constexpr uint32_t kClipAnyRangeSamples = 5;
constexpr float kClipAnyRangeMinLsb = 1000.0f;
constexpr uint32_t kMergeGapUs = 100000;   // MERGE_GAP_S

}  // namespace

ClipLevels detectClipping(Capture& c, float accel_range_g, const float lsb_g[3]) {
  PipelineScratch& s = c.s();
  ClipLevels levels = {};
  memset(s.clipped, 0, sizeof s.clipped);
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const float sign = side == 0 ? -1.0f : 1.0f;
      float top = -1e30f;
      for (uint32_t i = 0; i < c.n(); ++i) top = std::max(top, sign * s.vec[i][axis]);
      if (top < kClipAnyRangeMinG) continue;
      const float threshold = top * (1.0f - kClipTolerance);
      uint32_t count = 0;
      for (uint32_t i = 0; i < c.n(); ++i) count += sign * s.vec[i][axis] >= threshold ? 1 : 0;
      const bool clipped = top >= kClipNearRange * accel_range_g
                               ? count >= kClipMinSamples
                               : count >= kClipAnyRangeSamples &&
                                     top >= kClipAnyRangeMinLsb * lsb_g[axis];
      if (!clipped) continue;
      for (uint32_t i = 0; i < c.n(); ++i) {
        if (sign * s.vec[i][axis] >= threshold) bitSet(s.clipped[axis], i, true);
      }
      levels.level_g[axis][side] = top;
      levels.any = true;
    }
  }
  return levels;
}

void superRows(const Capture& c, uint32_t i, const Quat& q, float tau, SuperRows* out) {
  float w[3], al[3];
  c.gyroRps(i, w);
  c.angularAcceleration(i, al);
  // S(w)^2 + S(alpha): S(w)S(w) = w w^T - |w|^2 I.
  const float ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  const float skew_a[9] = {0.0f, -al[2], al[1], al[2], 0.0f, -al[0], -al[1], al[0], 0.0f};
  float m[9];
  qMatrix(q, m);  // body -> earth; R^T[r][k] = m[k][r]
  for (int r = 0; r < 3; ++r) {
    float* row = out->row[r];
    for (int k = 0; k < 3; ++k) {
      const float sw2 = w[r] * w[k] - (r == k ? ww : 0.0f);
      const float lever = (sw2 + skew_a[r * 3 + k]) / kG0;
      const float rt = m[k * 3 + r];
      const float eye = r == k ? 1.0f : 0.0f;
      row[kGR * 3 + k] = lever;
      row[kGB * 3 + k] = eye;
      row[kGC * 3 + k] = rt;
      row[kGTR * 3 + k] = tau * lever;
      row[kGTB * 3 + k] = tau * eye;
      row[kGTC * 3 + k] = tau * rt;
      row[kGTTR * 3 + k] = tau * tau * lever;
    }
    out->gravity[r] = m[2 * 3 + r];
  }
}

bool addAlternative(StretchFitC& f, AltKind kind, int trial, const double* x) {
  const int p = x == nullptr ? 0 : unknownsOf(trial / kWindowCount);
  if (f.alt_count == kMaxAlternatives || f.pool_used + p > kPoolFloats) return false;
  Alternative& alt = f.alts[f.alt_count++];
  alt.kind = kind;
  alt.trial = static_cast<uint8_t>(trial);
  alt.offset = f.pool_used;
  for (int i = 0; i < p; ++i) f.pool[f.pool_used + i] = static_cast<float>(x[i]);
  f.pool_used = static_cast<uint16_t>(f.pool_used + p);
  return true;
}

bool solveCandidate(const NormalEq& eq, const CandidateModel& m, double x[kMaxUnknowns]) {
  const int p = 3 * m.count;
  const int n_fixed = 3 * m.fixed;
  double a[kMaxUnknowns][kMaxUnknowns];
  double b[kMaxUnknowns];
  for (int i = 0; i < p; ++i) {
    b[i] = eq.rhs(columnIndex(m, i));
    for (int j = 0; j < p; ++j) a[i][j] = eq.at(columnIndex(m, i), columnIndex(m, j));
    if (i >= n_fixed) a[i][i] += kDriftRidge * static_cast<double>(eq.rows);
  }
  return solveScaledCholesky(a, b, p, kRidge, x);
}

double heldoutRms(const NormalEq& eq, const CandidateModel& m, const double* x) {
  const int p = 3 * m.count;
  double ss = eq.yySum();
  for (int i = 0; i < p; ++i) {
    ss -= 2.0 * x[i] * eq.rhs(columnIndex(m, i));
    for (int j = 0; j < p; ++j) ss += x[i] * eq.at(columnIndex(m, i), columnIndex(m, j)) * x[j];
  }
  return sqrt(std::max(ss, 0.0) / static_cast<double>(eq.rows));
}

bool armOk(const Capture& c, const CandidateModel& m, const double* x, const StretchFitC& f) {
  int tr = -1, ttr = -1;
  for (int j = 0; j < m.count; ++j) {
    if (m.groups[j] == kGTR) tr = 3 * j;
    if (m.groups[j] == kGTTR) ttr = 3 * j;
  }
  uint32_t us = 0;
  for (uint32_t k = f.start; k <= f.end; ++k) {
    if (k > f.start) us += c.dtUsRaw(k);
    const double tau = f.tau_start + static_cast<double>(us) / f.half_us;
    double r[3], d2 = 0.0, n2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double drift = (tr >= 0 ? tau * x[tr + a] : 0.0) + (ttr >= 0 ? tau * tau * x[ttr + a] : 0.0);
      r[a] = x[a] + drift;
      d2 += drift * drift;
      n2 += r[a] * r[a];
    }
    if (sqrt(n2) > kArmReachM || sqrt(d2) > kArmDriftM) return false;
  }
  return true;
}

void modelFromRows(const PipelineScratch& s, const ClipLevels& levels, int cand, const float* x, uint32_t k,
                   const SuperRows& rows, const float raw[3], float out[3]) {
  const CandidateModel& m = kCandidates[cand];
  for (int a = 0; a < 3; ++a) {
    out[a] = raw[a];
    if (!bitGet(s.clipped[a], k)) continue;
    float model = rows.gravity[a];
    for (int j = 0; j < 3 * m.count; ++j) model += rows.row[a][columnIndex(m, j)] * x[j];
    const float sign = signOf(raw[a]);
    out[a] = sign * std::max(sign * model, floorOf(levels, a, sign));
  }
}

void modelSample(const Capture& c, const ClipLevels& levels, int cand, const float* x, uint32_t k, const Quat& q,
                 float tau, const float raw[3], float out[3]) {
  SuperRows rows;
  superRows(c, k, q, tau, &rows);
  modelFromRows(c.s(), levels, cand, x, k, rows, raw, out);
}

void writtenFromRows(const PipelineScratch& s, const ClipLevels& levels, const StretchFitC& f, uint32_t k,
                     const SuperRows& rows, const float raw[3], float out[3]) {
  if (f.winner < 0) {
    for (int a = 0; a < 3; ++a) out[a] = raw[a];
    return;
  }
  const Alternative& w = f.alts[f.winner];
  modelFromRows(s, levels, w.trial / kWindowCount, f.pool + w.offset, k, rows, raw, out);
}

void writtenSample(const Capture& c, const ClipLevels& levels, const StretchFitC& f, uint32_t k, const Quat& q,
                   float tau, const float raw[3], float out[3]) {
  if (f.winner < 0) {
    for (int a = 0; a < 3; ++a) out[a] = raw[a];
    return;
  }
  const Alternative& w = f.alts[f.winner];
  modelSample(c, levels, w.trial / kWindowCount, solutionOf(f, w), k, q, tau, raw, out);
}

StretchSpan stretchSpan(const Capture& c, StretchFitC& f) {
  StretchSpan sp;
  sp.duration_us = 0;
  for (uint32_t k = f.start + 1; k <= f.end; ++k) sp.duration_us += c.dtUsRaw(k);
  const double duration_s = static_cast<double>(sp.duration_us) * 1e-6;
  sp.band_s = std::min(kBandMaxS, std::max(kBandMinS, kBandFraction * duration_s));
  const double outer_us = (sp.band_s + kFitWindowsS[kWindowCount - 1]) * 1e6;
  sp.lo = f.start;
  sp.back_us = 0.0;
  while (sp.lo > 0 && sp.back_us + c.dtUsRaw(sp.lo) <= outer_us) {
    sp.back_us += c.dtUsRaw(sp.lo);
    --sp.lo;
  }
  sp.hi = f.end + 1;
  double fwd_us = 0.0;
  while (sp.hi < c.n() && fwd_us + c.dtUsRaw(sp.hi) <= outer_us) {
    fwd_us += c.dtUsRaw(sp.hi);
    ++sp.hi;
  }
  f.half_us = 0.5 * static_cast<double>(sp.duration_us) + outer_us;
  f.tau_start = -0.5 * static_cast<double>(sp.duration_us) / f.half_us;
  return sp;
}

void accumulate(const Capture& c, OrientationTrack& track, const StretchFitC& f, const StretchSpan& sp,
                FitWork& fit, RowSet set, int side_window) {
  MOLADIS_STAGE(kAccumulate);
  const PipelineScratch& s = c.s();
  for (int w = 0; w < kWindowCount; ++w) fit.train[w].clear();
  if (set != kRowsFinal) fit.held.clear();
  track.seek(sp.lo);
  const double duration_us = static_cast<double>(sp.duration_us);
  double t_us = -sp.back_us;  // t_k - t_start
  for (uint32_t k = sp.lo; k < sp.hi; ++k) {
    if (k > sp.lo) {
      track.advance();
      t_us += c.dtUsRaw(k);
    }
    const double gap_s = std::max(0.0, std::max(-t_us, t_us - duration_us)) * 1e-6;
    const float tau = static_cast<float>(f.tau_start + t_us / f.half_us);
    SuperRows rows;
    superRows(c, k, track.smoothed(), tau, &rows);
    const bool in_band = gap_s <= sp.band_s;
    const bool before = t_us < 0.5 * duration_us;  // tt < (t[s] + t[e]) / 2
    for (int a = 0; a < 3; ++a) {
      if (bitGet(s.clipped[a], k)) continue;
      const float y = s.vec[k][a] - rows.gravity[a];
      if (set == kRowsSides) {
        if (gap_s <= kFitWindowsS[side_window]) fit.train[before ? 0 : 1].add(rows.row[a], y);
        continue;
      }
      if (in_band && set != kRowsSides) {
        if (set == kRowsScoring) fit.held.add(rows.row[a], y);
        continue;  // kRowsFinal: already in held
      }
      // The windows are nested: each row goes to the first that holds it, and the wider
      // window's sums get the narrower's below.
      const double beyond_s = set == kRowsFinal ? 0.0 : sp.band_s;
      for (int w = 0; w < kWindowCount; ++w) {
        if (gap_s <= beyond_s + kFitWindowsS[w]) {
          fit.train[w].add(rows.row[a], y);
          break;
        }
      }
    }
  }
  if (set == kRowsFinal) fit.train[0].merge(fit.held);  // every final window holds the band
  if (set != kRowsSides) {
    for (int w = 1; w < kWindowCount; ++w) fit.train[w].merge(fit.train[w - 1]);
  }
}

bool velocityLeft(const Capture& c, OrientationTrack& track, const StretchFitC& f, bool raw_inside,
                  double left[3]) {
  MOLADIS_STAGE(kVelocityLeft);
  const PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  uint32_t a, b;
  if (!motionRun(s, n, f.start, &a, &b) || b < f.end || b + 1 >= n) return false;
  const uint32_t lo = a == 0 ? 0 : a - 1, hi = b + 1;
  left[0] = left[1] = left[2] = 0.0;
  float prev[3] = {0.0f, 0.0f, 0.0f};
  track.seek(lo);
  for (uint32_t k = lo; k <= hi; ++k) {
    if (k > lo) track.advance();
    float body[3], e[3];
    if (raw_inside && k >= f.start && k <= f.end) {
      rawAccel(c, k, body);
    } else {
      for (int x = 0; x < 3; ++x) body[x] = s.vec[k][x];
    }
    earth(track.smoothed(), body, e);
    e[2] -= 1.0f;
    for (int x = 0; x < 3; ++x) {
      e[x] *= kG0;
      if (k > lo) left[x] += 0.5 * static_cast<double>((e[x] + prev[x]) * c.dtS(k));
      prev[x] = e[x];
    }
  }
  return true;
}

uint32_t findStretches(const Capture& c, StretchFitC* records, uint32_t* count, bool* fell_back) {
  const PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  *count = 0;
  uint32_t merged = 0;
  uint32_t i = 0;
  while (i < n) {
    if (!anyClipped(s, i)) {
      ++i;
      continue;
    }
    // A stretch, merged with the next ones closer than MERGE_GAP_S.
    const uint32_t start = i;
    uint32_t end = i;
    while (end + 1 < n && anyClipped(s, end + 1)) ++end;
    for (;;) {
      uint32_t next = end + 1;
      uint32_t gap_us = 0;
      while (next < n && !anyClipped(s, next)) {
        gap_us += c.dtUsRaw(next);
        ++next;
      }
      if (next >= n) break;
      gap_us += c.dtUsRaw(next);  // t[next] - t[end]
      if (gap_us >= kMergeGapUs) break;
      end = next;
      while (end + 1 < n && anyClipped(s, end + 1)) ++end;
    }
    i = end + 1;
    ++merged;
    if (*count == kMaxStretches) {
      *fell_back = true;  // left at the level
      continue;
    }
    StretchFitC& f = records[(*count)++];
    f = StretchFitC{};
    f.start = start;
    f.end = end;
    f.winner = -1;
    f.heldout_rms = NAN;
  }
  return merged;
}

bool reconstructUnconstrained(Capture& c, const ClipLevels& levels, OrientationTrack& track, FitWork& fit,
                              StretchFitC& f) {
  MOLADIS_STAGE(kUnconstrained);
  PipelineScratch& s = c.s();
  f.alt_count = 0;
  f.pool_used = 0;
  f.winner = -1;
  f.constrained = false;
  f.heldout_rms = NAN;
  f.unexplained_mps = 0.0f;
  const StretchSpan sp = stretchSpan(c, f);
  accumulate(c, track, f, sp, fit, kRowsScoring, 0);
  double score[kTrials];
  int order[kTrials];
  int tried = 0;
  double best = INFINITY;
  for (int trial = 0; trial < kTrials; ++trial) {
    const int cand = trial / kWindowCount, w = trial % kWindowCount;
    const CandidateModel& m = kCandidates[cand];
    score[trial] = INFINITY;
    if (fit.train[w].rows < static_cast<uint32_t>(12 * m.count) || fit.held.rows == 0) continue;
    double x[kMaxUnknowns];
    if (!solveCandidate(fit.train[w], m, x) || !armOk(c, m, x, f)) continue;
    score[trial] = heldoutRms(fit.held, m, x);
    best = std::min(best, score[trial]);
    order[tried++] = trial;
  }
  if (tried == 0) return false;
  const bool none_predicts = best > kFallbackRmsG;
  int accepted = 0;
  for (int j = 0; j < tried; ++j) {
    if (none_predicts || score[order[j]] <= kAcceptRatio * best + kAcceptFloorG) order[accepted++] = order[j];
  }
  // Simplest first (fewest unknowns), then the better held-out score. An insertion sort:
  // stable like Python's, and no temporary buffer (std::stable_sort allocates one).
  auto before = [&](int a, int b) {
    const int pa = kCandidates[a / kWindowCount].count, pb = kCandidates[b / kWindowCount].count;
    return pa != pb ? pa < pb : score[a] < score[b];
  };
  for (int j = 1; j < accepted; ++j) {
    const int item = order[j];
    int k = j;
    while (k > 0 && before(item, order[k - 1])) {
      order[k] = order[k - 1];
      --k;
    }
    order[k] = item;
  }
  accumulate(c, track, f, sp, fit, kRowsFinal, 0);
  for (int j = 0; j < accepted; ++j) {
    const int cand = order[j] / kWindowCount, w = order[j] % kWindowCount;
    const CandidateModel& m = kCandidates[cand];
    double x[kMaxUnknowns];
    if (!solveCandidate(fit.train[w], m, x) || !armOk(c, m, x, f)) continue;
    if (f.alt_count == 0 && !none_predicts) {
      f.winner = 0;
      f.heldout_rms = static_cast<float>(score[order[j]]);
    }
    addAlternative(f, kAltModel, order[j], x);
  }
  if (f.winner < 0) {
    if (none_predicts && f.alt_count > 0) f.heldout_rms = static_cast<float>(best);
    return false;
  }
  if (std::isfinite(f.heldout_rms)) {
    addAlternative(f, kAltResidualUp, f.alts[f.winner].trial, nullptr);
    addAlternative(f, kAltResidualDown, f.alts[f.winner].trial, nullptr);
  }
  // Write the chosen model into the stretch's clipped samples.
  track.seek(f.start);
  const OrientationTrack at_start = track;
  forStretch(c, at_start, f, [&](uint32_t k, const Quat& q, float tau) {
    float raw[3], out[3];
    rawAccel(c, k, raw);
    writtenSample(c, levels, f, k, q, tau, raw, out);
    for (int a = 0; a < 3; ++a) {
      if (bitGet(s.clipped[a], k)) s.vec[k][a] = out[a];
    }
  });
  return true;
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
