#include "moladis/core/continuous.h"

#include <math.h>
#include <string.h>

namespace moladis {
namespace core {

const StillBiasSettings kDefaultStillBiasSettings = {3.0f, 0.1f, 1.0f, 1.0f / 128.0f};

void SampleRing::attach(PackedSample* storage, uint32_t capacity) {
  buf_ = storage;
  capacity_ = capacity;
  total_ = 0;
}

void SampleRing::push(const PackedSample& s) {
  if (capacity_ == 0) return;
  buf_[total_ % capacity_] = s;
  ++total_;
}

bool SampleRing::copy(uint32_t first, uint32_t count, PackedSample* out) const {
  if (count == 0) return true;
  if (!holds(first) || !holds(first + count - 1)) return false;
  for (uint32_t i = 0; i < count; ++i) out[i] = buf_[(first + i) % capacity_];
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

void ContinuousSampler::begin(const SensorConfig& sensor, PackedSample* ring_storage, uint32_t ring_capacity,
                              ThrowDetector* detector) {
  ring_.attach(ring_storage, ring_capacity);
  bias_.begin(sensor);
  orientation_.begin(sensor);
  detector_ = detector;
  pending_count_ = 0;
  missed_ = 0;
}

void ContinuousSampler::onSample(const PackedSample& s) {
  const uint32_t index = ring_.total();
  ring_.push(s);
  bias_.update(s.gyro, s.accel);
  orientation_.update(s.gyro, s.accel, bias_.biasCounts(), s.dt_us * 1e-6f, bias_.still());
  // A pending window whose start has left the ring can no longer be taken whole.
  while (pending_count_ > 0 && !ring_.holds(pending_[0].first)) {
    memmove(pending_, pending_ + 1, (pending_count_ - 1) * sizeof pending_[0]);
    --pending_count_;
    ++missed_;
  }
  CaptureWindow w;
  if (detector_ != nullptr && detector_->onSample(s, index, &w)) {
    if (w.first > w.last || w.last > index || !ring_.holds(w.first) || pending_count_ == 4) {
      ++missed_;  // longer than the ring, from the future, or too many waiting
    } else {
      pending_[pending_count_++] = w;
    }
  }
}

bool ContinuousSampler::takeWindow(PackedSample* out, uint32_t max, uint32_t* count, CaptureWindow* window) {
  if (pending_count_ == 0) return false;
  const CaptureWindow w = pending_[0];
  memmove(pending_, pending_ + 1, (pending_count_ - 1) * sizeof pending_[0]);
  --pending_count_;
  uint32_t n = w.last - w.first + 1;
  if (n > max) n = max;
  if (!ring_.copy(w.first, n, out)) {
    ++missed_;
    return false;
  }
  *count = n;
  *window = w;
  return true;
}

}  // namespace core
}  // namespace moladis
