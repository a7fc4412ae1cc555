// Bare-metal image of the core in continuous mode (issue 20 points 4 and 7), for instruction
// counts under QEMU (mps2-an386, a Cortex-M4F, -icount shift=0). It replays a session from the
// host file `session.bin` (bench/moladis_bench/bench_device_latency.py writes it from a session
// CSV, counts as moladis-devsim converts them) in two passes, and prints one JSON line per
// measurement over semihosting:
//   pass 1: ContinuousSampler::onReading alone (ring + StillBias + OrientationTracker +
//           detector), one counted call per sample: {"pass":"sampler",...}
//   pass 2: a Device in continuous mode with a session vault on a RAM model of the NOR flash,
//           fed the same readings 10 ms at a time, as the sketch's loop would. For each window
//           the detector cuts: the instructions from the reading that cut it to the summary's
//           publish on `throws`, the flash operations in between (their time is the datasheet's,
//           added by the bench: QEMU has no flash timing), the held stream sent at MTU 247 and
//           23 (notifications counted), then, on the same window, the pipeline, the stream's
//           CRC pass, the window codec both ways and a SessionVault put and load alone:
//           {"pass":"device","window":N,...}
//           Each kept window is also written to the host file `windows.bin` as the pipeline
//           runs it (turned when end-anchored), for baremetal_pipeline.cpp's per-stage counts:
//           "MLWN", u32 window, u32 sizeof(SessionHeader), the header, u32 samples, the samples.
// QEMU's RAM model is not the nRF52840's flash: instructions here are not cycles (flash wait
// states, FPU stalls); the bench says which figures are counted and which computed.
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <new>

#include "moladis/core/device.h"
#include "moladis/core/session_vault.h"
#include "moladis/core/window_codec.h"
#include "moladis/frame_spec/control_command.h"
#include "moladis/frame_spec/crc32.h"
#include "qemu_support.h"

namespace {

using namespace moladis;
using qemu::insn;
using qemu::ticks;

// session.bin: "MLSS", u32 readings, u8 has_mag, 3 x u8 0; then per reading u32 timestamp_us
// (from the session's first sample) and accel, gyro, mag as 9 x i16, little-endian.
constexpr size_t kRecordBytes = 22;
constexpr size_t kChunkRecords = 256;

class TickClock final : public core::Clock {
 public:
  uint32_t nowMs() const override { return now_ms; }
  uint32_t now_ms = 1000;
};

// The session's readings, served once the clock has reached their time (as the FIFO would).
// Refills from the host file in chunks; a refill is one semihosting call (one instruction).
class SessionImu final : public core::Imu {
 public:
  explicit SessionImu(const TickClock& clock) : clock_(clock) {}
  bool open(uint32_t at_ms) {
    if (handle_ >= 0) qemu::close(handle_);
    handle_ = qemu::openRead("session.bin");
    uint8_t head[12];
    if (handle_ < 0 || qemu::read(handle_, head, sizeof head) != sizeof head || memcmp(head, "MLSS", 4) != 0) {
      return false;
    }
    memcpy(&count_, head + 4, 4);
    config_ = core::kLsm9ds1_16g;
    if (head[8] == 0) {
      config_.has_mag = false;
      config_.mag_range_uT = 0;
      config_.mag_scale_pT = 0;
    }
    start_us_ = at_ms * 1000u;
    served_ = 0;
    in_chunk_ = 0;
    next_in_chunk_ = 0;
    return true;
  }
  bool read(core::ImuReading* out) override {
    if (!peek()) return false;
    const uint8_t* rec = chunk_ + next_in_chunk_ * kRecordBytes;
    uint32_t t;
    memcpy(&t, rec, 4);
    if (start_us_ + t > clock_.now_ms * 1000u) return false;
    out->timestamp_us = start_us_ + t;
    memcpy(out->accel, rec + 4, 6);
    memcpy(out->gyro, rec + 10, 6);
    memcpy(out->mag, rec + 16, 6);
    ++next_in_chunk_;
    ++served_;
    last_served_ticks = ticks();
    return true;
  }
  // The next reading regardless of the clock (pass 1).
  bool next(core::ImuReading* out) {
    if (!peek()) return false;
    const uint8_t* rec = chunk_ + next_in_chunk_ * kRecordBytes;
    memcpy(&out->timestamp_us, rec, 4);
    memcpy(out->accel, rec + 4, 6);
    memcpy(out->gyro, rec + 10, 6);
    memcpy(out->mag, rec + 16, 6);
    ++next_in_chunk_;
    ++served_;
    return true;
  }
  bool done() const { return served_ >= count_; }
  uint32_t served() const { return served_; }
  uint32_t count() const { return count_; }
  const core::SensorConfig& config() const override { return config_; }
  uint64_t last_served_ticks = 0;

 private:
  bool peek() {
    if (served_ >= count_) return false;
    if (next_in_chunk_ == in_chunk_) {
      in_chunk_ = qemu::read(handle_, chunk_, sizeof chunk_) / kRecordBytes;
      next_in_chunk_ = 0;
      if (in_chunk_ == 0) {
        count_ = served_;  // the file is shorter than its head says
        return false;
      }
    }
    return true;
  }
  const TickClock& clock_;
  core::SensorConfig config_ = core::kLsm9ds1_16g;
  int handle_ = -1;
  uint32_t count_ = 0;
  uint32_t start_us_ = 0;
  uint32_t served_ = 0;
  size_t in_chunk_ = 0;
  size_t next_in_chunk_ = 0;
  uint8_t chunk_[kChunkRecords * kRecordBytes] = {};
};

uint32_t flash_operations = 0;  // every erase and program the session flash was asked for

class CountingLink final : public core::BleLink {
 public:
  bool connected() const override { return true; }
  uint16_t mtu() const override { return mtu_bytes; }
  bool notifyData(const uint8_t*, size_t len) override {
    ++notifications;
    bytes += len;
    return true;
  }
  // The number on the phone comes first in a status (state processing, last_peak_speed_cmps
  // set: device_continuous.cpp); the newest processing status before the summary is that one.
  void publishStatus(const uint8_t* value, size_t len) override {
    if (len >= 14 && value[1] == static_cast<uint8_t>(core::DeviceState::Processing)) {
      ++processing_statuses;
      processing_status_ticks = ticks();
      processing_status_peak = static_cast<uint16_t>(value[12] | value[13] << 8);
      processing_status_flash_ops = flash_operations;
    }
  }
  void publishThrow(const uint8_t*, size_t len) override {
    throw_ticks = ticks();
    throws_bytes += len;
  }
  uint16_t mtu_bytes = 247;
  uint32_t notifications = 0;
  uint32_t bytes = 0;
  uint32_t throws_bytes = 0;
  uint64_t throw_ticks = 0;
  uint32_t processing_statuses = 0;  // since the cut
  uint64_t processing_status_ticks = 0;
  uint16_t processing_status_peak = 0xFFFF;
  uint32_t processing_status_flash_ops = 0;
};

// The session flash as NOR (erase = 0xFF, program clears bits) in RAM, counting what the
// nRF52840's NVMC would be asked to do: page erases and programmed words.
class RamNorFlash final : public core::CaptureVault {
 public:
  static constexpr uint32_t kRegionBytes = core::kSessionVaultRegionBytes;
  uint32_t regionBytes() const override { return kRegionBytes; }
  bool erase(uint8_t r) override {
    if (r != 0) return false;
    memset(mem_, 0xFF, sizeof mem_);
    pages_erased += kRegionBytes / 4096u;
    ++flash_operations;
    return true;
  }
  bool program(uint8_t r, uint32_t off, const uint8_t* data, uint32_t len) override {
    if (r != 0 || off + len > kRegionBytes || off % core::kVaultBlockBytes != 0) return false;
    for (uint32_t i = 0; i < len; ++i) mem_[off + i] &= data[i];
    bytes_programmed += len;
    ++programs;
    ++flash_operations;
    return true;
  }
  bool read(uint8_t r, uint32_t off, uint8_t* out, uint32_t len) override {
    if (r != 0 || off + len > kRegionBytes) return false;
    memcpy(out, mem_ + off, len);
    return true;
  }
  void resetCounts() { pages_erased = bytes_programmed = programs = 0; }
  uint32_t pages_erased = 0;
  uint32_t bytes_programmed = 0;
  uint32_t programs = 0;

 private:
  uint8_t mem_[kRegionBytes];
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
SessionImu imu(clock_ms);
CountingLink link;
RamNorFlash flash;  // one region: each throw is acknowledged after its transfer, as the app does
NoDisplay display;
NoMotor motor;
char line[896];
// Pass 1's windows, in order: pass 2's device cuts the same ones from the same readings.
constexpr uint32_t kWindowsMax = 128;
struct CutWindow {
  uint32_t samples;
  bool reversed;            // no opening still: the pipeline runs it from its closing still back
};
CutWindow cut_windows[kWindowsMax];
uint32_t cut_window_count = 0;

// newlib-nano's printf has no %f: figures are printed as rounded integers.
unsigned long rounded(double v) { return v <= 0.0 ? 0ul : static_cast<unsigned long>(v + 0.5); }

// Instructions of an empty measurement (two ticks() calls), subtracted from per-call counts.
double measureOverheadTicks() {
  uint64_t sum = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t a = ticks();
    const uint64_t b = ticks();
    sum += b - a;
  }
  return static_cast<double>(sum) / 1000.0;
}

void passSampler(double overhead_ticks) {
  // The ring in the store's sample arrays, the sampler in a trajectory array: no static RAM.
  static_assert(sizeof(core::ContinuousSampler) <= sizeof(store.slot(0).traj), "sampler fits a trajectory array");
  core::ContinuousSampler* sampler = new (store.slot(0).traj) core::ContinuousSampler(imu.config());
  sampler->attachRing(store.slot(1).raw, core::kCaptureSamples, reinterpret_cast<uint8_t*>(store.slot(0).raw),
                      core::kCaptureSamples);
  // The detector alone on the same readings, for its share of the sampler's cost.
  constexpr size_t kSamplerBytes = (sizeof(core::ContinuousSampler) + 7u) / 8u * 8u;
  static_assert(kSamplerBytes + sizeof(core::ThrowDetector) <= sizeof(store.slot(0).traj), "both fit");
  core::ThrowDetector* detector = new (reinterpret_cast<uint8_t*>(store.slot(0).traj) + kSamplerBytes)
      core::ThrowDetector(core::kDefaultDetectSettings, imu.config());
  uint64_t total = 0, worst = 0, read_total = 0, detector_total = 0;
  uint32_t windows = 0;
  core::ImuReading r;
  core::DetectWindow w;
  for (;;) {
    const uint64_t r0 = ticks();
    const bool got = imu.next(&r);
    const uint64_t t0 = ticks();
    if (!got) break;
    const bool cut = sampler->onReading(r, &w);
    const uint64_t t1 = ticks();
    core::DetectWindow dw;
    detector->push(r, &dw);
    detector_total += ticks() - t1;
    read_total += t0 - r0;
    total += t1 - t0;
    if (t1 - t0 > worst) worst = t1 - t0;
    if (cut && !w.candidate && cut_window_count < kWindowsMax) {  // a reach candidate is no window yet
      cut_windows[cut_window_count++] = CutWindow{w.end - w.start + 1, !w.has_opening_still};
    }
    windows += cut && !w.candidate ? 1 : 0;
  }
  const uint32_t n = imu.served();
  const double per = (static_cast<double>(total) / n - overhead_ticks) * qemu::insnPerTick();
  snprintf(line, sizeof line,
           "{\"pass\":\"sampler\",\"samples\":%lu,\"windows\":%lu,\"onreading_insn_total\":%lu,"
           "\"onreading_insn_per_sample\":%lu,\"onreading_insn_max\":%lu,\"fake_read_insn_per_sample\":%lu,"
           "\"measure_overhead_insn\":%lu,\"gaps\":%lu,\"detector_push_insn_per_sample\":%lu}\n",
           static_cast<unsigned long>(n), static_cast<unsigned long>(windows), insn(total), rounded(per),
           insn(worst), rounded((static_cast<double>(read_total) / n - overhead_ticks) * qemu::insnPerTick()),
           rounded(overhead_ticks * qemu::insnPerTick()), static_cast<unsigned long>(sampler->gaps()),
           rounded((static_cast<double>(detector_total) / n - overhead_ticks) * qemu::insnPerTick()));
  qemu::print(line);
  detector->~ThrowDetector();
  sampler->~ContinuousSampler();
}

core::CommandResult command(core::Device& device, frame_spec::CommandOp op, uint16_t id, uint32_t crc) {
  uint8_t cmd[frame_spec::kCommandBytesMax];
  frame_spec::ControlCommand c = {};
  c.op = op;
  c.capture_id = id;
  c.crc32 = crc;
  return device.onControlWrite(cmd, frame_spec::commandEncode(c, cmd, sizeof cmd));
}

core::CaptureSlot* slotHolding(uint16_t id) {
  for (uint32_t i = 0; i < core::kCaptureSlots; ++i) {
    if (store.slot(i).header.capture_id == id && store.slot(i).sample_count > 0) return &store.slot(i);
  }
  return nullptr;
}

struct Transfer {
  unsigned long insn;
  uint32_t notifications;
  uint32_t bytes;
  bool ok;
};

Transfer transfer(core::Device& device, uint16_t id, uint16_t mtu) {
  link.mtu_bytes = mtu;
  const uint32_t n0 = link.notifications, b0 = link.bytes;
  const uint64_t t0 = ticks();
  const bool started = command(device, frame_spec::CommandOp::StartTransfer, id, 0) == core::CommandResult::Ok;
  while (started && device.state() == core::DeviceState::Transferring) device.poll();
  const uint64_t t1 = ticks();
  link.mtu_bytes = 247;
  return Transfer{insn(t1 - t0), link.notifications - n0, link.bytes - b0, started};
}

int windows_out = -1;  // windows.bin

bool writeWindow(uint32_t window, const core::CaptureSlot& slot) {
  const uint32_t head[2] = {window, static_cast<uint32_t>(sizeof slot.header)};
  const uint32_t n = slot.sample_count;
  return windows_out >= 0 && qemu::write(windows_out, "MLWN", 4) && qemu::write(windows_out, head, sizeof head) &&
         qemu::write(windows_out, &slot.header, sizeof slot.header) && qemu::write(windows_out, &n, sizeof n) &&
         qemu::write(windows_out, slot.raw, n * sizeof(core::PackedSample));
}

// Everything measured on one kept window once its summary is out; returns false on a mismatch.
uint32_t cut_flash_operations = 0;  // flash_operations when the window was cut

bool measureKept(core::Device& device, uint16_t id, uint32_t window, unsigned long cut_to_summary,
                 unsigned long cut_to_number, unsigned long processing_poll, uint32_t pages, uint32_t programmed, uint32_t programs,
                 bool reversed) {
  core::CaptureSlot* slot = slotHolding(id);
  if (slot == nullptr) return false;
  const uint32_t n = slot->sample_count;
  const bool same_window = window <= cut_window_count && cut_windows[window - 1].samples == n;
  const uint16_t peak = device.lastPeakSpeedCmps();
  const Transfer t247 = transfer(device, id, 247);
  const Transfer t23 = transfer(device, id, 23);
  // The parts, each a deterministic re-run on the same window. An end-anchored window sits in
  // the slot forward (SPEC 4.7) but the device's pipeline runs it from its closing still: turned
  // the same way first, so the pipeline's row is the device's run (the rows after it only need
  // a window of the same size; the device's slot is not used again before the next cut).
  if (slot->header.isEndAnchored()) core::detectReverseSamples(slot->raw, n, slot->header.calibration.gyro_bias);
  const bool written = writeWindow(window, *slot);
  const uint64_t p0 = ticks();
  core::pipelineRun(*slot, scratch);
  const uint64_t p1 = ticks();
  frame_spec::SessionEncoder hasher(slot->header, *slot, frame_spec::kChunkBytesMax);
  hasher.begin();
  const uint64_t p2 = ticks();
  const bool acked = command(device, frame_spec::CommandOp::Ack, id, slot->crc32) == core::CommandResult::Ok;
  const uint32_t raw_crc = frame_spec::crc32(reinterpret_cast<const uint8_t*>(slot->raw), n * sizeof(core::PackedSample));
  uint8_t* staging = reinterpret_cast<uint8_t*>(&scratch);
  const uint64_t c0 = ticks();
  const uint32_t coded = core::windowEncode(slot->raw, n, staging, sizeof scratch);
  const uint64_t c1 = ticks();
  const bool decoded = core::windowDecode(staging, coded, slot->raw, n);
  const uint64_t c2 = ticks();
  const bool roundtrip = decoded && raw_crc == frame_spec::crc32(reinterpret_cast<const uint8_t*>(slot->raw),
                                                                 n * sizeof(core::PackedSample));
  // A put and a load alone, on the region the ACK just freed (the device's vault sees it free).
  core::SessionVault vault(flash, 1);
  vault.mount();
  flash.resetCounts();
  core::VaultThrowMeta meta = {};
  meta.stream_crc32 = slot->crc32;
  const uint64_t v0 = ticks();
  const core::VaultPut put = vault.put(id, slot->header, slot->summary, slot->raw, n, staging, sizeof scratch, meta);
  const uint64_t v1 = ticks();
  frame_spec::SessionHeader header;
  core::CaptureSummary summary;
  const bool loaded = vault.load(id, &header, &summary, slot->raw, core::kCaptureSamples, staging, sizeof scratch);
  const uint64_t v2 = ticks();
  const bool load_same = loaded && raw_crc == frame_spec::crc32(reinterpret_cast<const uint8_t*>(slot->raw),
                                                                n * sizeof(core::PackedSample));
  vault.remove(id);
  snprintf(line, sizeof line,
           "{\"pass\":\"device\",\"window\":%lu,\"kept\":true,\"throw_id\":%u,\"samples\":%lu,\"reversed\":%s,"
           "\"peak_speed_cmps\":%u,\"cut_to_summary_insn\":%lu,\"cut_to_number_insn\":%lu,"
           "\"number_peak_cmps\":%u,\"flash_ops_cut_to_number\":%lu,\"processing_poll_insn\":%lu,"
           "\"pages_erased\":%lu,\"bytes_programmed\":%lu,\"programs\":%lu,"
           "\"transfer_247_insn\":%lu,\"notifications_247\":%lu,\"bytes_247\":%lu,"
           "\"transfer_23_insn\":%lu,\"notifications_23\":%lu,\"bytes_23\":%lu,"
           "\"pipeline_insn\":%lu,\"crc_pass_insn\":%lu,\"acked\":%s,\"encode_insn\":%lu,\"coded_bytes\":%lu,"
           "\"decode_insn\":%lu,\"roundtrip\":%s,\"put_insn\":%lu,\"put_ok\":%s,\"put_pages_erased\":%lu,"
           "\"put_bytes_programmed\":%lu,\"load_insn\":%lu,\"load_same\":%s}\n",
           static_cast<unsigned long>(window), id, static_cast<unsigned long>(n), reversed ? "true" : "false", peak,
           cut_to_summary, cut_to_number, link.processing_status_peak,
           static_cast<unsigned long>(link.processing_status_flash_ops - cut_flash_operations), processing_poll,
           static_cast<unsigned long>(pages),
           static_cast<unsigned long>(programmed), static_cast<unsigned long>(programs), t247.insn,
           static_cast<unsigned long>(t247.notifications), static_cast<unsigned long>(t247.bytes), t23.insn,
           static_cast<unsigned long>(t23.notifications), static_cast<unsigned long>(t23.bytes), insn(p1 - p0),
           insn(p2 - p1), acked ? "true" : "false", insn(c1 - c0), static_cast<unsigned long>(coded), insn(c2 - c1),
           roundtrip ? "true" : "false", insn(v1 - v0), put == core::VaultPut::Ok ? "true" : "false",
           static_cast<unsigned long>(flash.pages_erased), static_cast<unsigned long>(flash.bytes_programmed),
           insn(v2 - v1), load_same ? "true" : "false");
  qemu::print(line);
  return written && same_window && t247.ok && t23.ok && acked && roundtrip && put == core::VaultPut::Ok && load_same;
}

bool passDevice(double overhead_ticks) {
  static const core::DeviceIdentity identity = {{1, 2, 3, 4, 5, 6}, {1, 0, 0}};
  static core::Device device(imu, link, clock_ms, display, motor, store, scratch, identity,
                             core::calibrationIdentity());
  device.attachSessionFlash(&flash, 1);
  if (device.setMode(frame_spec::DeviceMode::Continuous) != core::CommandResult::Ok) return false;
  // A poll with nothing to read: the loop's fixed cost (status, display, queued events).
  uint64_t idle = 0;
  for (int i = 0; i < 200; ++i) {
    const uint64_t a = ticks();
    device.poll();
    idle += ticks() - a;
  }
  bool ok = true;
  uint64_t sampling_ticks = 0;
  uint32_t sampling_readings = 0, sampling_polls = 0, window = 0, kept = 0;
  uint64_t cut_ticks = 0;
  bool reversed = false;
  link.throw_ticks = 0;
  while (!imu.done()) {
    clock_ms.now_ms += 10;
    const core::DeviceState before = device.state();
    const uint32_t r0 = imu.served();
    const uint32_t kept0 = device.throwsKept();
    const uint64_t t0 = ticks();
    device.poll();
    const uint64_t t1 = ticks();
    const core::DeviceState after = device.state();
    if (before != core::DeviceState::Processing && after == core::DeviceState::Processing) {
      cut_ticks = imu.last_served_ticks;
      flash.resetCounts();
      link.processing_statuses = 0;
      cut_flash_operations = flash_operations;
      ++window;
      // The device does not say whether it runs this window backwards; pass 1 cut the same one.
      reversed = window <= cut_window_count && cut_windows[window - 1].reversed;
      if (window > cut_window_count) ok = false;
    } else if (before == core::DeviceState::Processing) {
      if (device.throwsKept() > kept0) {
        ++kept;
        uint16_t id = 0;
        device.sessionVault()->oldest(&id);
        // The cut poll published its own processing status before the reset above: one since is
        // the number's (none when the status did not change: the same cm/s as the last throw).
        const unsigned long to_number = link.processing_statuses >= 1 ? insn(link.processing_status_ticks - cut_ticks) : 0;
        ok = measureKept(device, id, window, insn(link.throw_ticks - cut_ticks), to_number, insn(t1 - t0),
                         flash.pages_erased, flash.bytes_programmed, flash.programs, reversed) && ok;
      } else {
        snprintf(line, sizeof line,
                 "{\"pass\":\"device\",\"window\":%lu,\"kept\":false,\"processing_poll_insn\":%lu,"
                 "\"cut_to_done_insn\":%lu}\n",
                 static_cast<unsigned long>(window), insn(t1 - t0), insn(t1 - cut_ticks));
        qemu::print(line);
      }
    } else {
      sampling_ticks += t1 - t0;
      sampling_readings += imu.served() - r0;
      ++sampling_polls;
    }
  }
  // What the high-g add-on would need in continuous mode (issue 20, "if it fits"): its window
  // type's size, and what the ring slot has spare beyond the samples the detector needs.
  const core::SampleRing& ring = device.sampler()->ring();
  snprintf(line, sizeof line,
           "{\"pass\":\"sizes\",\"ring_samples\":%lu,\"ring_samples_needed\":%lu,\"packed_sample_bytes\":%lu,"
           "\"highg_window_bytes\":%lu,\"highg_window_samples\":%lu,\"highg_stored_hz\":%lu,"
           "\"sampler_bytes\":%lu,\"session_vault_bytes\":%lu,\"capture_slot_bytes\":%lu}\n",
           static_cast<unsigned long>(ring.capacity()),
           static_cast<unsigned long>(core::ContinuousSampler::ringSamplesNeeded()),
           static_cast<unsigned long>(sizeof(core::PackedSample)), static_cast<unsigned long>(sizeof(core::HighGWindow)),
           static_cast<unsigned long>(core::kHighGWindowSamples),
           static_cast<unsigned long>(core::kHighGStoredOdrMhz / 1000u),
           static_cast<unsigned long>(sizeof(core::ContinuousSampler)),
           static_cast<unsigned long>(sizeof(core::SessionVault)), static_cast<unsigned long>(sizeof(core::CaptureSlot)));
  qemu::print(line);
  const double idle_ticks = static_cast<double>(idle) / 200.0 - overhead_ticks;
  snprintf(line, sizeof line,
           "{\"pass\":\"device_sampling\",\"samples\":%lu,\"polls\":%lu,\"insn_per_sample\":%lu,"
           "\"idle_poll_insn\":%lu,\"windows\":%lu,\"kept\":%lu,\"gated\":%lu,\"refused\":%lu,\"lost\":%lu,"
           "\"insn_per_tick_x1000\":%lu}\n",
           static_cast<unsigned long>(sampling_readings), static_cast<unsigned long>(sampling_polls),
           rounded(static_cast<double>(sampling_ticks) / sampling_readings * qemu::insnPerTick()),
           rounded(idle_ticks * qemu::insnPerTick()), static_cast<unsigned long>(window), static_cast<unsigned long>(kept),
           static_cast<unsigned long>(device.windowsGated()), static_cast<unsigned long>(device.throwsRefused()),
           static_cast<unsigned long>(device.throwsLost()), rounded(qemu::insnPerTick() * 1000.0));
  qemu::print(line);
  return ok && device.throwsLost() == 0 && device.throwsRefused() == 0;
}

}  // namespace

int main() {
  qemu::startCounter();
  const double overhead = measureOverheadTicks();
  if (!imu.open(clock_ms.now_ms)) {
    qemu::print("{\"error\":\"expected session.bin (MLSS) in QEMU's working directory\"}\n");
    qemu::exitQemu(2);
  }
  passSampler(overhead);
  if (!imu.open(clock_ms.now_ms)) qemu::exitQemu(2);
  windows_out = qemu::openWrite("windows.bin");
  const bool ok = passDevice(overhead);
  if (windows_out >= 0) qemu::close(windows_out);
  // How deep the core's stack went over both passes (the pipeline under Device is the deepest),
  // against the stack it has here: nrf52840.ld's, the mbed main thread's on the wristband.
  char line[120];
  snprintf(line, sizeof line, "{\"pass\":\"stack\",\"stack_max_bytes\":%lu,\"stack_bytes\":%lu}\n",
           static_cast<unsigned long>(qemu::stackMaxBytes()), static_cast<unsigned long>(qemu::stackSizeBytes()));
  qemu::print(line);
  qemu::exitQemu(ok ? 0 : 1);
}
