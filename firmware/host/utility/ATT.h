// Host stand-in: the two public ATTClass members firmware/moladis uses to learn the negotiated
// MTU (ArduinoBLE src/utility/ATT.h). ArduinoBLE has no public MTU accessor on BLEDevice.
#pragma once

#include "Arduino.h"

class ATTClass {
 public:
  virtual uint16_t connectionHandle(uint8_t addressType, const uint8_t address[6]) const;
  virtual uint16_t mtu(uint16_t handle) const;
};

extern ATTClass& ATT;
