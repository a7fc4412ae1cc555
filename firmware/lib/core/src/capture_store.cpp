#include "moladis/core/capture_store.h"

namespace moladis {
namespace core {

static_assert(sizeof(PackedSample) == 20, "a stored sample is the wire's 20 bytes");
static_assert(sizeof(CaptureSlot) - sizeof(HighGWindow) <= 65536, "one capture must fit the 64 KB budget");
static_assert(sizeof(HighGWindow) <= 5800, "the high-g window of a slot: 960 samples of 6 B and its frame times");
static_assert(kCaptureSlots >= 2, "SPEC 6: the device holds at least two captures");
static_assert((kCaptureSamples + kRawPerFrame - 1) / kRawPerFrame >= 1, "raw frames");

bool CaptureSlot::rawSample(uint32_t index, frame_spec::RawSample* out) const {
  if (index >= sample_count) return false;
  const PackedSample& s = raw[index];
  out->dt_us = s.dt_us;
  for (int i = 0; i < 3; ++i) {
    out->accel[i] = s.accel[i];
    out->gyro[i] = s.gyro[i];
    out->mag[i] = s.mag[i];
  }
  return true;
}

bool CaptureSlot::trajectorySample(uint32_t index, frame_spec::TrajectorySample* out) const {
  if (index >= traj_count) return false;
  *out = traj[index];
  return true;
}

bool CaptureSlot::highGSample(uint32_t index, frame_spec::HighGSample* out) const {
  return header.hasHighG() && highg.sample(index, out);
}

bool CaptureSlot::highGFrameTime(uint32_t frame, int32_t* t_first_us) const {
  return header.hasHighG() && highg.frameTime(frame, t_first_us);
}

CaptureSlot* CaptureStore::beginCapture() {
  for (CaptureSlot& s : slots_) {
    if (s.state == SlotState::Free) {
      s.state = SlotState::Filling;
      s.order = next_order_++;
      s.sample_count = 0;
      s.long_gaps = 0;
      s.traj_count = 0;
      s.crc32 = 0;
      s.transfer_chunk_bytes = 0;
      s.summary = CaptureSummary{};
      s.highg.reset();
      return &s;
    }
  }
  return nullptr;
}

CaptureSlot* CaptureStore::beginRestore(uint32_t i) {
  if (i >= kCaptureSlots || slots_[i].state != SlotState::Free) return nullptr;
  slots_[i].state = SlotState::Filling;
  slots_[i].order = next_order_++;
  return &slots_[i];
}

void CaptureStore::hold(CaptureSlot* slot) { slot->state = SlotState::Held; }

void CaptureStore::release(CaptureSlot* slot) {
  slot->state = SlotState::Free;
  slot->sample_count = 0;
  slot->traj_count = 0;
}

CaptureSlot* CaptureStore::findHeld(uint16_t capture_id) {
  for (CaptureSlot& s : slots_) {
    if (s.state == SlotState::Held && s.header.capture_id == capture_id) return &s;
  }
  return nullptr;
}

CaptureSlot* CaptureStore::oldestHeld() {
  CaptureSlot* best = nullptr;
  for (CaptureSlot& s : slots_) {
    if (s.state == SlotState::Held && (best == nullptr || s.order < best->order)) best = &s;
  }
  return best;
}

const CaptureSlot* CaptureStore::oldestHeld() const {
  return const_cast<CaptureStore*>(this)->oldestHeld();
}

CaptureSlot* CaptureStore::newestHeld() {
  CaptureSlot* best = nullptr;
  for (CaptureSlot& s : slots_) {
    if (s.state == SlotState::Held && (best == nullptr || s.order > best->order)) best = &s;
  }
  return best;
}

uint8_t CaptureStore::heldCount() const {
  uint8_t n = 0;
  for (const CaptureSlot& s : slots_) n += s.state == SlotState::Held ? 1 : 0;
  return n;
}

bool CaptureStore::full() const {
  for (const CaptureSlot& s : slots_) {
    if (s.state == SlotState::Free) return false;
  }
  return true;
}

frame_spec::SessionHeader sensorHeader(const SensorConfig& sensor, const frame_spec::Calibration& calibration) {
  frame_spec::SessionHeader h{};
  h.spec_version = frame_spec::kSpecVersion;
  h.sensor_model = static_cast<uint8_t>(sensor.model);
  h.flags = sensor.has_mag ? frame_spec::kFlagHasMag : 0;
  h.odr_mhz = sensor.odr_mhz;
  h.accel_range_g = sensor.accel_range_g;
  h.gyro_range_dps = sensor.gyro_range_dps;
  h.mag_range_uT = sensor.has_mag ? sensor.mag_range_uT : 0;
  h.accel_scale_ng = sensor.accel_scale_ng;
  h.gyro_scale_udps = sensor.gyro_scale_udps;
  h.mag_scale_pT = sensor.has_mag ? sensor.mag_scale_pT : 0;
  h.raw_per_frame = kRawPerFrame;
  h.traj_per_frame = kTrajPerFrame;
  h.traj_stride = kTrajStride;
  h.calibration = calibration;
  return h;
}

}  // namespace core
}  // namespace moladis
