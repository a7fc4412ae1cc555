// Buttons and battery, the hardware-free part: a debouncer that reports one press per push,
// and the LiPo charge estimate the Battery service and the status carry.
#pragma once

#include <stdint.h>

namespace moladis {
namespace core {

// Reports a press once the raw level has been "pressed" for `settle_ms` without a bounce.
class Debouncer {
 public:
  explicit Debouncer(uint32_t settle_ms = 30) : settle_ms_(settle_ms) {}

  // Feed the raw level every loop; true exactly once per press.
  bool update(bool pressed_raw, uint32_t now_ms);
  bool pressed() const { return stable_; }

 private:
  uint32_t settle_ms_;
  bool raw_ = false;
  bool stable_ = false;
  uint32_t changed_ms_ = 0;
};

// LiPo state of charge from its open-circuit voltage (piecewise linear over a typical
// discharge curve: 3.30 V empty, 4.20 V full). 255 = unknown (no battery sense wired).
uint8_t batteryPercentFromMillivolts(uint32_t millivolts);

}  // namespace core
}  // namespace moladis
