// Vibration patterns, played without blocking (the thesis used delay(), which stalls the IMU
// and BLE). The patterns are the thesis's: 500 ms before the capture starts, 200-200-200 ms
// when it ends; plus ours for a refused capture and an acknowledged transfer.
#pragma once

#include <stdint.h>

#include "moladis/core/ports.h"

namespace moladis {
namespace core {

enum class Vibration : uint8_t { CaptureStarting, CaptureDone, Refused, Acknowledged };

// Alternating on/off durations in ms, starting with "on"; 0 ends the pattern.
struct VibrationPattern {
  uint16_t steps_ms[8];
};

const VibrationPattern& vibrationPattern(Vibration vibration);

class VibrationPlayer {
 public:
  explicit VibrationPlayer(Motor& motor) : motor_(motor) {}

  // Starts `vibration` now, replacing whatever was playing.
  void play(Vibration vibration, uint32_t now_ms);
  // Switches the motor at the pattern's edges; call often (every loop).
  void poll(uint32_t now_ms);
  bool playing() const { return pattern_ != nullptr; }

 private:
  Motor& motor_;
  const VibrationPattern* pattern_ = nullptr;
  uint8_t step_ = 0;
  uint32_t step_start_ms_ = 0;
};

}  // namespace core
}  // namespace moladis
