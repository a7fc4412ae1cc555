// The deferred choice at the reach on the device (detect.h reach_defer, device_continuous.cpp
// takeWindow): the reach's forward window waits in the work slot while the detector waits for a
// closing still; start_transfer says Busy meanwhile; the window kept is the one the detector
// finally gives (the reversed one a late still closes, or the candidate at the time-out), the
// same one ThrowDetector alone gives on the same stream.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "detect_streams.h"
#include "device_rig.h"
#include "moladis/core/session_vault.h"

namespace moladis {
namespace {

using core::CommandResult;
using core::DetectWindow;
using fakes::DeviceRig;

// The device runs kDefaultDetectSettings, where reach_defer is on (Detect.TheDeferredChoiceIsTheDefault).
const core::DetectSettings& kDefer = core::kDefaultDetectSettings;

// The windows ThrowDetector alone cuts (candidates left out) and the reading after which it
// handed out the first candidate (or -1).
std::vector<DetectWindow> alone(const testing::Stream& s, long* candidate_at) {
  core::ThrowDetector d(kDefer, testing::kSensor);
  std::vector<DetectWindow> out;
  DetectWindow w;
  *candidate_at = -1;
  for (size_t i = 0; i < s.r.size(); ++i) {
    if (!d.push(s.r[i], &w)) continue;
    if (!w.candidate) {
      out.push_back(w);
    } else if (*candidate_at < 0) {
      *candidate_at = static_cast<long>(i);
    }
  }
  if (d.finish(&w)) out.push_back(w);
  return out;
}

// Continuous mode; the stream replayed, with start_transfer tried once
// while the detector holds its candidate. Returns what that start_transfer said.
CommandResult streamTryingATransfer(DeviceRig* rig, const testing::Stream& s) {
  rig->attachSessionVault();
  EXPECT_EQ(rig->setMode(frame_spec::DeviceMode::Continuous), CommandResult::Ok);
  CommandResult during = CommandResult::Ok;
  bool tried = false;
  rig->stream(s.r, [&] {
    if (!tried && rig->device.sampler() != nullptr && rig->device.sampler()->detector().holdsCandidate()) {
      tried = true;
      during = rig->startTransfer(frame_spec::kOldestCapture);
    }
    return false;
  });
  EXPECT_TRUE(tried) << "the detector never held a candidate";
  rig->advance(50);  // past the time-out of a window the stream's end left armed
  return during;
}

uint32_t keptSampleCount(const DeviceRig& rig) {
  uint16_t id = 0;
  core::VaultThrowInfo info = {};
  if (!rig.vault()->oldest(&id) || !rig.vault()->info(id, &info)) return 0;
  return info.sample_count;
}

TEST(DeviceDefer, ALateStillKeepsTheReversedWindowItCloses) {
  const testing::Stream s = testing::lateStill(1.8);
  long candidate_at = -1;
  const std::vector<DetectWindow> want = alone(s, &candidate_at);
  ASSERT_EQ(want.size(), 1u);
  ASSERT_GE(candidate_at, 0);
  ASSERT_TRUE(want[0].closed_by_still && !want[0].has_opening_still) << "the premise (Detect.DeferredChoice*)";
  std::unique_ptr<DeviceRig> rig(new DeviceRig(testing::kSensor));
  EXPECT_EQ(streamTryingATransfer(rig.get(), s), CommandResult::Busy) << "the work slot holds the candidate";
  EXPECT_EQ(rig->device.throwsKept() + rig->device.windowsGated(), 1u);
  EXPECT_EQ(rig->device.throwsLost(), 0u);
  ASSERT_EQ(rig->device.throwsKept(), 1u) << "the synthetic turn read as a swing";
  EXPECT_EQ(keptSampleCount(*rig), want[0].end - want[0].start + 1);
  EXPECT_FALSE(rig->device.sampler()->detector().holdsCandidate());
  EXPECT_EQ(rig->startTransfer(frame_spec::kOldestCapture), CommandResult::Ok) << "no candidate waits now";
}

TEST(DeviceDefer, TheTimeOutFirstKeepsTheCandidateCopiedAtTheReach) {
  const testing::Stream s = testing::lateStill(10.0);
  long candidate_at = -1;
  const std::vector<DetectWindow> want = alone(s, &candidate_at);
  ASSERT_EQ(want.size(), 1u);
  ASSERT_TRUE(want[0].from_candidate && want[0].has_opening_still);
  std::unique_ptr<DeviceRig> rig(new DeviceRig(testing::kSensor));
  EXPECT_EQ(streamTryingATransfer(rig.get(), s), CommandResult::Busy);
  EXPECT_EQ(rig->device.throwsLost(), 0u) << "the candidate's samples were in the work slot, not only the ring";
  ASSERT_EQ(rig->device.throwsKept(), 1u) << "the synthetic turn read as a swing";
  EXPECT_EQ(keptSampleCount(*rig), want[0].end - want[0].start + 1);
}

}  // namespace
}  // namespace moladis
