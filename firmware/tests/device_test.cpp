// The state machine, transfer, resend, acknowledgement and capture holding of the core,
// driven through fake IMU, clock and BLE link.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "moladis/core/device.h"
#include "moladis/frame_spec/byte_order.h"
#include "moladis/frame_spec/status.h"
#include "test_support.h"

namespace moladis {
namespace {

using core::CommandResult;
using core::DeviceState;
using fakes::DeviceRig;
using testing::Bytes;

frame_spec::DeviceStatus statusOf(const DeviceRig& rig) {
  frame_spec::DeviceStatus st = {};
  const frame_spec::FrameError e = frame_spec::statusDecode(rig.ble.status.data(), rig.ble.status.size(), &st);
  EXPECT_TRUE(e.ok()) << frame_spec::frameResultName(e.result);
  return st;
}

class DeviceTest : public ::testing::Test {
 protected:
  DeviceRig rig{core::kLsm9ds1_16g};
  std::vector<core::ImuReading> readings = testing::syntheticThrow(core::kLsm9ds1_16g);

  // One capture, processed and held.
  uint16_t captureOne() {
    rig.capture(readings);
    EXPECT_EQ(rig.device.state(), DeviceState::Ready);
    return rig.store->newestHeld()->header.capture_id;
  }

  std::vector<Bytes> transferAll(uint16_t capture_id, uint16_t mtu) {
    if (!rig.ble.is_connected || rig.ble.mtu_value != mtu) rig.connect(mtu);
    rig.ble.notifications.clear();
    EXPECT_EQ(rig.startTransfer(capture_id), CommandResult::Ok);
    rig.drain();
    return rig.ble.notifications;
  }
};

TEST_F(DeviceTest, StartsIdleWithAnHonestStatus) {
  rig.device.poll();
  ASSERT_EQ(rig.ble.status.size(), frame_spec::kStatusBytes);
  const frame_spec::DeviceStatus st = statusOf(rig);
  EXPECT_EQ(st.state, static_cast<uint8_t>(DeviceState::Idle));
  EXPECT_EQ(st.battery_pct, 255);
  EXPECT_EQ(st.mtu, 23);
  EXPECT_EQ(st.captures_held, 0);
  EXPECT_EQ(st.oldest_capture_id, 0xFFFF);
  EXPECT_EQ(st.last_peak_speed_cmps, 0xFFFF);
  EXPECT_EQ(st.firmware[0], 1);
  // No boot report yet: version 2 says unknown IMU, no add-on, heap not measured.
  EXPECT_EQ(st.status_version, frame_spec::kStatusVersion);
  EXPECT_EQ(st.imu, static_cast<uint8_t>(frame_spec::StatusImu::Unknown));
  EXPECT_EQ(st.highg, static_cast<uint8_t>(frame_spec::StatusHighG::None));
  EXPECT_EQ(st.free_heap_bytes, frame_spec::kFreeHeapUnknown);
  ASSERT_FALSE(rig.display.shown.empty());
  EXPECT_EQ(rig.display.shown.back().screen, core::Screen::Idle);
}

TEST_F(DeviceTest, PhasesFollowTheThesisTimingWithoutBlocking) {
  rig.device.pressLeft();
  EXPECT_EQ(rig.device.state(), DeviceState::Stabilising);
  rig.advance(100);
  EXPECT_EQ(rig.display.shown.back().screen, core::Screen::Stabilising);
  EXPECT_EQ(rig.display.shown.back().seconds_left, 20);
  rig.advance(18800);  // 18.9 s in: not yet vibrating
  EXPECT_FALSE(rig.motor.is_on);
  EXPECT_EQ(rig.device.state(), DeviceState::Stabilising);
  rig.advance(200);  // 19.1 s: the 500 ms "get ready" buzz ends before the capture starts
  EXPECT_TRUE(rig.motor.is_on);
  rig.advance(500);
  EXPECT_FALSE(rig.motor.is_on);
  EXPECT_EQ(rig.device.state(), DeviceState::Stabilising);
  rig.advance(400);
  EXPECT_EQ(rig.device.state(), DeviceState::Capturing);
  EXPECT_EQ(rig.display.shown.back().screen, core::Screen::Capturing);

  rig.imu.replay(readings, rig.clock.now_ms * 1000u);
  rig.motor.edges.clear();
  rig.advance(5990);
  EXPECT_EQ(rig.device.state(), DeviceState::Capturing);
  rig.advance(30);
  // 2856 samples taken: the 200-200-200 ms "done" pattern, then processing, then ready.
  EXPECT_NE(rig.device.state(), DeviceState::Capturing);
  rig.advance(700);
  EXPECT_EQ(rig.device.state(), DeviceState::Ready);
  EXPECT_EQ(rig.motor.edges, (std::vector<bool>{true, false, true, false}));
  EXPECT_EQ(rig.display.shown.back().screen, core::Screen::Ready);
  EXPECT_NE(rig.display.shown.back().peak_speed_cmps, core::kNoPeak);
  const frame_spec::DeviceStatus st = statusOf(rig);
  EXPECT_EQ(st.state, static_cast<uint8_t>(DeviceState::Ready));
  EXPECT_EQ(st.captures_held, 1);
  EXPECT_EQ(st.oldest_capture_id, 1);
  EXPECT_EQ(st.last_peak_speed_cmps, rig.device.lastPeakSpeedCmps());
}

TEST_F(DeviceTest, ProcessingIsReportedBeforeItRuns) {
  std::vector<uint8_t> states;
  rig.device.pressLeft();
  while (rig.device.state() == DeviceState::Stabilising) rig.advance(10);
  rig.imu.replay(readings, rig.clock.now_ms * 1000u);
  while (rig.device.state() != DeviceState::Ready) {
    rig.advance(10);
    states.push_back(rig.ble.status[1]);
  }
  EXPECT_NE(std::find(states.begin(), states.end(), static_cast<uint8_t>(DeviceState::Processing)),
            states.end());
}

TEST_F(DeviceTest, TransferredCaptureDecodesToTheSamplesTaken) {
  rig.setTime(1767225600000ull);
  const uint16_t id = captureOne();
  const std::vector<Bytes> sent = transferAll(id, 247);
  EXPECT_EQ(rig.device.state(), DeviceState::Ready);  // sent, held until the ACK
  EXPECT_EQ(rig.ble.truncated, 0u);
  const auto d = testing::decodeLog(testing::logOf(sent));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->result.chunk_bytes, 242u);
  EXPECT_EQ(d->result.notifications, sent.size());
  ASSERT_EQ(d->raw.size(), core::kCaptureSamples);
  for (size_t i = 0; i < d->raw.size(); ++i) {
    const uint32_t expect_dt = i == 0 ? 0 : readings[i].timestamp_us - readings[i - 1].timestamp_us;
    ASSERT_EQ(d->raw[i].dt_us, expect_dt) << i;
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(d->raw[i].accel[a], readings[i].accel[a]) << i;
      ASSERT_EQ(d->raw[i].gyro[a], readings[i].gyro[a]) << i;
      ASSERT_EQ(d->raw[i].mag[a], readings[i].mag[a]) << i;
    }
  }
  EXPECT_EQ(d->traj.size(), core::kTrajSamples);
  EXPECT_EQ(d->header.capture_id, id);
  EXPECT_EQ(d->header.sensor_model, 1);
  EXPECT_EQ(d->header.accel_scale_ng, 732000u);
  EXPECT_TRUE(d->header.hasMag());
  EXPECT_EQ(d->header.traj_stride, core::kTrajStride);
  // SET_TIME came 21.0 s of uptime before the first sample.
  EXPECT_EQ(d->header.start_unix_ms, 1767225600000ull + (d->header.start_uptime_ms - 1000));
  EXPECT_EQ(d->end.crc32, rig.store->findHeld(id)->crc32);
}

TEST_F(DeviceTest, NotificationsNeverExceedTheMtu) {
  const uint16_t id = captureOne();
  for (uint16_t mtu : {23, 24, 100, 185, 247, 517}) {
    const std::vector<Bytes> sent = transferAll(id, mtu);
    const uint32_t chunk = frame_spec::chunkBytesForMtu(mtu);
    const uint32_t stream = rig.device.transferEncoder()->streamBytes();
    EXPECT_EQ(sent.size(), (stream + chunk - 1) / chunk) << mtu;
    for (const Bytes& n : sent) ASSERT_LE(n.size(), std::min<size_t>(mtu, 247) - 3) << mtu;
    EXPECT_EQ(rig.ble.truncated, 0u) << mtu;
    const auto d = testing::decodeLog(testing::logOf(sent));
    EXPECT_TRUE(d->result.error.ok()) << mtu << ": " << testing::errorName(d->result);
  }
}

TEST_F(DeviceTest, ResendFillsLostNotificationsByteForByte) {
  const uint16_t id = captureOne();
  const std::vector<Bytes> sent = transferAll(id, 185);
  ASSERT_GT(sent.size(), 20u);
  const std::set<uint16_t> lost = {0, 3, 7, 8, static_cast<uint16_t>(sent.size() - 1)};
  std::vector<Bytes> received;
  for (const Bytes& n : sent) {
    if (!lost.count(testing::seqOf(n))) received.push_back(n);
  }
  const auto gap = testing::decodeLog(testing::logOf(received));
  EXPECT_EQ(gap->result.error.result, frame_spec::FrameResult::SequenceGap);

  rig.ble.notifications.clear();
  EXPECT_EQ(rig.resend(id, 0, 0), CommandResult::Ok);
  EXPECT_EQ(rig.resend(id, 3, 3), CommandResult::Ok);
  EXPECT_EQ(rig.resend(id, 7, 8), CommandResult::Ok);
  EXPECT_EQ(rig.resend(id, static_cast<uint16_t>(sent.size() - 1), 0xFFFF), CommandResult::Ok);
  EXPECT_EQ(rig.device.state(), DeviceState::Transferring);
  rig.drain();
  ASSERT_EQ(rig.ble.notifications.size(), lost.size());
  for (const Bytes& n : rig.ble.notifications) {
    const uint16_t seq = testing::seqOf(n);
    EXPECT_TRUE(lost.count(seq)) << seq;
    EXPECT_EQ(n, sent[seq]) << "resend of " << seq << " differs from the original";
    received.push_back(n);  // resends arrive late, after everything else
  }
  const auto d = testing::decodeLog(testing::logOf(received));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->raw.size(), core::kCaptureSamples);
}

TEST_F(DeviceTest, ResendServesHolesBeforeTheRestOfTheTransfer) {
  const uint16_t id = captureOne();
  rig.connect(247);
  ASSERT_EQ(rig.startTransfer(id), CommandResult::Ok);
  rig.clock.now_ms += 1;
  rig.device.poll();  // one poll: notifications_per_poll of them
  const size_t first = rig.ble.notifications.size();
  ASSERT_GT(first, 2u);
  EXPECT_EQ(rig.resend(id, 1, 1), CommandResult::Ok);
  rig.clock.now_ms += 1;
  rig.device.poll();
  EXPECT_EQ(testing::seqOf(rig.ble.notifications[first]), 1);
  EXPECT_EQ(testing::seqOf(rig.ble.notifications[first + 1]), first);
}

TEST_F(DeviceTest, ResendRefusesWhatDoesNotExist) {
  const uint16_t id = captureOne();
  EXPECT_EQ(rig.resend(id, 0, 3), CommandResult::BadRange);  // never started: no chunk size yet
  const std::vector<Bytes> sent = transferAll(id, 247);
  const uint16_t last = static_cast<uint16_t>(sent.size() - 1);
  EXPECT_EQ(rig.resend(id, 5, 4), CommandResult::BadRange);
  EXPECT_EQ(rig.resend(id, 0, static_cast<uint16_t>(last + 1)), CommandResult::BadRange);
  EXPECT_EQ(rig.resend(id, static_cast<uint16_t>(last + 1), 0xFFFF), CommandResult::BadRange);
  EXPECT_EQ(rig.resend(static_cast<uint16_t>(id + 1), 0, 0), CommandResult::NoSuchCapture);
  EXPECT_EQ(statusOf(rig).last_result, static_cast<uint8_t>(CommandResult::NoSuchCapture));
  EXPECT_EQ(rig.device.state(), DeviceState::Ready);
}

TEST_F(DeviceTest, AckWithTheRightCrcFreesTheCaptureAndOnlyThen) {
  const uint16_t id = captureOne();
  const std::vector<Bytes> sent = transferAll(id, 247);
  const auto d = testing::decodeLog(testing::logOf(sent));
  ASSERT_TRUE(d->result.error.ok());
  EXPECT_EQ(rig.ack(id, d->end.crc32 ^ 1u), CommandResult::CrcMismatch);
  EXPECT_EQ(rig.store->heldCount(), 1);
  EXPECT_EQ(statusOf(rig).last_result, static_cast<uint8_t>(CommandResult::CrcMismatch));
  EXPECT_EQ(rig.ack(static_cast<uint16_t>(id + 7), d->end.crc32), CommandResult::NoSuchCapture);
  EXPECT_EQ(rig.store->heldCount(), 1);
  EXPECT_EQ(rig.ack(id, d->end.crc32), CommandResult::Ok);
  EXPECT_EQ(rig.store->heldCount(), 0);
  EXPECT_EQ(rig.device.state(), DeviceState::Acknowledged);
  rig.advance(20);
  const frame_spec::DeviceStatus st = statusOf(rig);
  EXPECT_EQ(st.state, static_cast<uint8_t>(DeviceState::Acknowledged));
  EXPECT_EQ(st.captures_held, 0);
  EXPECT_EQ(st.oldest_capture_id, 0xFFFF);
  EXPECT_NE(st.last_peak_speed_cmps, 0xFFFF);  // the newest capture's peak stays on show
  EXPECT_EQ(rig.display.shown.back().screen, core::Screen::Acknowledged);
  // A second ACK of a freed capture is an error, not a crash.
  EXPECT_EQ(rig.ack(id, d->end.crc32), CommandResult::NoSuchCapture);
}

TEST_F(DeviceTest, AckIsCheckedEvenWithoutATransferInThisConnection) {
  const uint16_t id = captureOne();
  const std::vector<Bytes> sent = transferAll(id, 247);
  const uint32_t crc = testing::decodeLog(testing::logOf(sent))->end.crc32;
  rig.disconnect();
  rig.advance(50);
  rig.connect(247);
  EXPECT_EQ(rig.ack(id, crc), CommandResult::Ok);
  EXPECT_EQ(rig.store->heldCount(), 0);
}

TEST_F(DeviceTest, HoldsTwoCapturesThenRefusesWithBusy) {
  const uint16_t first = captureOne();
  const uint16_t second = captureOne();
  EXPECT_NE(first, second);
  EXPECT_EQ(rig.store->heldCount(), 2);
  EXPECT_EQ(statusOf(rig).oldest_capture_id, first);

  rig.advance(1000);  // the "capture done" buzz is over
  rig.motor.edges.clear();
  rig.device.pressLeft();
  EXPECT_EQ(rig.device.lastResult(), CommandResult::Busy);
  EXPECT_EQ(rig.device.state(), DeviceState::Ready);
  rig.advance(20);
  EXPECT_EQ(rig.display.shown.back().screen, core::Screen::Busy);
  EXPECT_EQ(statusOf(rig).last_result, static_cast<uint8_t>(CommandResult::Busy));
  rig.advance(500);
  EXPECT_EQ(rig.motor.edges, (std::vector<bool>{true, false, true, false, true, false}));
  rig.advance(2600);
  EXPECT_EQ(rig.display.shown.back().screen, core::Screen::Ready);

  // The same through the control characteristic.
  frame_spec::ControlCommand start = {};
  start.op = frame_spec::CommandOp::StartCapture;
  EXPECT_EQ(rig.command(start), CommandResult::Busy);

  // Both captures are intact and come out oldest first.
  const std::vector<Bytes> a = transferAll(0xFFFF, 247);
  const auto da = testing::decodeLog(testing::logOf(a));
  ASSERT_TRUE(da->result.error.ok());
  EXPECT_EQ(da->header.capture_id, first);
  EXPECT_EQ(rig.ack(first, da->end.crc32), CommandResult::Ok);
  const std::vector<Bytes> b = transferAll(0xFFFF, 247);
  const auto db = testing::decodeLog(testing::logOf(b));
  ASSERT_TRUE(db->result.error.ok());
  EXPECT_EQ(db->header.capture_id, second);

  // One slot is free again: a new capture is accepted.
  rig.device.pressLeft();
  EXPECT_EQ(rig.device.lastResult(), CommandResult::Ok);
  EXPECT_EQ(rig.device.state(), DeviceState::Stabilising);
}

TEST_F(DeviceTest, OneCaptureIsSentAtATime) {
  const uint16_t first = captureOne();
  const uint16_t second = captureOne();
  const std::vector<Bytes> a = transferAll(first, 247);
  const uint32_t crc_a = testing::decodeLog(testing::logOf(a))->end.crc32;
  ASSERT_EQ(rig.startTransfer(second), CommandResult::Ok);
  rig.clock.now_ms += 1;
  rig.device.poll();
  // While the second is being sent, a resend of the first would mix the two streams.
  EXPECT_EQ(rig.resend(first, 0, 0), CommandResult::Busy);
  // The ACK of the first is fine and does not stop the second.
  EXPECT_EQ(rig.ack(first, crc_a), CommandResult::Ok);
  EXPECT_EQ(rig.device.state(), DeviceState::Transferring);
  rig.ble.notifications.clear();
  rig.drain();
  EXPECT_EQ(rig.device.state(), DeviceState::Ready);
  EXPECT_EQ(rig.store->heldCount(), 1);
  EXPECT_FALSE(rig.ble.notifications.empty());
}

TEST_F(DeviceTest, SmallerMtuAfterReconnectAnswersMtuChangedAndRestartWorks) {
  const uint16_t id = captureOne();
  rig.connect(247);
  ASSERT_EQ(rig.startTransfer(id), CommandResult::Ok);
  for (int i = 0; i < 3; ++i) {
    rig.clock.now_ms += 1;
    rig.device.poll();
  }
  const size_t before = rig.ble.notifications.size();
  rig.disconnect();
  rig.advance(100);
  EXPECT_EQ(rig.device.state(), DeviceState::Ready);  // paused, capture kept
  EXPECT_EQ(rig.ble.notifications.size(), before);
  EXPECT_EQ(rig.store->heldCount(), 1);

  rig.connect(23);
  EXPECT_EQ(rig.resend(id, static_cast<uint16_t>(before), 0xFFFF), CommandResult::MtuChanged);
  rig.advance(10);
  EXPECT_EQ(statusOf(rig).last_result, static_cast<uint8_t>(CommandResult::MtuChanged));
  EXPECT_EQ(statusOf(rig).mtu, 23);
  const std::vector<Bytes> sent = transferAll(id, 23);
  const auto d = testing::decodeLog(testing::logOf(sent));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->result.chunk_bytes, 18u);
}

TEST_F(DeviceTest, LargerMtuAfterReconnectResumesWithTheOriginalChunks) {
  const uint16_t id = captureOne();
  rig.connect(100);
  ASSERT_EQ(rig.startTransfer(id), CommandResult::Ok);
  for (int i = 0; i < 4; ++i) {
    rig.clock.now_ms += 1;
    rig.device.poll();
  }
  std::vector<Bytes> received = rig.ble.notifications;
  rig.disconnect();
  rig.connect(247);
  rig.ble.notifications.clear();
  EXPECT_EQ(rig.resend(id, static_cast<uint16_t>(received.size()), 0xFFFF), CommandResult::Ok);
  rig.drain();
  received.insert(received.end(), rig.ble.notifications.begin(), rig.ble.notifications.end());
  const auto d = testing::decodeLog(testing::logOf(received));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->result.chunk_bytes, frame_spec::chunkBytesForMtu(100));
}

TEST_F(DeviceTest, FullStackDelaysButLosesNothing) {
  const uint16_t id = captureOne();
  rig.connect(247);
  rig.ble.refuse_next = 25;
  ASSERT_EQ(rig.startTransfer(id), CommandResult::Ok);
  rig.drain();
  const auto d = testing::decodeLog(testing::logOf(rig.ble.notifications));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  for (size_t i = 0; i < rig.ble.notifications.size(); ++i) {
    EXPECT_EQ(testing::seqOf(rig.ble.notifications[i]), i);
  }
}

TEST_F(DeviceTest, AbortStopsTheTransferAndKeepsTheCapture) {
  const uint16_t id = captureOne();
  rig.connect(247);
  ASSERT_EQ(rig.startTransfer(id), CommandResult::Ok);
  rig.clock.now_ms += 1;
  rig.device.poll();
  const size_t sent = rig.ble.notifications.size();
  frame_spec::ControlCommand abort = {};
  abort.op = frame_spec::CommandOp::Abort;
  EXPECT_EQ(rig.command(abort), CommandResult::Ok);
  rig.advance(100);
  EXPECT_EQ(rig.ble.notifications.size(), sent);
  EXPECT_EQ(rig.device.state(), DeviceState::Ready);
  EXPECT_EQ(rig.store->heldCount(), 1);
}

TEST_F(DeviceTest, TransferIsRefusedWhileCapturing) {
  const uint16_t id = captureOne();
  rig.connect(247);
  rig.device.pressLeft();
  EXPECT_EQ(rig.startTransfer(id), CommandResult::Busy);
  EXPECT_EQ(rig.resend(id, 0, 0), CommandResult::Busy);
  rig.advance(20100);
  EXPECT_EQ(rig.device.state(), DeviceState::Capturing);
  EXPECT_EQ(rig.startTransfer(id), CommandResult::Busy);
}

TEST_F(DeviceTest, StartCaptureIsRefusedWhileTransferring) {
  const uint16_t id = captureOne();
  rig.connect(23);
  ASSERT_EQ(rig.startTransfer(id), CommandResult::Ok);
  rig.device.pressLeft();
  EXPECT_EQ(rig.device.lastResult(), CommandResult::Busy);
  EXPECT_EQ(rig.device.state(), DeviceState::Transferring);
}

TEST_F(DeviceTest, MalformedCommandsAreNamedInTheStatus) {
  rig.connect(247);
  const uint8_t unknown[] = {0x09, 0x00};
  EXPECT_EQ(rig.device.onControlWrite(unknown, sizeof unknown), CommandResult::UnknownCommand);
  EXPECT_EQ(statusOf(rig).last_result, static_cast<uint8_t>(CommandResult::UnknownCommand));
  const uint8_t short_ack[] = {0x04, 0x01, 0x00};
  EXPECT_EQ(rig.device.onControlWrite(short_ack, sizeof short_ack), CommandResult::BadLength);
  EXPECT_EQ(statusOf(rig).last_result, static_cast<uint8_t>(CommandResult::BadLength));
  EXPECT_EQ(rig.device.onControlWrite(nullptr, 0), CommandResult::BadLength);
  EXPECT_EQ(rig.startTransfer(0xFFFF), CommandResult::NoSuchCapture);
  EXPECT_EQ(rig.device.state(), DeviceState::Idle);
}

TEST_F(DeviceTest, RightButtonCancelsTheCountdown) {
  rig.device.pressLeft();
  rig.advance(3000);
  rig.device.pressRight();
  EXPECT_EQ(rig.device.state(), DeviceState::Idle);
  EXPECT_EQ(rig.store->heldCount(), 0);
  rig.advance(20000);
  EXPECT_EQ(rig.device.state(), DeviceState::Idle);
  EXPECT_FALSE(rig.store->full());
}

TEST_F(DeviceTest, SilentImuEndsInErrorWithoutHoldingAnything) {
  rig.device.pressLeft();
  rig.advance(20000 + core::kDefaultDeviceSettings.capture_timeout_ms + 100);
  EXPECT_EQ(rig.device.state(), DeviceState::Error);
  EXPECT_EQ(rig.store->heldCount(), 0);
  rig.device.pressRight();
  EXPECT_EQ(rig.device.state(), DeviceState::Idle);
}

TEST_F(DeviceTest, ShortCaptureEndsByTimeoutAndIsStillSent) {
  std::vector<core::ImuReading> few(readings.begin(), readings.begin() + 500);
  rig.capture(few);
  EXPECT_EQ(rig.device.state(), DeviceState::Ready);
  const std::vector<Bytes> sent = transferAll(0xFFFF, 247);
  const auto d = testing::decodeLog(testing::logOf(sent));
  ASSERT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
  EXPECT_EQ(d->raw.size(), 500u);
  EXPECT_EQ(d->traj.size(), (500u + core::kTrajStride - 1) / core::kTrajStride);
}

TEST_F(DeviceTest, CaptureIdsContinueFromAStoredValue) {
  rig.device.setNextCaptureId(41);
  EXPECT_EQ(captureOne(), 41);
  EXPECT_EQ(captureOne(), 42);
}

TEST_F(DeviceTest, StatusNamesTheBootReportImuHighGAndHeap) {
  rig.device.setBootReport(core::BootReport{core::ImuKind::Bmi270Bmm150, core::HighGKind::Adxl375, 28431});
  rig.device.poll();
  frame_spec::DeviceStatus st = statusOf(rig);
  EXPECT_EQ(st.imu, static_cast<uint8_t>(frame_spec::StatusImu::Bmi270Bmm150));
  EXPECT_EQ(st.highg, static_cast<uint8_t>(frame_spec::StatusHighG::Adxl375));
  EXPECT_EQ(st.free_heap_bytes, 28431);

  // A heap above the u16 saturates rather than wrapping; the other IMU and add-on map too.
  rig.device.setBootReport(core::BootReport{core::ImuKind::Lsm9ds1, core::HighGKind::H3lis331dl, 70000});
  rig.device.pressLeft();  // a state change publishes the status again
  rig.device.poll();
  st = statusOf(rig);
  EXPECT_EQ(st.imu, static_cast<uint8_t>(frame_spec::StatusImu::Lsm9ds1));
  EXPECT_EQ(st.highg, static_cast<uint8_t>(frame_spec::StatusHighG::H3lis331dl));
  EXPECT_EQ(st.free_heap_bytes, 0xFFFF);
}

}  // namespace
}  // namespace moladis
