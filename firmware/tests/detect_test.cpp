// The streaming throw detector (core/detect.h) on synthetic streams: a spin with a throw's
// force is cut into one window opening in the still before it and closing 0.4 s into the
// still after; the same spin without the force, a shake-out and sub-threshold motion are not;
// the time-out and the reversed fill; its memory stays small and fixed.
#include <gtest/gtest.h>
#include <math.h>

#include <memory>
#include <vector>

#include "moladis/core/calibration.h"
#include "moladis/core/detect.h"
#include "moladis/core/pipeline.h"
#include "detect_streams.h"

namespace moladis {
namespace {

using core::DetectWindow;
using core::ImuReading;
using core::kDefaultDetectSettings;
using testing::kSensor;
using testing::lateStill;
using testing::Stream;

TEST(Detect, ATurnWithAThrowsForceIsCutFromTheStillBeforeToTheStillAfter) {
  Stream s;
  s.still(3.0);
  const uint32_t turn_start = static_cast<uint32_t>(s.r.size());
  s.turn(1.5, 1000.0, 0.9);  // 17 rad/s at 0.9 m: ~27 g, clipped at 20 g
  const uint32_t turn_end = static_cast<uint32_t>(s.r.size());
  s.still(3.0);
  const std::vector<DetectWindow> w = s.detect();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_TRUE(w[0].has_opening_still);
  EXPECT_TRUE(w[0].closed_by_still);
  // 1 s of the opening still (open_n), ending 0.1 s (the lookahead) before the first moving
  // sample, which comes when the rate passes 20 dps, within 60 samples of the turn's start.
  const uint32_t opening_end = w[0].start + kDefaultDetectSettings.open_n - 1;
  EXPECT_GE(opening_end + 1 + kDefaultDetectSettings.still_before_n, turn_start);
  EXPECT_LE(opening_end + 1 + kDefaultDetectSettings.still_before_n, turn_start + 60);
  EXPECT_GT(w[0].core_start, turn_start);
  EXPECT_LT(w[0].core_end, turn_end);
  // The still after begins 0.2 s after the last motion; the window ends close_n into it.
  EXPECT_GT(w[0].end, turn_end + kDefaultDetectSettings.still_after_n);
  EXPECT_LT(w[0].end, turn_end + kDefaultDetectSettings.still_after_n + kDefaultDetectSettings.close_n);
  EXPECT_LE(w[0].end - w[0].start + 1, core::kCaptureSamples);
}

TEST(Detect, TheSameTurnWithoutTheForceOrTooShortIsNoThrow) {
  Stream weak;
  weak.still(2.0);
  weak.turn(1.5, 1000.0, 0.05);  // same rates, the sensor near the axis: ~1.5 g
  weak.still(2.0);
  EXPECT_TRUE(weak.detect().empty());
  Stream brief;
  brief.still(2.0);
  brief.turn(0.3, 1500.0, 0.9);  // a flick: forceful but shorter than core_min_n
  brief.still(2.0);
  EXPECT_TRUE(brief.detect().empty());
}

TEST(Detect, AShakeOutAveragesOutOfTheVectorMean) {
  Stream s;
  s.still(2.0);
  s.add(5.0, 0.9, [](double t) { return 1500.0 * sin(2 * M_PI * 6.0 * t); });  // 6 Hz, 1500 dps
  s.still(2.0);
  EXPECT_TRUE(s.detect().empty());
}

// Practice swings are a pendulum (machine.py's counter-swing rule): two cycles at 11 m/s on a
// 1 m lever (630 dps, 12 g: every sweep passes the core test), then a gentler cycle (6 m/s, hot
// but no core): each fast sweep is answered by one the other way, so no throw. The detector
// before round 7 armed on the first sweep and cut one window (test_counter_swing.py, the same).
TEST(Detect, HardSwingsAnsweredByACounterSweepAreNoThrow) {
  Stream s;
  s.still(3.0);
  const double w_fast = 11.0 / 1.0 * 180.0 / M_PI, w_slow = 6.0 / 1.0 * 180.0 / M_PI;
  s.add(2.0 / 0.7, 1.0, [=](double t) { return w_fast * sin(2 * M_PI * 0.7 * t); });
  s.add(1.0 / 0.7, 1.0, [=](double t) { return w_slow * sin(2 * M_PI * 0.7 * t); });
  s.still(3.0);
  const std::vector<DetectWindow> w = s.detect();
  EXPECT_TRUE(w.empty()) << "expected no window for swings, got " << w.size() << " (first core "
                         << (w.empty() ? 0u : w[0].core_start) << ")";
}

// A wind-up sweep fast enough to be a core, then the turn the other way: the counter-swing
// re-arms on the turn, which is the throw.
TEST(Detect, AFastWindUpSweepThenTheTurnIsOneThrowAtTheTurn) {
  Stream s;
  s.still(3.0);
  const double w_fast = 11.0 * 180.0 / M_PI;
  s.add(0.5 / 0.7, 1.0, [=](double t) { return w_fast * sin(2 * M_PI * 0.7 * t); });
  const uint32_t turn_start = static_cast<uint32_t>(s.r.size());
  s.turn(1.3, -1100.0, 0.9);
  s.still(3.0);
  const std::vector<DetectWindow> w = s.detect();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_GE(w[0].core_start, turn_start) << "the core should be the turn, not the wind-up sweep";
}

TEST(Detect, ReversesMeansMoreThan120DegreesApart) {
  const int64_t a[3] = {1000, 0, 0}, opposite[3] = {-1000, 0, 0}, at_120_5[3] = {-1000, 1700, 0},
                at_119[3] = {-1000, 1800, 0}, across[3] = {0, 1000, 0};
  EXPECT_TRUE(core::detectReverses(a, 200, opposite, 200));
  EXPECT_TRUE(core::detectReverses(a, 200, at_120_5, 200));
  EXPECT_FALSE(core::detectReverses(a, 200, at_119, 200));
  EXPECT_FALSE(core::detectReverses(a, 200, across, 200));
  EXPECT_FALSE(core::detectReverses(a, 200, opposite, core::kDetectReversalMaxN + 1));
}

TEST(Detect, NoStillAfterTheTurnTheWindowTimesOut) {
  Stream s;
  s.still(2.0);
  s.turn(1.5, 1000.0, 0.9);
  s.add(10.0, 0.3, [](double t) { return 100.0 * sin(2 * M_PI * 0.9 * t); });  // walking off
  const std::vector<DetectWindow> w = s.detect();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_FALSE(w[0].closed_by_still);
  EXPECT_EQ(w[0].end, w[0].core_end + kDefaultDetectSettings.after_n);
}

TEST(Detect, OpeningStillLeavingTheBufferWithNoStillAfterCutsForward) {
  // machine.py's reach cut: the time-out (core end + 3 s) would come after the opening still
  // has left the 6 s buffer, leaving a window with no still at either end.
  Stream s;
  s.still(2.0);
  s.add(2.5, 0.3, [](double t) { return 150.0 * sin(2 * M_PI * 0.6 * t); });  // swinging, < 250 dps mean
  s.turn(1.5, 1000.0, 0.9);
  s.add(10.0, 0.3, [](double t) { return 100.0 * sin(2 * M_PI * 0.9 * t); });  // walking off
  const std::vector<DetectWindow> w = s.detect();
  ASSERT_EQ(w.size(), 1u);
  const core::DetectSettings& d = kDefaultDetectSettings;
  EXPECT_TRUE(w[0].has_opening_still) << "window " << w[0].start << ".." << w[0].end << " core "
                                      << w[0].core_start << ".." << w[0].core_end;
  EXPECT_FALSE(w[0].closed_by_still);
  EXPECT_LT(w[0].end, w[0].core_end + d.after_n) << "cut by the time-out, not the reach";
  EXPECT_EQ(w[0].end - w[0].start + 1, d.max_window_n);
  // reach_keep_n of the opening still is kept: the still ends 0.1 s (the lookahead) before the
  // swinging shows, which is 17 samples into it (150 dps sin(2 pi 0.6 t) > 20 dps).
  EXPECT_EQ(w[0].start + d.reach_keep_n - 1, 952u + 17 - d.still_before_n - 1);
}

bool sameWindow(const DetectWindow& a, const DetectWindow& b) {
  return a.start == b.start && a.end == b.end && a.core_start == b.core_start && a.core_end == b.core_end &&
         a.has_opening_still == b.has_opening_still && a.closed_by_still == b.closed_by_still;
}

core::DetectSettings deferSettings(bool defer) {
  core::DetectSettings d = kDefaultDetectSettings;
  d.reach_defer = defer;
  return d;
}

TEST(Detect, TheDeferredChoiceIsTheDefault) { EXPECT_TRUE(kDefaultDetectSettings.reach_defer); }

TEST(Detect, DeferredChoiceAStillAfterTheReachGivesTheReversedClosedWindow) {
  const Stream s = lateStill(1.8);  // the still begins after the reach, before core end + 3 s
  const std::vector<DetectWindow> now = s.detect(deferSettings(false));  // round 9's reach cut
  ASSERT_EQ(now.size(), 1u);
  ASSERT_TRUE(now[0].has_opening_still && !now[0].closed_by_still) << "the premise: the reach cut fires first";
  std::vector<DetectWindow> candidates;
  const std::vector<DetectWindow> w = s.detect(deferSettings(true), &candidates);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_FALSE(w[0].has_opening_still);
  EXPECT_TRUE(w[0].closed_by_still);
  EXPECT_FALSE(w[0].from_candidate);
  ASSERT_EQ(candidates.size(), 1u) << "the reach's forward window, handed out to be kept aside";
  EXPECT_TRUE(sameWindow(candidates[0], now[0]));
  core::DetectSettings round8 = deferSettings(false);
  round8.reach_keep_n = 0;  // no reach cut at all
  const std::vector<DetectWindow> old = s.detect(round8);
  ASSERT_EQ(old.size(), 1u);
  EXPECT_TRUE(sameWindow(w[0], old[0])) << "the window the still closes, as before the reach cut: "
                                        << w[0].start << ".." << w[0].end << " vs " << old[0].start << ".."
                                        << old[0].end;
}

TEST(Detect, DeferredChoiceTheTimeOutFirstGivesTheCandidate) {
  const Stream s = lateStill(10.0);
  const std::vector<DetectWindow> now = s.detect(deferSettings(false));
  ASSERT_EQ(now.size(), 1u);
  std::vector<DetectWindow> candidates;
  const std::vector<DetectWindow> w = s.detect(deferSettings(true), &candidates);
  ASSERT_EQ(w.size(), 1u);
  ASSERT_EQ(candidates.size(), 1u);
  EXPECT_TRUE(w[0].from_candidate);
  EXPECT_TRUE(sameWindow(w[0], now[0]));
  EXPECT_TRUE(sameWindow(candidates[0], now[0]));
}

// Round 13 (machine.py, test_counter_swing.py): armed on a fast back-sweep, the reach cut keeps a
// candidate around it; the turn the other way is a counter-swing that is itself a core and
// re-arms the machine. The candidate is dropped (it used to stand: the throw came out twice).
TEST(Detect, ACounterSwingCoreDropsTheReachCandidateOfTheSweep) {
  Stream s;
  s.still(3.0);
  s.add(4.2, 0.3, [](double t) { return 150.0 * sin(2 * M_PI * 0.6 * t); });  // swinging, < 250 dps mean
  s.add(0.7, 1.0, [](double t) { return 630.0 * sin(M_PI * t / 0.7); });     // the back-sweep: 12 g
  const uint32_t turn_start = static_cast<uint32_t>(s.r.size());
  s.add(1.3, 0.9, [](double t) {  // the turn, the other sense
    const double u = t / 1.3;
    return u <= 0 || u >= 1 ? 0.0 : -1100.0 * pow(sin(M_PI * u), 2.0) * (0.4 + 0.6 * u);
  });
  s.still(3.0);
  std::vector<DetectWindow> candidates;
  const std::vector<DetectWindow> w = s.detect(kDefaultDetectSettings, &candidates);
  ASSERT_EQ(candidates.size(), 1u) << "the premise: the reach cut kept a candidate for the sweep";
  EXPECT_LT(candidates[0].core_start, turn_start);
  ASSERT_EQ(w.size(), 1u) << "the turn's window only";
  EXPECT_GE(w[0].core_start, turn_start);
  EXPECT_TRUE(w[0].closed_by_still);
  EXPECT_FALSE(w[0].has_opening_still);
  EXPECT_FALSE(w[0].from_candidate);
}

TEST(Detect, NoOpeningStillInReachStartsHalfASecondBeforeTheTurn) {
  Stream s;
  s.still(2.0);
  s.add(7.0, 0.3, [](double t) { return 150.0 * sin(2 * M_PI * 0.6 * t); });  // swinging, < 250 dps mean
  s.turn(1.5, 1000.0, 0.9);
  s.still(2.0);
  const std::vector<DetectWindow> w = s.detect();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_FALSE(w[0].has_opening_still);
  EXPECT_EQ(w[0].start, w[0].core_start - kDefaultDetectSettings.reverse_pre_n);
}

TEST(Detect, ReversedFillPlaysTheWindowBackwardsWithTheRateNegated) {
  std::vector<ImuReading> r(4);
  const uint32_t stamps[4] = {100, 2200, 4400, 6500};
  for (int i = 0; i < 4; ++i) {
    r[i] = ImuReading{};
    r[i].timestamp_us = stamps[i];
    r[i].accel[0] = static_cast<int16_t>(10 * i);
    r[i].gyro[1] = static_cast<int16_t>(i == 3 ? INT16_MIN : 7 * i);
  }
  std::unique_ptr<core::CaptureSlot> slot(new core::CaptureSlot());
  ASSERT_TRUE(core::detectFillSlot(kSensor, core::calibrationIdentity(), r.data(), 4, true, slot.get()));
  EXPECT_EQ(slot->sample_count, 4u);
  EXPECT_EQ(slot->raw[0].accel[0], 30);
  EXPECT_EQ(slot->raw[0].gyro[1], INT16_MAX);  // -(-32768) saturates
  EXPECT_EQ(slot->raw[3].gyro[1], 0);
  EXPECT_EQ(slot->raw[1].gyro[1], -14);
  const uint16_t steps[4] = {0, 2100, 2200, 2100};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(slot->raw[i].dt_us, steps[i]) << i;
  ASSERT_TRUE(core::detectFillSlot(kSensor, core::calibrationIdentity(), r.data(), 4, false, slot.get()));
  EXPECT_EQ(slot->raw[1].dt_us, 2100);
  EXPECT_EQ(slot->raw[3].gyro[1], INT16_MIN);
  EXPECT_FALSE(core::detectFillSlot(kSensor, core::calibrationIdentity(), r.data(), 0, false, slot.get()));
  EXPECT_FALSE(core::detectFillSlot(kSensor, core::calibrationIdentity(), r.data(), core::kCaptureSamples + 1,
                                    false, slot.get()));
}

TEST(Detect, ReversingNegatesTheCalibratedRateNotTheCounts) {
  // A header with a gyro bias (and gains): reversed in time, the body rate the calibration gives
  // is the forward rate negated at the same instant. Negating the counts (-c) instead would read
  // -(c - b) - 2b: off by twice the bias on every sample.
  frame_spec::Calibration cal = core::calibrationIdentity();
  const int16_t bias[3] = {143, -61, 9};
  const int32_t gain_ppm[3] = {2500, -1200, 0};
  for (int a = 0; a < 3; ++a) {
    cal.gyro_bias[a] = bias[a];
    cal.gyro_gain_ppm[a] = gain_ppm[a];
  }
  std::vector<ImuReading> r(5);
  const int16_t gz[5] = {0, 900, -4000, 32700, -32760};
  for (int i = 0; i < 5; ++i) {
    r[i] = ImuReading{};
    r[i].timestamp_us = static_cast<uint32_t>(i) * 2101;
    r[i].gyro[0] = static_cast<int16_t>(100 * i);
    r[i].gyro[1] = static_cast<int16_t>(-37 * i);
    r[i].gyro[2] = gz[i];
  }
  std::unique_ptr<core::CaptureSlot> fwd(new core::CaptureSlot()), rev(new core::CaptureSlot());
  ASSERT_TRUE(core::detectFillSlot(kSensor, cal, r.data(), 5, false, fwd.get()));
  ASSERT_TRUE(core::detectFillSlot(kSensor, cal, r.data(), 5, true, rev.get()));
  const core::CalibrationApplier ap = core::calibrationApplier(cal, kSensor);
  for (int i = 0; i < 5; ++i) {
    core::CalibratedSample f, b;
    calibrationApply(ap, fwd->raw[4 - i].accel, fwd->raw[4 - i].gyro, fwd->raw[4 - i].mag, &f);
    calibrationApply(ap, rev->raw[i].accel, rev->raw[i].gyro, rev->raw[i].mag, &b);
    for (int a = 0; a < 3; ++a) {
      if (a == 2 && i == 0) continue;  // 2 * 9 + 32760 does not fit an int16: saturated below
      EXPECT_NEAR(b.gyro_dps[a], -f.gyro_dps[a], 1e-3) << "sample " << i << " axis " << a;
    }
  }
  EXPECT_EQ(rev->raw[0].gyro[2], INT16_MAX);  // 2b - c = 32778 saturates
  EXPECT_EQ(rev->raw[1].gyro[2], -32682);     // 18 - 32700
  EXPECT_EQ(rev->raw[4].gyro[0], 286);        // 2 * 143 - 0
}

// The speed gate after the pipeline (round 8; server/tests/detect/test_speed_gate.py, the same
// streams): one sweep from a still to a still at 10.5 or 11 m/s on a 1 m lever is a core the
// counter-swing rule cannot answer, measured right (closing still, nothing clipped) above the
// 9 m/s point gate: only the interval's floor drops it; at 12.5 m/s it is a throw.
struct SweepResult {
  bool cut;
  core::CaptureSummary summary;
};
SweepResult sweepThroughThePipeline(double hand_speed_mps) {
  Stream s;
  s.still(3.0);
  const double w = hand_speed_mps / 1.0 * 180.0 / M_PI;
  s.add(0.5 / 0.7, 1.0, [=](double t) { return w * sin(2 * M_PI * 0.7 * t); });
  s.still(3.0);
  const std::vector<DetectWindow> windows = s.detect();
  if (windows.size() != 1) return {false, {}};
  const DetectWindow& win = windows[0];
  std::unique_ptr<core::CaptureSlot> slot(new core::CaptureSlot());
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  if (!core::detectFillSlot(kSensor, core::calibrationIdentity(), s.r.data() + win.start, win.end - win.start + 1,
                            !win.has_opening_still, slot.get())) {
    return {false, {}};
  }
  if (!core::pipelineRun(*slot, *scratch)) return {false, {}};
  return {true, slot->summary};
}

TEST(Detect, ASwingMeasuredRightAboveThePointGateIsNoThrow) {
  for (const double v : {10.5, 11.0}) {
    const SweepResult r = sweepThroughThePipeline(v);
    ASSERT_TRUE(r.cut) << "expected the " << v << " m/s sweep to be cut into one window and processed";
    EXPECT_NEAR(r.summary.peak_speed_mps, v, 0.02 * v);
    EXPECT_GE(r.summary.peak_speed_mps, kDefaultDetectSettings.min_peak_speed_mps);
    EXPECT_FALSE(core::detectAccepts(kDefaultDetectSettings, r.summary))
        << v << " m/s swing read " << r.summary.peak_speed_mps << " [" << r.summary.peak_speed_low_mps << ", "
        << r.summary.peak_speed_high_mps << "] accepted as a throw";
  }
  const SweepResult slow_throw = sweepThroughThePipeline(12.5);
  ASSERT_TRUE(slow_throw.cut);
  EXPECT_TRUE(core::detectAccepts(kDefaultDetectSettings, slow_throw.summary))
      << "12.5 m/s read " << slow_throw.summary.peak_speed_mps << " [" << slow_throw.summary.peak_speed_low_mps
      << ", " << slow_throw.summary.peak_speed_high_mps << "] dropped";
}

TEST(Detect, TheGateKeysOnTheIntervalAndKeepsThePointGate) {
  const float floor_mps = kDefaultDetectSettings.min_peak_high_mps;
  core::CaptureSummary s = {};
  auto with = [&](float peak, float high) {
    s.peak_speed_mps = peak;
    s.peak_speed_high_mps = high;
    return core::detectAccepts(kDefaultDetectSettings, s);
  };
  EXPECT_TRUE(with(10.7f, 15.0f));               // a 12 m/s throw read low, honest interval
  EXPECT_TRUE(with(12.0f, floor_mps));           // the floor itself is a throw
  EXPECT_FALSE(with(10.9f, floor_mps - 0.01f));  // a swing measured right
  EXPECT_FALSE(with(8.9f, 14.0f));               // under the point gate whatever the interval
  EXPECT_FALSE(with(NAN, NAN));
}

TEST(Detect, StateIsSmallAndFixed) {
  // The delay line (143 samples x 12 B) and a few counters: no buffer grows with the stream.
  EXPECT_LE(sizeof(core::ThrowDetector), 2560u);
}


// Issue 20 round 14: the whip peak is the largest squared box sum of the gyro counts, the first
// on a tie, the box reaching box_n - 1 samples before `first` (features.whip_peak).
TEST(Detect, TheWhipPeakIsTheLargestBoxSumFirstOnATie) {
  std::vector<core::ImuReading> r(600);
  uint32_t seed = 12345;
  for (auto& x : r) {
    for (int a = 0; a < 3; ++a) {
      seed = seed * 1103515245u + 12345u;
      x.gyro[a] = static_cast<int16_t>(static_cast<int32_t>((seed >> 16) % 20001) - 10000);
    }
  }
  const uint32_t box = 95;
  for (uint32_t first : {0u, 40u, 94u, 95u, 300u}) {
    const uint32_t last = first + 200;
    uint32_t expected = first;
    int64_t best = -1;
    for (uint32_t k = first; k <= last; ++k) {
      int64_t b[3] = {0, 0, 0};
      for (uint32_t i = k + 1 >= box ? k + 1 - box : 0; i <= k; ++i) {
        for (int a = 0; a < 3; ++a) b[a] += r[i].gyro[a];
      }
      const int64_t sq = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
      if (sq > best) best = sq, expected = k;
    }
    EXPECT_EQ(core::detectWhipPeak(r.data(), first, last, box), expected) << "first " << first;
  }
  // The release of a window with an open end: the whip plus the setting, kept inside the window.
  const core::DetectSettings& s = core::kDefaultDetectSettings;
  // A peak far from the whip gives way to it; one near it stands.
  EXPECT_EQ(core::detectWhipRelease(s, 500, 100, 0, 2000), static_cast<uint32_t>(500 + s.whip_release_n));
  EXPECT_EQ(core::detectWhipRelease(s, 500, 500 + s.whip_peak_after_n + 1, 0, 2000),
            static_cast<uint32_t>(500 + s.whip_release_n));
  EXPECT_EQ(core::detectWhipRelease(s, 500, 500 - s.whip_peak_before_n, 0, 2000),
            500u - s.whip_peak_before_n);
  EXPECT_EQ(core::detectWhipRelease(s, 500, 500 + s.whip_peak_after_n, 0, 2000),
            500u + s.whip_peak_after_n);
  EXPECT_EQ(core::detectWhipRelease(s, 10, 1500, 0, 2000), 0u);
  EXPECT_EQ(core::detectWhipRelease(s, 10, 1500, 20, 2000), 20u);
}

TEST(Detect, AStillMissingAtEitherEndIsAnOpenEnd) {
  core::CaptureSummary s{};
  EXPECT_FALSE(core::detectOpenEnd(s));
  s.flags = core::kFlagNoStillStart;
  EXPECT_TRUE(core::detectOpenEnd(s));
  s.flags = core::kFlagNoStillEnd;
  EXPECT_TRUE(core::detectOpenEnd(s));
  s.flags = core::kFlagNoStillStart | core::kFlagNoStillEnd;
  EXPECT_TRUE(core::detectOpenEnd(s));
  s.flags = static_cast<uint16_t>(~(core::kFlagNoStillStart | core::kFlagNoStillEnd));  // every other flag
  EXPECT_FALSE(core::detectOpenEnd(s));
}

}  // namespace
}  // namespace moladis
