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
  static constexpr uint8_t kReadingsMask = 0x3F, kClipped = 0x40, kFrozen = 0x80;
};

}  // namespace core
}  // namespace moladis
