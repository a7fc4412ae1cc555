// clipping.py: clipping detection, the merged clipped stretches, the lever-arm candidates
// every reconstruction fits (the 21-column superset of their columns, their normal
// equations, the arm bound), the stretch records that carry a fit and its alternatives to the
// interval, and moladis-1.5's unconstrained fit (LeverArmFit / _fit_stretch) for the
// stretches no still closes. clip_constrained.h fits the others.
#pragma once

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "moladis/core/pipeline.h"
#include "moladis/core/pipeline/capture.h"
#include "moladis/core/pipeline/compensated.h"
#include "moladis/core/pipeline/orientation.h"
#include "moladis/core/pipeline/quaternion.h"
#include "moladis/core/pipeline/solver.h"

namespace moladis {
namespace core {
namespace pipeline {

struct FitWork;  // pipeline/memory.h: the accumulators, in the slot's trajectory buffer

constexpr float kPoorFitRmsG = 0.6f;  // POOR_FIT_RMS_G: held-out residual of the chosen model

struct ClipLevels {
  float level_g[3][2];  // [axis][negative, positive]; 0 = none
  bool any;
};

// detect_clipping (moladis-1.3): a flat top at >= 95 % of the range repeated at least 3
// times, or, below that (a capture processed with the wrong range), 5 times at >= 1000 LSB.
// `lsb_g[axis]` is the smallest step between distinct readings of that axis. Writes
// scratch.clipped from scratch.vec (calibrated accelerometer, g).
ClipLevels detectClipping(Capture& c, float accel_range_g, const float lsb_g[3]);

inline bool anyClipped(const PipelineScratch& s, uint32_t i) {
  return bitGet(s.clipped[0], i) || bitGet(s.clipped[1], i) || bitGet(s.clipped[2], i);
}

// One row of the 21-column superset of every candidate's columns, for sample i, axis a: with
// L = (S(w)^2 + S(alpha)) / g0 and R^T earth -> body,
// [L | I | R^T | tau L | tau I | tau R^T | tau^2 L]_a, and gravity's direction (R^T z)_a.
enum Group : uint8_t { kGR = 0, kGB = 1, kGC = 2, kGTR = 3, kGTB = 4, kGTC = 5, kGTTR = 6 };
constexpr int kSuper = 21;

struct SuperRows {
  float row[3][kSuper];
  float gravity[3];
};

void superRows(const Capture& c, uint32_t i, const Quat& q, float tau, SuperRows* out);

// clipping.py CANDIDATES, in order of parameter count. `fixed`: leading groups without ridge.
struct CandidateModel {
  uint8_t groups[5];
  uint8_t count;
  uint8_t fixed;
};
constexpr CandidateModel kCandidates[] = {
    {{kGR, kGB}, 2, 2},                     // arm+offset
    {{kGR, kGC}, 2, 2},                     // arm+pivot
    {{kGR, kGB, kGC}, 3, 3},                // arm+offset+pivot
    {{kGR, kGB, kGTR, kGTB}, 4, 2},         // drifting arm+offset
    {{kGR, kGC, kGTC, kGTR, kGTTR}, 5, 2},  // drifting arm+pivot
};
constexpr int kCandidateCount = 5;
constexpr int kWindowCount = 2;
constexpr double kFitWindowsS[kWindowCount] = {0.10, 0.25};  // FIT_WINDOWS_S
constexpr int kTrials = kCandidateCount * kWindowCount;
constexpr double kBandFraction = 0.25;  // HELDOUT_BAND_FRACTION
constexpr double kBandMinS = 0.03;
constexpr double kBandMaxS = 0.10;
static_assert(kBandMaxS <= kFitWindowsS[0], "the held-out band lies inside every final window (accumulate)");
constexpr double kAcceptRatio = 1.5;
constexpr double kAcceptFloorG = 0.05;
constexpr double kFallbackRmsG = 2.0;
constexpr double kArmReachM = 2.0;
constexpr double kArmDriftM = 0.4;
constexpr double kRidge = 1e-6;
constexpr double kDriftRidge = 1e-3;
constexpr int kChosenFrom = 3;  // clip_constrained.py CHOSEN_FROM: the first three candidates (no drift terms)
// More clipped stretches than this: the later ones are left at the level (and flagged). A
// throw clips in its turn and delivery (preliminary swings stay far below 16 g), and stretches
// closer than 0.1 s merge. Over 108 bench throws (3 generators, +-8 and +-16 g parts) no capture
// had more than 2; 3 (was 8) frees 4.2 KB for issue 10's RAM headroom.
constexpr uint32_t kMaxStretches = 3;

// The normal equations of one fit: A = sum r r^T is symmetric, so only its lower triangle is
// kept (231 of 441 sums); at() reads either half. The sums are compensated float pairs
// (compensated.h), not doubles: this is the reconstruction's hottest loop (~150 products a row),
// and the products of float rows are exact either way; the sums agree with double ones to
// ~1e-12 of their size, and the solves read them in double.
constexpr int kTriangle = kSuper * (kSuper + 1) / 2;
struct NormalEq {
  CompensatedSum tri[kTriangle];  // a[p][q] for q <= p at p * (p + 1) / 2 + q
  CompensatedSum b[kSuper];
  CompensatedSum yy;
  uint32_t rows;

  static int index(int p, int q) { return p * (p + 1) / 2 + q; }
  double at(int i, int j) const { return i >= j ? tri[index(i, j)].value() : tri[index(j, i)].value(); }
  double rhs(int p) const { return b[p].value(); }
  double yySum() const { return yy.value(); }
  void clear() { memset(this, 0, sizeof *this); }
  // Zero entries (the offset columns' other axes) are skipped: adding their 0 products
  // changes no sum.
  void add(const float* row, float y) {
    for (int p = 0; p < kSuper; ++p) {
      const float rp = row[p];
      if (rp == 0.0f) continue;
      b[p].addProduct(rp, y);
      CompensatedSum* lower = &tri[index(p, 0)];
      for (int q = 0; q <= p; ++q) {
        if (row[q] != 0.0f) lower[q].addProduct(rp, row[q]);
      }
    }
    yy.addProduct(y, y);
    ++rows;
  }
  // Adds another set of rows' sums (the wider window = the narrower one + its outer ring).
  void merge(const NormalEq& other) {
    for (int i = 0; i < kTriangle; ++i) tri[i].add(other.tri[i]);
    for (int i = 0; i < kSuper; ++i) b[i].add(other.b[i]);
    yy.add(other.yy);
    rows += other.rows;
  }
};

// What one alternative of the interval replaces a stretch's clipped axes with.
enum AltKind : uint8_t {
  kAltModel,         // a candidate x window's fit (its solution in the pool)
  kAltShift,         // constrained: the chosen fit, the constraint moved by +-0.3 m/s on one axis
  kAltSide,          // constrained: the chosen fit on its rows before / after the midpoint only
  kAltTimingUp,      // constrained: + held-out residual over the first half of the clipped
  kAltTimingDown,    //   entries and - over the second (and the reverse)
  kAltResidualUp,    // unconstrained: the held-out residual as a bias of either sign
  kAltResidualDown,
};
struct Alternative {
  uint8_t kind;    // AltKind
  uint8_t trial;   // candidate * kWindowCount + window
  uint16_t offset; // its solution's first unknown in StretchFitC::pool
};

constexpr int unknownsOf(int cand) { return 3 * kCandidates[cand].count; }
constexpr int sumUnknowns(int cand) { return cand < 0 ? 0 : unknownsOf(cand) + sumUnknowns(cand - 1); }
// A constrained stretch keeps every candidate x window (10), the chosen one moved six ways and
// fitted on either side (8 more of a chosen candidate, <= 9 unknowns), and the two timing ones;
// an unconstrained one its accepted models (<= 10) and the residual's two.
constexpr int kMaxAlternatives = kTrials + 6 + 2 + 2;
constexpr int kPoolFloats = kWindowCount * sumUnknowns(kCandidateCount - 1) + 8 * unknownsOf(kChosenFrom - 1);
static_assert(kPoolFloats == 168, "pool: 96 floats of candidate x window fits + 72 of the chosen's variants");

struct StretchFitC {
  uint32_t start, end;
  double tau_start, half_us;  // tau(k) = tau_start + (t_k - t_start) / half
  int8_t winner;              // the alternative written into the stretch; -1: left at the level
  bool constrained;           // clip_constrained's fit (else LeverArmFit's)
  uint8_t alt_count;
  uint16_t pool_used;
  uint32_t timing_split;      // first sample past the first half of the clipped entries
  float heldout_rms;
  float unexplained_mps;      // velocity the written fit still leaves at the closing still
  Alternative alts[kMaxAlternatives];
  float pool[kPoolFloats];    // the alternatives' solutions, packed
};

inline int columnIndex(const CandidateModel& m, int j) { return m.groups[j / 3] * 3 + j % 3; }

// False only past the capacities above, which the fits' counts cannot exceed.
bool addAlternative(StretchFitC& f, AltKind kind, int trial, const double* x);

// clipping.py solve_least_squares: drift ridge, unit-diagonal scaling, tiny ridge, Cholesky.
bool solveCandidate(const NormalEq& eq, const CandidateModel& m, double x[kMaxUnknowns]);

// Residual RMS of a solution on the rows of `eq`: sqrt((y'y - 2 x'b + x'Ax) / rows).
double heldoutRms(const NormalEq& eq, const CandidateModel& m, const double* x);

// clipping.py _arm_ok: r(tau) over the stretch within reach, drifting no more than a body can.
bool armOk(const Capture& c, const CandidateModel& m, const double* x, const StretchFitC& f);

// The clip level a clipped reading of this sign stays at or above.
inline float floorOf(const ClipLevels& levels, int axis, float sign) { return levels.level_g[axis][sign > 0.0f ? 1 : 0]; }

// A model's value on the clipped axes of sample k (never below the clip level, with the
// reading's sign); the unclipped axes are the reading.
void modelFromRows(const PipelineScratch& s, const ClipLevels& levels, int cand, const float* x, uint32_t k,
                   const SuperRows& rows, const float raw[3], float out[3]);
void modelSample(const Capture& c, const ClipLevels& levels, int cand, const float* x, uint32_t k, const Quat& q,
                 float tau, const float raw[3], float out[3]);

inline const float* solutionOf(const StretchFitC& f, const Alternative& alt) { return f.pool + alt.offset; }

// The fit written into the stretch, or the reading where none is.
void writtenFromRows(const PipelineScratch& s, const ClipLevels& levels, const StretchFitC& f, uint32_t k,
                     const SuperRows& rows, const float raw[3], float out[3]);
void writtenSample(const Capture& c, const ClipLevels& levels, const StretchFitC& f, uint32_t k, const Quat& q,
                   float tau, const float raw[3], float out[3]);

// The window of a stretch's fits (_fit_stretch / clip_constrained._Stretch): [lo, hi) holds
// every sample within `outer` s of the stretch; also sets the stretch's tau.
struct StretchSpan {
  uint32_t lo, hi;
  double back_us;        // t_start - t_lo
  uint32_t duration_us;  // t_end - t_start
  double band_s;         // held-out band on each side
};
StretchSpan stretchSpan(const Capture& c, StretchFitC& f);

// Which rows one pass over a stretch's window gathers (see FitWork).
enum RowSet : uint8_t { kRowsScoring, kRowsFinal, kRowsSides };

// One pass over [lo, hi): every unclipped axis sample, as a row of the superset, into the
// normal equations of the row set. kRowsFinal follows kRowsScoring of the same stretch and
// reuses its held-out band (held, which it leaves as it is). kRowsSides: the window
// `side_window`'s final rows before the stretch's midpoint into train[0], after it into
// train[1].
void accumulate(const Capture& c, OrientationTrack& track, const StretchFitC& f, const StretchSpan& sp,
                FitWork& fit, RowSet set, int side_window);

// clipping.py velocity_left_at_closing_still: the earth-frame velocity (m/s) integrated over
// the motion run holding the stretch, at the still sample that closes it, of scratch.vec (with
// the stretch's own rows as read when `raw_inside`); false without a closing still.
bool velocityLeft(const Capture& c, OrientationTrack& track, const StretchFitC& f, bool raw_inside,
                  double left[3]);

// Iterates the stretch's samples with their orientation and tau (from a track already at
// f.start, which it leaves untouched).
template <typename Visit>
void forStretch(const Capture& c, const OrientationTrack& at_start, const StretchFitC& f, Visit visit) {
  OrientationTrack track = at_start;
  double us = 0.0;  // t_k - t_start, one step at a time
  for (uint32_t k = f.start; k <= f.end; ++k) {
    if (k > f.start) {
      track.advance();
      us += c.dtUsRaw(k);
    }
    visit(k, track.smoothed(), static_cast<float>(f.tau_start + us / f.half_us));
  }
}

// The merged clipped stretches (runs of any axis clipped, merged across gaps < MERGE_GAP_S)
// into `records` (the first kMaxStretches; *fell_back when there were more, the rest left at
// the level). Returns how many there were, kept or not.
uint32_t findStretches(const Capture& c, StretchFitC* records, uint32_t* count, bool* fell_back);

// clip_leverarm.py LeverArmFit / _fit_stretch (moladis-1.5's fit, without the end-still
// rescale 1.6 dropped) for a stretch clip_constrained left alone: every candidate on every
// window scored on held-out rows, the simplest that predicts about as well as the best
// written, the accepted ones kept for the interval. Returns whether a model was written.
bool reconstructUnconstrained(Capture& c, const ClipLevels& levels, OrientationTrack& track, FitWork& fit,
                              StretchFitC& f);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
