// Host stand-in: TwoWire as the mbed core declares it (ArduinoCore-API HardwareI2C).
#pragma once

#include "Arduino.h"

class TwoWire {
 public:
  void begin();
  void end();
  void setClock(uint32_t freq);
  void beginTransmission(uint8_t address);
  uint8_t endTransmission(bool stopBit);
  uint8_t endTransmission(void);
  size_t requestFrom(uint8_t address, size_t len, bool stopBit);
  size_t requestFrom(uint8_t address, size_t len);
  size_t write(uint8_t data);
  size_t write(const uint8_t* data, size_t len);
  int available(void);
  int read(void);
};

extern TwoWire Wire;   // A4/A5: the OLED
extern TwoWire Wire1;  // internal: the Nano 33 BLE's IMU
