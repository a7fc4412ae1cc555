// Wiring of the MOLADIS wrist unit (thesis, chapter 2: Nano 33 BLE, SSD1306 0.91" OLED on
// I2C, two push buttons, a 3.3 V phone vibration motor through a BC847 NPN transistor,
// LiPo through a BAT48 Schottky diode into the 3.3 V pin).
#pragma once

#include <Arduino.h>

namespace moladis {
namespace board {

constexpr pin_size_t kButtonLeft = D4;    // start a capture (thesis: "botón izquierdo")
constexpr pin_size_t kButtonRight = D5;   // start over / cancel the countdown
constexpr pin_size_t kMotor = D2;         // base of the NPN driving the vibration motor
constexpr uint8_t kOledAddress = 0x3C;    // SSD1306 128x32 on Wire (A4 SDA, A5 SCL)

// Battery sense is not in the thesis wiring: with a 2 x 100 kOhm divider from the battery's
// + to A7, define MOLADIS_BATTERY_SENSE (uncomment below; the Arduino IDE takes no build
// flags) and the level is measured against the SAADC's internal reference; otherwise the
// Battery service and the status report 255 ("unknown"), never a number that cannot move.
// #define MOLADIS_BATTERY_SENSE 1
constexpr pin_size_t kBatterySense = A7;
constexpr uint32_t kBatteryDividerRatio = 2;
constexpr uint32_t kAdcFullScaleMv = 2400;  // analogReadResolution(12), AR_INTERNAL2V4 (0.6 V x 4)

}  // namespace board
}  // namespace moladis
