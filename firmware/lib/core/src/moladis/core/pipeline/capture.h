// The capture as every stage sees it: the held slot's counts, calibrated on the fly (nothing
// per sample is stored but PipelineScratch), its time steps in integer microseconds, the
// gyroscope with the opening still's bias removed, and the bit arrays the stages share.
// Inline: read for every sample of every pass.
#pragma once

#include <math.h>
#include <stdint.h>

#include "moladis/core/calibration.h"
#include "moladis/core/capture_store.h"
#include "moladis/core/pipeline.h"
#include "moladis/core/pipeline/quaternion.h"

namespace moladis {
namespace core {
namespace pipeline {

constexpr float kG0 = 9.80665f;            // STANDARD_GRAVITY_MPS2
constexpr float kDegToRad = 0.017453292519943295f;

inline bool bitGet(const uint8_t* bits, uint32_t i) { return (bits[i >> 3] >> (i & 7)) & 1u; }
inline void bitSet(uint8_t* bits, uint32_t i, bool v) {
  if (v) {
    bits[i >> 3] = static_cast<uint8_t>(bits[i >> 3] | (1u << (i & 7)));
  } else {
    bits[i >> 3] = static_cast<uint8_t>(bits[i >> 3] & ~(1u << (i & 7)));
  }
}

// Integer-round like Python's round() (half to even), for window lengths in samples.
inline int32_t pyRound(float v) { return static_cast<int32_t>(lrintf(v)); }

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

// The raw (calibrated, unreconstructed) accelerometer reading.
inline void rawAccel(const Capture& c, uint32_t k, float out[3]) {
  CalibratedSample cs;
  c.calibrated(k, &cs);
  for (int a = 0; a < 3; ++a) out[a] = cs.accel_g[a];
}

inline float signOf(float v) { return v > 0.0f ? 1.0f : (v < 0.0f ? -1.0f : 0.0f); }

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
