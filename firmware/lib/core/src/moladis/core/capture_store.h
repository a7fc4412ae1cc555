// The captures the device holds until the app acknowledges them, in int16 sensor counts.
//
// RAM budget (nRF52840: 256 KB SRAM, of which mbed OS + ArduinoBLE take about 60-70 KB):
//   one capture = 2856 samples (6 s at 476 Hz) x 20 B (u16 dt_us + 9 x i16 counts)  = 57,120 B
//               + 476 trajectory samples (every 6th raw sample) x 14 B               =  6,664 B
//               + header and bookkeeping                                              ~   220 B
//               = 64,004 B per slot, within the 64 KB (65,536 B) target
//                 (the thesis held one capture as floats: 120,000 B).
//   + with the high-g add-on's window (highg.h): 960 x 6 B + 4 frame times + counters = 5,792 B
//   two slots (kCaptureSlots) = 128,008 B (+ 11,584 B of high-g windows, always reserved); the pipeline's scratch adds 36,504 B (pipeline.h;
//   the cross-build's symbol size).
// The numbers are checked by static_asserts in capture_store.cpp and printed by the
// cross-build (firmware/cross/build.sh) from the linked image.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/core/highg.h"
#include "moladis/core/sensor.h"
#include "moladis/frame_spec/session.h"
#include "moladis/frame_spec/session_encoder.h"

namespace moladis {
namespace core {

constexpr uint32_t kOdrHz = 476;
constexpr uint32_t kCaptureSeconds = 6;
constexpr uint32_t kCaptureSamples = kOdrHz * kCaptureSeconds;   // 2856
constexpr uint8_t kTrajStride = 6;                                  // 79 Hz trajectory
constexpr uint32_t kTrajSamples = (kCaptureSamples + kTrajStride - 1) / kTrajStride;  // 476
constexpr uint32_t kCaptureSlots = 2;
// Frame sizes of the stream: 12 RawSamples frames and 2 Trajectory frames per capture.
constexpr uint8_t kRawPerFrame = 238;
constexpr uint8_t kTrajPerFrame = 238;

// One raw sample as stored: 20 bytes, the wire's layout with the magnetometer.
struct PackedSample {
  uint16_t dt_us;
  int16_t accel[3];
  int16_t gyro[3];
  int16_t mag[3];
};

// What the on-device pipeline says about a capture (SPEC 7 carries the peak in cm/s).
struct CaptureSummary {
  float peak_speed_mps;
  float peak_time_s;
  float release_height_m;
  float clipped_ms;
  uint32_t peak_index;
  uint16_t flags;                 // PipelineFlag bits (pipeline.h)
  float peak_speed_low_mps;       // where the true peak may lie (moladis-1.7 interval)
  float peak_speed_high_mps;
  bool peak_speed_reconstructed;  // clipped samples were replaced by a fitted model
};

enum class SlotState : uint8_t { Free, Filling, Held };

class CaptureSlot final : public frame_spec::SampleSource {
 public:
  bool rawSample(uint32_t index, frame_spec::RawSample* out) const override;
  bool trajectorySample(uint32_t index, frame_spec::TrajectorySample* out) const override;
  bool highGSample(uint32_t index, frame_spec::HighGSample* out) const override;
  bool highGFrameTime(uint32_t frame, int32_t* t_first_us) const override;

  SlotState state = SlotState::Free;
  uint32_t order = 0;             // larger = newer; the oldest held capture is sent first
  frame_spec::SessionHeader header = {};
  uint32_t sample_count = 0;      // raw samples stored so far
  uint32_t long_gaps = 0;         // steps above 65535 us, stored as 65535 (never seen at 476 Hz)
  uint32_t traj_count = 0;
  uint32_t crc32 = 0;             // of the session stream, what an ACK must repeat
  uint8_t transfer_chunk_bytes = 0;  // fixed when its first transfer starts; 0 = never sent
  CaptureSummary summary = {};
  PackedSample raw[kCaptureSamples];
  // alignas(8): while the pipeline runs, before it writes the trajectory, this buffer holds
  // its clip-fit accumulators (doubles; moladis/core/pipeline/memory.h).
  alignas(8) frame_spec::TrajectorySample traj[kTrajSamples];
  HighGWindow highg;              // the add-on's samples; on the wire only in a spec_version 2 header
};

class CaptureStore {
 public:
  // A free slot, marked Filling; nullptr when every slot holds an unacknowledged capture.
  CaptureSlot* beginCapture();
  // The capture is complete and processed: it is held until acknowledged.
  void hold(CaptureSlot* slot);
  // Frees a slot (after an ACK with the right CRC, or a cancelled capture).
  void release(CaptureSlot* slot);

  CaptureSlot* findHeld(uint16_t capture_id);
  CaptureSlot* oldestHeld();
  const CaptureSlot* oldestHeld() const;
  CaptureSlot* newestHeld();
  uint8_t heldCount() const;
  bool full() const;

  CaptureSlot& slot(uint32_t i) { return slots_[i]; }
  uint8_t indexOf(const CaptureSlot* slot) const { return static_cast<uint8_t>(slot - slots_); }
  // Slot `i` marked Filling (newest order) for a capture read back from the vault after a
  // reset; nullptr when that slot is not free.
  CaptureSlot* beginRestore(uint32_t i);

 private:
  CaptureSlot slots_[kCaptureSlots];
  uint32_t next_order_ = 1;
};

/** A capture's header as the sensor and calibration give it (identity, capture id and add-on are
 * the caller's): one place for the button capture (device.cpp) and a detected window (detect.cpp). */
frame_spec::SessionHeader sensorHeader(const SensorConfig& sensor, const frame_spec::Calibration& calibration);

}  // namespace core
}  // namespace moladis
