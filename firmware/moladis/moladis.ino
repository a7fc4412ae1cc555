// MOLADIS wrist unit (Arduino Nano 33 BLE and Nano 33 BLE Rev2: one image, the IMU is found
// at boot). Build: see firmware/README.md (arduino-cli, Arduino IDE, PlatformIO).
// The umbrella headers come first: the IDE finds the two MOLADIS libraries by them.
#include <moladis_frame_spec.h>
#include <moladis_core.h>
#include <ArduinoBLE.h>
#include <Arduino_BMI270_BMM150.h>
#include <SSD1306AsciiWire.h>

#include "moladis_app.h"

void setup() { moladis::app::setup(); }

void loop() { moladis::app::loop(); }
