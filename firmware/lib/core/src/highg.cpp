#include "moladis/core/highg.h"

#include <algorithm>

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

// RAM.md: 20 KB free after BLE.begin() holds only with the window no larger than before (5,792 B).
static_assert(sizeof(HighGWindow) <= 5792, "the high-g window: 960 samples of 6 B and 32 B of state");

void HighGWindow::reset() {
  total_ = 0;
  last_clip_us_ = 0;
  state_ = 0;
  view_reversed_ = 0;
}

namespace {
// floor(a / b) for a signed a: a FIFO reading timed back from its read can precede raw sample 0.
int32_t floorDiv(int32_t a, int32_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

int16_t roundedMean(int32_t sum, uint32_t count) {
  const int32_t c = static_cast<int32_t>(count), half = c / 2;
  return static_cast<int16_t>(sum >= 0 ? (sum + half) / c : -((-sum + half) / c));
}
}  // namespace

uint16_t HighGWindow::lastOffsetUs() const {
  return static_cast<uint16_t>(total_ == 0 ? kHighGStoredPeriodUs / 2
                                           : phase_[((total_ - 1) / kHighGPerFrame) % kHighGFrames] * kPhaseUnitUs);
}

void HighGWindow::store(const int16_t accel[3], uint16_t offset_us) {
  if (total_ == 0xFFFFu) return;
  if (total_ % kHighGPerFrame == 0) {
    const uint32_t units = (offset_us + kPhaseUnitUs / 2) / kPhaseUnitUs;
    phase_[(total_ / kHighGPerFrame) % kHighGFrames] = static_cast<uint8_t>(units > 249 ? 249 : units);
  }
  frame_spec::HighGSample& s = ring_[total_ % kHighGWindowSamples];
  for (int i = 0; i < 3; ++i) s.accel[i] = accel[i];
  ++total_;
}

void HighGWindow::flushBin() {
  const uint32_t readings = state_ & kReadingsMask;
  if (readings == 0) return;
  int16_t mean[3];
  for (int i = 0; i < 3; ++i) mean[i] = roundedMean(bin_sum_[i], readings);
  store(mean, static_cast<uint16_t>((bin_offset_sum_us_ + readings / 2) / readings));
  state_ = static_cast<uint8_t>(state_ & ~kReadingsMask);
}

void HighGWindow::push(const HighGReading& r, uint32_t imu_t0_us) {
  if (frozen()) return;
  // Signed: a FIFO sample timed back from its read may be older than the last clip.
  const int32_t since_clip_us = static_cast<int32_t>(r.timestamp_us - last_clip_us_);
  if ((state_ & kClipped) != 0 && since_clip_us > static_cast<int32_t>(kHighGTailUs)) {
    flushBin();  // its readings are all within the tail
    state_ = static_cast<uint8_t>(state_ | kFrozen);
    return;
  }
  // uint32 uptimes wrap; their difference as int32 is right within +-35 minutes.
  const int32_t t_us = static_cast<int32_t>(r.timestamp_us - imu_t0_us);
  const int32_t period = static_cast<int32_t>(kHighGStoredPeriodUs);
  const int32_t bin = floorDiv(t_us, period);
  const bool open = (state_ & kReadingsMask) != 0;
  if (!open && total_ == 0) {
    origin_bin_ = bin;  // the first reading (after reset or a restart)
  } else if (bin > origin_bin_ + static_cast<int32_t>(total_)) {
    // A later bin than the open one: that one is complete; bins nothing fell in hold its mean.
    flushBin();
    const int32_t empty = bin - (origin_bin_ + static_cast<int32_t>(total_));
    if (empty > static_cast<int32_t>(kHighGMaxHeldBins)) {
      total_ = 0;  // the part stopped delivering: what came before is not continuous with this
      origin_bin_ = bin;
    } else if (total_ > 0) {
      const frame_spec::HighGSample held = ring_[(total_ - 1) % kHighGWindowSamples];
      for (int32_t e = 0; e < empty; ++e) store(held.accel, lastOffsetUs());
    }
  }
  const uint32_t readings = state_ & kReadingsMask;
  if (readings == kReadingsMask) return;  // 63 readings in 5 ms: no part runs that fast
  if (readings == 0) {
    bin_sum_[0] = bin_sum_[1] = bin_sum_[2] = 0;
    bin_offset_sum_us_ = 0;
  }
  // The open bin is the next to be stored; a reading older than it counts at its start.
  const int32_t open_start_us = (origin_bin_ + static_cast<int32_t>(total_)) * period;
  for (int i = 0; i < 3; ++i) bin_sum_[i] += r.accel[i];
  bin_offset_sum_us_ += static_cast<uint32_t>(std::max<int32_t>(0, t_us - open_start_us));
  state_ = static_cast<uint8_t>(state_ + 1);
}

void HighGWindow::noteImuClip(uint32_t timestamp_us) {
  if (frozen()) return;
  state_ = static_cast<uint8_t>(state_ | kClipped);
  last_clip_us_ = timestamp_us;
}

uint32_t HighGWindow::firstFrame() const {
  if (total_ == 0) return 0;
  const uint32_t last = (total_ - 1) / kHighGPerFrame;
  return last >= kHighGFrames - 1 ? last - (kHighGFrames - 1) : 0;
}

uint32_t HighGWindow::count() const { return total_ - firstFrame() * kHighGPerFrame; }

uint32_t HighGWindow::frames() const { return total_ == 0 ? 0 : (total_ - 1) / kHighGPerFrame + 1 - firstFrame(); }

bool HighGWindow::forwardSample(uint32_t index, frame_spec::HighGSample* out) const {
  if (index >= count()) return false;
  *out = ring_[(firstFrame() * kHighGPerFrame + index) % kHighGWindowSamples];
  return true;
}

bool HighGWindow::sample(uint32_t index, frame_spec::HighGSample* out) const {
  if (view_reversed_ == 0) return forwardSample(index, out);
  return index < count() && forwardSample(count() - 1 - index, out);
}

bool HighGWindow::frameTime(uint32_t frame, int32_t* t_first_us) const {
  if (view_reversed_ == 0) return forwardFrameTime(frame, t_first_us);
  if (frame >= frames()) return false;
  const uint32_t i = count() - 1 - frame * kHighGPerFrame;  // the forward sample it starts with
  int32_t t = 0;
  if (!forwardFrameTime(i / kHighGPerFrame, &t)) return false;
  t += static_cast<int32_t>((i % kHighGPerFrame) * kHighGStoredPeriodUs);
  *t_first_us = static_cast<int32_t>(last_clip_us_) - t;
  return true;
}

void HighGWindow::reversed(int32_t end_us) {
  if (!frozen()) {
    flushBin();
    state_ = static_cast<uint8_t>(state_ | kFrozen);
  }
  last_clip_us_ = static_cast<uint32_t>(end_us);  // a frozen window notes no clip (highg.h)
  view_reversed_ = 1;
}

void HighGWindow::frozenAs(uint32_t count, const int32_t t_first_us[kHighGFrames]) {
  reset();
  if (count > kHighGWindowSamples) count = kHighGWindowSamples;
  total_ = static_cast<uint16_t>(count);
  state_ = kFrozen;
  if (count == 0) return;
  const int32_t period = static_cast<int32_t>(kHighGStoredPeriodUs);
  origin_bin_ = floorDiv(t_first_us[0], period);
  for (uint32_t f = 0; f * kHighGPerFrame < count; ++f) {
    const int32_t bin_start_us = (origin_bin_ + static_cast<int32_t>(f * kHighGPerFrame)) * period;
    const int32_t units = floorDiv(t_first_us[f] - bin_start_us + static_cast<int32_t>(kPhaseUnitUs / 2),
                                   static_cast<int32_t>(kPhaseUnitUs));
    phase_[f] = static_cast<uint8_t>(units < 0 ? 0 : (units > 249 ? 249 : units));
  }
}

void highGHeaderFill(const HighGConfig& part, uint32_t count, frame_spec::SessionHeader* h) {
  h->spec_version = frame_spec::kSpecVersionHighG;
  h->highg.part = static_cast<uint8_t>(part.part);
  h->highg.per_frame = kHighGPerFrame;
  h->highg.range_g = part.range_g;
  h->highg.scale_ng = part.scale_ng;
  h->highg.odr_mhz = kHighGStoredOdrMhz;  // the window stores 5 ms means, not the part's rate
  h->highg.sample_count = count;
  // Mounted beside the Nano with the axes parallel (firmware/README.md): identity.
  for (int i = 0; i < 9; ++i) h->highg.rotation_ppm[i] = (i % 4 == 0) ? 1000000 : 0;
}

bool HighGWindow::forwardFrameTime(uint32_t frame, int32_t* t_first_us) const {
  if (frame >= frames()) return false;
  const uint32_t absolute = firstFrame() + frame;
  *t_first_us = (origin_bin_ + static_cast<int32_t>(absolute * kHighGPerFrame)) * static_cast<int32_t>(kHighGStoredPeriodUs) +
                static_cast<int32_t>(phase_[absolute % kHighGFrames] * kPhaseUnitUs);
  return true;
}

}  // namespace core
}  // namespace moladis
