// Button debouncing and the battery estimate.
#include <gtest/gtest.h>

#include "moladis/core/inputs.h"

namespace moladis {
namespace {

TEST(Debouncer, BouncesDoNotCountAndAPressCountsOnce) {
  core::Debouncer d(30);
  EXPECT_FALSE(d.update(true, 0));
  EXPECT_FALSE(d.update(false, 5));  // bounce
  EXPECT_FALSE(d.update(true, 8));
  EXPECT_FALSE(d.update(true, 37));
  EXPECT_TRUE(d.update(true, 38));   // 30 ms stable
  EXPECT_FALSE(d.update(true, 500)); // held: no repeat
  EXPECT_FALSE(d.update(false, 600));
  EXPECT_FALSE(d.update(false, 640));
  EXPECT_FALSE(d.pressed());
  EXPECT_FALSE(d.update(true, 700));
  EXPECT_TRUE(d.update(true, 731));
}

TEST(Battery, CurveEndsAndMiddle) {
  EXPECT_EQ(core::batteryPercentFromMillivolts(0), 255);
  EXPECT_EQ(core::batteryPercentFromMillivolts(3000), 0);
  EXPECT_EQ(core::batteryPercentFromMillivolts(4300), 100);
  EXPECT_EQ(core::batteryPercentFromMillivolts(3800), 50);
  EXPECT_EQ(core::batteryPercentFromMillivolts(3775), 45);
}

}  // namespace
}  // namespace moladis
