// pipeline_interval.cpp's finaliseInterval: the one place the interval's ends are set
// (pipeline.py's combination of moladis-1.6's spread, the sensor noise and moladis-1.7's peak).
#include <gtest/gtest.h>

#include "moladis/core/interval_calibration.h"
#include "moladis/core/pipeline/interval.h"

namespace moladis {
namespace {

using core::pipeline::IntervalParts;
using core::pipeline::PeakRange;
using core::pipeline::finaliseInterval;
using core::pipeline::peakReconstructed;

IntervalParts parts(float peak, float down, float up, float noise) {
  IntervalParts p = {};
  p.lever_arm_peak_mps = peak;
  p.down_mps = down;
  p.up_mps = up;
  p.noise_mps = noise;
  return p;
}

TEST(FinaliseInterval, SpreadAndNoiseAroundTheLeverArmPeak) {
  const PeakRange r = finaliseInterval(parts(25.0f, 0.5f, 0.25f, 0.125f));
  EXPECT_FLOAT_EQ(r.low_mps, 25.0f - 0.5f - 0.125f);
  EXPECT_FLOAT_EQ(r.high_mps, 25.0f + 0.25f + 0.125f);
}

TEST(FinaliseInterval, LowEndNeverBelowZero) {
  const PeakRange r = finaliseInterval(parts(0.3f, 0.5f, 0.0f, 0.1f));
  EXPECT_EQ(r.low_mps, 0.0f) << "expected the low end clamped at 0 m/s, got " << r.low_mps;
  EXPECT_FLOAT_EQ(r.high_mps, 0.4f);
}

TEST(FinaliseInterval, WidenedToIncludeTheSmoothRefitsPeak) {
  IntervalParts above = parts(25.0f, 0.5f, 0.5f, 0.0f);
  above.smooth_refitted = true;
  above.smooth_peak_mps = 27.0f;  // 1.7 moved the number above 1.6's range
  PeakRange r = finaliseInterval(above);
  EXPECT_FLOAT_EQ(r.low_mps, 24.5f);
  EXPECT_FLOAT_EQ(r.high_mps, 27.0f);

  IntervalParts below = above;
  below.smooth_peak_mps = 23.0f;
  r = finaliseInterval(below);
  EXPECT_FLOAT_EQ(r.low_mps, 23.0f);
  EXPECT_FLOAT_EQ(r.high_mps, 25.5f);

  IntervalParts inside = above;
  inside.smooth_peak_mps = 25.2f;  // inside 1.6's range: nothing moves
  r = finaliseInterval(inside);
  EXPECT_FLOAT_EQ(r.low_mps, 24.5f);
  EXPECT_FLOAT_EQ(r.high_mps, 25.5f);
}

TEST(FinaliseInterval, TheSmoothPeakCountsOnlyWhenARunWasRefitted) {
  IntervalParts p = parts(25.0f, 0.5f, 0.5f, 0.0f);
  p.smooth_peak_mps = 30.0f;  // left over: smooth_refitted is false
  const PeakRange r = finaliseInterval(p);
  EXPECT_FLOAT_EQ(r.high_mps, 25.5f);
}

// Issue 22: peak_speed_reconstructed follows the strategy that gave the number (policy.py;
// server/tests/kinematics/test_flags.py has the server's case). The smooth refit alone (every
// lever-arm stretch fell back) still gives a reconstructed number; nothing modelled gives none.
TEST(PeakReconstructed, TheSmoothRefitAloneGivesAReconstructedNumber) {
  IntervalParts p = parts(25.0f, 0.5f, 0.25f, 0.125f);
  p.smooth_refitted = true;
  p.smooth_peak_mps = 26.0f;
  EXPECT_TRUE(peakReconstructed(p, /*lever_arm_modelled=*/false));
  EXPECT_TRUE(peakReconstructed(p, true));
}

TEST(PeakReconstructed, NothingModelledIsNotReconstructed) {
  const IntervalParts p = parts(25.0f, 0.0f, 0.0f, 0.125f);
  EXPECT_FALSE(peakReconstructed(p, false));
  EXPECT_TRUE(peakReconstructed(p, true));
}

}  // namespace
// interval_calibration.cpp (r4-cal): the class's ends, as interval_calibration.interval_ends.
TEST(IntervalEnds, AClosingStillIsClosedWhateverTheTime) {
  EXPECT_EQ(core::intervalEnds(true, 0.2f), core::IntervalEnds::Closed);
  EXPECT_EQ(core::intervalEnds(true, 5.0f), core::IntervalEnds::Closed);
}

TEST(IntervalEnds, NoClosingStillSplitsAtTheBoundary) {
  EXPECT_EQ(core::intervalEnds(false, 0.4f), core::IntervalEnds::ShortOpen);
  EXPECT_EQ(core::intervalEnds(false, core::kIntervalShortOpenMaxS), core::IntervalEnds::ShortOpen);
  EXPECT_EQ(core::intervalEnds(false, core::kIntervalShortOpenMaxS + 0.01f), core::IntervalEnds::LongOpen);
}

// Issue 20 round 14: no still at either end is its own class, whatever the time; a closing still wins.
TEST(IntervalEnds, NoStillAtEitherEndIsUnanchored) {
  EXPECT_EQ(core::intervalEnds(false, 0.4f, false), core::IntervalEnds::Unanchored);
  EXPECT_EQ(core::intervalEnds(false, 5.0f, false), core::IntervalEnds::Unanchored);
  EXPECT_EQ(core::intervalEnds(true, 5.0f, false), core::IntervalEnds::Closed);
}

TEST(IntervalCalibrate, TheEndsPickTheRow) {
  // A 20 m/s peak with no spread: each side is its class's floor, so the four rows show.
  for (uint8_t e = 0; e < 4; ++e) {
    float low = 20.0f, high = 20.0f;
    core::intervalCalibrate(20.0f, 1, false, static_cast<core::IntervalEnds>(e), &low, &high);
    const core::IntervalClassCalibration& c = core::kIntervalCalibration[e][0][1];
    EXPECT_FLOAT_EQ(low, 20.0f - c.floor_down * 20.0f) << "ends " << int(e);
    EXPECT_FLOAT_EQ(high, 20.0f + c.floor_up * 20.0f) << "ends " << int(e);
  }
}

}  // namespace moladis
