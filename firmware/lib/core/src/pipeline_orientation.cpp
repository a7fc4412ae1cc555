// orientation.py: initial_orientation, tilt_correction, the corrections of
// smooth_orientation, and pipeline.py's opening still.
#include "moladis/core/pipeline/orientation.h"

#include <math.h>

#include <algorithm>

namespace moladis {
namespace core {
namespace pipeline {

namespace {

constexpr float kMagFieldMinUt = 20.0f;   // pipeline.py MAG_FIELD_RANGE_UT
constexpr float kMagFieldMaxUt = 75.0f;
constexpr float kMagDeviation = 0.15f;    // MAG_DEVIATION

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

}  // namespace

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

uint32_t openingStill(Capture& c, bool has_start, bool* mag_disturbed) {
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  *mag_disturbed = false;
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
  bool use_mag = c.slot().header.hasMag();
  if (use_mag) {
    const float ref = norm3(mag_mean);
    bool disturbed = !(ref >= kMagFieldMinUt && ref <= kMagFieldMaxUt);
    for (uint32_t i = 0; i < n && !disturbed; ++i) {
      CalibratedSample cs;
      c.calibrated(i, &cs);
      disturbed = fabsf(norm3(cs.mag_uT) - ref) > kMagDeviation * ref;
    }
    if (disturbed) {
      *mag_disturbed = true;
      use_mag = false;
    }
  }
  c.q0 = initialOrientation(accel_mean, use_mag ? mag_mean : nullptr);
  return first_end;
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
