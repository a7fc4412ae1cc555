// integration.py earth_accel_mps2, zupt_velocity, integrate_position; release_metrics.
#include "moladis/core/pipeline/integration.h"

#include <math.h>
#include <string.h>

namespace moladis {
namespace core {
namespace pipeline {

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

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
