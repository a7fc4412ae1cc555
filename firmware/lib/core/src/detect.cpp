// The streaming throw detector (moladis/core/detect.h): features, then the machine, each a
// mirror of server/moladis/detect/features.py (in counts, integers) and machine.py (line for line).
#include "moladis/core/detect.h"

#include <math.h>
#include <string.h>

#include "moladis/core/pipeline.h"
#include "moladis/frame_spec/session.h"

namespace moladis {
namespace core {

const DetectSettings kDefaultDetectSettings = {
    /*still_gyro_dps=*/20.0,  /*still_accel_g=*/0.08, /*still_smooth_n=*/11,
    /*still_after_n=*/95,     /*still_before_n=*/kDetectLookahead,
    /*turn_box_n=*/kDetectBox, /*hot_dps=*/250.0,    /*hot_gap_n=*/48,
    /*core_min_n=*/167,       /*core_peak_dps=*/400.0, /*core_accel_g=*/7.0,
    /*close_n=*/190,          /*after_n=*/1428,       /*open_min_n=*/143,
    /*open_n=*/476,           /*max_window_n=*/kCaptureSamples, /*reverse_pre_n=*/238,
    /*min_peak_speed_mps=*/9.0f,  /*min_peak_high_mps=*/11.5f,  /*reach_keep_n=*/190,
    /*reach_defer=*/true,     /*whip_release_n=*/-36, /*whip_peak_before_n=*/167,
    /*whip_peak_after_n=*/24,
};

bool detectAccepts(const DetectSettings& settings, const CaptureSummary& summary) {
  // Written so a NaN (no number from the pipeline) is no throw, as Python's comparisons are.
  return summary.peak_speed_mps >= settings.min_peak_speed_mps &&
         summary.peak_speed_high_mps >= settings.min_peak_high_mps;
}

bool detectOpenEnd(const CaptureSummary& summary) {
  return (summary.flags & (kFlagNoStillStart | kFlagNoStillEnd)) != 0;
}

uint32_t detectWhipRelease(const DetectSettings& settings, uint32_t whip, uint32_t peak, uint32_t first,
                           uint32_t last) {
  const int64_t w = whip, p = peak;
  if (p >= w - static_cast<int64_t>(settings.whip_peak_before_n) &&
      p <= w + static_cast<int64_t>(settings.whip_peak_after_n)) {
    return peak;
  }
  const int64_t k = w + settings.whip_release_n;
  return k < first ? first : (k > last ? last : static_cast<uint32_t>(k));
}

ThrowDetector::ThrowDetector(const DetectSettings& settings, const SensorConfig& sensor)
    : ThrowDetector(settings, static_cast<double>(sensor.accel_scale_ng) * 1e-9,
                    static_cast<double>(sensor.gyro_scale_udps) * 1e-6) {}

// Thresholds in counts, computed once (double, as features.py computes them): for an integer x,
// x > t <=> x > floor(t) and x >= t <=> x >= ceil(t), so the integer comparisons a sample makes
// are the real ones on the settings.
static double squared(double x) { return x * x; }

ThrowDetector::ThrowDetector(const DetectSettings& settings, double accel_lsb_g, double gyro_lsb_dps)
    : s_(settings),
      accel_lsb_g_(accel_lsb_g),
      gyro_lsb_dps_(gyro_lsb_dps),
      still_gyro_sq_(static_cast<uint32_t>(floor(squared(settings.still_gyro_dps / gyro_lsb_dps)))),
      accel_sum_hi_(static_cast<uint32_t>(
          floor(static_cast<double>(settings.still_smooth_n) * (1.0 + settings.still_accel_g) / accel_lsb_g))),
      accel_sum_lo_(static_cast<uint32_t>(
          ceil(static_cast<double>(settings.still_smooth_n) * (1.0 - settings.still_accel_g) / accel_lsb_g))),
      hot_sq_(static_cast<uint64_t>(ceil(squared(settings.hot_dps * settings.turn_box_n / gyro_lsb_dps)))),
      whip_sq_(static_cast<uint64_t>(ceil(squared(settings.core_peak_dps * settings.turn_box_n / gyro_lsb_dps)))),
      load_sq_(static_cast<uint32_t>(ceil(squared(settings.core_accel_g / accel_lsb_g)))) {}

void ThrowDetector::reset() { *this = ThrowDetector(s_, accel_lsb_g_, gyro_lsb_dps_); }

// round(sqrt(x)), exactly: the float root (hardware on the M4F) is within one of it for every
// x < 2^32, and the integer corrections make it exact, as features.py's round_sqrt.
static uint32_t roundSqrt(uint32_t x) {
  uint32_t r = static_cast<uint32_t>(sqrtf(static_cast<float>(x)));
  while (r > 0 && r * r > x) --r;
  while ((r + 1) * (r + 1) <= x) ++r;
  return x - r * r > r ? r + 1 : r;
}

static uint32_t squareSum(const int16_t v[3]) {
  return static_cast<uint32_t>(v[0] * v[0]) + static_cast<uint32_t>(v[1] * v[1]) + static_cast<uint32_t>(v[2] * v[2]);
}

bool ThrowDetector::accelMoving(uint32_t sum, uint32_t have) const {
  if (have == s_.still_smooth_n) return sum > accel_sum_hi_ || sum < accel_sum_lo_;
  // The first still_smooth_n - 1 samples after a start: a shorter mean (features.py's bounds).
  const double h = static_cast<double>(have);
  return sum > floor(h * (1.0 + s_.still_accel_g) / accel_lsb_g_) || sum < ceil(h * (1.0 - s_.still_accel_g) / accel_lsb_g_);
}

bool ThrowDetector::push(const ImuReading& r, DetectWindow* out) {
  const uint32_t k = count_++;
  const uint32_t slot = slot_;
  slot_ = slot + 1 == kDetectDelay ? 0 : slot + 1;
  // The box sum ends at j = k - 48: the sample leaving the box is j - 95 = k - 143, the one
  // entering is j, both still in the delay line (slot of k - 143 is this slot, before writing).
  if (k >= kDetectDelay) {
    for (int i = 0; i < 3; ++i) box_sum_[i] -= gyro_[slot][i];
  }
  for (int i = 0; i < 3; ++i) gyro_[slot][i] = r.gyro[i];
  // Still: |w|^2 and the trailing sum of the rounded |f| counts at k.
  const uint32_t accel_sq = squareSum(r.accel);
  load_bits_ = (load_bits_ << 1) | (accel_sq >= load_sq_ ? 1u : 0u);
  const uint32_t smooth_at = k % s_.still_smooth_n;
  const uint16_t norm = static_cast<uint16_t>(roundSqrt(accel_sq));  // <= 56756
  if (k >= s_.still_smooth_n) smooth_sum_ -= smooth_[smooth_at];
  smooth_[smooth_at] = norm;
  smooth_sum_ += norm;
  const uint32_t have = k + 1 < s_.still_smooth_n ? k + 1 : s_.still_smooth_n;
  if (squareSum(r.gyro) > still_gyro_sq_ || accelMoving(smooth_sum_, have)) {
    any_moving_ = true;
    last_moving_ = k;
  }
  if (k < kDetectLookahead) return false;
  const uint32_t j = k - kDetectLookahead;
  const uint32_t js = slot >= kDetectLookahead ? slot - kDetectLookahead : slot + kDetectDelay - kDetectLookahead;
  for (int i = 0; i < 3; ++i) box_sum_[i] += gyro_[js][i];
  // still[j]: no motion in [j - after, j + before] = [k - 143, k], clipped at sample 0.
  const uint32_t lo = k >= s_.still_after_n + s_.still_before_n ? k - s_.still_after_n - s_.still_before_n : 0;
  const bool still = !any_moving_ || last_moving_ < lo;
  uint64_t turn_sq = 0;
  for (int i = 0; i < 3; ++i) turn_sq += static_cast<uint64_t>(static_cast<int64_t>(box_sum_[i]) * box_sum_[i]);
  const bool load = ((load_bits_ >> kDetectLookahead) & 1u) != 0;
  return step(j, still, turn_sq >= hot_sq_, turn_sq >= whip_sq_, load, gyro_[js], out);
}

bool detectReverses(const int64_t a[3], uint32_t na, const int64_t b[3], uint32_t nb) {
  if (!(na > 0 && na <= kDetectReversalMaxN && nb > 0 && nb <= kDetectReversalMaxN)) return false;
  const int64_t dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  if (dot >= 0) return false;
  const double d = static_cast<double>(dot);
  const double aa = static_cast<double>(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double bb = static_cast<double>(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  return 4.0 * d * d >= aa * bb;
}

bool ThrowDetector::step(uint32_t j, bool still, bool hot, bool whip, bool load, const int16_t gyro[3],
                         DetectWindow* out) {
  bool cut = false;
  if (still) {
    if (!in_still_) {
      in_still_ = true;
      still_start_ = j;
    }
    if (armed_ && still_start_ > core_end_ && j - still_start_ + 1 == s_.close_n) {
      emit(j, true, out);
      cut = true;
    }
  } else if (in_still_) {
    in_still_ = false;
    if (j - still_start_ >= s_.open_min_n) {
      have_last_still_ = true;
      last_still_start_ = still_start_;
      last_still_end_ = j - 1;
    }
  }
  if (hot) {
    if (!in_hot_) {
      in_hot_ = true;
      hot_start_ = j;
      hot_whip_ = false;
      hot_load_ = false;
      for (int i = 0; i < 3; ++i) hot_sum_[i] = 0;
    }
    last_hot_ = j;
    hot_whip_ = hot_whip_ || whip;
  }
  if (in_hot_) {
    for (int i = 0; i < 3; ++i) hot_sum_[i] += gyro[i];
    if (hot) {
      for (int i = 0; i < 3; ++i) hot_sum_last_[i] = hot_sum_[i];
    }
    hot_load_ = hot_load_ || load;
    if (j - last_hot_ == s_.hot_gap_n) {
      in_hot_ = false;
      const uint32_t n = last_hot_ - hot_start_ + 1;
      const bool core = n >= s_.core_min_n && hot_whip_ && hot_load_;
      // A counter-swing (machine.py): the arm swings back the other way, so no delivery came.
      // A deferred reach candidate is the window the reach cut would have given by now: it
      // stands, unless the counter-swing is itself a core: the machine re-arms on that turn,
      // and the candidate (cut around a wind-up sweep) is dropped, as a closing still's window
      // replaces it; the work slot is rewritten by the next window (Device::takeWindow).
      if (armed_ && detectReverses(hot_sum_last_, n, core_sum_, core_n_)) {
        if (have_candidate_ && !cut) {
          if (core) {
            have_candidate_ = false;
          } else {
            takeCandidate(out);
            cut = true;
          }
        }
        armed_ = false;
      }
      if (core) {
        if (!armed_) {
          armed_ = true;
          core_start_ = hot_start_;
          have_opening_ = have_last_still_;
          opening_start_ = last_still_start_;
          opening_end_ = last_still_end_;
          for (int i = 0; i < 3; ++i) core_sum_[i] = hot_sum_last_[i];
          core_n_ = n;
        }
        core_end_ = last_hot_;
      }
    }
  }
  if (!cut && armed_ && j - core_end_ == s_.after_n) {
    if (have_candidate_) {
      takeCandidate(out);
    } else {
      emit(j, false, out);
    }
    cut = true;
  }
  if (!cut && armed_ && !have_candidate_ && reachEnds(j)) {
    if (s_.reach_defer) {
      // The deferred choice (machine.py): the forward window goes out as a candidate, the
      // detector stays armed and waits for a closing still or the time-out.
      window(j, false, &candidate_);
      have_candidate_ = true;
      *out = candidate_;
      out->candidate = true;
    } else {
      emit(j, false, out);
    }
    cut = true;
  }
  return cut;
}

void ThrowDetector::takeCandidate(DetectWindow* out) {
  *out = candidate_;
  out->from_candidate = true;
  have_candidate_ = false;
  armed_ = false;
}

// The reach cut (machine.py's _reach_ends): the window of max_window_n ending at j holds at
// most reach_keep_n of the opening still (and at least open_min_n), no still begun since the
// core: cut forward now rather than lose the still and time out into a window with no still
// at either end.
bool ThrowDetector::reachEnds(uint32_t j) const {
  if (!have_opening_ || (in_still_ && still_start_ > core_end_)) return false;
  const uint32_t reach = opening_end_ + s_.max_window_n;
  return j + s_.reach_keep_n >= reach && j + s_.open_min_n <= reach;
}

bool ThrowDetector::finish(DetectWindow* out) {
  if (!armed_ || count_ <= kDetectLookahead) return false;
  if (have_candidate_) {
    takeCandidate(out);
  } else {
    emit(count_ - 1 - kDetectLookahead, false, out);
  }
  return true;
}

void ThrowDetector::emit(uint32_t end, bool closed, DetectWindow* out) {
  armed_ = false;
  have_candidate_ = false;  // a closing still: the window it closes replaces the candidate
  window(end, closed, out);
}

void ThrowDetector::window(uint32_t end, bool closed, DetectWindow* out) const {
  uint32_t start = end + 1 >= s_.max_window_n ? end + 1 - s_.max_window_n : 0;
  if (have_opening_) {
    if (opening_start_ > start) start = opening_start_;
    const uint32_t tail = opening_end_ + 1 >= s_.open_n ? opening_end_ + 1 - s_.open_n : 0;
    if (tail > start) start = tail;
  }
  // The window opens in a still only if at least open_min_n of it is inside.
  const bool opening = have_opening_ && opening_end_ + 1 >= start + s_.open_min_n;
  if (!opening && core_start_ >= s_.reverse_pre_n && core_start_ - s_.reverse_pre_n > start) {
    start = core_start_ - s_.reverse_pre_n;
  }
  out->start = start;
  out->end = end;
  out->core_start = core_start_;
  out->core_end = core_end_;
  out->has_opening_still = opening;
  out->closed_by_still = closed;
  out->candidate = false;
  out->from_candidate = false;
}

static int16_t negated(int16_t v) { return v == INT16_MIN ? INT16_MAX : static_cast<int16_t>(-v); }

// 2 * bias - v, saturated to int16 (bias 0: -v, with -(-32768) saturating to 32767).
static int16_t negatedAbout(int16_t v, int16_t bias) {
  const int32_t r = 2 * static_cast<int32_t>(bias) - v;
  return static_cast<int16_t>(r > INT16_MAX ? INT16_MAX : r < INT16_MIN ? INT16_MIN : r);
}

bool detectFillSlot(const SensorConfig& sensor, const frame_spec::Calibration& calibration,
                    const ImuReading* readings, uint32_t count, bool reverse, CaptureSlot* slot) {
  if (count == 0 || count > kCaptureSamples) return false;
  frame_spec::SessionHeader& h = slot->header;
  h = sensorHeader(sensor, calibration);
  slot->long_gaps = 0;
  for (uint32_t i = 0; i < count; ++i) {
    PackedSample& s = slot->raw[i];
    const ImuReading& r = readings[i];
    const uint32_t dt = i > 0 ? r.timestamp_us - readings[i - 1].timestamp_us : 0;
    if (dt > 0xFFFFu) ++slot->long_gaps;
    s.dt_us = static_cast<uint16_t>(dt > 0xFFFFu ? 0xFFFFu : dt);
    for (int a = 0; a < 3; ++a) {
      s.accel[a] = r.accel[a];
      s.gyro[a] = r.gyro[a];
      s.mag[a] = sensor.has_mag ? r.mag[a] : 0;
    }
  }
  if (reverse) detectReverseSamples(slot->raw, count, calibration.gyro_bias);
  slot->sample_count = count;
  h.sample_count = count;
  return true;
}

void detectReverseSamples(PackedSample* samples, uint32_t count, const int16_t gyro_bias[3]) {
  if (count == 0) return;
  for (uint32_t i = 0, j = count - 1; i < j; ++i, --j) {
    const PackedSample t = samples[i];
    samples[i] = samples[j];
    samples[j] = t;
  }
  // Reversed sample i is forward sample n-1-i; its step is the one forward sample n-i carried,
  // which now sits at i-1: the dt column moves down by one and the first step is 0.
  for (uint32_t i = count - 1; i > 0; --i) samples[i].dt_us = samples[i - 1].dt_us;
  samples[0].dt_us = 0;
  // The calibrated rate is (c - b) * scale * gain (SPEC 4.1): its negation is the count 2b - c,
  // not -c (whose calibrated rate is -(c - b) - 2b scaled: off by twice the bias).
  for (uint32_t i = 0; i < count; ++i) {
    for (int a = 0; a < 3; ++a) samples[i].gyro[a] = negatedAbout(samples[i].gyro[a], gyro_bias[a]);
  }
}

static int16_t lerpI16(int16_t a, int16_t b, float f) {
  const float v = static_cast<float>(a) + (static_cast<float>(b) - static_cast<float>(a)) * f;
  return static_cast<int16_t>(v < 0.0f ? v - 0.5f : v + 0.5f);  // between a and b: fits
}

bool detectForwardResult(CaptureSlot* slot, frame_spec::TrajectorySample* temp, uint32_t temp_count) {
  const uint32_t n = slot->sample_count;
  const uint32_t m = slot->traj_count;
  const uint32_t stride = slot->header.traj_stride;
  if (m > temp_count) return false;
  CaptureSummary& s = slot->summary;
  float duration_s = 0.0f;
  for (uint32_t i = 1; i < n; ++i) duration_s += static_cast<float>(slot->raw[i].dt_us) * 1e-6f;
  if (n > 0 && s.peak_index < n) s.peak_index = n - 1 - s.peak_index;
  s.peak_time_s = duration_s - s.peak_time_s;
  if (m == 0 || stride == 0 || n == 0) return true;
  memcpy(temp, slot->traj, m * sizeof(frame_spec::TrajectorySample));
  for (uint32_t k = 0; k < m; ++k) {
    const uint32_t forward_raw = k * stride;
    const uint32_t reversed_raw = forward_raw < n ? n - 1 - forward_raw : 0;
    uint32_t i0 = reversed_raw / stride;
    const uint32_t rem = reversed_raw % stride;
    if (i0 >= m) i0 = m - 1;
    // Forward sample 0 (reversed raw n-1) lies past the last reversed trajectory sample when
    // (n-1) % stride != 0: the nearest one, less than a stride away, stands in.
    const uint32_t i1 = rem == 0 || i0 + 1 >= m ? i0 : i0 + 1;
    const float f = i1 == i0 ? 0.0f : static_cast<float>(rem) / static_cast<float>(stride);
    const frame_spec::TrajectorySample& a = temp[i0];
    const frame_spec::TrajectorySample& b = temp[i1];
    frame_spec::TrajectorySample& out = slot->traj[k];
    for (int axis = 0; axis < 3; ++axis) {
      out.position_mm[axis] = lerpI16(a.position_mm[axis], b.position_mm[axis], f);
      out.velocity_mmps[axis] = negated(lerpI16(a.velocity_mmps[axis], b.velocity_mmps[axis], f));
    }
    const float speed = static_cast<float>(a.speed_mmps) +
                        (static_cast<float>(b.speed_mmps) - static_cast<float>(a.speed_mmps)) * f;
    out.speed_mmps = static_cast<uint16_t>(speed + 0.5f);
  }
  return true;
}

}  // namespace core
}  // namespace moladis
