// clip_constrained.py ConstrainedFit (moladis-1.6).
#include "moladis/core/pipeline/clip_constrained.h"

#include <math.h>
#include <string.h>

#include <algorithm>

#include "moladis/core/pipeline/memory.h"
#include "moladis/core/pipeline/profile.h"
#include "moladis/core/pipeline/solver.h"

namespace moladis {
namespace core {
namespace pipeline {

namespace {

constexpr int kClampIterations = 3;            // CLAMP_ITERATIONS
constexpr double kConstraintDriftMps = 0.3;    // CONSTRAINT_DRIFT_MPS
constexpr double kConstraintSigmaMps = 0.3;    // CONSTRAINT_SIGMA_MPS
constexpr double kFitSigmaG = 0.02;            // FIT_SIGMA_G
constexpr double kCorrelatedRows = 320.0;      // CORRELATED_ROWS
constexpr double kSolveRidge = 1e-9;           // ConstrainedSettings.ridge

// The earth-frame velocity change (m/s) from replacing a set of clipped entries by a model:
// J x + j0 over the superset's columns (_Stretch.constraint), trapezoid weights
// w_k = (t[k+1] - t[k-1]) / 2 (the stretch's neighbours are unclipped, unchanged). Compensated
// float sums (compensated.h), as the normal equations: each entry's weight is a float product
// (g0 w_k R, rounded once, 6e-8 of itself) and every sum over entries keeps ~2^-48 of its size,
// so taking the entries below the level out again cancels as a double would.
struct Constraint {
  CompensatedSum j[3][kSuper];
  CompensatedSum j0[3];
  void clear() { memset(this, 0, sizeof *this); }
  // `sign` -1 takes an entry's contribution out again.
  void add(const Capture& c, uint32_t k, const Quat& q, const SuperRows& rows, int axis, float raw,
           float sign = 1.0f) {
    const uint32_t next_us = k + 1 < c.n() ? c.dtUsRaw(k + 1) : 0;
    const float w_s = sign * 0.5f * static_cast<float>(c.dtUsRaw(k) + next_us) * 1e-6f;
    float m[9];
    qMatrix(q, m);  // body -> earth
    const float gap = rows.gravity[axis] - raw;
    for (int i = 0; i < 3; ++i) {
      const float coef = kG0 * w_s * m[i * 3 + axis];
      for (int col = 0; col < kSuper; ++col) {
        if (rows.row[axis][col] != 0.0f) j[i][col].addProduct(coef, rows.row[axis][col]);
      }
      j0[i].addProduct(coef, gap);
    }
  }
};

// A candidate's normal equations over one row set, weighted by its own error there
// (fit_normal_equations): N = A'A + drift ridge, A'y, both x 1 / (sigma^2 CORRELATED_ROWS),
// sigma = the plain fit's RMS residual, at least FIT_SIGMA_G.
struct WeightedSystem {
  double tri[kMaxUnknowns * (kMaxUnknowns + 1) / 2];  // symmetric: the lower triangle, as NormalEq
  double b[kMaxUnknowns];
  int p;
  double at(int i, int j) const { return i >= j ? tri[i * (i + 1) / 2 + j] : tri[j * (j + 1) / 2 + i]; }
};

bool weightedSystem(const NormalEq& eq, const CandidateModel& m, WeightedSystem* out) {
  MOLADIS_STAGE(kConstrainedSolve);
  const int p = 3 * m.count;
  const int n_fixed = 3 * m.fixed;
  out->p = p;
  // The candidate's system, solved plainly for its residual, then kept weighted (packed: the
  // stack holds one full matrix at a time).
  double a[kMaxUnknowns][kMaxUnknowns], b[kMaxUnknowns], x0[kMaxUnknowns];
  for (int i = 0; i < p; ++i) {
    b[i] = eq.rhs(columnIndex(m, i));
    for (int j = 0; j < p; ++j) a[i][j] = eq.at(columnIndex(m, i), columnIndex(m, j));
    if (i >= n_fixed) a[i][i] += kDriftRidge * static_cast<double>(eq.rows);
  }
  for (int i = 0; i < p; ++i) {
    out->b[i] = b[i];
    for (int j = 0; j <= i; ++j) out->tri[i * (i + 1) / 2 + j] = a[i][j];
  }
  if (!solveScaledGauss(a, b, p, kSolveRidge, x0)) return false;
  const double sigma_g = std::max(heldoutRms(eq, m, x0), kFitSigmaG);
  const double w = 1.0 / (sigma_g * sigma_g * kCorrelatedRows);
  for (int i = 0; i < p; ++i) out->b[i] *= w;
  for (int i = 0; i < p * (p + 1) / 2; ++i) out->tri[i] *= w;
  return true;
}

// _Stretch.fit's solves: solve_constrained, then the clip level as an active set (entries
// whose model falls below it leave the constraint; at most CLAMP_ITERATIONS solves).
// `full`: the constraint of every clipped entry; `target` = shift - left (m/s).
bool fitConstrained(const Capture& c, const ClipLevels& levels, const OrientationTrack& at_start,
                    const StretchFitC& f, int cand, const WeightedSystem& sys, const Constraint& full,
                    const double target[3], double x[kMaxUnknowns]) {
  MOLADIS_STAGE(kConstrainedSolve);
  const CandidateModel& m = kCandidates[cand];
  const int p = sys.p;
  const double inv_var = 1.0 / (kConstraintSigmaMps * kConstraintSigmaMps);
  const PipelineScratch& s = c.s();
  int cols[kMaxUnknowns];
  for (int j = 0; j < p; ++j) cols[j] = columnIndex(m, j);
  Constraint con = full;
  float xf[kMaxUnknowns] = {}, xf_prev[kMaxUnknowns] = {};
  for (int it = 0; it < kClampIterations; ++it) {
    // The constraint's rows over the candidate's columns, read once (J and the target less j0).
    double jc[3][kMaxUnknowns], gap[3];
    for (int r = 0; r < 3; ++r) {
      gap[r] = (target[r] - con.j0[r].value()) * inv_var;
      for (int i = 0; i < p; ++i) jc[r][i] = con.j[r][cols[i]].value();
    }
    double a[kMaxUnknowns][kMaxUnknowns], b[kMaxUnknowns];
    for (int i = 0; i < p; ++i) {
      b[i] = sys.b[i];
      for (int r = 0; r < 3; ++r) b[i] += jc[r][i] * gap[r];
      for (int j = 0; j <= i; ++j) {  // symmetric: J'J and the weighted system both
        const double jj = jc[0][i] * jc[0][j] + jc[1][i] * jc[1][j] + jc[2][i] * jc[2][j];
        a[i][j] = sys.at(i, j) + jj * inv_var;
        a[j][i] = a[i][j];
      }
    }
    if (!solveScaledGauss(a, b, p, kSolveRidge, x)) return false;
    if (it + 1 == kClampIterations) break;
    // Entries whose model is below the level: any still in the constraint -> solve again
    // with the constraint of the others (active = clipped and not below, as in the Python):
    // the full constraint less the entries below. The models in float, as they are written.
    for (int j = 0; j < p; ++j) xf[j] = static_cast<float>(x[j]);
    bool below_active = false;
    con = full;  // becomes the next solve's constraint
    MOLADIS_STAGE(kConstraint);  // to the end of this iteration
    forStretch(c, at_start, f, [&](uint32_t k, const Quat& q, float tau) {
      if (!anyClipped(s, k)) return;
      SuperRows rows;
      superRows(c, k, q, tau, &rows);
      float raw[3];
      rawAccel(c, k, raw);
      for (int ax = 0; ax < 3; ++ax) {
        if (!bitGet(s.clipped[ax], k)) continue;
        float model = rows.gravity[ax], model_prev = model;
        for (int j = 0; j < p; ++j) {
          const float r = rows.row[ax][cols[j]];
          model += r * xf[j];
          model_prev += r * xf_prev[j];
        }
        const float sign = signOf(raw[ax]);
        const float floor = floorOf(levels, ax, sign);
        const bool below = sign * model < floor;
        const bool active = it == 0 || !(sign * model_prev < floor);
        if (below && active) below_active = true;
        if (below) con.add(c, k, q, rows, ax, raw[ax], -1.0f);
      }
    });
    if (!below_active) break;
    for (int j = 0; j < p; ++j) xf_prev[j] = xf[j];
  }
  return true;
}

}  // namespace

bool reconstructConstrained(Capture& c, const ClipLevels& levels, OrientationTrack& track, FitWork& fit,
                            StretchFitC& f) {
  MOLADIS_STAGE(kConstraint);
  PipelineScratch& s = c.s();
  double left[3];
  if (!velocityLeft(c, track, f, true, left)) return false;
  const StretchSpan sp = stretchSpan(c, f);
  track.seek(f.start);
  const OrientationTrack at_start = track;
  Constraint full;
  full.clear();
  forStretch(c, at_start, f, [&](uint32_t k, const Quat& q, float tau) {
    SuperRows rows;
    superRows(c, k, q, tau, &rows);
    float raw[3];
    rawAccel(c, k, raw);
    for (int ax = 0; ax < 3; ++ax) {
      if (bitGet(s.clipped[ax], k)) full.add(c, k, q, rows, ax, raw[ax]);
    }
  });
  const double no_shift[3] = {-left[0], -left[1], -left[2]};

  // Every candidate on every window, fitted on its training rows, scored on the held-out ones.
  double score[kTrials];
  accumulate(c, track, f, sp, fit, kRowsScoring, 0);
  for (int trial = 0; trial < kTrials; ++trial) {
    score[trial] = NAN;
    const int cand = trial / kWindowCount, w = trial % kWindowCount;
    const CandidateModel& m = kCandidates[cand];
    WeightedSystem sys;
    double x[kMaxUnknowns];
    if (fit.train[w].rows < static_cast<uint32_t>(4 * unknownsOf(cand)) || fit.held.rows == 0) continue;
    if (!weightedSystem(fit.train[w], m, &sys) ||
        !fitConstrained(c, levels, at_start, f, cand, sys, full, no_shift, x)) {
      continue;
    }
    score[trial] = heldoutRms(fit.held, m, x);
  }
  // Refitted on the final rows: these are the results (the interval's alternatives). A second
  // pass that found none (it cannot, short of a singular solve) would leave the stretch to the
  // unconstrained fit, where the Python keeps its first pass.
  accumulate(c, track, f, sp, fit, kRowsFinal, 0);
  f.alt_count = 0;
  f.pool_used = 0;
  f.winner = -1;
  f.constrained = false;
  int8_t alt_of[kTrials];
  for (int trial = 0; trial < kTrials; ++trial) {
    alt_of[trial] = -1;
    if (!std::isfinite(score[trial])) continue;
    const int cand = trial / kWindowCount, w = trial % kWindowCount;
    if (fit.train[w].rows < static_cast<uint32_t>(4 * unknownsOf(cand))) continue;
    WeightedSystem sys;
    double x[kMaxUnknowns];
    if (!weightedSystem(fit.train[w], kCandidates[cand], &sys) ||
        !fitConstrained(c, levels, at_start, f, cand, sys, full, no_shift, x)) {
      continue;
    }
    alt_of[trial] = static_cast<int8_t>(f.alt_count);
    if (!addAlternative(f, kAltModel, trial, x)) return false;
  }
  // Written only from CHOSEN_FROM: accepted = score <= 1.5 best + 0.05, then the fewest
  // unknowns, then the better score (sorted() is stable: ties keep the results' order).
  double best = INFINITY;
  for (int trial = 0; trial < kChosenFrom * kWindowCount; ++trial) {
    if (alt_of[trial] >= 0) best = std::min(best, score[trial]);
  }
  if (!std::isfinite(best)) return false;
  int chosen = -1;
  for (int trial = 0; trial < kChosenFrom * kWindowCount; ++trial) {
    if (alt_of[trial] < 0 || !(score[trial] <= kAcceptRatio * best + kAcceptFloorG)) continue;
    if (chosen < 0) {
      chosen = trial;
      continue;
    }
    const int pa = unknownsOf(trial / kWindowCount), pb = unknownsOf(chosen / kWindowCount);
    if (pa < pb || (pa == pb && score[trial] < score[chosen])) chosen = trial;
  }
  const int cand = chosen / kWindowCount, w = chosen % kWindowCount;
  const CandidateModel& m = kCandidates[cand];
  f.winner = alt_of[chosen];
  f.constrained = true;
  f.heldout_rms = static_cast<float>(score[chosen]);
  // The constraint moved by the closing still's own drift, each earth axis either way.
  WeightedSystem sys;
  if (weightedSystem(fit.train[w], m, &sys)) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int sign = -1; sign <= 1; sign += 2) {
        double target[3] = {no_shift[0], no_shift[1], no_shift[2]};
        target[axis] += static_cast<double>(sign) * kConstraintDriftMps;
        double x[kMaxUnknowns];
        if (fitConstrained(c, levels, at_start, f, cand, sys, full, target, x)) {
          addAlternative(f, kAltShift, chosen, x);
        }
      }
    }
  }
  // The held-out residual as the profile's timing: split after half the clipped entries.
  {
    uint32_t total = 0;
    for (uint32_t k = f.start; k <= f.end; ++k) {
      for (int ax = 0; ax < 3; ++ax) total += bitGet(s.clipped[ax], k) ? 1u : 0u;
    }
    uint32_t count = 0;
    f.timing_split = f.end + 1;
    for (uint32_t k = f.start; k <= f.end; ++k) {
      for (int ax = 0; ax < 3; ++ax) count += bitGet(s.clipped[ax], k) ? 1u : 0u;
      if (static_cast<double>(count) > 0.5 * static_cast<double>(total)) {
        f.timing_split = k;
        break;
      }
    }
    addAlternative(f, kAltTimingDown, chosen, nullptr);
    addAlternative(f, kAltTimingUp, chosen, nullptr);
  }
  // One side only: the chosen window's rows before the midpoint, then after it.
  accumulate(c, track, f, sp, fit, kRowsSides, w);
  for (int side = 0; side < 2; ++side) {
    if (fit.train[side].rows < static_cast<uint32_t>(4 * unknownsOf(cand))) continue;
    double x[kMaxUnknowns];
    if (weightedSystem(fit.train[side], m, &sys) && fitConstrained(c, levels, at_start, f, cand, sys, full, no_shift, x)) {
      addAlternative(f, kAltSide, chosen, x);
    }
  }
  // Written; what it still leaves at the closing still widens the interval: `left` plus the
  // change the written rows make (velocity_left_at_closing_still's `base` shortcut, the same
  // trapezoid sums, since only the stretch's rows differ).
  double after[3] = {left[0], left[1], left[2]};
  forStretch(c, at_start, f, [&](uint32_t k, const Quat& q, float tau) {
    if (!anyClipped(s, k)) return;
    float raw[3], out[3], m[9];
    rawAccel(c, k, raw);
    writtenSample(c, levels, f, k, q, tau, raw, out);
    qMatrix(q, m);  // body -> earth
    const uint32_t next_us = k + 1 < c.n() ? c.dtUsRaw(k + 1) : 0;
    const double w_s = 0.5 * static_cast<double>(c.dtUsRaw(k) + next_us) * 1e-6;
    for (int a = 0; a < 3; ++a) {
      if (!bitGet(s.clipped[a], k)) continue;
      s.vec[k][a] = out[a];
      const double change = static_cast<double>(kG0) * w_s * static_cast<double>(out[a] - raw[a]);
      for (int i = 0; i < 3; ++i) after[i] += change * static_cast<double>(m[i * 3 + a]);
    }
  });
  f.unexplained_mps = static_cast<float>(sqrt(after[0] * after[0] + after[1] * after[1] + after[2] * after[2]));
  return true;
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
