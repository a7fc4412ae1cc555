// The optional high-g accelerometer beside the Nano (firmware/README.md, "High-g add-on"):
// detection by its identity register, its configuration for the session header (SPEC 4.5),
// the port the Arduino layer implements, and the window of its samples a capture keeps.
#pragma once

#include <stdint.h>

#include "moladis/core/imu_detect.h"
#include "moladis/frame_spec/session.h"

namespace moladis {
namespace core {

enum class HighGKind : uint8_t { None, Adxl375, H3lis331dl };

struct HighGDetection {
  HighGKind kind;
  uint8_t address;                // I2C address that answered (0 when none)
};

// On `Wire` (the Nano's A4/A5): ADXL375 DEVID (0x00) = 0xE5 at 0x53 (ALT low) or 0x1D (ALT
// high); H3LIS331DL WHO_AM_I (0x0F) = 0x32 at 0x18 (SA0 low) or 0x19. An address that does not
// answer, or answers with another id, is not the part: absent means single-IMU mode.
HighGDetection detectHighG(RegisterReader& bus);

// "ADXL375", "H3LIS331DL", "none".
const char* highGKindName(HighGKind kind);

struct HighGConfig {
  HighGKind kind;
  frame_spec::HighGPart part;
  uint16_t range_g;
  uint32_t scale_ng;              // nano-g per 16-bit count (SPEC 4.5)
  uint32_t odr_mhz;
};

// ADXL375: +-200 g, 49 mg/LSB, 800 Hz (BW_RATE 0x0D), FIFO in stream mode.
extern const HighGConfig kAdxl375_800Hz;
// H3LIS331DL: +-400 g (195 mg/digit, 12 bits left-justified), 1000 Hz; it has no FIFO.
extern const HighGConfig kH3lis331dl_400g;
const HighGConfig* highGConfigFor(HighGKind kind);  // nullptr for None

// One sample with its own time: a FIFO read gives several, timed back from the read at 1/odr.
struct HighGReading {
  uint32_t timestamp_us;          // microsecond uptime, the IMU's clock
  int16_t accel[3];               // counts, the add-on's own axes
};

class HighGAccel {
 public:
  virtual bool read(HighGReading* out) = 0;  // the next unread sample, false when none
  virtual const HighGConfig& config() const = 0;

 protected:
  ~HighGAccel() = default;
};

// What a capture keeps of the add-on: the whole motion, stored at 200 Hz. RAM
// (firmware/arduino/RAM.md) has no room for the part's 800 Hz over the 3.4-4.4 s of a throw in
// each of two slots (16.4-21.1 KB per slot), so the window averages the stream over 5 ms bins of
// the IMU's clock (4 readings of the ADXL375 at 800 Hz, 5 of the H3LIS331DL at 1000 Hz) and keeps
// a ring of 4 frames of 240 such samples (4.8 s, 5,760 B) that stops 1.5 s after the IMU last
// clipped. bench/highg-window.md measured this design against the add-on recorded at every IMU
// sample: fused peak within median 0.020 % / max 0.201 % (the 1.2 s window at 800 Hz it replaces:
// 0.104 / 0.835 %). Frame boundaries are those of SPEC 4.5, so the encoder reads the ring in place;
// the header's highg.odr_mhz is the stored rate, kHighGStoredOdrMhz, not the part's.
constexpr uint8_t kHighGPerFrame = 240;
constexpr uint32_t kHighGFrames = 4;
constexpr uint32_t kHighGWindowSamples = kHighGPerFrame * kHighGFrames;  // 960
constexpr uint32_t kHighGStoredPeriodUs = 5000;                          // one stored sample per 5 ms bin
constexpr uint32_t kHighGStoredOdrMhz = 1000000000u / kHighGStoredPeriodUs;  // 200 Hz
constexpr uint32_t kHighGTailUs = 1500000;
// A bin no reading fell in (a late FIFO read) holds the previous mean, up to this many in a row;
// a longer gap is no measurement: the window starts again after it.
constexpr uint32_t kHighGMaxHeldBins = 4;

class HighGWindow {
 public:
  void reset();
  // Continuous mode fills a window whole (HighGRing::cut, SessionVault::load): samples()[0, count)
  // in time order first, then frozenAs() with each frame's first time (us after raw sample 0).
  // A frame time the 5 ms grid of frame 0 cannot place (phases are 0-249 x 20 us of a bin) is
  // clamped to the nearest it can: the ring's phases drift by tens of us within a window.
  frame_spec::HighGSample* samples() { return ring_; }
  const frame_spec::HighGSample* samples() const { return ring_; }
  void frozenAs(uint32_t count, const int32_t t_first_us[kHighGFrames]);
  // An end-anchored window's pipeline runs from its closing still backwards (SPEC 4.7): while
  // reversed, sample(j) is sample count-1-j and frame g starts at end_us - t(count-1-240 g), t(i)
  // the forward time of sample i (its frame's time + 5 ms per sample), end_us the time of the
  // IMU's last raw sample. Nothing moves, so forward() gives back exactly what was there.
  // server/moladis/app/crud/end_anchored.py reverses the add-on of such a capture the same way.
  void reversed(int32_t end_us);
  void forward() { view_reversed_ = 0; }
  // `imu_t0_us`: the timestamp of the capture's raw sample 0. Readings arrive in time order (a
  // reading older than the open bin is averaged into it).
  void push(const HighGReading& r, uint32_t imu_t0_us);
  // The IMU clipped at `timestamp_us`: keep recording until kHighGTailUs after the last one.
  void noteImuClip(uint32_t timestamp_us);

  bool frozen() const { return (state_ & kFrozen) != 0; }
  uint32_t count() const;         // stored samples in the window (the oldest frame first)
  uint32_t frames() const;
  bool sample(uint32_t index, frame_spec::HighGSample* out) const;
  // A frame's time: the mean time of the readings averaged into its first sample, us after raw
  // sample 0; sample k of the frame is kHighGStoredPeriodUs * k later (SPEC 4.5).
  bool frameTime(uint32_t frame, int32_t* t_first_us) const;

 private:
  uint32_t firstFrame() const;    // absolute frame number of the window's first frame
  bool forwardSample(uint32_t index, frame_spec::HighGSample* out) const;
  bool forwardFrameTime(uint32_t frame, int32_t* t_first_us) const;
  void flushBin();                // the open bin's mean, stored
  void store(const int16_t accel[3], uint16_t offset_us);
  uint16_t lastOffsetUs() const;
  static constexpr uint32_t kPhaseUnitUs = 20;  // 5,000 / 20 = 250 fits a byte

  // sizeof 5,792 (capture_store.cpp bounds it at 5,800; RAM.md keeps 20 KB free after BLE.begin()
  // only with these bytes): the samples, and 32 B of state. The stored samples are
  // consecutive 5 ms bins (a gap is held or restarts the window), so sample i is bin
  // origin_bin_ + i, the open bin is origin_bin_ + total_, and a frame's time is its first bin's
  // start plus the mean offset of that bin's readings (phase_us_).
  frame_spec::HighGSample ring_[kHighGWindowSamples];
  int32_t origin_bin_ = 0;        // the bin of stored sample 0: [bin * 5 ms, +5 ms) after raw sample 0
  uint32_t last_clip_us_ = 0;
  int32_t bin_sum_[3] = {0, 0, 0};  // the open bin's readings, summed
  uint32_t bin_offset_sum_us_ = 0;  // their times after the bin's start, summed
  uint8_t phase_[kHighGFrames] = {0, 0, 0, 0};  // each frame's first sample: offset in its bin, 20 us units
  uint16_t total_ = 0;            // samples stored since reset() (or the last restart); 6 s is 1,200
  uint8_t state_ = 0;             // bits 0-5: readings in the open bin; kClipped, kFrozen
  uint8_t view_reversed_ = 0;     // reversed(): in the struct's padding byte (sizeof unchanged)
  static constexpr uint8_t kReadingsMask = 0x3F, kClipped = 0x40, kFrozen = 0x80;
  // While reversed (the window is frozen, so no clip is noted any more): last_clip_us_ holds end_us.
};

// The header of a capture that carries the add-on's window (SPEC 4.5): spec_version 2, the part,
// its range and scale, the stored rate (kHighGStoredOdrMhz, not the part's) and `count` samples,
// mounted parallel to the IMU (identity rotation, firmware/README.md). Button and continuous mode.
void highGHeaderFill(const HighGConfig& part, uint32_t count, frame_spec::SessionHeader* h);

// Continuous mode (device_continuous.cpp): the add-on's stream binned into 5 ms means as the
// window bins it, kept in a ring beside the IMU's ring, so each window the detector cuts gets the
// add-on's samples of the same time span (cut()). The storage is lent, as the IMU ring's is: the
// ring slot's own HighGWindow (idle in continuous mode) and what the IMU ring does not need of
// its trajectory array; two pieces of bytes (memcpy: no alignment needed).
//   layout: capacity() samples of 6 B, then one phase byte per kHighGRingBlock samples (the mean
//   offset of the readings in the block's first bin, 20 us units, as a window's frame phase).
// A gap in the stream longer than kHighGMaxHeldBins bins (the device busy: a pipeline run, a
// flash erase) starts the ring over: what came before is no longer on the same clock grid.
// Where a detected window's add-on samples end, us after its raw sample 0: at its last sample, or
// kHighGTailUs after the IMU's last clipped sample (`last_clip_us`, < 0 when none clipped) when
// that is earlier, where a button capture's window stops recording.
inline int32_t highGCutEndUs(int32_t window_end_us, int32_t last_clip_us) {
  if (last_clip_us < 0) return window_end_us;
  const int32_t tail_us = last_clip_us + static_cast<int32_t>(kHighGTailUs);
  return tail_us < window_end_us ? tail_us : window_end_us;
}

constexpr uint32_t kHighGRingBlock = 16;
constexpr uint32_t kHighGRingBlockBytes = kHighGRingBlock * sizeof(frame_spec::HighGSample) + 1;  // 97

class HighGRing {
 public:
  static constexpr uint32_t capacityFor(uint32_t bytes) { return bytes / kHighGRingBlockBytes * kHighGRingBlock; }
  void attach(uint8_t* first, uint32_t first_bytes, uint8_t* extra, uint32_t extra_bytes);
  uint32_t capacity() const { return capacity_; }
  void push(const HighGReading& r);
  // The add-on's samples from the window's raw sample 0 (IMU time stamp start_us) up to
  // last_us after it (the window's end, or 1.5 s after its last clipped sample, as a button
  // capture's window stops: kHighGTailUs), at most the newest kHighGWindowSamples of them,
  // into `out` (frozen, forward). Returns how many; 0 leaves `out` empty (reset).
  uint32_t cut(uint32_t start_us, int32_t last_us, HighGWindow* out) const;
  uint32_t stored() const { return total_; }     // samples stored since attach()
  uint32_t restarts() const { return restarts_; }

 private:
  void store(const int16_t accel[3], uint32_t offset_us);
  void flushBin();
  void writeBytes(uint32_t at, const void* src, uint32_t n);
  void readBytes(uint32_t at, void* dst, uint32_t n) const;
  uint8_t phaseOf(uint32_t index) const;
  uint32_t timeOf(uint32_t index) const;     // the stored sample's IMU time stamp, us

  uint8_t* first_ = nullptr;
  uint32_t first_bytes_ = 0;
  uint8_t* extra_ = nullptr;
  uint32_t capacity_ = 0;
  uint32_t total_ = 0;            // samples stored since attach
  uint32_t valid_from_ = 0;       // the first stored sample on the current grid (after a restart)
  uint32_t restarts_ = 0;
  uint32_t open_start_us_ = 0;    // IMU time stamp where the open bin (stored sample total_) starts
  int32_t bin_sum_[3] = {0, 0, 0};
  uint32_t bin_offset_sum_us_ = 0;
  uint8_t readings_ = 0;          // in the open bin
  uint8_t last_phase_ = 0;
  bool started_ = false;
};

}  // namespace core
}  // namespace moladis
