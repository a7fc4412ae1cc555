// Continuous mode's plumbing (issue 20 point 1): the IMU runs all the time into a ring buffer,
// the gyroscope bias is learnt whenever the wrist is still for about a second (the shape of x-io
// Fusion's FusionOffset), orientation is tracked on every sample, and a throw detector -- any
// class behind ThrowDetector, written elsewhere -- turns the stream into capture windows that are
// copied out of the ring. The ring's storage is the caller's: in continuous mode the device lends
// it the second capture slot's sample array (capture_store.h), so it costs no RAM of its own.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/core/capture_store.h"
#include "moladis/core/sensor.h"

namespace moladis {
namespace core {

// The last `capacity` samples, addressed by their absolute index since start().
class SampleRing {
 public:
  void attach(PackedSample* storage, uint32_t capacity);
  void push(const PackedSample& s);
  uint32_t capacity() const { return capacity_; }
  uint32_t total() const { return total_; }            // samples pushed since attach
  uint32_t oldestIndex() const { return total_ > capacity_ ? total_ - capacity_ : 0; }
  bool holds(uint32_t index) const { return index >= oldestIndex() && index < total_; }
  // Copies samples [first, first + count) out; false when any of them is no longer held.
  bool copy(uint32_t first, uint32_t count, PackedSample* out) const;

 private:
  PackedSample* buf_ = nullptr;
  uint32_t capacity_ = 0;
  uint32_t total_ = 0;
};

struct StillBiasSettings {
  float still_rate_dps;           // every axis under this (raw, minus the current bias) counts as still
  float still_accel_g;            // and |accel| within this of 1 g
  float still_seconds;            // this long in a row before the bias is updated
  float gain;                     // per-sample low-pass weight of the running bias while still
};
extern const StillBiasSettings kDefaultStillBiasSettings;  // 3 dps, 0.1 g, 1 s, 1/128

// Gyroscope bias learnt while still, in counts; still() says whether the wrist is still now.
class StillBias {
 public:
  void begin(const SensorConfig& sensor, const StillBiasSettings& settings = kDefaultStillBiasSettings);
  void update(const int16_t gyro[3], const int16_t accel[3]);
  const float* biasCounts() const { return bias_; }
  bool still() const { return still_samples_ >= still_needed_; }
  uint32_t updates() const { return updates_; }   // samples at which the bias moved

 private:
  StillBiasSettings settings_ = kDefaultStillBiasSettings;
  float dps_per_count_ = 0.07f;
  float g_per_count_ = 0.000732f;
  uint32_t still_needed_ = 476;
  uint32_t still_samples_ = 0;
  uint32_t updates_ = 0;
  float bias_[3] = {0, 0, 0};
};

// Orientation of the sensor, integrated from the bias-corrected rate on every sample, with a
// small pull toward gravity while still so tilt does not drift (heading is free). w, x, y, z.
class OrientationTracker {
 public:
  void begin(const SensorConfig& sensor);
  void update(const int16_t gyro[3], const int16_t accel[3], const float bias_counts[3], float dt_s, bool still);
  const float* quaternion() const { return q_; }

 private:
  float dps_per_count_ = 0.07f;
  float q_[4] = {1, 0, 0, 0};
};

// A capture window in ring indices: [first, last], with the release the detector saw.
struct CaptureWindow {
  uint32_t first;
  uint32_t last;
  uint32_t release;
};

// What a throw detector implements (the detector itself is issue 20 point 1's other half, in
// detect*.{h,cpp}); the plumbing calls onSample once per sample, in order.
class ThrowDetector {
 public:
  // `index` is the sample's absolute ring index; true with *out filled when a window closed.
  virtual bool onSample(const PackedSample& sample, uint32_t index, CaptureWindow* out) = 0;

 protected:
  ~ThrowDetector() = default;
};

// Ring + bias + orientation + detector. Windows come out through takeWindow(), copied from the
// ring before they are overwritten; one the caller cannot take in time is counted as missed.
class ContinuousSampler {
 public:
  void begin(const SensorConfig& sensor, PackedSample* ring_storage, uint32_t ring_capacity, ThrowDetector* detector);
  // One IMU sample (counts, dt since the previous sample in us).
  void onSample(const PackedSample& sample);
  // The oldest pending window, copied into out (at most max samples); false when none is pending.
  // `count` gets the samples copied.
  bool takeWindow(PackedSample* out, uint32_t max, uint32_t* count, CaptureWindow* window);
  uint32_t windowsMissed() const { return missed_; }
  const StillBias& bias() const { return bias_; }
  const OrientationTracker& orientation() const { return orientation_; }
  const SampleRing& ring() const { return ring_; }

 private:
  SampleRing ring_;
  StillBias bias_;
  OrientationTracker orientation_;
  ThrowDetector* detector_ = nullptr;
  CaptureWindow pending_[4] = {};
  uint8_t pending_count_ = 0;
  uint32_t missed_ = 0;
};

}  // namespace core
}  // namespace moladis
