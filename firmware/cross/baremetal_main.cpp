// Bare-metal image of the portable core for the nRF52840 (Cortex-M4F): links lib/core and
// lib/frame_spec exactly as the firmware uses them, so arm-none-eabi-size reports their real
// flash and RAM, and runs one capture end to end (stabilise, capture, process, transfer, ACK)
// from a simulated throw held in flash. Under QEMU (cross/build.sh --run) it also counts the
// instructions of each phase with SysTick and reports them over semihosting; on a real board
// semihosting would trap, so this image is for measuring only.
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "moladis/core/device.h"
#include "qemu_support.h"
#include "moladis/frame_spec/control_command.h"

// The throw: 2856 stored samples (u16 dt_us + 9 x i16), `moladis simulate --seed 2` at
// LSM9DS1 +-16 g, converted with the SPEC 4.1 scale factors (clips for 309 ms).
extern "C" const uint8_t kThrow[];
extern "C" const uint8_t kThrowEnd[];
__asm__(
    "  .section .rodata.throw,\"a\"\n"
    "  .balign 4\n"
    "  .global kThrow\n"
    "kThrow:\n"
    "  .incbin \"" MOLADIS_THROW_BIN "\"\n"
    "  .global kThrowEnd\n"
    "kThrowEnd:\n"
    "  .text\n");

namespace {

using namespace moladis;

// ----- ports -----
class TickClock final : public core::Clock {
 public:
  uint32_t nowMs() const override { return now_ms; }
  uint32_t now_ms = 1000;
};

class FlashImu final : public core::Imu {
 public:
  explicit FlashImu(const TickClock& clock) : clock_(clock) {}
  void start(uint32_t at_ms) {
    start_us_ = at_ms * 1000u;
    next_ = 0;
    t_us_ = 0;
  }
  bool read(core::ImuReading* out) override {
    const size_t count = static_cast<size_t>(kThrowEnd - kThrow) / sizeof(core::PackedSample);
    if (next_ >= count) return false;
    core::PackedSample s;
    memcpy(&s, kThrow + next_ * sizeof s, sizeof s);
    const uint32_t t = t_us_ + s.dt_us;
    if (start_us_ + t > clock_.now_ms * 1000u) return false;
    t_us_ = t;
    ++next_;
    out->timestamp_us = start_us_ + t;
    memcpy(out->accel, s.accel, sizeof s.accel);
    memcpy(out->gyro, s.gyro, sizeof s.gyro);
    memcpy(out->mag, s.mag, sizeof s.mag);
    return true;
  }
  const core::SensorConfig& config() const override { return core::kLsm9ds1_16g; }

 private:
  const TickClock& clock_;
  uint32_t start_us_ = 0;
  uint32_t t_us_ = 0;
  size_t next_ = 0;
};

class CountingLink final : public core::BleLink {
 public:
  bool connected() const override { return true; }
  uint16_t mtu() const override { return 247; }
  bool notifyData(const uint8_t* value, size_t len) override {
    ++notifications;
    bytes += len;
    (void)value;
    return true;
  }
  void publishStatus(const uint8_t* value, size_t len) override {
    memcpy(status, value, len < sizeof status ? len : sizeof status);
  }
  void publishThrow(const uint8_t* value, size_t len) override {
    (void)value;
    throws_bytes += len;
  }
  uint32_t notifications = 0;
  uint32_t bytes = 0;
  uint32_t throws_bytes = 0;
  uint8_t status[14] = {};
};

class NoDisplay final : public core::Display {
 public:
  void show(const core::ScreenInfo&) override {}
};
class NoMotor final : public core::Motor {
 public:
  void set(bool) override {}
};

core::CaptureStore store;
core::PipelineScratch scratch;
TickClock clock_ms;
FlashImu imu(clock_ms);
CountingLink link;
NoDisplay display;
NoMotor motor;

}  // namespace

int main() {
  using qemu::ticks;
  qemu::startCounter();
  const double insn_per_tick = qemu::insnPerTick();
  auto insn = [](uint64_t t) { return qemu::insn(t); };

  static const core::DeviceIdentity identity = {{1, 2, 3, 4, 5, 6}, {1, 0, 0}};
  static core::Device device(imu, link, clock_ms, display, motor, store, scratch, identity,
                             core::calibrationIdentity());
  char line[320];
  device.pressLeft();
  while (device.state() == core::DeviceState::Stabilising) {
    clock_ms.now_ms += 10;
    device.poll();
  }
  imu.start(clock_ms.now_ms);
  const uint64_t t0 = ticks();
  while (device.state() == core::DeviceState::Capturing) {
    clock_ms.now_ms += 10;
    device.poll();
  }
  const uint64_t t1 = ticks();
  device.poll();  // processing: pipeline + CRC
  const uint64_t t2 = ticks();
  core::CaptureSlot* slot = store.newestHeld();
  uint8_t cmd[frame_spec::kCommandBytesMax];
  frame_spec::ControlCommand start = {};
  start.op = frame_spec::CommandOp::StartTransfer;
  start.capture_id = slot->header.capture_id;
  device.onControlWrite(cmd, frame_spec::commandEncode(start, cmd, sizeof cmd));
  while (device.state() == core::DeviceState::Transferring) device.poll();
  const uint64_t t3 = ticks();
  // The two parts of processing, measured apart (both are deterministic re-runs).
  const uint64_t p0 = ticks();
  core::pipelineRun(*slot, scratch);
  const uint64_t p1 = ticks();
  frame_spec::SessionEncoder hasher(slot->header, *slot, frame_spec::kChunkBytesMax);
  hasher.begin();
  const uint64_t p2 = ticks();
  const uint32_t samples = slot->sample_count;
  frame_spec::ControlCommand ack = {};
  ack.op = frame_spec::CommandOp::Ack;
  ack.capture_id = slot->header.capture_id;
  ack.crc32 = slot->crc32;
  const bool acked =
      device.onControlWrite(cmd, frame_spec::commandEncode(ack, cmd, sizeof cmd)) ==
      core::CommandResult::Ok;
  snprintf(line, sizeof line,
           "{\"acked\":%s,\"capture_insn\":%lu,\"insn_per_tick\":%lu,\"notifications\":%lu,"
           "\"peak_speed_cmps\":%u,\"process_insn\":%lu,\"samples\":%lu,\"transfer_insn\":%lu,"
           "\"pipeline_insn\":%lu,\"crc_pass_insn\":%lu,\"stack_max_bytes\":%lu,\"stack_bytes\":%lu}\n",
           acked ? "true" : "false", insn(t1 - t0), static_cast<unsigned long>(insn_per_tick + 0.5),
           static_cast<unsigned long>(link.notifications), device.lastPeakSpeedCmps(),
           insn(t2 - t1), static_cast<unsigned long>(samples), insn(t3 - t2),
           insn(p1 - p0), insn(p2 - p1), static_cast<unsigned long>(qemu::stackMaxBytes()),
           static_cast<unsigned long>(qemu::stackSizeBytes()));
  qemu::print(line);
  // A stack that reached its end overflowed into the statics below it: the run proves nothing.
  qemu::exitQemu(acked && qemu::stackMaxBytes() < qemu::stackSizeBytes() ? 0 : 1);
}
