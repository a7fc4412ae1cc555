// The add-on's ring in continuous mode (highg.h HighGRing): the same 5 ms means a button
// capture's window stores, on a grid of the ring's own (from the first reading after a start),
// cut into a window's grid when the detector cuts the IMU's window.
#include <string.h>

#include "moladis/core/highg.h"

namespace moladis {
namespace core {

namespace {
constexpr uint32_t kSampleBytes = sizeof(frame_spec::HighGSample);
constexpr uint32_t kPhaseUnitUs = 20;  // as a window's frame phases (highg.cpp)

int16_t roundedMean(int32_t sum, uint32_t count) {
  const int32_t c = static_cast<int32_t>(count), half = c / 2;
  return static_cast<int16_t>(sum >= 0 ? (sum + half) / c : -((-sum + half) / c));
}
}  // namespace

void HighGRing::attach(uint8_t* first, uint32_t first_bytes, uint8_t* extra, uint32_t extra_bytes) {
  first_ = first;
  first_bytes_ = first_bytes;
  extra_ = extra;
  capacity_ = capacityFor(first_bytes + (extra != nullptr ? extra_bytes : 0));
  total_ = valid_from_ = restarts_ = 0;
  readings_ = 0;
  last_phase_ = 0;
  started_ = false;
}

void HighGRing::writeBytes(uint32_t at, const void* src, uint32_t n) {
  const uint8_t* p = static_cast<const uint8_t*>(src);
  for (uint32_t i = 0; i < n; ++i, ++at) {
    if (at < first_bytes_) {
      first_[at] = p[i];
    } else {
      extra_[at - first_bytes_] = p[i];
    }
  }
}

void HighGRing::readBytes(uint32_t at, void* dst, uint32_t n) const {
  uint8_t* p = static_cast<uint8_t*>(dst);
  for (uint32_t i = 0; i < n; ++i, ++at) p[i] = at < first_bytes_ ? first_[at] : extra_[at - first_bytes_];
}

uint8_t HighGRing::phaseOf(uint32_t index) const {
  uint8_t phase = 0;
  readBytes(capacity_ * kSampleBytes + (index % capacity_) / kHighGRingBlock, &phase, 1);
  return phase;
}

void HighGRing::store(const int16_t accel[3], uint32_t offset_us) {
  if (capacity_ == 0) return;
  // A block's phase is its first sample's; after a restart the first sample on the new grid
  // writes it too (the block's older samples are off the grid and no longer cut).
  if (total_ % kHighGRingBlock == 0 || total_ == valid_from_) {
    const uint32_t units = (offset_us + kPhaseUnitUs / 2) / kPhaseUnitUs;
    last_phase_ = static_cast<uint8_t>(units > 249 ? 249 : units);
    writeBytes(capacity_ * kSampleBytes + (total_ % capacity_) / kHighGRingBlock, &last_phase_, 1);
  }
  frame_spec::HighGSample s;
  for (int i = 0; i < 3; ++i) s.accel[i] = accel[i];
  writeBytes((total_ % capacity_) * kSampleBytes, &s, kSampleBytes);
  ++total_;
}

void HighGRing::flushBin() {
  if (readings_ == 0) return;
  int16_t mean[3];
  for (int i = 0; i < 3; ++i) mean[i] = roundedMean(bin_sum_[i], readings_);
  store(mean, (bin_offset_sum_us_ + readings_ / 2u) / readings_);
  readings_ = 0;
}

void HighGRing::push(const HighGReading& r) {
  if (capacity_ == 0) return;
  const int32_t period = static_cast<int32_t>(kHighGStoredPeriodUs);
  if (!started_) {
    started_ = true;
    open_start_us_ = r.timestamp_us;
  }
  // uint32 uptimes wrap; the open bin is never more than a few bins old, so int32 is exact.
  int32_t since_us = static_cast<int32_t>(r.timestamp_us - open_start_us_);
  if (since_us >= period) {
    // The open bin is complete; bins nothing fell in hold the last mean, as a window's do.
    const bool had = readings_ > 0;
    flushBin();
    int32_t bins = since_us / period;
    if (had) {
      open_start_us_ += kHighGStoredPeriodUs;
      --bins;
    }
    if (bins > static_cast<int32_t>(kHighGMaxHeldBins) || total_ == valid_from_) {
      // The part stopped delivering: what came before is not on this reading's grid.
      if (total_ != valid_from_) ++restarts_;
      valid_from_ = total_;
      open_start_us_ = r.timestamp_us;
    } else {
      frame_spec::HighGSample held;
      readBytes(((total_ - 1) % capacity_) * kSampleBytes, &held, kSampleBytes);
      for (int32_t e = 0; e < bins; ++e) store(held.accel, static_cast<uint32_t>(last_phase_) * kPhaseUnitUs);
      open_start_us_ += static_cast<uint32_t>(bins) * kHighGStoredPeriodUs;
    }
    since_us = static_cast<int32_t>(r.timestamp_us - open_start_us_);
  }
  if (readings_ == 0) {
    bin_sum_[0] = bin_sum_[1] = bin_sum_[2] = 0;
    bin_offset_sum_us_ = 0;
  }
  if (readings_ == 63) return;  // 63 readings in 5 ms: no part runs that fast
  for (int i = 0; i < 3; ++i) bin_sum_[i] += r.accel[i];
  // A reading older than the open bin (timed back from a FIFO read) counts at its start.
  bin_offset_sum_us_ += static_cast<uint32_t>(since_us > 0 ? since_us : 0);
  ++readings_;
}

uint32_t HighGRing::timeOf(uint32_t index) const {
  return open_start_us_ - (total_ - index) * kHighGStoredPeriodUs + static_cast<uint32_t>(phaseOf(index)) * kPhaseUnitUs;
}

uint32_t HighGRing::cut(uint32_t start_us, int32_t last_us, HighGWindow* out) const {
  out->reset();
  const uint32_t oldest = total_ > capacity_ ? total_ - capacity_ : 0;
  const uint32_t from = valid_from_ > oldest ? valid_from_ : oldest;
  uint32_t a = total_, b = total_;  // [a, b) on the window's span
  for (uint32_t i = from; i < total_; ++i) {
    const int32_t t_us = static_cast<int32_t>(timeOf(i) - start_us);
    if (t_us < 0) continue;
    if (t_us > last_us) break;
    if (a == total_) a = i;
    b = i + 1;
  }
  if (a >= b) {
    out->frozenAs(0, nullptr);
    return 0;
  }
  if (b - a > kHighGWindowSamples) a = b - kHighGWindowSamples;  // the newest: the clip's tail
  int32_t t_first_us[kHighGFrames] = {0, 0, 0, 0};
  frame_spec::HighGSample* dst = out->samples();
  for (uint32_t i = a; i < b; ++i) {
    readBytes((i % capacity_) * kSampleBytes, &dst[i - a], kSampleBytes);
    if ((i - a) % kHighGPerFrame == 0) t_first_us[(i - a) / kHighGPerFrame] = static_cast<int32_t>(timeOf(i) - start_us);
  }
  out->frozenAs(b - a, t_first_us);
  return b - a;
}

}  // namespace core
}  // namespace moladis
