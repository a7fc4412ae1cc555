// The capture mode (set_mode, SPEC 6) and its settings record: a mode that changes is saved
// (settings_store.h), and restoreMode() brings it back at boot, so a wristband left in
// continuous mode comes back in it after a reset or a power cut (issue 20).
#include "moladis/core/device.h"
#include "moladis/core/settings_store.h"

namespace moladis {
namespace core {

CommandResult Device::setMode(frame_spec::DeviceMode mode) {
  const frame_spec::DeviceMode before = mode_;
  const CommandResult result = switchMode(mode);
  // Saved only on a change: a set_mode repeating the mode (an app setting it on connecting)
  // costs no flash (erase budget: settings_store.h).
  if (result == CommandResult::Ok && mode_ != before && settings_flash_ != nullptr &&
      !settingsSave(*settings_flash_, StoredSettings{mode_})) {
    ++vault_failures_;
  }
  return result;
}

CommandResult Device::restoreMode() {
  StoredSettings stored = {frame_spec::DeviceMode::Button};
  if (settings_flash_ == nullptr || !settingsLoad(*settings_flash_, &stored)) return CommandResult::Ok;
  return switchMode(stored.mode);
}

CommandResult Device::switchMode(frame_spec::DeviceMode mode) {
  if (state_ == DeviceState::Stabilising || state_ == DeviceState::Capturing ||
      state_ == DeviceState::Processing) {
    return CommandResult::Busy;
  }
  if (mode == mode_) return CommandResult::Ok;
  if (mode == frame_spec::DeviceMode::Continuous) {
    const CommandResult entered = enterContinuous();
    if (entered != CommandResult::Ok) return entered;
  } else {
    leaveContinuous();
  }
  mode_ = mode;
  return CommandResult::Ok;
}

}  // namespace core
}  // namespace moladis
