// Host-only: a Device with all its fakes, for the simulator and the tests.
#pragma once

#include <memory>
#include <vector>

#include "host_fakes.h"
#include "moladis/core/device.h"
#include "moladis/core/session_vault.h"
#include "moladis/frame_spec/control_command.h"

namespace moladis {
namespace fakes {

struct DeviceRig {
  explicit DeviceRig(const core::SensorConfig& sensor,
                     const core::DeviceSettings& settings = core::kDefaultDeviceSettings,
                     const frame_spec::Calibration& calibration = core::calibrationIdentity(),
                     const core::DeviceIdentity& id = identity())
      : imu(sensor, clock),
        store(new core::CaptureStore()),
        scratch(new core::PipelineScratch()),
        device(imu, ble, clock, display, motor, *store, *scratch, id, calibration, settings) {}

  static core::DeviceIdentity identity() {
    return core::DeviceIdentity{{0x10, 0x32, 0x54, 0x76, 0x98, 0xba}, {1, 0, 0}};
  }

  void advance(uint32_t ms, uint32_t step_ms = 5) {
    const uint32_t end = clock.now_ms + ms;
    while (clock.now_ms < end) {
      clock.now_ms += step_ms;
      device.poll();
    }
  }

  // Left button, stabilisation, then the readings replayed at their own times; returns once
  // the capture is processed (or the device gave up).
  void capture(const std::vector<core::ImuReading>& readings) {
    device.pressLeft();
    while (device.state() == core::DeviceState::Stabilising) advance(10);
    imu.replay(readings, clock.now_ms * 1000u);
    while (device.state() == core::DeviceState::Capturing ||
           device.state() == core::DeviceState::Processing) {
      advance(10);
    }
  }

  // Continuous mode's store on `flash` (the rig's own NOR flash of `regions` regions when
  // null); the device mounts it when continuous mode starts.
  void attachSessionVault(uint8_t regions = core::kSessionVaultRegions, NorFlash* flash = nullptr) {
    if (flash == nullptr) {
      own_flash.reset(new NorFlash(regions, core::kSessionVaultRegionBytes));
      flash = own_flash.get();
    }
    session_flash = flash;
    device.attachSessionFlash(flash, regions);
  }
  // The device's mounted session vault (continuous mode), or nullptr.
  const core::SessionVault* vault() const { return device.sessionVault(); }

  core::CommandResult setMode(frame_spec::DeviceMode mode) {
    frame_spec::ControlCommand c = {};
    c.op = frame_spec::CommandOp::SetMode;
    c.mode = static_cast<uint8_t>(mode);
    return command(c);
  }

  // Continuous mode: the readings replayed from now at their own times, polled every step_ms,
  // until the IMU has delivered them all and the last window is processed. `until` (optional)
  // is asked after every poll and stops the replay early when it returns true.
  template <typename Until>
  void stream(const std::vector<core::ImuReading>& readings, Until until, uint32_t step_ms = 5) {
    imu.replay(readings, clock.now_ms * 1000u);
    while (!imu.queue.empty() || device.state() == core::DeviceState::Processing) {
      clock.now_ms += step_ms;
      device.poll();
      if (until()) return;
    }
  }
  void stream(const std::vector<core::ImuReading>& readings, uint32_t step_ms = 5) {
    stream(readings, [] { return false; }, step_ms);
  }

  core::CommandResult command(const frame_spec::ControlCommand& c) {
    uint8_t bytes[frame_spec::kCommandBytesMax];
    const size_t len = frame_spec::commandEncode(c, bytes, sizeof bytes);
    return device.onControlWrite(bytes, len);
  }

  core::CommandResult startTransfer(uint16_t capture_id) {
    frame_spec::ControlCommand c = {};
    c.op = frame_spec::CommandOp::StartTransfer;
    c.capture_id = capture_id;
    return command(c);
  }
  core::CommandResult resend(uint16_t capture_id, uint16_t from, uint16_t to) {
    frame_spec::ControlCommand c = {};
    c.op = frame_spec::CommandOp::Resend;
    c.capture_id = capture_id;
    c.from_seq = from;
    c.to_seq = to;
    return command(c);
  }
  core::CommandResult ack(uint16_t capture_id, uint32_t crc32) {
    frame_spec::ControlCommand c = {};
    c.op = frame_spec::CommandOp::Ack;
    c.capture_id = capture_id;
    c.crc32 = crc32;
    return command(c);
  }
  core::CommandResult deleteThrow(uint16_t throw_id) {
    frame_spec::ControlCommand c = {};
    c.op = frame_spec::CommandOp::DeleteThrow;
    c.throw_id = throw_id;
    return command(c);
  }
  core::CommandResult listHeld() {
    frame_spec::ControlCommand c = {};
    c.op = frame_spec::CommandOp::ListHeld;
    return command(c);
  }
  core::CommandResult setTime(uint64_t unix_ms) {
    frame_spec::ControlCommand c = {};
    c.op = frame_spec::CommandOp::SetTime;
    c.unix_ms = unix_ms;
    return command(c);
  }

  void connect(uint16_t mtu) {
    ble.is_connected = true;
    ble.mtu_value = mtu;
    device.onConnected();
  }
  void disconnect() {
    ble.is_connected = false;
    device.onDisconnected();
  }

  // Polls until the device has nothing left to send.
  void drain(uint32_t max_polls = 100000) {
    for (uint32_t i = 0; i < max_polls && device.state() == core::DeviceState::Transferring; ++i) {
      clock.now_ms += 1;
      device.poll();
    }
  }

  FakeClock clock;
  FakeImu imu;
  FakeBle ble;
  FakeDisplay display;
  FakeMotor motor;
  std::unique_ptr<core::CaptureStore> store;
  std::unique_ptr<core::PipelineScratch> scratch;
  core::Device device;
  std::unique_ptr<NorFlash> own_flash;
  NorFlash* session_flash = nullptr;
};

}  // namespace fakes
}  // namespace moladis
