// Host stand-in: greiman/SSD1306Ascii src/SSD1306AsciiWire.h (I2C on Wire).
#pragma once

#include "SSD1306Ascii.h"
#include "Wire.h"

class SSD1306AsciiWire : public SSD1306Ascii {
 public:
  void begin(const DevType* dev, uint8_t i2cAddr);
  void begin(const DevType* dev, uint8_t i2cAddr, uint8_t rst);
};
