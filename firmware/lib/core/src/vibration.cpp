#include "moladis/core/vibration.h"

namespace moladis {
namespace core {

namespace {

const VibrationPattern kCaptureStarting = {{500, 0}};
const VibrationPattern kCaptureDone = {{200, 200, 200, 0}};
const VibrationPattern kRefused = {{80, 80, 80, 80, 80, 0}};
const VibrationPattern kAcknowledged = {{120, 0}};

}  // namespace

const VibrationPattern& vibrationPattern(Vibration vibration) {
  switch (vibration) {
    case Vibration::CaptureStarting: return kCaptureStarting;
    case Vibration::CaptureDone: return kCaptureDone;
    case Vibration::Refused: return kRefused;
    case Vibration::Acknowledged: return kAcknowledged;
  }
  return kRefused;
}

void VibrationPlayer::play(Vibration vibration, uint32_t now_ms) {
  pattern_ = &vibrationPattern(vibration);
  step_ = 0;
  step_start_ms_ = now_ms;
  motor_.set(true);
}

void VibrationPlayer::poll(uint32_t now_ms) {
  while (pattern_ != nullptr && now_ms - step_start_ms_ >= pattern_->steps_ms[step_]) {
    step_start_ms_ += pattern_->steps_ms[step_];
    ++step_;
    if (step_ >= 8 || pattern_->steps_ms[step_] == 0) {
      pattern_ = nullptr;
      motor_.set(false);
      return;
    }
    motor_.set(step_ % 2 == 0);
  }
}

}  // namespace core
}  // namespace moladis
