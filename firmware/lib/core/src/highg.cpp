#include "moladis/core/highg.h"

namespace moladis {
namespace core {

namespace {
constexpr uint8_t kAdxl375Addresses[] = {0x53, 0x1D};
constexpr uint8_t kAdxl375DevIdReg = 0x00;
constexpr uint8_t kAdxl375DevId = 0xE5;
constexpr uint8_t kH3lisAddresses[] = {0x18, 0x19};
constexpr uint8_t kH3lisWhoAmIReg = 0x0F;
constexpr uint8_t kH3lisWhoAmI = 0x32;
}  // namespace

const HighGConfig kAdxl375_800Hz = {HighGKind::Adxl375, frame_spec::HighGPart::Adxl375, 200, 49000000, 800000};
const HighGConfig kH3lis331dl_400g = {HighGKind::H3lis331dl, frame_spec::HighGPart::H3lis331dl, 400, 12187500,
                                      1000000};

HighGDetection detectHighG(RegisterReader& bus) {
  for (uint8_t address : kAdxl375Addresses) {
    uint8_t id = 0;
    if (bus.readRegister(address, kAdxl375DevIdReg, &id) && id == kAdxl375DevId) {
      return HighGDetection{HighGKind::Adxl375, address};
    }
  }
  for (uint8_t address : kH3lisAddresses) {
    uint8_t id = 0;
    if (bus.readRegister(address, kH3lisWhoAmIReg, &id) && id == kH3lisWhoAmI) {
      return HighGDetection{HighGKind::H3lis331dl, address};
    }
  }
  return HighGDetection{HighGKind::None, 0};
}

const char* highGKindName(HighGKind kind) {
  switch (kind) {
    case HighGKind::Adxl375: return "ADXL375";
    case HighGKind::H3lis331dl: return "H3LIS331DL";
    case HighGKind::None: break;
  }
  return "none";
}

const HighGConfig* highGConfigFor(HighGKind kind) {
  switch (kind) {
    case HighGKind::Adxl375: return &kAdxl375_800Hz;
    case HighGKind::H3lis331dl: return &kH3lis331dl_400g;
    case HighGKind::None: break;
  }
  return nullptr;
}

void HighGWindow::reset() {
  total_ = 0;
  last_clip_us_ = 0;
  clipped_ = false;
  frozen_ = false;
}

void HighGWindow::push(const HighGReading& r, uint32_t imu_t0_us) {
  if (frozen_) return;
  // Signed: a FIFO sample timed back from its read may be older than the last clip.
  const int32_t since_clip_us = static_cast<int32_t>(r.timestamp_us - last_clip_us_);
  if (clipped_ && since_clip_us > static_cast<int32_t>(kHighGTailUs)) {
    frozen_ = true;
    return;
  }
  if (total_ == 0xFFFFFFFFu) return;
  if (total_ % kHighGPerFrame == 0) {
    // uint32 uptimes wrap; their difference as int32 is right within +-35 minutes.
    frame_t_us_[(total_ / kHighGPerFrame) % kHighGFrames] = static_cast<int32_t>(r.timestamp_us - imu_t0_us);
  }
  frame_spec::HighGSample& s = ring_[total_ % kHighGWindowSamples];
  for (int i = 0; i < 3; ++i) s.accel[i] = r.accel[i];
  ++total_;
}

void HighGWindow::noteImuClip(uint32_t timestamp_us) {
  if (frozen_) return;
  clipped_ = true;
  last_clip_us_ = timestamp_us;
}

uint32_t HighGWindow::firstFrame() const {
  if (total_ == 0) return 0;
  const uint32_t last = (total_ - 1) / kHighGPerFrame;
  return last >= kHighGFrames - 1 ? last - (kHighGFrames - 1) : 0;
}

uint32_t HighGWindow::count() const { return total_ - firstFrame() * kHighGPerFrame; }

uint32_t HighGWindow::frames() const { return total_ == 0 ? 0 : (total_ - 1) / kHighGPerFrame + 1 - firstFrame(); }

bool HighGWindow::sample(uint32_t index, frame_spec::HighGSample* out) const {
  if (index >= count()) return false;
  *out = ring_[(firstFrame() * kHighGPerFrame + index) % kHighGWindowSamples];
  return true;
}

bool HighGWindow::frameTime(uint32_t frame, int32_t* t_first_us) const {
  if (frame >= frames()) return false;
  *t_first_us = frame_t_us_[(firstFrame() + frame) % kHighGFrames];
  return true;
}

}  // namespace core
}  // namespace moladis
