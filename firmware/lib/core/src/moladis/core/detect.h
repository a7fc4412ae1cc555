// Throw detection in the continuous stream: the streaming port of server/moladis/detect
// (README.md there says how it was designed and what it keys on). One call per IMU sample,
// fixed memory (a 143-sample delay line of gyro counts, ~0.9 KB), no heap. Every feature is
// computed in 32- and 64-bit integers on the counts and compared with thresholds in counts
// computed once from the settings (server/moladis/detect/features.py says how), so the decisions
// match the Python reference sample for sample, and the Cortex-M4F, whose FPU is single
// precision, runs no double arithmetic a sample (the double features cost it ~7,500
// instructions a sample; bench/device-latency.md has today's count).
//
// It decides on index j = k - 48 once sample k has arrived (the still flag looks 0.1 s ahead),
// and cuts a window [start, end] of sample indices counted from the first pushed sample; the
// caller's ring buffer must still hold sample `start` when push() returns the window: at most
// kDetectMaxWindow + kDetectLookahead samples back.
#pragma once

#include <stdint.h>

#include "moladis/core/capture_store.h"
#include "moladis/core/ports.h"
#include "moladis/core/sensor.h"

namespace moladis {
namespace core {

// Every count in samples at 476 Hz (server/moladis/detect/settings.py, the same values).
struct DetectSettings {
  double still_gyro_dps;     // |w| above this is motion (the pipeline's still rule)
  double still_accel_g;      // | mean |f| - 1 g | above this is motion
  uint32_t still_smooth_n;   // trailing mean of |f|, samples (<= kDetectSmoothMax)
  uint32_t still_after_n;    // motion settles this long after it shows
  uint32_t still_before_n;   // and starts this long before: the lookahead (== kDetectLookahead)
  uint32_t turn_box_n;       // vector mean of the gyro over this many samples (== kDetectBox)
  double hot_dps;            // that mean's magnitude that counts as turning
  uint32_t hot_gap_n;        // dips shorter than this do not end a turn
  uint32_t core_min_n;       // a throw turns at least this long
  double core_peak_dps;      // and its mean rate reaches this
  double core_accel_g;       // |f| in the turn or the hot_gap_n after it
  uint32_t close_n;          // the window ends this far into the still after the throw
  uint32_t after_n;          // no still by then after the turn: the window ends there
  uint32_t open_min_n;       // a shorter still does not open a window
  uint32_t open_n;           // at most this much of the opening still is kept
  uint32_t max_window_n;     // the capture buffer (kCaptureSamples)
  uint32_t reverse_pre_n;    // no opening still: the window starts this long before the turn
  float min_peak_speed_mps;  // after the pipeline: a slower peak is a swing
  float min_peak_high_mps;   // and so is a window whose calibrated interval's upper bound
                             // (peak_speed_high_mps) stays under this (detectAccepts)
  uint32_t reach_keep_n;     // the reach cut: armed, no still since the turn, the window is cut
                             // forward while it holds this much of the opening still
  bool reach_defer;          // the deferred choice: that forward window is a candidate (push()
                             // returns it with `candidate`); a closing still before the time-out
                             // gives the reversed window it closes instead (machine.py)
  int32_t whip_release_n;       // a still missing at one end of the processed window or both: the
                                // release is the core's whip peak (detectWhipPeak) plus this,
  uint32_t whip_peak_before_n;  // unless the pipeline's peak lies from this long before
  uint32_t whip_peak_after_n;   // the whip to this long after it: then that peak (settings.py)
};

constexpr uint32_t kDetectLookahead = 48;
constexpr uint32_t kDetectBox = 95;
constexpr uint32_t kDetectSmoothMax = 16;
constexpr uint32_t kDetectDelay = kDetectLookahead + kDetectBox;  // samples the delay line holds
// Hot runs longer than this (17.2 s) are never compared for a counter-swing (machine.py's
// REVERSAL_MAX_N): the 64-bit dot products are exact up to it.
constexpr uint32_t kDetectReversalMaxN = 8192;
// a (a run of na samples) and b (nb), summed gyro counts, point more than 120 deg apart: a
// counter-swing (machine.py's `reverses`, the same integers and the same double comparison).
bool detectReverses(const int64_t a[3], uint32_t na, const int64_t b[3], uint32_t nb);
static_assert(kDetectLookahead < 64, "the load flags of the lookahead fit one 64-bit shift register");
extern const DetectSettings kDefaultDetectSettings;

// features.whip_peak: the sample in [first, last] of `s` whose trailing box sum of box_n gyro
// counts has the largest squared magnitude, the first on a tie (exact integers, as Python's).
// The box of `first` reaches box_n - 1 samples before it (clipped at s[0]). Any sample type
// with `int16_t gyro[3]`: the stream's ImuReading (devsim) or the work slot's RawSample (device).
template <class Sample>
uint32_t detectWhipPeak(const Sample* s, uint32_t first, uint32_t last, uint32_t box_n) {
  const uint32_t lo = first + 1 >= box_n ? first + 1 - box_n : 0;
  int64_t box[3] = {0, 0, 0};
  for (uint32_t i = lo; i < first; ++i) {
    for (int a = 0; a < 3; ++a) box[a] += s[i].gyro[a];
  }
  uint32_t best = first;
  int64_t best_sq = -1;
  for (uint32_t k = first; k <= last; ++k) {
    for (int a = 0; a < 3; ++a) box[a] += s[k].gyro[a];
    if (k >= lo + box_n) {
      for (int a = 0; a < 3; ++a) box[a] -= s[k - box_n].gyro[a];
    }
    const int64_t sq = box[0] * box[0] + box[1] * box[1] + box[2] * box[2];
    if (sq > best_sq) {
      best_sq = sq;
      best = k;
    }
  }
  return best;
}

struct DetectWindow {
  uint32_t start;            // first sample index (from the first push)
  uint32_t end;              // last, inclusive
  uint32_t core_start;       // the turn run that armed the detector
  uint32_t core_end;
  bool has_opening_still;    // >= open_min_n of the opening still is inside the window; if not
                             // (the athlete swung straight into the turn), the pipeline runs
                             // the window reversed, from its closing still back
  bool closed_by_still;      // false: the time-out cut it
  // reach_defer: `candidate` = not a throw yet, the forward window cut at the reach: copy its
  // samples aside now (the ring loses its start while the detector waits for a closing still);
  // a later window either replaces it or is it. `from_candidate` = this window IS the candidate
  // given out earlier (the time-out, a counter-swing or the stream's end came first): its
  // samples are the ones copied aside, the ring may no longer hold them.
  bool candidate;
  bool from_candidate;
};

class ThrowDetector {
 public:
  ThrowDetector(const DetectSettings& settings, const SensorConfig& sensor);
  // Feeds sample k (= samples() before the call). True when a window was cut; *out holds it.
  bool push(const ImuReading& r, DetectWindow* out);
  // The stream ends: an armed throw is cut at the last index decided. True when it was.
  bool finish(DetectWindow* out);
  uint32_t samples() const { return count_; }
  // reach_defer: a candidate was given out and neither replaced nor taken yet (its samples
  // must stay where the caller copied them).
  bool holdsCandidate() const { return have_candidate_; }
  // Starts over as if just constructed (same settings and sensor): the stream had a gap, so
  // the delay line and the machine would mix samples from both sides of it.
  void reset();

 private:
  ThrowDetector(const DetectSettings& settings, double accel_lsb_g, double gyro_lsb_dps);
  bool step(uint32_t j, bool still, bool hot, bool whip, bool load, const int16_t gyro[3], DetectWindow* out);
  void emit(uint32_t end, bool closed, DetectWindow* out);
  void window(uint32_t end, bool closed, DetectWindow* out) const;
  void takeCandidate(DetectWindow* out);
  bool reachEnds(uint32_t j) const;
  bool accelMoving(uint32_t sum, uint32_t have) const;

  DetectSettings s_;
  double accel_lsb_g_;
  double gyro_lsb_dps_;
  // The settings in counts (features.py's Thresholds, the same numbers).
  uint32_t still_gyro_sq_;   // |w|^2 above this is motion
  uint32_t accel_sum_hi_;    // a full smoothing sum of rounded |f| counts above this is motion
  uint32_t accel_sum_lo_;    // or below this
  uint64_t hot_sq_;          // |gyro box sum|^2 at or above this is turning
  uint64_t whip_sq_;         // and this the delivery's rate (core_peak_dps)
  uint32_t load_sq_;         // |f|^2 at or above this is a throw's load (core_accel_g)
  uint32_t count_ = 0;
  uint32_t slot_ = 0;        // count_ % kDetectDelay: where sample count_ goes
  // Delay line of the last kDetectDelay samples' gyro counts (the box needs 95, the lookahead 48).
  int16_t gyro_[kDetectDelay][3] = {};
  int32_t box_sum_[3] = {0, 0, 0};     // gyro counts of samples j-94..j (exact: integers)
  uint64_t load_bits_ = 0;             // bit i: sample k - i was a load sample
  uint16_t smooth_[kDetectSmoothMax] = {};  // rounded |f| counts of the last still_smooth_n samples
  uint32_t smooth_sum_ = 0;            // their sum (exact: integers)
  bool any_moving_ = false;
  uint32_t last_moving_ = 0;
  // The machine (server/moladis/detect/machine.py, the same fields).
  bool in_still_ = false;
  uint32_t still_start_ = 0;
  bool have_last_still_ = false;
  uint32_t last_still_start_ = 0, last_still_end_ = 0;
  bool in_hot_ = false;
  uint32_t hot_start_ = 0, last_hot_ = 0;
  bool hot_whip_ = false, hot_load_ = false;
  int64_t hot_sum_[3] = {0, 0, 0};       // gyro counts summed from the run's start (dips included)
  int64_t hot_sum_last_[3] = {0, 0, 0};  // ... up to its last hot sample
  bool armed_ = false;
  int64_t core_sum_[3] = {0, 0, 0};      // the arming core's summed counts (its sense of rotation)
  uint32_t core_n_ = 0;
  uint32_t core_start_ = 0, core_end_ = 0;
  bool have_opening_ = false;
  uint32_t opening_start_ = 0, opening_end_ = 0;
  bool have_candidate_ = false;          // reach_defer: the forward window cut at the reach
  DetectWindow candidate_ = {};
};

// After the pipeline: is this window a throw (server/moladis/detect/__init__.py `accepts`, the
// same rule)? Its peak must reach min_peak_speed_mps and its calibrated interval's upper bound
// min_peak_high_mps: a practice swing (the wind-up alone, 8-11 m/s) is measured within its
// interval, so a swing cannot reach a floor that every throw of 12 m/s, read low or not, reaches
// (README.md there: where the floor is and what a coach loses).
bool detectAccepts(const DetectSettings& settings, const CaptureSummary& summary);

// detect.open_end: the pipeline found no still at one end of the window or at both (no_still_start
// or no_still_end), so its speed peak may not be the release (settings.py whip_release_n).
bool detectOpenEnd(const CaptureSummary& summary);
// The release of such a window: the pipeline's peak `peak` when it lies within
// [whip - whip_peak_before_n, whip + whip_peak_after_n], else the whip plus
// whip_release_n, kept in [first, last] (all in the same sample indices).
uint32_t detectWhipRelease(const DetectSettings& settings, uint32_t whip, uint32_t peak, uint32_t first,
                           uint32_t last);

// Fills `slot` (header from `sensor` and `calibration`, raw samples) with `count` readings
// (<= kCaptureSamples) as a button capture of the same samples would be, ready for
// pipelineRun; `reverse`: played backwards (a rigid body's motion run backwards: the body
// rate changes sign, the specific force at each instant does not), so the closing still
// opens it; the summary's peak_index then counts from the window's end. Returns false when
// count is 0 or above kCaptureSamples.
bool detectFillSlot(const SensorConfig& sensor, const frame_spec::Calibration& calibration,
                    const ImuReading* readings, uint32_t count, bool reverse,
                    CaptureSlot* slot);

// Plays `count` packed samples (forward, dt_us = the step from the previous sample, 0 first)
// backwards in place, as detectFillSlot's `reverse`: order reversed, the calibrated gyro rate
// negated (the count c becomes 2 * gyro_bias - c, saturated to int16: with the header's
// calibration.gyro_bias b the rate is (c - b) scaled, SPEC 4.1, so -c would be off by 2b), each
// step kept between the same two samples. The device's windows come out of its ring already
// packed and go through this with their header's calibration.gyro_bias.
void detectReverseSamples(PackedSample* samples, uint32_t count, const int16_t gyro_bias[3]);

// An end-anchored window (SPEC 4.7, header flags bit 2) after its pipeline ran on the reversed
// samples and its samples were put back in forward order: the pipeline's results turned into
// forward time, so the stream carries nothing backwards. Trajectory sample k (raw sample
// k*stride) is the reversed trajectory at reversed raw sample n-1-k*stride, interpolated between
// its two neighbours, velocity negated; the summary's peak_index and peak_time_s count from the
// window's start. `temp` holds a copy of the trajectory meanwhile (>= slot->traj_count samples;
// the pipeline's scratch, idle by then). Returns false (nothing changed) when temp is too small.
bool detectForwardResult(CaptureSlot* slot, frame_spec::TrajectorySample* temp, uint32_t temp_count);

}  // namespace core
}  // namespace moladis
