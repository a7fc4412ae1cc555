#include "moladis/core/inputs.h"

namespace moladis {
namespace core {

bool Debouncer::update(bool pressed_raw, uint32_t now_ms) {
  if (pressed_raw != raw_) {
    raw_ = pressed_raw;
    changed_ms_ = now_ms;
    return false;
  }
  if (raw_ != stable_ && now_ms - changed_ms_ >= settle_ms_) {
    stable_ = raw_;
    return stable_;
  }
  return false;
}

uint8_t batteryPercentFromMillivolts(uint32_t millivolts) {
  // (mV, %) from a typical 1C LiPo discharge curve.
  static const struct {
    uint16_t mv;
    uint8_t pct;
  } kCurve[] = {{3300, 0}, {3600, 10}, {3700, 25}, {3750, 40}, {3800, 50},
                {3850, 60}, {3950, 75}, {4050, 88}, {4200, 100}};
  const uint32_t n = sizeof(kCurve) / sizeof(kCurve[0]);
  if (millivolts == 0) return 255;
  if (millivolts <= kCurve[0].mv) return 0;
  if (millivolts >= kCurve[n - 1].mv) return 100;
  for (uint32_t i = 1; i < n; ++i) {
    if (millivolts <= kCurve[i].mv) {
      const uint32_t span_mv = kCurve[i].mv - kCurve[i - 1].mv;
      const uint32_t span_pct = kCurve[i].pct - kCurve[i - 1].pct;
      return static_cast<uint8_t>(kCurve[i - 1].pct +
                                  (millivolts - kCurve[i - 1].mv) * span_pct / span_mv);
    }
  }
  return 100;
}

}  // namespace core
}  // namespace moladis
