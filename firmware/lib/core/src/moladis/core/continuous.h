// Continuous mode (issue 20 point 1): the IMU runs all the time into a ring buffer, the
// gyroscope bias is learnt whenever the wrist is still for about a second (the shape of x-io
// Fusion's FusionOffset), orientation is tracked on every sample, and the throw detector
// (detect.h, the one detector) cuts the stream into capture windows that are copied out of the
// ring. The ring's storage is the caller's: the device lends it the second capture slot's sample
// array and the part of its trajectory array this sampler does not sit in (device_continuous.cpp),
// so continuous mode costs no RAM of its own.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/core/capture_store.h"
#include "moladis/core/detect.h"
#include "moladis/core/ports.h"
#include "moladis/core/sensor.h"

namespace moladis {
namespace core {

// The last `capacity` samples, addressed by their absolute index since attach(). The storage
// may be two pieces: `first` samples, then `extra_samples` more as bytes (copied with memcpy, so
// they need no alignment: the device's second piece is the tail of a trajectory array).
class SampleRing {
 public:
  void attach(PackedSample* storage, uint32_t capacity) { attach(storage, capacity, nullptr, 0); }
  void attach(PackedSample* first, uint32_t first_count, uint8_t* extra, uint32_t extra_samples);
  void push(const PackedSample& s);
  uint32_t capacity() const { return capacity_; }
  uint32_t total() const { return total_; }            // samples pushed since attach
  uint32_t oldestIndex() const { return total_ > capacity_ ? total_ - capacity_ : 0; }
  bool holds(uint32_t index) const { return index >= oldestIndex() && index < total_; }
  // Copies samples [first, first + count) out; false when any of them is no longer held.
  bool copy(uint32_t first, uint32_t count, PackedSample* out) const;

 private:
  PackedSample* buf_ = nullptr;
  uint32_t first_ = 0;
  uint8_t* extra_ = nullptr;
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

// A step between two samples above this is a gap in the stream (the FIFO overflowed while the
// device was busy: processing a throw, a flash erase): the detector starts over after it, so no
// window spans a gap. 50 ms is 24 samples at 476 Hz; the LSM9DS1's FIFO holds 67 ms.
constexpr uint32_t kStreamGapUs = 50000;

// Ring + bias + orientation + the detector, one call per IMU reading. A window the detector cuts
// is returned in ring indices and must be copied out (copyWindow) before the ring overwrites its
// start: the caller does it before the next reading.
class ContinuousSampler {
 public:
  ContinuousSampler(const SensorConfig& sensor, const DetectSettings& settings = kDefaultDetectSettings);
  // The ring's storage (SampleRing::attach); the ring must hold a whole window when it is cut:
  // ringSamplesNeeded() samples.
  void attachRing(PackedSample* first, uint32_t first_count, uint8_t* extra, uint32_t extra_samples);
  static constexpr uint32_t ringSamplesNeeded() { return kCaptureSamples + kDetectLookahead + 1; }

  // One reading; true when the detector cut a window (*out, its start and end in ring indices).
  bool onReading(const ImuReading& r, DetectWindow* out);
  // Copies the window's samples (<= kCaptureSamples of them) packed and forward into out;
  // false when the ring no longer holds its start.
  bool copyWindow(const DetectWindow& w, PackedSample* out) const;
  // The last window onReading() cut, copied again (an end-anchored window's samples back in
  // forward order after its reversed pipeline run: exact, where reversing twice would turn a
  // gyro count of -32768 into -32767); false when there is none or the ring lost its start.
  bool copyLastWindow(PackedSample* out) const;
  // Microseconds from ring sample `ring_index` to the newest one (the sum of the steps between):
  // a window's start time is the newest reading's time minus this.
  uint32_t microsSince(uint32_t ring_index) const;

  uint32_t gaps() const { return gaps_; }          // detector restarts after a gap
  const StillBias& bias() const { return bias_; }
  const OrientationTracker& orientation() const { return orientation_; }
  const SampleRing& ring() const { return ring_; }
  const ThrowDetector& detector() const { return detector_; }

 private:
  SampleRing ring_;
  StillBias bias_;
  OrientationTracker orientation_;
  ThrowDetector detector_;
  uint32_t detector_base_ = 0;    // ring index of the detector's sample 0
  bool have_last_ = false;
  uint32_t last_timestamp_us_ = 0;
  uint32_t gaps_ = 0;
  DetectWindow last_window_ = {};
  bool have_last_window_ = false;
  const SensorConfig& sensor_;
};

}  // namespace core
}  // namespace moladis
