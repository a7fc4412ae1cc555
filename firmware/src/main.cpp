// MOLADIS wrist unit: the Arduino entry points. Everything with a decision in it lives in
// the portable core (lib/core); this file wires the hardware to it.
#include <Arduino.h>
#include <Wire.h>

#include <new>

#include "ble_link.h"
#include "board.h"
#include "calibration_mode.h"
#include "device_calibration.h"
#include "moladis/core/device.h"
#include "moladis/core/inputs.h"
#include "oled_display.h"

#if defined(MOLADIS_BOARD_NANO33BLE)
#include "imu_lsm9ds1.h"
#elif defined(MOLADIS_BOARD_NANO33BLE_REV2)
#include "imu_bmi270.h"
#else
#error "define MOLADIS_BOARD_NANO33BLE or MOLADIS_BOARD_NANO33BLE_REV2 (platformio.ini does)"
#endif

namespace {

using namespace moladis;

constexpr uint8_t kFirmware[3] = {1, 0, 0};
constexpr const char* kFirmwareText = "1.0.0";

class PinMotor final : public core::Motor {
 public:
  void set(bool on) override { digitalWrite(board::kMotor, on ? HIGH : LOW); }
};

class MillisClock final : public core::Clock {
 public:
  uint32_t nowMs() const override { return static_cast<uint32_t>(millis()); }
};

#if defined(MOLADIS_BOARD_NANO33BLE)
Lsm9ds1Imu imu(Wire1);
constexpr const char* kModelName = "LSM9DS1";
#else
Bmi270Imu imu(Wire1);
constexpr const char* kModelName = "BMI270_BMM150";
#endif

// All large buffers are static: 128 KB of captures, 39 KB of pipeline scratch (see
// lib/core/include/moladis/core/capture_store.h for the budget). Nothing is allocated later.
core::CaptureStore store;
core::PipelineScratch scratch;
ArduinoBleLink link;
OledDisplay display;
PinMotor motor;
MillisClock clock_ms;
core::Device* device = nullptr;
core::Debouncer left_button;
core::Debouncer right_button;
uint32_t last_battery_ms = 0;

uint8_t readBatteryPercent() {
#if defined(MOLADIS_BATTERY_SENSE)
  const uint32_t raw = static_cast<uint32_t>(analogRead(board::kBatterySense));
  const uint32_t mv = raw * board::kAdcFullScaleMv * board::kBatteryDividerRatio / 4095u;
  return core::batteryPercentFromMillivolts(mv);
#else
  return 255;
#endif
}

[[noreturn]] void halt(const char* why) {
  Serial.println(why);
  for (;;) {
    digitalWrite(board::kMotor, LOW);
    delay(1000);
  }
}

}  // namespace

void setup() {
  pinMode(board::kButtonLeft, INPUT_PULLDOWN);
  pinMode(board::kButtonRight, INPUT_PULLDOWN);
  pinMode(board::kMotor, OUTPUT);
  digitalWrite(board::kMotor, LOW);
  analogReadResolution(12);
  Serial.begin(115200);
  Wire.begin();
  Wire.setClock(400000);
  display.begin(board::kOledAddress);
  if (!imu.begin()) halt("IMU did not answer");

  if (digitalRead(board::kButtonLeft) == HIGH && digitalRead(board::kButtonRight) == HIGH) {
    runCalibrationMode(imu, static_cast<uint32_t>(millis()));
    halt("calibration done: paste the values, rebuild, flash");
  }

  if (!link.begin(kModelName, kFirmwareText)) halt("BLE did not start");
  core::DeviceIdentity identity = {};
  link.deviceId(identity.device_id);
  for (int i = 0; i < 3; ++i) identity.firmware[i] = kFirmware[i];
  // Placement-new into static storage: constructed once, at start-up.
  alignas(core::Device) static uint8_t device_storage[sizeof(core::Device)];
  device = new (device_storage) core::Device(imu, link, clock_ms, display, motor, store, scratch,
                                             identity, deviceCalibration());
  link.attach(device);
  device->setBatteryPercent(readBatteryPercent());
}

void loop() {
  link.poll();
  const uint32_t now = static_cast<uint32_t>(millis());
  if (left_button.update(digitalRead(board::kButtonLeft) == HIGH, now)) device->pressLeft();
  if (right_button.update(digitalRead(board::kButtonRight) == HIGH, now)) device->pressRight();
  if (now - last_battery_ms >= 10000u) {
    last_battery_ms = now;
    const uint8_t pct = readBatteryPercent();
    device->setBatteryPercent(pct);
    link.setBatteryPercent(pct);
  }
  device->poll();
}
