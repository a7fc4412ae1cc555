// Host stand-in: greiman/SSD1306Ascii (src/SSD1306Ascii.h, src/fonts/allFonts.h).
#pragma once

#include "Arduino.h"

struct DevType {
  const uint8_t* initcmds;
  const uint8_t initSize;
  const uint8_t lcdWidth;
  const uint8_t lcdHeight;
  const uint8_t colOffset;
};

extern const DevType Adafruit128x32;
extern const uint8_t Adafruit5x7[];
extern const uint8_t Callibri15[];

class SSD1306Ascii : public Print {
 public:
  void clear();
  void clear(uint8_t c0, uint8_t c1, uint8_t r0, uint8_t r1);
  void clearToEOL();
  void home();
  void setCursor(uint8_t col, uint8_t row);
  void setFont(const uint8_t* font);
  void set1X();
  void set2X();
  uint8_t displayRows();
  size_t write(uint8_t c) override;
};
