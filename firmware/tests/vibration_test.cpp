// Vibration patterns are played without blocking, edge by edge.
#include <gtest/gtest.h>

#include "host_fakes.h"
#include "moladis/core/vibration.h"

namespace moladis {
namespace {

TEST(Vibration, CaptureDoneIsTheThesisPattern) {
  fakes::FakeMotor motor;
  core::VibrationPlayer player(motor);
  player.play(core::Vibration::CaptureDone, 1000);
  EXPECT_TRUE(motor.is_on);
  player.poll(1199);
  EXPECT_TRUE(motor.is_on);
  player.poll(1200);
  EXPECT_FALSE(motor.is_on);
  player.poll(1400);
  EXPECT_TRUE(motor.is_on);
  player.poll(1599);
  EXPECT_TRUE(player.playing());
  player.poll(1600);
  EXPECT_FALSE(motor.is_on);
  EXPECT_FALSE(player.playing());
  EXPECT_EQ(motor.edges, (std::vector<bool>{true, false, true, false}));
}

TEST(Vibration, LatePollStillEndsOff) {
  fakes::FakeMotor motor;
  core::VibrationPlayer player(motor);
  player.play(core::Vibration::Refused, 0);
  player.poll(5000);  // the loop was busy: every edge is caught up at once
  EXPECT_FALSE(motor.is_on);
  EXPECT_FALSE(player.playing());
}

TEST(Vibration, StartingIsHalfASecond) {
  fakes::FakeMotor motor;
  core::VibrationPlayer player(motor);
  player.play(core::Vibration::CaptureStarting, 10);
  player.poll(509);
  EXPECT_TRUE(motor.is_on);
  player.poll(510);
  EXPECT_FALSE(motor.is_on);
}

}  // namespace
}  // namespace moladis
