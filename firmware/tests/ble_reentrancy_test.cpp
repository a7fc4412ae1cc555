// The sketch's ArduinoBleLink and the core's Device against a fake ArduinoBLE with the real
// stack's semantics (tests/fake_arduino/fake_ble.h): writeValue() spins in poll() while the
// controller is full, and that poll() delivers the central's commands, MTU exchanges,
// disconnects and reconnects re-entrantly. Seeded random centrals (thousands of re-entrant
// dispatches in all, under ASan + UBSan) must get the capture byte-exact, never a cut
// notification, and the capture must stay held until the one right ACK.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <map>
#include <memory>
#include <random>

#include "ble_link.h"
#include "fake_arduino/fake_ble.h"
#include "fake_flash_vault.h"
#include "host_fakes.h"
#include "moladis/core/device.h"
#include "moladis/frame_spec/control_command.h"
#include "moladis/frame_spec/status.h"
#include "test_support.h"

namespace moladis {
namespace {

using fakeble::Bytes;
using frame_spec::CommandOp;
using frame_spec::ControlCommand;

const char* const kData = "4d4f4c41-0002-4a8e-9c1b-2f5d3e7a6b10";
const char* const kControl = "4d4f4c41-0003-4a8e-9c1b-2f5d3e7a6b10";
const char* const kStatus = "4d4f4c41-0004-4a8e-9c1b-2f5d3e7a6b10";
const uint16_t kMtus[] = {23, 64, 185, 247, 247, 247, 517};

class ControllerClock final : public core::Clock {
 public:
  uint32_t nowMs() const override { return fakeble::controller().now_ms; }
};

// One capture, made once (the pipeline is the slow part under ASan) and copied per seed.
const core::CaptureStore& heldCapture() {
  static std::unique_ptr<core::CaptureStore> store = [] {
    fakes::DeviceRig rig(core::kLsm9ds1_16g);
    rig.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
    EXPECT_EQ(rig.device.state(), core::DeviceState::Ready);
    return std::unique_ptr<core::CaptureStore>(new core::CaptureStore(*rig.store));
  }();
  return *store;
}

Bytes command(const ControlCommand& c) {
  uint8_t bytes[frame_spec::kCommandBytesMax];
  const size_t n = frame_spec::commandEncode(c, bytes, sizeof bytes);
  return Bytes(bytes, bytes + n);
}

struct Outcome {
  bool acknowledged = false;
  uint64_t reentrant = 0;
  uint64_t polls = 0;
};

// A central with a random mind: connects, exchanges an MTU, subscribes, starts the transfer,
// asks for what it lacks, drops the link, sends rubbish and wrong ACKs, and ACKs right once it
// holds every notification of one chunk size.
Outcome runSeed(uint32_t seed) {
  fakeble::Controller& ctl = fakeble::controller();
  ctl.reset();
  ctl.rng.seed(seed);
  std::mt19937 rng(seed ^ 0x9e3779b9u);
  ctl.max_pkt = 1 + static_cast<int>(rng() % 6);

  std::unique_ptr<core::CaptureStore> store(new core::CaptureStore(heldCapture()));
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  fakes::FakeClock imu_clock;
  fakes::FakeImu imu(core::kLsm9ds1_16g, imu_clock);
  fakes::FakeDisplay display;
  fakes::FakeMotor motor;
  ControllerClock clock;
  ArduinoBleLink link;
  EXPECT_TRUE(link.begin("LSM9DS1", "1.0.0"));
  core::Device device(imu, link, clock, display, motor, *store, *scratch,
                      fakes::DeviceRig::identity(), core::calibrationIdentity());
  link.attach(&device);

  // The oracle reads the untouched original: the device's copy is freed by the ACK while
  // notifications may still be in flight.
  const core::CaptureSlot* slot = heldCapture().oldestHeld();
  const uint16_t id = slot->header.capture_id;
  const uint32_t crc = slot->crc32;
  // What every notification must be, for each chunk size an MTU here can give.
  std::map<uint8_t, std::unique_ptr<frame_spec::SessionEncoder>> oracle;
  for (uint16_t mtu : kMtus) {
    const uint8_t chunk = frame_spec::chunkBytesForMtu(mtu);
    if (oracle.count(chunk)) continue;
    oracle[chunk].reset(new frame_spec::SessionEncoder(slot->header, *slot, chunk));
    EXPECT_TRUE(oracle[chunk]->begin().ok());
  }
  std::map<uint8_t, std::map<uint16_t, Bytes>> received;  // by chunk size, by seq
  bool acked = false, bad_notification = false;
  uint64_t last_data_ms = 0;

  ctl.on_notification = [&](const std::string& uuid, const Bytes& value) {
    if (uuid != kData) return;
    ASSERT_GE(value.size(), 3u);
    const uint16_t seq = static_cast<uint16_t>(value[0] | (value[1] << 8));
    bool matched = false;
    for (auto& entry : oracle) {
      uint8_t expect[frame_spec::kNotificationBytesMax];
      const size_t n = entry.second->notification(seq, expect, sizeof expect);
      if (n == value.size() && memcmp(expect, value.data(), n) == 0) {
        received[entry.first][seq] = value;
        matched = true;
      }
    }
    if (!matched) {
      bad_notification = true;
      ADD_FAILURE() << "seed " << seed << ": seq " << seq << ", " << value.size() << " B, mtu " << ctl.mtu;
    }
    last_data_ms = ctl.now_ms;
  };

  auto complete = [&](uint8_t* chunk_out) {
    for (auto& entry : received) {
      if (entry.second.size() == oracle[entry.first]->notificationCount()) {
        *chunk_out = entry.first;
        return true;
      }
    }
    return false;
  };

  bool subscribed = false;
  ctl.central = [&] {
    if (acked || ctl.poll_depth > 3) return;  // bounded nesting, as a real central paces itself
    const uint32_t r = rng() % 1000;
    if (!ctl.connected) {
      if (r < 50) {
        ctl.connect();
        subscribed = false;
      }
      return;
    }
    if (!subscribed) {
      ctl.exchangeMtu(kMtus[rng() % (sizeof kMtus / sizeof kMtus[0])]);
      ctl.subscribe(kStatus, true);
      ctl.subscribe(kData, true);
      subscribed = true;
      return;
    }
    if (r < 2) {
      ctl.disconnect();
      return;
    }
    if (ctl.writeInFlight()) return;
    ControlCommand c = {};
    c.capture_id = id;
    uint8_t chunk = 0;
    if (complete(&chunk)) {
      c.op = CommandOp::Ack;
      c.crc32 = crc;
      if (ctl.write(kControl, command(c))) acked = true;
      return;
    }
    if (r < 6) {
      c.op = CommandOp::Ack;
      c.crc32 = crc ^ (1u + rng() % 0xFFFFu);  // wrong CRC: must be refused
      ctl.write(kControl, command(c));
    } else if (r < 9) {
      const uint8_t junk[3] = {static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()),
                               static_cast<uint8_t>(rng())};
      ctl.write(kControl, Bytes(junk, junk + 1 + rng() % 3));
    } else if (r < 30) {
      // A RESEND of whatever is missing from the biggest set so far (or a random range).
      c.op = CommandOp::Resend;
      c.from_seq = static_cast<uint16_t>(rng() % 40);
      c.to_seq = rng() % 2 ? frame_spec::kLastSeq : static_cast<uint16_t>(c.from_seq + rng() % 20);
      for (auto& entry : received) {
        for (uint16_t s = 0; s < oracle[entry.first]->notificationCount(); ++s) {
          if (!entry.second.count(s)) {
            c.from_seq = s;
            break;
          }
        }
      }
      ctl.write(kControl, command(c));
    } else if (r < 40 && ctl.now_ms - last_data_ms > 400) {
      c.op = CommandOp::StartTransfer;
      c.capture_id = rng() % 2 ? frame_spec::kOldestCapture : id;
      ctl.write(kControl, command(c));
      last_data_ms = ctl.now_ms;
    }
  };

  Outcome out;
  for (uint64_t step = 0; step < 400000; ++step) {
    link.poll();
    device.poll();
    ++out.polls;
    if (acked && store->heldCount() == 0) break;
    if (ctl.hung || bad_notification) break;
  }
  EXPECT_FALSE(bad_notification) << "seed " << seed << ": a notification matched no encoding";
  EXPECT_FALSE(ctl.hung) << "seed " << seed;
  EXPECT_EQ(ctl.truncated, 0u) << "seed " << seed << ": a notification was cut to MTU-3";
  EXPECT_EQ(ctl.advertise_in_handler, 0) << "seed " << seed << ": advertise() inside a handler";
  EXPECT_EQ(device.eventsDropped(), 0u) << "seed " << seed;
  EXPECT_TRUE(acked) << "seed " << seed << ": the central never held a whole capture";
  EXPECT_EQ(store->heldCount(), 0u) << "seed " << seed << ": the right ACK did not free it";
  out.acknowledged = acked && store->heldCount() == 0;
  out.reentrant = ctl.reentrant_dispatches;
  ctl.central = nullptr;
  ctl.on_notification = nullptr;
  link.attach(nullptr);
  return out;
}

TEST(BleReentrancy, RandomCentralsGetTheWholeCaptureThroughTheRealStacksReentrancy) {
  const char* env = getenv("MOLADIS_REENTRANCY_SEEDS");
  const uint32_t seeds = env ? static_cast<uint32_t>(atoi(env)) : 20;  // ~1 s each under ASan
  uint64_t reentrant = 0, polls = 0;
  uint32_t acknowledged = 0;
  for (uint32_t seed = 1; seed <= seeds && !HasFailure(); ++seed) {
    const Outcome o = runSeed(seed);
    reentrant += o.reentrant;
    polls += o.polls;
    acknowledged += o.acknowledged ? 1 : 0;
  }
  EXPECT_EQ(acknowledged, seeds);
  // The point of the fake: handlers really ran from inside writeValue()'s spin.
  EXPECT_GE(reentrant, 100u * seeds);
  printf("seeds %u, acknowledged %u, re-entrant dispatches %llu, loop passes %llu\n", seeds,
         acknowledged, static_cast<unsigned long long>(reentrant),
         static_cast<unsigned long long>(polls));
}

// A central that takes the whole capture at MTU 247 and ACKs it; returns once acknowledged
// (or after `max_passes` loop passes).
bool transferAndAck(ArduinoBleLink& link, core::Device& device, uint16_t id, uint32_t crc,
                    uint32_t stop_after_notifications, uint64_t max_passes) {
  fakeble::Controller& ctl = fakeble::controller();
  std::map<uint16_t, Bytes> got;
  uint32_t total = 0;
  bool started = false, acked = false;
  ctl.on_notification = [&](const std::string& uuid, const Bytes& value) {
    if (uuid == kData) got[static_cast<uint16_t>(value[0] | (value[1] << 8))] = value;
  };
  ctl.central = [&] {
    if (!ctl.connected) {
      ctl.connect();
      ctl.exchangeMtu(247);
      ctl.subscribe(kStatus, true);
      ctl.subscribe(kData, true);
      return;
    }
    if (ctl.writeInFlight() || acked) return;
    ControlCommand c = {};
    c.capture_id = id;
    if (!started) {
      c.op = CommandOp::StartTransfer;
      started = ctl.write(kControl, command(c));
    } else if (total > 0 && got.size() == total) {
      c.op = CommandOp::Ack;
      c.crc32 = crc;
      acked = ctl.write(kControl, command(c));
    }
  };
  const core::CaptureSlot* slot = heldCapture().oldestHeld();
  frame_spec::SessionEncoder encoder(slot->header, *slot, frame_spec::chunkBytesForMtu(247));
  EXPECT_TRUE(encoder.begin().ok());
  total = encoder.notificationCount();
  for (uint64_t pass = 0; pass < max_passes && !ctl.hung; ++pass) {
    link.poll();
    device.poll();
    if (got.size() >= stop_after_notifications) break;
    if (acked && device.store().heldCount() == 0) break;
  }
  ctl.central = nullptr;
  ctl.on_notification = nullptr;
  return acked && device.store().heldCount() == 0;
}

TEST(BleReentrancy, AStackStuckInSendAclPktIsAWatchdogResetThatKeepsTheCapture) {
  fakeble::Controller& ctl = fakeble::controller();
  testing::FakeFlashVault vault;
  const core::CaptureSlot* original = heldCapture().oldestHeld();
  const uint16_t id = original->header.capture_id;
  const uint32_t crc = original->crc32;
  fakes::FakeClock imu_clock;
  fakes::FakeImu imu(core::kLsm9ds1_16g, imu_clock);
  fakes::FakeDisplay display;
  fakes::FakeMotor motor;
  ControllerClock clock;
  {
    ctl.reset();
    std::unique_ptr<core::CaptureStore> store(new core::CaptureStore(heldCapture()));
    std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
    ArduinoBleLink link;
    ASSERT_TRUE(link.begin("LSM9DS1", "1.0.0"));
    core::Device device(imu, link, clock, display, motor, *store, *scratch,
                        fakes::DeviceRig::identity(), core::calibrationIdentity());
    device.attachVault(&vault);
    // What the device wrote when it processed this capture (Device's own save path is
    // tested in capture_vault_test.cpp).
    const core::CaptureSlot* held = store->findHeld(id);
    ASSERT_TRUE(core::vaultSave(vault, store->indexOf(held), *held));
    link.attach(&device);
    EXPECT_FALSE(transferAndAck(link, device, id, crc, 40, 100000));
    // The controller stops completing packets (ArduinoBLE issue #45): the next writeValue()
    // spins for ever in HCI::sendAclPkt. The fake gives up after 100,000 idle polls; the
    // device's mbed::Watchdog would reset it long before.
    ctl.completes_packets = false;
    transferAndAck(link, device, id, crc, 100000, 100000);
    ASSERT_TRUE(ctl.hung) << "the stack never got stuck";
    link.attach(nullptr);
  }  // watchdog reset: RAM and the controller start afresh, the flash stays

  ctl.reset();
  std::unique_ptr<core::CaptureStore> store(new core::CaptureStore());
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  ArduinoBleLink link;
  ASSERT_TRUE(link.begin("LSM9DS1", "1.0.0"));
  core::Device device(imu, link, clock, display, motor, *store, *scratch,
                      fakes::DeviceRig::identity(), core::calibrationIdentity());
  device.attachVault(&vault);
  ASSERT_EQ(device.restoreFromVault(), 1u);
  ASSERT_NE(store->findHeld(id), nullptr);
  EXPECT_EQ(store->findHeld(id)->crc32, crc);
  link.attach(&device);
  EXPECT_TRUE(transferAndAck(link, device, id, crc, 100000, 200000));
  EXPECT_FALSE(ctl.hung);
  link.attach(nullptr);
  core::CaptureStore after;
  EXPECT_FALSE(core::vaultLoad(vault, 0, &after.slot(0)) || core::vaultLoad(vault, 1, &after.slot(1)))
      << "the ACK did not clear the flash copy";
}

}  // namespace
}  // namespace moladis
