// Host stand-in: mbed's hardware watchdog (mbed-os drivers/include/drivers/Watchdog.h, as in
// ArduinoCore-mbed). Declarations only.
#pragma once

#include <stdint.h>

namespace mbed {

class Watchdog {
 public:
  static Watchdog& get_instance();
  bool start(uint32_t timeout);
  bool stop();
  void kick();
  uint32_t get_timeout() const;
  uint32_t get_max_timeout() const;
  bool is_running() const;
};

}  // namespace mbed
