// orientation.py (+ quaternion.integrate_gyro): the opening still's gyroscope bias, tilt and
// heading; the orientation track, the gyroscope integrated one sample at a time and re-levelled
// at every later still period (smooth_orientation), recomputed in each pass instead of stored.
#pragma once

#include <stdint.h>

#include "moladis/core/pipeline.h"
#include "moladis/core/pipeline/capture.h"
#include "moladis/core/pipeline/profile.h"
#include "moladis/core/pipeline/quaternion.h"

namespace moladis {
namespace core {
namespace pipeline {

// Orientation track: integrate_gyro + smooth_orientation, one sample at a time, so no
// per-sample quaternion array is needed (it would take 45 KB). Inline: every pass steps it.
class OrientationTrack {
 public:
  OrientationTrack(const Capture& c, const StillRun* runs, uint32_t run_count)
      : c_(c), runs_(runs), run_count_(run_count) {
    reset();
    mark_ = Mark{k_, q_raw_, turned_, {prev_w_[0], prev_w_[1], prev_w_[2]}};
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

  // A seek back restarts from the sample the last seek back went to, when that is not past
  // `k`, instead of from sample 0: the stages go back to a stretch's window again and again,
  // and integrating a forward window's 2,000 samples up to its clip each time was millions of
  // instructions. The state there is the one the same steps from 0 reached, so every
  // orientation is bit for bit the same.
  void seek(uint32_t k) {
    MOLADIS_STAGE(kTrackSeek);
    if (k >= k_) {
      while (k_ < k) advance();
      return;
    }
    if (mark_.k <= k) {
      k_ = mark_.k;
      q_raw_ = mark_.q_raw;
      turned_ = mark_.turned;
      for (int i = 0; i < 3; ++i) prev_w_[i] = mark_.prev_w[i];
    } else {
      reset();
    }
    while (k_ < k) advance();
    mark_ = Mark{k_, q_raw_, turned_, {prev_w_[0], prev_w_[1], prev_w_[2]}};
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
  struct Mark {
    uint32_t k;
    Quat q_raw;
    float turned;
    float prev_w[3];
  } mark_;  // the track at the last seek back's sample
};

// The corrections of smooth_orientation, computed once along the raw track: at every still
// run after the first, the tilt error its mean acceleration reveals (accel_g: the calibrated
// accelerometer, g, sensor frame).
void computeCorrections(const Capture& c, const float (*accel_g)[3], StillRun* runs, uint32_t run_count);

// The opening still (pipeline.py, orientation.initial_orientation): its window [0, returned
// end), the gyroscope bias (c.gyro_bias_dps, when `has_start`) and the initial orientation
// (c.q0) from scratch.vec (calibrated accelerometer, g) and the magnetometer, unless that is
// disturbed (*mag_disturbed).
uint32_t openingStill(Capture& c, bool has_start, bool* mag_disturbed);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
