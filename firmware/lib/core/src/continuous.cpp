#include "moladis/core/continuous.h"

#include <math.h>
#include <string.h>

namespace moladis {
namespace core {

const StillBiasSettings kDefaultStillBiasSettings = {3.0f, 0.1f, 1.0f, 1.0f / 128.0f};

void SampleRing::attach(PackedSample* first, uint32_t first_count, uint8_t* extra, uint32_t extra_samples) {
  buf_ = first;
  first_ = first_count;
  extra_ = extra;
  capacity_ = first_count + (extra != nullptr ? extra_samples : 0);
  total_ = 0;
}

void SampleRing::push(const PackedSample& s) {
  if (capacity_ == 0) return;
  const uint32_t at = total_ % capacity_;
  if (at < first_) {
    buf_[at] = s;
  } else {
    memcpy(extra_ + (at - first_) * sizeof(PackedSample), &s, sizeof s);
  }
  ++total_;
}

bool SampleRing::copy(uint32_t first, uint32_t count, PackedSample* out) const {
  if (count == 0) return true;
  if (!holds(first) || !holds(first + count - 1)) return false;
  for (uint32_t i = 0; i < count; ++i) {
    const uint32_t at = (first + i) % capacity_;
    if (at < first_) {
      out[i] = buf_[at];
    } else {
      memcpy(&out[i], extra_ + (at - first_) * sizeof(PackedSample), sizeof out[i]);
    }
  }
  return true;
}

void StillBias::begin(const SensorConfig& sensor, const StillBiasSettings& settings) {
  settings_ = settings;
  dps_per_count_ = sensor.gyro_scale_udps * 1e-6f;
  g_per_count_ = sensor.accel_scale_ng * 1e-9f;
  still_needed_ = static_cast<uint32_t>(settings.still_seconds * (sensor.odr_mhz / 1000.0f) + 0.5f);
  still_samples_ = 0;
  updates_ = 0;
  for (float& b : bias_) b = 0.0f;
}

void StillBias::update(const int16_t gyro[3], const int16_t accel[3]) {
  bool calm = true;
  for (int i = 0; i < 3; ++i) {
    if (fabsf((gyro[i] - bias_[i]) * dps_per_count_) > settings_.still_rate_dps) calm = false;
  }
  float a2 = 0.0f;
  for (int i = 0; i < 3; ++i) a2 += (accel[i] * g_per_count_) * (accel[i] * g_per_count_);
  if (fabsf(sqrtf(a2) - 1.0f) > settings_.still_accel_g) calm = false;
  if (!calm) {
    still_samples_ = 0;
    return;
  }
  if (still_samples_ < still_needed_) ++still_samples_;
  if (still_samples_ < still_needed_) return;
  for (int i = 0; i < 3; ++i) bias_[i] += settings_.gain * (gyro[i] - bias_[i]);
  ++updates_;
}

void OrientationTracker::begin(const SensorConfig& sensor) {
  dps_per_count_ = sensor.gyro_scale_udps * 1e-6f;
  q_[0] = 1.0f;
  q_[1] = q_[2] = q_[3] = 0.0f;
}

void OrientationTracker::update(const int16_t gyro[3], const int16_t accel[3], const float bias[3], float dt_s,
                                bool still) {
  constexpr float kDegToRad = 3.14159265f / 180.0f;
  float w[3];
  for (int i = 0; i < 3; ++i) w[i] = (gyro[i] - bias[i]) * dps_per_count_ * kDegToRad;
  if (still) {
    // Pull tilt toward the measured gravity: the error between the sensor-frame "up" this
    // orientation predicts and the accelerometer's, fed back as a small rate (Mahony's P term).
    const float* q = q_;
    const float vx = 2.0f * (q[1] * q[3] - q[0] * q[2]);
    const float vy = 2.0f * (q[0] * q[1] + q[2] * q[3]);
    const float vz = q[0] * q[0] - q[1] * q[1] - q[2] * q[2] + q[3] * q[3];
    const float n = sqrtf(static_cast<float>(accel[0]) * accel[0] + static_cast<float>(accel[1]) * accel[1] +
                          static_cast<float>(accel[2]) * accel[2]);
    if (n > 0.0f) {
      const float ax = accel[0] / n, ay = accel[1] / n, az = accel[2] / n;
      constexpr float kPull = 2.0f;  // 1/s
      w[0] += kPull * (ay * vz - az * vy);
      w[1] += kPull * (az * vx - ax * vz);
      w[2] += kPull * (ax * vy - ay * vx);
    }
  }
  float* q = q_;
  const float h = 0.5f * dt_s;
  const float dq[4] = {-q[1] * w[0] - q[2] * w[1] - q[3] * w[2], q[0] * w[0] + q[2] * w[2] - q[3] * w[1],
                       q[0] * w[1] - q[1] * w[2] + q[3] * w[0], q[0] * w[2] + q[1] * w[1] - q[2] * w[0]};
  float norm = 0.0f;
  for (int i = 0; i < 4; ++i) {
    q[i] += h * dq[i];
    norm += q[i] * q[i];
  }
  norm = sqrtf(norm);
  for (int i = 0; i < 4; ++i) q[i] /= norm;
}

ContinuousSampler::ContinuousSampler(const SensorConfig& sensor, const DetectSettings& settings)
    : detector_(settings, sensor), sensor_(sensor) {
  bias_.begin(sensor);
  orientation_.begin(sensor);
}

void ContinuousSampler::attachRing(PackedSample* first, uint32_t first_count, uint8_t* extra,
                                   uint32_t extra_samples) {
  ring_.attach(first, first_count, extra, extra_samples);
  detector_.reset();
  detector_base_ = 0;
  have_last_ = false;
}

bool ContinuousSampler::onReading(const ImuReading& r, DetectWindow* out) {
  // Packed as a button capture packs it (device.cpp), so a window out of the ring is the
  // capture the same samples would have made.
  PackedSample s;
  const uint32_t dt = have_last_ ? r.timestamp_us - last_timestamp_us_ : 0;
  s.dt_us = static_cast<uint16_t>(dt > 0xFFFFu ? 0xFFFFu : dt);
  for (int i = 0; i < 3; ++i) {
    s.accel[i] = r.accel[i];
    s.gyro[i] = r.gyro[i];
    s.mag[i] = sensor_.has_mag ? r.mag[i] : 0;
  }
  const uint32_t index = ring_.total();
  if (have_last_ && dt > kStreamGapUs) {
    // The detector's counts are samples: across a gap they would lie. It starts over here.
    detector_.reset();
    detector_base_ = index;
    ++gaps_;
  }
  have_last_ = true;
  last_timestamp_us_ = r.timestamp_us;
  ring_.push(s);
  bias_.update(s.gyro, s.accel);
  orientation_.update(s.gyro, s.accel, bias_.biasCounts(), static_cast<float>(s.dt_us) * 1e-6f, bias_.still());
  if (!detector_.push(r, out)) return false;
  out->start += detector_base_;
  out->end += detector_base_;
  out->core_start += detector_base_;
  out->core_end += detector_base_;
  last_window_ = *out;
  have_last_window_ = true;
  return true;
}

bool ContinuousSampler::copyWindow(const DetectWindow& w, PackedSample* out) const {
  if (w.end < w.start || w.end - w.start + 1 > kCaptureSamples) return false;
  if (!ring_.copy(w.start, w.end - w.start + 1, out)) return false;
  out[0].dt_us = 0;  // a capture's first sample has no step
  return true;
}

bool ContinuousSampler::copyLastWindow(PackedSample* out) const {
  return have_last_window_ && copyWindow(last_window_, out);
}

uint32_t ContinuousSampler::microsSince(uint32_t ring_index) const {
  uint32_t us = 0;
  for (uint32_t i = ring_index + 1; i < ring_.total(); ++i) {
    PackedSample s;
    if (!ring_.copy(i, 1, &s)) break;
    us += s.dt_us;
  }
  return us;
}

}  // namespace core
}  // namespace moladis
