// Host stand-in: the variant's mbed configuration (ArduinoCore-mbed
// variants/ARDUINO_NANO33BLE/mbed_config.h); nothing the host build needs.
#pragma once
