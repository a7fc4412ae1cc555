// The OLED messages of the thesis's phases (SSD1306 0.91" 128x32 through SSD1306Ascii), plus
// the peak speed right after the throw.
#pragma once

#include <SSD1306AsciiWire.h>

#include "moladis/core/ports.h"

namespace moladis {

class OledDisplay final : public core::Display {
 public:
  void begin(uint8_t address);
  void show(const core::ScreenInfo& info) override;

 private:
  void lines(const char* top, const char* bottom, bool big_bottom);
  SSD1306AsciiWire oled_;
};

}  // namespace moladis
