// Port of server/moladis/kinematics (method "moladis"). Each block names the Python function
// it mirrors, so the two can be read side by side.
#include "moladis/core/pipeline.h"

#include <math.h>
#include <string.h>

#include <algorithm>
#include <new>

#include "moladis/core/calibration.h"
#include "moladis/core/interval_calibration.h"  // issue 22 (i22): the interval calibration

namespace moladis {
namespace core {

namespace {

constexpr float kG0 = 9.80665f;            // STANDARD_GRAVITY_MPS2
constexpr float kDegToRad = 0.017453292519943295f;
constexpr uint32_t kMinSamples = 16;

// pipeline.py
constexpr float kMinStillStartS = 0.30f;
constexpr float kMinStillEndS = 0.20f;
constexpr float kGyroOverRange = 0.995f;
constexpr float kMagFieldMinUt = 20.0f;
constexpr float kMagFieldMaxUt = 75.0f;
constexpr float kMagDeviation = 0.15f;

// stationary.py StationarySettings
constexpr float kStillGyroDps = 20.0f;
constexpr float kStillAccelG = 0.08f;
constexpr float kStillSmoothS = 0.02f;
constexpr float kStillMarginBeforeS = 0.10f;
constexpr float kStillMarginAfterS = 0.20f;
constexpr float kMinStillS = 0.10f;

// clipping.py
constexpr float kClipNearRange = 0.95f;
constexpr float kClipTolerance = 1e-4f;     // 2-3 LSB: saturated readings repeat one count
constexpr uint32_t kClipMinSamples = 3;
constexpr float kClipAnyRangeMinG = 2.0f;   // below this a side never clipped
constexpr uint32_t kClipAnyRangeSamples = 5;
constexpr float kClipAnyRangeMinLsb = 1000.0f;
constexpr uint32_t kMergeGapUs = 100000;   // MERGE_GAP_S
constexpr float kPoorFitRmsG = 0.6f;  // held-out residual of the chosen model

// ---------------------------------------------------------------------------------------
// Bits

inline bool bitGet(const uint8_t* bits, uint32_t i) { return (bits[i >> 3] >> (i & 7)) & 1u; }
inline void bitSet(uint8_t* bits, uint32_t i, bool v) {
  if (v) {
    bits[i >> 3] = static_cast<uint8_t>(bits[i >> 3] | (1u << (i & 7)));
  } else {
    bits[i >> 3] = static_cast<uint8_t>(bits[i >> 3] & ~(1u << (i & 7)));
  }
}

// ---------------------------------------------------------------------------------------
// Quaternions (w, x, y, z), body -> earth: quaternion.py

struct Quat {
  float w, x, y, z;
};

constexpr Quat kIdentity = {1.0f, 0.0f, 0.0f, 0.0f};

Quat qMul(const Quat& p, const Quat& q) {
  return Quat{p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z,
              p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
              p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x,
              p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w};
}

// Row-major body -> earth rotation matrix (to_matrix).
void qMatrix(const Quat& q, float m[9]) {
  const float w = q.w, x = q.x, y = q.y, z = q.z;
  m[0] = 1.0f - 2.0f * (y * y + z * z);
  m[1] = 2.0f * (x * y - w * z);
  m[2] = 2.0f * (x * z + w * y);
  m[3] = 2.0f * (x * y + w * z);
  m[4] = 1.0f - 2.0f * (x * x + z * z);
  m[5] = 2.0f * (y * z - w * x);
  m[6] = 2.0f * (x * z - w * y);
  m[7] = 2.0f * (y * z + w * x);
  m[8] = 1.0f - 2.0f * (x * x + y * y);
}

void qRotate(const Quat& q, const float v[3], float out[3]) {
  float m[9];
  qMatrix(q, m);
  for (int r = 0; r < 3; ++r) out[r] = m[r * 3] * v[0] + m[r * 3 + 1] * v[1] + m[r * 3 + 2] * v[2];
}

Quat qFromRotationVector(const float rv[3]) {
  const float angle = sqrtf(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2]);
  const float half = 0.5f * angle;
  const float scale = angle > 1e-12f ? sinf(half) / angle : 0.5f;
  return Quat{cosf(half), rv[0] * scale, rv[1] * scale, rv[2] * scale};
}

void cross(const float a[3], const float b[3], float out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

float norm3(const float v[3]) { return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// from_two_vectors: shortest rotation taking direction a onto direction b.
Quat qFromTwoVectors(const float a_in[3], const float b_in[3]) {
  float a[3], b[3];
  const float na = norm3(a_in), nb = norm3(b_in);
  for (int i = 0; i < 3; ++i) {
    a[i] = a_in[i] / na;
    b[i] = b_in[i] / nb;
  }
  float axis[3];
  cross(a, b, axis);
  const float s = norm3(axis);
  const float c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  if (s < 1e-12f) {
    if (c > 0.0f) return kIdentity;
    const float x_axis[3] = {1.0f, 0.0f, 0.0f};
    const float y_axis[3] = {0.0f, 1.0f, 0.0f};
    float ortho[3];
    cross(a, x_axis, ortho);
    if (norm3(ortho) < 1e-6f) cross(a, y_axis, ortho);
    const float no = norm3(ortho);
    return Quat{0.0f, ortho[0] / no, ortho[1] / no, ortho[2] / no};
  }
  const float angle = atan2f(s, c);
  const float rv[3] = {axis[0] / s * angle, axis[1] / s * angle, axis[2] / s * angle};
  return qFromRotationVector(rv);
}

Quat qAboutZ(float angle_rad) { return Quat{cosf(angle_rad / 2.0f), 0.0f, 0.0f, sinf(angle_rad / 2.0f)}; }

// orientation.py initial_orientation
Quat initialOrientation(const float accel_mean_g[3], const float* mag_mean_ut) {
  const float up[3] = {0.0f, 0.0f, 1.0f};
  const Quat q_tilt = qFromTwoVectors(accel_mean_g, up);
  float ref[3];
  if (mag_mean_ut != nullptr) {
    qRotate(q_tilt, mag_mean_ut, ref);
  } else {
    const float x_axis[3] = {1.0f, 0.0f, 0.0f};
    qRotate(q_tilt, x_axis, ref);
    if (hypotf(ref[0], ref[1]) < 0.2f) {
      const float y_axis[3] = {0.0f, 1.0f, 0.0f};
      float r[3];
      qRotate(q_tilt, y_axis, r);
      ref[0] = r[1];
      ref[1] = -r[0];
      ref[2] = 0.0f;
    }
  }
  const float heading = atan2f(ref[1], ref[0]);
  return qMul(qAboutZ(-heading), q_tilt);
}

// orientation.py tilt_correction, from the measured up direction already in the earth frame
// (the mean of each still reading rotated with its own orientation).
void tiltCorrection(const float measured_up_e[3], float out[3]) {
  float m[3] = {measured_up_e[0], measured_up_e[1], measured_up_e[2]};
  const float nm = norm3(m);
  for (float& v : m) v /= nm;
  // axis = m x up = (m_y, -m_x, 0)
  const float axis[3] = {m[1], -m[0], 0.0f};
  const float s = norm3(axis);
  if (s < 1e-12f) {
    out[0] = out[1] = out[2] = 0.0f;
    return;
  }
  const float angle = atan2f(s, m[2]);
  for (int i = 0; i < 3; ++i) out[i] = axis[i] / s * angle;
}

// Integer-round like Python's round() (half to even), for window lengths in samples.
int32_t pyRound(float v) { return static_cast<int32_t>(lrintf(v)); }

// ---------------------------------------------------------------------------------------
// The capture, as the stages see it.

class Capture {
 public:
  Capture(const CaptureSlot& slot, PipelineScratch& scratch)
      : slot_(slot),
        s_(scratch),
        n_(slot.sample_count),
        cal_(calibrationApplier(slot.header.calibration, slot.header.accel_scale_ng,
                                slot.header.gyro_scale_udps, slot.header.mag_scale_pT)) {}

  uint32_t n() const { return n_; }
  PipelineScratch& s() { return s_; }
  const PipelineScratch& s() const { return s_; }
  const CaptureSlot& slot() const { return slot_; }

  // dt of step k (k >= 1), seconds; dt[0] = dt[1] as in pipeline.py.
  uint32_t dtUs(uint32_t k) const { return slot_.raw[k == 0 ? 1 : k].dt_us; }
  // t[k] - t[k-1] as stored (0 for k = 0).
  uint32_t dtUsRaw(uint32_t k) const { return slot_.raw[k].dt_us; }
  float dtS(uint32_t k) const { return static_cast<float>(dtUs(k)) * 1e-6f; }

  void calibrated(uint32_t i, CalibratedSample* out) const {
    const PackedSample& p = slot_.raw[i];
    calibrationApply(cal_, p.accel, p.gyro, p.mag, out);
  }

  // Body rate with the still-period bias removed, rad/s.
  void gyroRps(uint32_t i, float out[3]) const {
    const PackedSample& p = slot_.raw[i];
    for (int a = 0; a < 3; ++a) {
      const float dps = (static_cast<float>(p.gyro[a]) - cal_.gyro_bias[a]) * cal_.gyro_factor[a];
      out[a] = (dps - gyro_bias_dps[a]) * kDegToRad;
    }
  }

  // clipping.py angular_acceleration: central differences, one-sided at the ends.
  void angularAcceleration(uint32_t i, float out[3]) const {
    const uint32_t lo = i == 0 ? 0 : i - 1;
    const uint32_t hi = i + 1 >= n_ ? n_ - 1 : i + 1;
    float a[3], b[3];
    gyroRps(lo, a);
    gyroRps(hi, b);
    uint32_t span_us = 0;
    for (uint32_t k = lo + 1; k <= hi; ++k) span_us += slot_.raw[k].dt_us;
    const float span_s = static_cast<float>(span_us) * 1e-6f;
    for (int k = 0; k < 3; ++k) out[k] = (b[k] - a[k]) / span_s;
  }

  float gyro_bias_dps[3] = {0.0f, 0.0f, 0.0f};
  Quat q0 = kIdentity;
  float period_s = 0.0f;

 private:
  const CaptureSlot& slot_;
  PipelineScratch& s_;
  uint32_t n_;
  CalibrationApplier cal_;
};

// ---------------------------------------------------------------------------------------
// Orientation track: integrate_gyro + smooth_orientation, one sample at a time, so no
// per-sample quaternion array is needed (it would take 45 KB).

class OrientationTrack {
 public:
  OrientationTrack(const Capture& c, const StillRun* runs, uint32_t run_count)
      : c_(c), runs_(runs), run_count_(run_count) {
    reset();
  }

  void reset() {
    k_ = 0;
    q_raw_ = c_.q0;
    turned_ = 0.0f;
    c_.gyroRps(0, prev_w_);
  }

  uint32_t index() const { return k_; }
  float turned() const { return turned_; }
  const Quat& raw() const { return q_raw_; }

  void advance() {
    ++k_;
    float w[3];
    c_.gyroRps(k_, w);
    const float h = 0.5f * c_.dtS(k_);
    const float rv[3] = {(prev_w_[0] + w[0]) * h, (prev_w_[1] + w[1]) * h,
                         (prev_w_[2] + w[2]) * h};
    const float angle = norm3(rv);
    Quat d;
    if (angle > 1e-9f) {
      const float s = sinf(0.5f * angle) / angle;
      d = Quat{cosf(0.5f * angle), rv[0] * s, rv[1] * s, rv[2] * s};
    } else {
      d = Quat{1.0f, 0.5f * rv[0], 0.5f * rv[1], 0.5f * rv[2]};
    }
    q_raw_ = qMul(q_raw_, d);  // the increment is in the body frame
    // float32 drifts off unit length over thousands of steps (float64 Python does not).
    const float qn = sqrtf(q_raw_.w * q_raw_.w + q_raw_.x * q_raw_.x + q_raw_.y * q_raw_.y +
                           q_raw_.z * q_raw_.z);
    q_raw_ = Quat{q_raw_.w / qn, q_raw_.x / qn, q_raw_.y / qn, q_raw_.z / qn};
    turned_ += norm3(w) * c_.dtS(k_);
    for (int i = 0; i < 3; ++i) prev_w_[i] = w[i];
  }

  void seek(uint32_t k) {
    if (k < k_) reset();
    while (k_ < k) advance();
  }

  // Smoothed orientation at the current sample (smooth_orientation). Needs the runs'
  // corrections (computed by computeCorrections) and at least two runs.
  Quat smoothed() const {
    if (run_count_ < 2 || k_ <= runs_[0].end) return q_raw_;
    for (uint32_t j = 1; j < run_count_; ++j) {
      const StillRun& cur = runs_[j];
      const StillRun& prev = runs_[j - 1];
      if (k_ < cur.start) {
        // Motion between two still runs: part of this run's correction, in proportion to the
        // angle turned since the previous run.
        float weight;
        if (cur.span > 1e-9f) {
          weight = (turned_ - cur.turned_prev_end) / cur.span;
        } else {
          weight = static_cast<float>(k_ - prev.end) / static_cast<float>(cur.start - prev.end);
        }
        const float rv[3] = {weight * cur.delta[0], weight * cur.delta[1], weight * cur.delta[2]};
        const Quat before = toQuat(prev.correction);
        return qMul(qFromRotationVector(rv), qMul(before, q_raw_));
      }
      if (k_ <= cur.end || j + 1 == run_count_) return qMul(toQuat(cur.correction), q_raw_);
    }
    return q_raw_;
  }

  static Quat toQuat(const float c[4]) { return Quat{c[0], c[1], c[2], c[3]}; }

 private:
  const Capture& c_;
  const StillRun* runs_;
  uint32_t run_count_;
  uint32_t k_ = 0;
  Quat q_raw_ = kIdentity;
  float turned_ = 0.0f;
  float prev_w_[3] = {0.0f, 0.0f, 0.0f};
};

// The corrections of smooth_orientation, computed once along the raw track: at every still
// run after the first, the tilt error its mean acceleration reveals.
void computeCorrections(const Capture& c, const float (*accel_g)[3], StillRun* runs,
                        uint32_t run_count) {
  if (run_count < 2) return;
  OrientationTrack track(c, runs, 0);
  Quat correction = kIdentity;
  runs[0].correction[0] = 1.0f;
  runs[0].correction[1] = runs[0].correction[2] = runs[0].correction[3] = 0.0f;
  for (uint32_t j = 1; j < run_count; ++j) {
    StillRun& cur = runs[j];
    track.seek(runs[j - 1].end);
    cur.turned_prev_end = track.turned();
    track.seek(cur.start);
    cur.span = track.turned() - cur.turned_prev_end;
    // Each still reading rotated to the earth frame with its own orientation, then averaged
    // (moladis-1.2: a hand or foot at rest still rolls a little).
    float up[3] = {0.0f, 0.0f, 0.0f};
    for (uint32_t i = cur.start; i <= cur.end; ++i) {
      if (i > cur.start) track.advance();
      float e[3];
      qRotate(qMul(correction, track.raw()), accel_g[i], e);
      for (int a = 0; a < 3; ++a) up[a] += e[a];
    }
    tiltCorrection(up, cur.delta);
    correction = qMul(qFromRotationVector(cur.delta), correction);
    cur.correction[0] = correction.w;
    cur.correction[1] = correction.x;
    cur.correction[2] = correction.y;
    cur.correction[3] = correction.z;
  }
}

// ---------------------------------------------------------------------------------------
// Stationary detection (stationary.py detect_stationary). Writes scratch.still.

void detectStationary(Capture& c) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  const int32_t smooth_n = std::max<int32_t>(1, pyRound(kStillSmoothS / c.period_s) | 1);
  const int32_t half = smooth_n / 2;
  // moving: |gyro| above threshold or the smoothed |f| away from 1 g.
  for (uint32_t i = 0; i < n; ++i) {
    const int32_t lo = std::max<int32_t>(0, static_cast<int32_t>(i) - half);
    const int32_t hi = std::min<int32_t>(static_cast<int32_t>(n), static_cast<int32_t>(i) + half + 1);
    float sum = 0.0f;
    for (int32_t k = lo; k < hi; ++k) sum += norm3(s.vec[k]);
    const float accel_norm = sum / static_cast<float>(hi - lo);
    CalibratedSample cs;
    c.calibrated(i, &cs);
    const bool moving = norm3(cs.gyro_dps) > kStillGyroDps || fabsf(accel_norm - 1.0f) > kStillAccelG;
    bitSet(s.moving, i, moving);
  }
  // Dilate: motion starts before the thresholds see it and settles after.
  const int32_t before_n = pyRound(kStillMarginBeforeS / c.period_s);
  const int32_t after_n = pyRound(kStillMarginAfterS / c.period_s);
  int32_t count = 0;  // moving samples in [i - after_n, i + before_n]
  for (int32_t k = 0; k <= before_n && k < static_cast<int32_t>(n); ++k) count += bitGet(s.moving, k);
  for (int32_t i = 0; i < static_cast<int32_t>(n); ++i) {
    bitSet(s.still, i, count == 0);
    const int32_t enter = i + before_n + 1;
    const int32_t leave = i - after_n;
    if (enter < static_cast<int32_t>(n)) count += bitGet(s.moving, enter);
    if (leave >= 0) count -= bitGet(s.moving, leave);
  }
  // Short still runs are motion.
  const int32_t min_n = pyRound(kMinStillS / c.period_s);
  uint32_t i = 0;
  while (i < n) {
    if (!bitGet(s.still, i)) {
      ++i;
      continue;
    }
    uint32_t end = i;
    while (end + 1 < n && bitGet(s.still, end + 1)) ++end;
    if (static_cast<int32_t>(end - i + 1) < min_n) {
      for (uint32_t k = i; k <= end; ++k) bitSet(s.still, k, false);
    }
    i = end + 1;
  }
}

// Still runs from scratch.still; false when there are more than kMaxStillRuns.
bool collectRuns(Capture& c) {
  PipelineScratch& s = c.s();
  s.run_count = 0;
  uint32_t i = 0;
  while (i < c.n()) {
    if (!bitGet(s.still, i)) {
      ++i;
      continue;
    }
    uint32_t end = i;
    while (end + 1 < c.n() && bitGet(s.still, end + 1)) ++end;
    if (s.run_count == kMaxStillRuns) return false;
    StillRun& r = s.runs[s.run_count++];
    r = StillRun{};
    r.start = static_cast<uint16_t>(i);
    r.end = static_cast<uint16_t>(end);
    i = end + 1;
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// Clipping (clipping.py)

struct ClipLevels {
  float level_g[3][2];  // [axis][negative, positive]; 0 = none
  bool any;
};

// detect_clipping (moladis-1.3): a flat top at >= 95 % of the range repeated at least 3
// times, or, below that (a capture processed with the wrong range), 5 times at >= 1000 LSB.
// `lsb_g[axis]` is the smallest step between distinct readings of that axis.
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

bool anyClipped(const PipelineScratch& s, uint32_t i) {
  return bitGet(s.clipped[0], i) || bitGet(s.clipped[1], i) || bitGet(s.clipped[2], i);
}

// ---------------------------------------------------------------------------------------
// Reconstruction (moladis-1.6): candidate lever-arm models, each fitted with the closing
// still's velocity weighted into its least squares (clip_constrained.py) where a still closes
// the motion, chosen by how well they predict unclipped samples they were not fitted on;
// clipping.py's unconstrained fit elsewhere; and the peak-speed interval (interval.py).

// One row of the 21-column superset of every candidate's columns, for sample i, axis a: with
// L = (S(w)^2 + S(alpha)) / g0 and R^T earth -> body,
// [L | I | R^T | tau L | tau I | tau R^T | tau^2 L]_a, and gravity's direction (R^T z)_a.
enum Group : uint8_t { kGR = 0, kGB = 1, kGC = 2, kGTR = 3, kGTB = 4, kGTC = 5, kGTTR = 6 };
constexpr int kSuper = 21;
constexpr int kMaxUnknowns = 15;

struct SuperRows {
  float row[3][kSuper];
  float gravity[3];
};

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
// clip_constrained.py
constexpr int kChosenFrom = 3;  // CHOSEN_FROM: the first three candidates (no drift terms)
constexpr int kClampIterations = 3;            // CLAMP_ITERATIONS
constexpr double kConstraintDriftMps = 0.3;    // CONSTRAINT_DRIFT_MPS
constexpr double kConstraintSigmaMps = 0.3;    // CONSTRAINT_SIGMA_MPS
constexpr double kFitSigmaG = 0.02;            // FIT_SIGMA_G
constexpr double kCorrelatedRows = 320.0;      // CORRELATED_ROWS
constexpr double kSolveRidge = 1e-9;           // _scaled_solve
constexpr float kResidualZ = 1.0f;  // interval.py, clip_constrained.py RESIDUAL_Z
constexpr float kNoiseZ = 2.0f;
constexpr float kUnexplainedZ = 0.5f;  // UNEXPLAINED_Z
constexpr float kPoorWidth = 0.08f;  // pipeline.py POOR_WIDTH
// More clipped stretches than this: the later ones are left at the level (and flagged). A
// throw clips in its turn and delivery (preliminary swings stay far below 16 g), and stretches
// closer than 0.1 s merge. Over 108 bench throws (3 generators, +-8 and +-16 g parts) no capture
// had more than 2; 3 (was 8) frees 4.2 KB for issue 10's RAM headroom.
constexpr uint32_t kMaxStretches = 3;

// The normal equations of one fit: A = sum r r^T is symmetric, so only its lower triangle is
// kept (231 of 441 doubles); at() reads either half. The sums are the ones the full matrix
// held, in the same order, so every solution is bit-for-bit what it was.
constexpr int kTriangle = kSuper * (kSuper + 1) / 2;
struct NormalEq {
  double tri[kTriangle];  // a[p][q] for q <= p at p * (p + 1) / 2 + q
  double b[kSuper];
  double yy;
  uint32_t rows;

  static int index(int p, int q) { return p * (p + 1) / 2 + q; }
  double at(int i, int j) const { return i >= j ? tri[index(i, j)] : tri[index(j, i)]; }
  void clear() { memset(this, 0, sizeof *this); }
  // Zero entries (the offset columns' other axes) are skipped: adding their 0 products
  // changes no sum, and on the Cortex-M4F each double multiply-add is a library call.
  void add(const float* row, double y) {
    for (int p = 0; p < kSuper; ++p) {
      if (row[p] == 0.0f) continue;
      const double rp = static_cast<double>(row[p]);
      b[p] += rp * y;
      double* lower = &tri[index(p, 0)];
      for (int q = 0; q <= p; ++q) {
        if (row[q] != 0.0f) lower[q] += rp * static_cast<double>(row[q]);
      }
    }
    yy += y * y;
    ++rows;
  }
  // Adds another set of rows' sums (the wider window = the narrower one + its outer ring).
  void merge(const NormalEq& other) {
    for (int i = 0; i < kTriangle; ++i) tri[i] += other.tri[i];
    for (int i = 0; i < kSuper; ++i) b[i] += other.b[i];
    yy += other.yy;
    rows += other.rows;
  }
};

// The accumulators of one stretch, 6 KB. They need no RAM of their own: they live in the
// processed slot's trajectory buffer, which pipelineRun clears and only writes in its
// position pass, long after the last fit (see fitWorkIn). Three row sets at a time, so a
// stretch takes up to three passes over its window: scoring (train[] and held), the final
// fits (every unclipped sample within each window, into the train[] slots) and, for the
// constrained fit, the chosen window's samples before / after the stretch's midpoint.
struct FitWork {
  NormalEq train[kWindowCount];  // pass 1: outside the held-out band, within the window beyond
                                 // it; pass 2: every unclipped sample within the window;
                                 // pass 3: the chosen window before / after the midpoint
  NormalEq held;                 // the held-out band and the stretch's unclipped axes
};
static_assert(sizeof(FitWork) == 3 * (kTriangle + kSuper + 2) * sizeof(double),
              "FitWork: three packed normal equations (train x 2 windows, held) and nothing else");
static_assert(sizeof(FitWork) <= sizeof(CaptureSlot::traj),
              "the fit accumulators must fit the trajectory buffer they borrow");

// The slot's trajectory buffer as fit accumulators, until the position pass rewrites it
// (CaptureSlot::traj is alignas(8) for the doubles). Nothing reads the trajectory while the
// slot is Filling, and pipelineRun zeroes the buffer again before writing it.
FitWork& fitWorkIn(CaptureSlot& slot) { return *new (static_cast<void*>(slot.traj)) FitWork; }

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
  bool constrained;           // clip_constrained's fit (else reconstruct_clipped's)
  uint8_t alt_count;
  uint16_t pool_used;
  uint32_t timing_split;      // first sample past the first half of the clipped entries
  float heldout_rms;
  float unexplained_mps;      // velocity the written fit still leaves at the closing still
  Alternative alts[kMaxAlternatives];
  float pool[kPoolFloats];    // the alternatives' solutions, packed
};
StretchFitC g_stretch[kMaxStretches];
uint32_t g_stretch_count = 0;

int columnIndex(const CandidateModel& m, int j) { return m.groups[j / 3] * 3 + j % 3; }

// False only past the capacities above, which the fits' counts cannot exceed.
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

// clipping.py solve_least_squares: drift ridge, unit-diagonal scaling, tiny ridge, Cholesky.
bool solveCandidate(const NormalEq& eq, const CandidateModel& m, double x[kMaxUnknowns]) {
  const int p = 3 * m.count;
  const int n_fixed = 3 * m.fixed;
  double a[kMaxUnknowns][kMaxUnknowns];
  double b[kMaxUnknowns], scale[kMaxUnknowns];
  for (int i = 0; i < p; ++i) {
    b[i] = eq.b[columnIndex(m, i)];
    for (int j = 0; j < p; ++j) a[i][j] = eq.at(columnIndex(m, i), columnIndex(m, j));
    if (i >= n_fixed) a[i][i] += kDriftRidge * static_cast<double>(eq.rows);
  }
  for (int i = 0; i < p; ++i) scale[i] = 1.0 / sqrt(std::max(a[i][i], 1e-300));
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) a[i][j] *= scale[i] * scale[j];
    a[i][i] += kRidge;
  }
  for (int j = 0; j < p; ++j) {
    double d = a[j][j];
    for (int k = 0; k < j; ++k) d -= a[j][k] * a[j][k];
    if (!(d > 0.0)) return false;
    a[j][j] = sqrt(d);
    for (int i = j + 1; i < p; ++i) {
      double v = a[i][j];
      for (int k = 0; k < j; ++k) v -= a[i][k] * a[j][k];
      a[i][j] = v / a[j][j];
    }
  }
  double y[kMaxUnknowns];
  for (int i = 0; i < p; ++i) {
    double v = b[i] * scale[i];
    for (int k = 0; k < i; ++k) v -= a[i][k] * y[k];
    y[i] = v / a[i][i];
  }
  for (int i = p - 1; i >= 0; --i) {
    double v = y[i];
    for (int k = i + 1; k < p; ++k) v -= a[k][i] * x[k];
    x[i] = v / a[i][i];
  }
  for (int i = 0; i < p; ++i) x[i] *= scale[i];
  return true;
}

// Residual RMS of a solution on the rows of `eq`: sqrt((y'y - 2 x'b + x'Ax) / rows).
double heldoutRms(const NormalEq& eq, const CandidateModel& m, const double* x) {
  const int p = 3 * m.count;
  double ss = eq.yy;
  for (int i = 0; i < p; ++i) {
    ss -= 2.0 * x[i] * eq.b[columnIndex(m, i)];
    for (int j = 0; j < p; ++j) ss += x[i] * eq.at(columnIndex(m, i), columnIndex(m, j)) * x[j];
  }
  return sqrt(std::max(ss, 0.0) / static_cast<double>(eq.rows));
}

// clipping.py _arm_ok: r(tau) over the stretch within reach, drifting no more than a body can.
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

// The raw (calibrated, unreconstructed) accelerometer reading.
void rawAccel(const Capture& c, uint32_t k, float out[3]) {
  CalibratedSample cs;
  c.calibrated(k, &cs);
  for (int a = 0; a < 3; ++a) out[a] = cs.accel_g[a];
}

float signOf(float v) { return v > 0.0f ? 1.0f : (v < 0.0f ? -1.0f : 0.0f); }

// The clip level a clipped reading of this sign stays at or above.
float floorOf(const ClipLevels& levels, int axis, float sign) { return levels.level_g[axis][sign > 0.0f ? 1 : 0]; }

// A model's value on the clipped axes of sample k (never below the clip level, with the
// reading's sign); the unclipped axes are the reading.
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

const float* solutionOf(const StretchFitC& f, const Alternative& alt) { return f.pool + alt.offset; }

// The fit written into the stretch, or the reading where none is.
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

// The window of a stretch's fits (_fit_stretch / clip_constrained._Stretch): [lo, hi) holds
// every sample within `outer` s of the stretch; also sets the stretch's tau.
struct StretchSpan {
  uint32_t lo, hi;
  double back_us;        // t_start - t_lo
  uint32_t duration_us;  // t_end - t_start
  double band_s;         // held-out band on each side
};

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

// Which rows one pass over a stretch's window gathers (see FitWork).
enum RowSet : uint8_t { kRowsScoring, kRowsFinal, kRowsSides };

// One pass over [lo, hi): every unclipped axis sample, as a row of the superset, into the
// normal equations of the row set. kRowsFinal follows kRowsScoring of the same stretch and
// reuses its held-out band (held, which it leaves as it is). kRowsSides: the window
// `side_window`'s final rows before the stretch's midpoint into train[0], after it into
// train[1].
void accumulate(const Capture& c, OrientationTrack& track, const StretchFitC& f, const StretchSpan& sp,
                FitWork& fit, RowSet set, int side_window) {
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
      const double y = static_cast<double>(s.vec[k][a] - rows.gravity[a]);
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

// The motion run (not still) holding sample k: [*a, *b]; false if k is still.
bool motionRun(const PipelineScratch& s, uint32_t n, uint32_t k, uint32_t* a, uint32_t* b) {
  if (bitGet(s.still, k)) return false;
  *a = k;
  while (*a > 0 && !bitGet(s.still, *a - 1)) --*a;
  *b = k;
  while (*b + 1 < n && !bitGet(s.still, *b + 1)) ++*b;
  return true;
}

void earth(const Quat& q, const float body[3], float out[3]) {
  float m[9];
  qMatrix(q, m);
  for (int r = 0; r < 3; ++r) out[r] = m[r * 3] * body[0] + m[r * 3 + 1] * body[1] + m[r * 3 + 2] * body[2];
}

// clipping.py velocity_left_at_closing_still: the earth-frame velocity (m/s) integrated over
// the motion run holding the stretch, at the still sample that closes it, of scratch.vec (with
// the stretch's own rows as read when `raw_inside`); false without a closing still.
bool velocityLeft(const Capture& c, OrientationTrack& track, const StretchFitC& f, bool raw_inside,
                  double left[3]) {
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

// ---------------------------------------------------------------------------------------
// clip_constrained.py (moladis-1.6): each candidate fitted with the closing still's velocity
// weighted into its least squares.

// The earth-frame velocity change (m/s) from replacing a set of clipped entries by a model:
// J x + j0 over the superset's columns (_Stretch.constraint), trapezoid weights
// w_k = (t[k+1] - t[k-1]) / 2 (the stretch's neighbours are unclipped, unchanged).
struct Constraint {
  double j[3][kSuper];
  double j0[3];
  void clear() { memset(this, 0, sizeof *this); }
  // `sign` -1 takes an entry's contribution out again.
  void add(const Capture& c, uint32_t k, const Quat& q, const SuperRows& rows, int axis, float raw,
           double sign = 1.0) {
    const uint32_t next_us = k + 1 < c.n() ? c.dtUsRaw(k + 1) : 0;
    const double w_s = sign * 0.5 * static_cast<double>(c.dtUsRaw(k) + next_us) * 1e-6;
    float m[9];
    qMatrix(q, m);  // body -> earth
    for (int i = 0; i < 3; ++i) {
      const double coef = static_cast<double>(kG0) * w_s * static_cast<double>(m[i * 3 + axis]);
      for (int col = 0; col < kSuper; ++col) j[i][col] += coef * static_cast<double>(rows.row[axis][col]);
      j0[i] += coef * static_cast<double>(rows.gravity[axis] - raw);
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

// _scaled_solve: unit-diagonal scaling, a 1e-9 ridge, then Gaussian elimination with partial
// pivoting (numpy.linalg.solve). `a` and `b` are overwritten.
bool scaledSolve(double a[kMaxUnknowns][kMaxUnknowns], double b[kMaxUnknowns], int p, double x[kMaxUnknowns]) {
  double scale[kMaxUnknowns];
  for (int i = 0; i < p; ++i) scale[i] = 1.0 / sqrt(std::max(a[i][i], 1e-300));
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) a[i][j] *= scale[i] * scale[j];
    a[i][i] += kSolveRidge;
    b[i] *= scale[i];
  }
  for (int col = 0; col < p; ++col) {
    int pivot = col;
    for (int r = col + 1; r < p; ++r) {
      if (fabs(a[r][col]) > fabs(a[pivot][col])) pivot = r;
    }
    if (!(fabs(a[pivot][col]) > 0.0)) return false;
    if (pivot != col) {
      for (int j = 0; j < p; ++j) std::swap(a[col][j], a[pivot][j]);
      std::swap(b[col], b[pivot]);
    }
    for (int r = col + 1; r < p; ++r) {
      const double factor = a[r][col] / a[col][col];
      for (int j = col; j < p; ++j) a[r][j] -= factor * a[col][j];
      b[r] -= factor * b[col];
    }
  }
  for (int i = p - 1; i >= 0; --i) {
    double v = b[i];
    for (int j = i + 1; j < p; ++j) v -= a[i][j] * x[j];
    x[i] = v / a[i][i];
  }
  for (int i = 0; i < p; ++i) x[i] *= scale[i];
  return true;
}

bool weightedSystem(const NormalEq& eq, const CandidateModel& m, WeightedSystem* out) {
  const int p = 3 * m.count;
  const int n_fixed = 3 * m.fixed;
  out->p = p;
  // The candidate's system, solved plainly for its residual, then kept weighted (packed: the
  // stack holds one full matrix at a time).
  double a[kMaxUnknowns][kMaxUnknowns], b[kMaxUnknowns], x0[kMaxUnknowns];
  for (int i = 0; i < p; ++i) {
    b[i] = eq.b[columnIndex(m, i)];
    for (int j = 0; j < p; ++j) a[i][j] = eq.at(columnIndex(m, i), columnIndex(m, j));
    if (i >= n_fixed) a[i][i] += kDriftRidge * static_cast<double>(eq.rows);
  }
  for (int i = 0; i < p; ++i) {
    out->b[i] = b[i];
    for (int j = 0; j <= i; ++j) out->tri[i * (i + 1) / 2 + j] = a[i][j];
  }
  if (!scaledSolve(a, b, p, x0)) return false;
  const double sigma_g = std::max(heldoutRms(eq, m, x0), kFitSigmaG);
  const double w = 1.0 / (sigma_g * sigma_g * kCorrelatedRows);
  for (int i = 0; i < p; ++i) out->b[i] *= w;
  for (int i = 0; i < p * (p + 1) / 2; ++i) out->tri[i] *= w;
  return true;
}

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

// _Stretch.fit's solves: solve_constrained, then the clip level as an active set (entries
// whose model falls below it leave the constraint; at most CLAMP_ITERATIONS solves).
// `full`: the constraint of every clipped entry; `target` = shift - left (m/s).
bool fitConstrained(const Capture& c, const ClipLevels& levels, const OrientationTrack& at_start,
                    const StretchFitC& f, int cand, const WeightedSystem& sys, const Constraint& full,
                    const double target[3], double x[kMaxUnknowns]) {
  const CandidateModel& m = kCandidates[cand];
  const int p = sys.p;
  const double inv_var = 1.0 / (kConstraintSigmaMps * kConstraintSigmaMps);
  const PipelineScratch& s = c.s();
  int cols[kMaxUnknowns];
  for (int j = 0; j < p; ++j) cols[j] = columnIndex(m, j);
  Constraint con = full;
  float xf[kMaxUnknowns] = {}, xf_prev[kMaxUnknowns] = {};
  for (int it = 0; it < kClampIterations; ++it) {
    double a[kMaxUnknowns][kMaxUnknowns], b[kMaxUnknowns];
    for (int i = 0; i < p; ++i) {
      const int ci = cols[i];
      b[i] = sys.b[i];
      for (int r = 0; r < 3; ++r) b[i] += con.j[r][ci] * (target[r] - con.j0[r]) * inv_var;
      for (int j = 0; j < p; ++j) {
        const int cj = cols[j];
        double jj = 0.0;
        for (int r = 0; r < 3; ++r) jj += con.j[r][ci] * con.j[r][cj];
        a[i][j] = sys.at(i, j) + jj * inv_var;
      }
    }
    if (!scaledSolve(a, b, p, x)) return false;
    if (it + 1 == kClampIterations) break;
    // Entries whose model is below the level: any still in the constraint -> solve again
    // with the constraint of the others (active = clipped and not below, as in the Python):
    // the full constraint less the entries below. The models in float, as they are written.
    for (int j = 0; j < p; ++j) xf[j] = static_cast<float>(x[j]);
    bool below_active = false;
    con = full;  // becomes the next solve's constraint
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
        if (below) con.add(c, k, q, rows, ax, raw[ax], -1.0);
      }
    });
    if (!below_active) break;
    for (int j = 0; j < p; ++j) xf_prev[j] = xf[j];
  }
  return true;
}

// clip_constrained.reconstruct_constrained for one stretch (one of its passes): every
// candidate x window fitted under the velocity the closing still implies, the chosen one
// written into scratch.vec, the others and the chosen's variants kept for the interval.
// False (nothing written) without a closing still or a fit.
bool reconstructConstrained(Capture& c, const ClipLevels& levels, OrientationTrack& track, FitWork& fit,
                            StretchFitC& f) {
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

// clipping.py reconstruct_clipped / _fit_stretch (moladis-1.5's fit, without the end-still
// rescale 1.6 dropped) for a stretch clip_constrained left alone: every candidate on every
// window scored on held-out rows, the simplest that predicts about as well as the best
// written, the accepted ones kept for the interval. Returns whether a model was written.
bool reconstructUnconstrained(Capture& c, const ClipLevels& levels, OrientationTrack& track, FitWork& fit,
                              StretchFitC& f) {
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

// pipeline.py's reconstruction: the merged clipped stretches; clip_constrained on those a
// still closes (every stretch twice over when there are several, so each sees the others'
// fits), reconstruct_clipped on the rest. Returns the worst written held-out residual (g).
float reconstruct(Capture& c, const ClipLevels& levels, OrientationTrack& track, FitWork& fit, bool* fell_back) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  *fell_back = false;
  g_stretch_count = 0;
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
    if (g_stretch_count == kMaxStretches) {
      *fell_back = true;  // left at the level
      continue;
    }
    StretchFitC& f = g_stretch[g_stretch_count++];
    f = StretchFitC{};
    f.start = start;
    f.end = end;
    f.winner = -1;
    f.heldout_rms = NAN;
  }
  const int passes = merged > 1 ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    for (uint32_t si = 0; si < g_stretch_count; ++si) {
      StretchFitC& f = g_stretch[si];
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
  for (uint32_t si = 0; si < g_stretch_count; ++si) {
    StretchFitC& f = g_stretch[si];
    if (f.winner < 0 && !reconstructUnconstrained(c, levels, track, fit, f)) *fell_back = true;
    if (f.winner >= 0) worst = std::max(worst, f.heldout_rms);
  }
  return worst;
}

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

// interval.py peak_interval (without the noise term): how far below / above `peak` the
// alternatives of every stretch reach, and at least UNEXPLAINED_Z x the velocity a constrained
// fit still leaves at the closing still.
void peakInterval(Capture& c, const ClipLevels& levels, OrientationTrack& track, float peak, float* down,
                  float* up) {
  *down = *up = 0.0f;
  for (uint32_t si = 0; si < g_stretch_count; ++si) {
    const StretchFitC& f = g_stretch[si];
    track.seek(f.start);
    const OrientationTrack at_start = track;
    float peaks[kMaxAlternatives];
    peaksWith(c, levels, at_start, f, peaks);
    float lo = INFINITY, hi = -INFINITY;
    for (uint32_t ai = 0; ai < f.alt_count; ++ai) {
      // The constrained fit's own result is not among its alternatives (reconstruct_clipped's is).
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


// ---------------------------------------------------------------------------------------
// clip_smooth.py (moladis-1.7): every motion run a still closes refitted at once: on each
// clipped axis of each of its stretches the missing excess is |w|^2 (measured, normalised by
// the median over clipped rows) times cubic B-splines (25 ms knots, <= 24 per axis), the one
// whose force is least curved over the stretch +- 50 ms, weighted against the velocity the
// closing still says the excess must supply (empirical Bayes over the weight), samples whose
// excess came out negative pinned. The basis is evaluated on the fly (<= 4 non-zero splines a
// row); nothing per row is stored.

constexpr double kSmoothMarginS = 0.05;     // MARGIN_S
constexpr double kKnotS = 0.025;            // KNOT_S
constexpr int kMaxCoefficients = 24;        // MAX_COEFFICIENTS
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
constexpr uint32_t kMaxSmoothFits = kMaxStretches * 3;
constexpr int kCoefTriangle = kMaxCoefficients * (kMaxCoefficients + 1) / 2;

// What the step borrows: the slot's trajectory buffer (as the 1.6 fit does; the position pass
// rewrites it afterwards) holds the pins and every fit's solutions (x0 | K, float: they are
// combined once mu is known); the stretch records, dead once the interval is computed and
// moladis-1.6's reconstruction rewritten from them, hold one fit's normal equations at a time.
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
static_assert(sizeof(SmoothWork) <= sizeof(CaptureSlot::traj), "clip_smooth's work must fit the trajectory buffer");
static_assert(sizeof(g_stretch) >= kCoefTriangle * sizeof(double),
              "one axis's normal equations must fit the stretch records they borrow");
static_assert(alignof(StretchFitC) >= alignof(double), "the stretch records hold doubles");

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

// solve_spd with 4 right-hand sides: unit-diagonal scaling, the ridge, Cholesky (the matrix
// is a sum of squares plus the ridge). `tri` is overwritten; `rhs` becomes the solution.
void solveSpd4(double* tri, int m, double rhs[kMaxCoefficients][4]) {
  double scale[kMaxCoefficients];
  for (int i = 0; i < m; ++i) scale[i] = 1.0 / sqrt(std::max(tri[i * (i + 1) / 2 + i], 1e-300));
  for (int i = 0; i < m; ++i) {
    double* row = tri + i * (i + 1) / 2;
    for (int j = 0; j <= i; ++j) row[j] *= scale[i] * scale[j];
    row[i] += kSmoothRidge;
    for (int r = 0; r < 4; ++r) rhs[i][r] *= scale[i];
  }
  for (int j = 0; j < m; ++j) {
    double* rj = tri + j * (j + 1) / 2;
    double d = rj[j];
    for (int k = 0; k < j; ++k) d -= rj[k] * rj[k];
    rj[j] = sqrt(std::max(d, 1e-300));
    for (int i = j + 1; i < m; ++i) {
      double* ri = tri + i * (i + 1) / 2;
      double v = ri[j];
      for (int k = 0; k < j; ++k) v -= ri[k] * rj[k];
      ri[j] = v / rj[j];
    }
  }
  for (int r = 0; r < 4; ++r) {
    for (int i = 0; i < m; ++i) {
      const double* ri = tri + i * (i + 1) / 2;
      double v = rhs[i][r];
      for (int k = 0; k < i; ++k) v -= ri[k] * rhs[k][r];
      rhs[i][r] = v / ri[i];
    }
    for (int i = m - 1; i >= 0; --i) {
      double v = rhs[i][r];
      for (int k = i + 1; k < m; ++k) v -= tri[k * (k + 1) / 2 + i] * rhs[k][r];
      rhs[i][r] = v / tri[i * (i + 1) / 2 + i];
    }
  }
  for (int i = 0; i < m; ++i) {
    for (int r = 0; r < 4; ++r) rhs[i][r] *= scale[i];
  }
}

// 3 x 3 Gaussian elimination with partial pivoting (numpy.linalg.solve / slogdet): x = a^-1 b,
// returns log |det a|.
double solve3(double a[3][3], double b[3], double x[3]) {
  double det = 1.0;
  for (int col = 0; col < 3; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 3; ++r) {
      if (fabs(a[r][col]) > fabs(a[pivot][col])) pivot = r;
    }
    if (pivot != col) {
      for (int j = 0; j < 3; ++j) std::swap(a[col][j], a[pivot][j]);
      std::swap(b[col], b[pivot]);
    }
    det *= a[col][col];
    for (int r = col + 1; r < 3; ++r) {
      const double factor = a[r][col] / a[col][col];
      for (int j = col; j < 3; ++j) a[r][j] -= factor * a[col][j];
      b[r] -= factor * b[col];
    }
  }
  for (int i = 2; i >= 0; --i) {
    double v = b[i];
    for (int j = i + 1; j < 3; ++j) v -= a[i][j] * x[j];
    x[i] = v / a[i][i];
  }
  return log(fabs(det));
}

// choose_weight: the weight under which d0 ~ N(0, DRIFT^2 (I + w M)) is most probable.
double chooseWeight(const double coupling[3][3], const double d0[3]) {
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

// fit_run + the write-back of reconstruct_smooth for the motion run [p, q] (a still at q + 1)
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
      solveSpd4(tri, f.m, rhs);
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
void rewriteReconstruction(Capture& c, const ClipLevels& levels, OrientationTrack& track) {
  PipelineScratch& s = c.s();
  for (uint32_t i = 0; i < c.n(); ++i) rawAccel(c, i, s.vec[i]);
  for (uint32_t si = 0; si < g_stretch_count; ++si) {
    const StretchFitC& f = g_stretch[si];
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

struct CoefNormal {
  double tri[kCoefTriangle];
};

// reconstruct_smooth: scratch.vec (moladis-1.6's reconstruction) with every motion run that a
// still closes refitted; returns how many runs were. Borrows the slot's trajectory buffer and
// the stretch records (see SmoothWork).
uint32_t reconstructSmooth(Capture& c, const ClipLevels& levels, OrientationTrack& track, CaptureSlot& slot,
                           const SmoothStretch* stretches, uint32_t stretch_count) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  SmoothWork& work = *new (static_cast<void*>(slot.traj)) SmoothWork;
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
  double* tri = (new (static_cast<void*>(g_stretch)) CoefNormal)->tri;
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

// Gravity removal, zupt_velocity, integrate_position and release_metrics on scratch.vec
// (the accelerometer, g, sensor frame; the velocity, m/s, on return), writing the slot's
// trajectory (zeroed first).
struct PeakMetrics {
  float peak;
  uint32_t index;
  float height_m;
  float time_s;
};

PeakMetrics integrateTrajectory(Capture& c, CaptureSlot& slot, OrientationTrack& track, uint32_t stride) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  memset(slot.traj, 0, sizeof slot.traj);
  auto span_s = [&](uint32_t a, uint32_t b) {
    uint32_t us = 0;
    for (uint32_t k = a + 1; k <= b; ++k) us += slot.raw[k].dt_us;
    return static_cast<float>(us) * 1e-6f;
  };
  // Gravity removal in the earth frame.
  track.reset();
  for (uint32_t i = 0; i < n; ++i) {
    if (i > 0) track.advance();
    float m[9];
    qMatrix(track.smoothed(), m);
    const float* f = s.vec[i];
    float e[3];
    for (int r = 0; r < 3; ++r) e[r] = m[r * 3] * f[0] + m[r * 3 + 1] * f[1] + m[r * 3 + 2] * f[2];
    e[2] -= 1.0f;
    for (int r = 0; r < 3; ++r) s.vec[i][r] = kG0 * e[r];
  }

  // integration.py zupt_velocity. First the trapezoid increments, in place from the back.
  for (uint32_t i = n - 1; i >= 1; --i) {
    const float h_s = 0.5f * c.dtS(i);
    for (int a = 0; a < 3; ++a) s.vec[i][a] = (s.vec[i][a] + s.vec[i - 1][a]) * h_s;
  }
  s.vec[0][0] = s.vec[0][1] = s.vec[0][2] = 0.0f;
  // Then each motion stretch from zero at the still sample before it, its left-over
  // velocity at the still sample after it removed linearly in time.
  {
    uint32_t i = 0;
    while (i < n) {
      if (bitGet(s.still, i)) {
        ++i;
        continue;
      }
      const uint32_t start = i;
      uint32_t end = i;
      while (end + 1 < n && !bitGet(s.still, end + 1)) ++end;
      const uint32_t anchor = start == 0 ? 0 : start - 1;
      const uint32_t stop = end + 1 < n ? end + 1 : n - 1;
      float v[3] = {0.0f, 0.0f, 0.0f};
      for (uint32_t k = anchor + 1; k <= stop; ++k) {
        for (int a = 0; a < 3; ++a) {
          v[a] += s.vec[k][a];
          s.vec[k][a] = v[a];
        }
      }
      if (end + 1 < n && stop > anchor) {
        const float total_s = span_s(anchor, stop);
        float t = 0.0f;
        for (uint32_t k = anchor + 1; k <= stop; ++k) {
          t += c.dtS(k);
          const float frac = t / total_s;
          for (int a = 0; a < 3; ++a) s.vec[k][a] -= frac * v[a];
        }
        s.vec[stop][0] = s.vec[stop][1] = s.vec[stop][2] = 0.0f;
      }
      i = end + 1;
    }
    for (uint32_t k = 0; k < n; ++k) {
      if (bitGet(s.still, k)) s.vec[k][0] = s.vec[k][1] = s.vec[k][2] = 0.0f;
    }
  }

  // Position, speed, peak, trajectory.
  float pos[3] = {0.0f, 0.0f, 0.0f};
  float peak = -1.0f;
  uint32_t peak_index = 0;
  float peak_height = 0.0f;
  float time_s = 0.0f, peak_time_s = 0.0f;
  auto clampI16 = [](float v) -> int16_t {
    const float r = roundf(v);
    if (r > 32767.0f) return 32767;
    if (r < -32768.0f) return -32768;
    return static_cast<int16_t>(r);
  };
  for (uint32_t i = 0; i < n; ++i) {
    if (i > 0) {
      const float h_s = 0.5f * c.dtS(i);
      time_s += c.dtS(i);
      for (int a = 0; a < 3; ++a) pos[a] += (s.vec[i][a] + s.vec[i - 1][a]) * h_s;
    }
    const float speed = norm3(s.vec[i]);
    if (speed > peak) {
      peak = speed;
      peak_index = i;
      peak_height = pos[2];
      peak_time_s = time_s;
    }
    if (i % stride == 0 && i / stride < slot.traj_count) {
      frame_spec::TrajectorySample& t = slot.traj[i / stride];
      for (int a = 0; a < 3; ++a) {
        t.position_mm[a] = clampI16(pos[a] * 1000.0f);
        t.velocity_mmps[a] = clampI16(s.vec[i][a] * 1000.0f);
      }
      const float mmps = roundf(speed * 1000.0f);
      t.speed_mmps = mmps > 65535.0f ? 65535 : static_cast<uint16_t>(mmps);
    }
  }
  return PeakMetrics{peak, peak_index, peak_height, peak_time_s};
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
      {kFlagMagDisturbed, "mag_disturbed"},        {kFlagAccelClipped, "accel_clipped"},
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
  Capture c(slot, scratch);
  PipelineScratch& s = scratch;
  uint16_t flags = 0;

  // Median step (np.median of dt with dt[0] = dt[1]), using vec as a temporary.
  {
    uint16_t* tmp = reinterpret_cast<uint16_t*>(&s.vec[0][0]);
    for (uint32_t k = 0; k < n; ++k) tmp[k] = static_cast<uint16_t>(c.dtUs(k));
    std::nth_element(tmp, tmp + n / 2, tmp + n);
    float median = static_cast<float>(tmp[n / 2]);
    if (n % 2 == 0) {
      const uint16_t below = *std::max_element(tmp, tmp + n / 2);
      median = 0.5f * (median + static_cast<float>(below));
    }
    c.period_s = median * 1e-6f;
  }

  // Smallest step between distinct readings per accelerometer axis: one count, scaled,
  // unless the capture never moved that axis by exactly one count. vec is the temporary.
  float lsb_g[3];
  {
    int16_t* tmp = reinterpret_cast<int16_t*>(&s.vec[0][0]);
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
  const ClipLevels clip = detectClipping(c, static_cast<float>(h.accel_range_g), lsb_g);

  detectStationary(c);
  if (!collectRuns(c)) s.run_count = 0;  // cannot happen in 6 s (see kMaxStillRuns)
  // Time from sample a to sample b, s.
  auto span_s = [&](uint32_t a, uint32_t b) {
    uint32_t us = 0;
    for (uint32_t k = a + 1; k <= b; ++k) us += slot.raw[k].dt_us;
    return static_cast<float>(us) * 1e-6f;
  };
  const bool has_start = s.run_count > 0 && s.runs[0].start == 0 &&
                         span_s(0, s.runs[0].end) >= kMinStillStartS;
  const bool has_end = s.run_count > 0 && s.runs[s.run_count - 1].end == n - 1 &&
                       span_s(s.runs[s.run_count - 1].start, n - 1) >= kMinStillEndS;
  if (!has_start) flags |= kFlagNoStillStart;
  if (!has_end) flags |= kFlagNoStillEnd;

  // Opening still: gyroscope bias, tilt and heading.
  const uint32_t first_end = has_start
                                 ? static_cast<uint32_t>(s.runs[0].end) + 1
                                 : std::max<uint32_t>(2, static_cast<uint32_t>(0.1f / c.period_s));
  float accel_mean[3] = {0.0f, 0.0f, 0.0f}, gyro_mean[3] = {0.0f, 0.0f, 0.0f},
        mag_mean[3] = {0.0f, 0.0f, 0.0f};
  for (uint32_t i = 0; i < first_end && i < n; ++i) {
    CalibratedSample cs;
    c.calibrated(i, &cs);
    for (int a = 0; a < 3; ++a) {
      accel_mean[a] += s.vec[i][a];
      gyro_mean[a] += cs.gyro_dps[a];
      mag_mean[a] += cs.mag_uT[a];
    }
  }
  const float first_count = static_cast<float>(std::min(first_end, n));
  for (int a = 0; a < 3; ++a) {
    accel_mean[a] /= first_count;
    gyro_mean[a] /= first_count;
    mag_mean[a] /= first_count;
    c.gyro_bias_dps[a] = has_start ? gyro_mean[a] : 0.0f;
  }
  bool use_mag = h.hasMag();
  if (use_mag) {
    const float ref = norm3(mag_mean);
    bool disturbed = !(ref >= kMagFieldMinUt && ref <= kMagFieldMaxUt);
    for (uint32_t i = 0; i < n && !disturbed; ++i) {
      CalibratedSample cs;
      c.calibrated(i, &cs);
      disturbed = fabsf(norm3(cs.mag_uT) - ref) > kMagDeviation * ref;
    }
    if (disturbed) {
      flags |= kFlagMagDisturbed;
      use_mag = false;
    }
  }
  c.q0 = initialOrientation(accel_mean, use_mag ? mag_mean : nullptr);

  // Tilt corrections only from still runs when the capture opens still (as the server).
  const uint32_t smooth_runs = has_start ? s.run_count : 0;
  computeCorrections(c, s.vec, s.runs, smooth_runs);
  OrientationTrack track(c, s.runs, smooth_runs);

  // Sensor noise on the opening still (interval.py noise_half_width_mps), before any
  // sample is reconstructed.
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
  const float noise_mps = kNoiseZ * noise_sigma_g * kG0 *
                          sqrtf(static_cast<float>(moving_count) * c.period_s * c.period_s);

  float clipped_ms = 0.0f;
  bool fell_back = false;
  float worst = 0.0f;
  g_stretch_count = 0;
  if (clip.any) {
    worst = reconstruct(c, clip, track, fitWorkIn(slot), &fell_back);
    memset(slot.traj, 0, sizeof slot.traj);  // the fit's accumulators are done with
    for (uint32_t i = 0; i < n; ++i) {
      if (anyClipped(s, i)) clipped_ms += c.dtS(i) * 1e3f;
    }
    flags |= kFlagAccelClipped;
  }

  PeakMetrics result = integrateTrajectory(c, slot, track, stride);
  float down = 0.0f, up = 0.0f;
  if (clip.any) peakInterval(c, clip, track, result.peak, &down, &up);
  float low = std::max(0.0f, result.peak - down - noise_mps), high = result.peak + up + noise_mps;
  bool reconstructed = false;
  for (uint32_t si = 0; si < g_stretch_count; ++si) {
    reconstructed = reconstructed || g_stretch[si].winner >= 0;
  }
  if (clip.any) {
    // moladis-1.7: the number is the smoothest excess's (clip_smooth); the range is 1.6's
    // widened to include it. The stretch records are done with after the rewrite.
    SmoothStretch stretches[kMaxStretches];
    const uint32_t stretch_count = g_stretch_count;
    for (uint32_t si = 0; si < stretch_count; ++si) stretches[si] = SmoothStretch{g_stretch[si].start, g_stretch[si].end};
    if (smoothApplies(c, stretches, stretch_count)) {
      rewriteReconstruction(c, clip, track);
      g_stretch_count = 0;  // their bytes hold the smooth fit's normal equations from here
      const uint32_t refitted = reconstructSmooth(c, clip, track, slot, stretches, stretch_count);
      // The trajectory buffer was borrowed: integrated again (the same numbers if nothing was
      // refitted, as scratch.vec is 1.6's reconstruction again).
      result = integrateTrajectory(c, slot, track, stride);
      if (refitted > 0) {
        low = std::min(low, result.peak);
        high = std::max(high, result.peak);
      }
    }
  }
  const float peak = result.peak;
  // pipeline.py: nothing predicted the held-out samples, or the range is too wide to act on.
  if (clip.any && (fell_back || worst > kPoorFitRmsG || high - low > kPoorWidth * std::max(peak, 1e-9f))) {
    flags |= kFlagClipFitPoor;
  }
  intervalCalibrate(peak, intervalClippedAxes(clip.level_g), /*highg_fused=*/false, &low, &high);  // issue 22 (i22): interval by class, interval_calibration.cpp
  slot.summary.peak_speed_low_mps = low;
  slot.summary.peak_speed_high_mps = high;
  slot.summary.peak_speed_reconstructed = reconstructed;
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
