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

// What a capture keeps of the add-on. RAM (firmware/arduino/RAM.md) has no room for 6 s at
// 800 Hz in each of two slots (2 x 28,800 B), so each slot keeps a ring of 4 frames of 240
// samples (1.2 s, 5,760 B) that stops 0.3 s after the IMU last clipped: the clipped interval
// with unclipped margins for the alignment of issue 14, item 4. Frame boundaries are those of
// SPEC 4.5, so the encoder reads the ring in place.
constexpr uint8_t kHighGPerFrame = 240;
constexpr uint32_t kHighGFrames = 4;
constexpr uint32_t kHighGWindowSamples = kHighGPerFrame * kHighGFrames;  // 960
constexpr uint32_t kHighGTailUs = 300000;

class HighGWindow {
 public:
  void reset();
  // `imu_t0_us`: the timestamp of the capture's raw sample 0.
  void push(const HighGReading& r, uint32_t imu_t0_us);
  // The IMU clipped at `timestamp_us`: keep recording until kHighGTailUs after the last one.
  void noteImuClip(uint32_t timestamp_us);

  bool frozen() const { return frozen_; }
  uint32_t count() const;         // samples in the window (the oldest frame first)
  uint32_t frames() const;
  bool sample(uint32_t index, frame_spec::HighGSample* out) const;
  bool frameTime(uint32_t frame, int32_t* t_first_us) const;

 private:
  uint32_t firstFrame() const;    // absolute frame number of the window's first frame

  frame_spec::HighGSample ring_[kHighGWindowSamples];
  int32_t frame_t_us_[kHighGFrames];
  uint32_t total_ = 0;            // samples pushed since reset()
  uint32_t last_clip_us_ = 0;
  bool clipped_ = false;
  bool frozen_ = false;
};

}  // namespace core
}  // namespace moladis
