// Synthetic IMU streams for the detector's tests (detect_test.cpp) and the device's
// (device_defer_test.cpp): rotation about z at a rate(t), gravity on z, LSM9DS1 counts.
#pragma once

#include <math.h>

#include <vector>

#include "moladis/core/detect.h"
#include "moladis/core/sensor.h"

namespace moladis {
namespace testing {

using core::DetectWindow;
using core::ImuReading;
using core::kDefaultDetectSettings;

static const core::SensorConfig& kSensor = core::kLsm9ds1_16g;

struct Stream {
  std::vector<ImuReading> r;
  uint32_t period_us = 2101;
  // `seconds` of rotation about z at rate(t) dps with the sensor `radius_m` out, gravity on z.
  template <typename Rate>
  void add(double seconds, double radius_m, Rate rate) {
    const double g_lsb = kSensor.accel_scale_ng * 1e-9, w_lsb = kSensor.gyro_scale_udps * 1e-6;
    const uint32_t n = static_cast<uint32_t>(lround(seconds * 476.0));
    for (uint32_t i = 0; i < n; ++i) {
      const double t = i / 476.0;
      const double w = rate(t) * M_PI / 180.0;
      const double wdot = (rate(t + 1e-4) - rate(t - 1e-4)) / 2e-4 * M_PI / 180.0;
      ImuReading x = {};
      x.timestamp_us = static_cast<uint32_t>(r.size()) * period_us;
      const double ax = -radius_m * w * w / 9.80665, ay = radius_m * wdot / 9.80665;
      const double clip = kSensor.accel_clip_counts;
      x.accel[0] = static_cast<int16_t>(fmax(-clip, fmin(clip, lround(ax / g_lsb))));
      x.accel[1] = static_cast<int16_t>(fmax(-clip, fmin(clip, lround(ay / g_lsb))));
      x.accel[2] = static_cast<int16_t>(lround(1.0 / g_lsb));
      x.gyro[2] = static_cast<int16_t>(lround(rate(t) / w_lsb));
      r.push_back(x);
    }
  }
  void still(double seconds) {
    add(seconds, 0.0, [](double) { return 0.0; });
  }
  // A turn that rises to `peak_dps` over `seconds` (a throw's turn and delivery, one sense).
  void turn(double seconds, double peak_dps, double radius_m) {
    add(seconds, radius_m, [=](double t) {
      const double u = t / seconds;
      return u <= 0 || u >= 1 ? 0.0 : peak_dps * pow(sin(M_PI * u), 2.0) * (0.4 + 0.6 * u);
    });
  }
  // The windows cut; a reach candidate (reach_defer) goes to *candidates, not the result.
  std::vector<DetectWindow> detect(const core::DetectSettings& settings = kDefaultDetectSettings,
                                   std::vector<DetectWindow>* candidates = nullptr) const {
    core::ThrowDetector d(settings, kSensor);
    std::vector<DetectWindow> out;
    DetectWindow w;
    for (const ImuReading& x : r) {
      if (!d.push(x, &w)) continue;
      if (!w.candidate) {
        out.push_back(w);
      } else if (candidates != nullptr) {
        candidates->push_back(w);
      }
    }
    if (d.finish(&w)) out.push_back(w);
    return out;
  }
};

// The deferred choice (machine.py, reach_defer): still, swinging, the turn, `walk_s` of walking
// off, then a still (none when walk_s is long).
inline Stream lateStill(double walk_s) {
  Stream s;
  s.still(2.0);
  s.add(2.5, 0.3, [](double t) { return 150.0 * sin(2 * M_PI * 0.6 * t); });  // swinging, < 250 dps mean
  s.turn(1.5, 1000.0, 0.9);
  s.add(walk_s, 0.3, [](double t) { return 100.0 * sin(2 * M_PI * 0.9 * t); });
  s.still(3.0);
  return s;
}

}  // namespace testing
}  // namespace moladis
