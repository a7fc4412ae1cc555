// MOLADIS wrist unit: setup() and loop() of the sketch. Everything with a decision in it
// lives in the portable core (lib/core); this file wires the hardware to it.
#include "moladis_app.h"

#include <Arduino.h>
#include <Wire.h>
#include <drivers/Watchdog.h>
#include <platform/mbed_stats.h>

#include <new>

#include "ble_link.h"
#include "board.h"
#include "calibration_mode.h"
#include "device_calibration.h"
#include "flash_vault.h"
#include "imu_bmi270.h"
#include "highg_i2c.h"
#include "imu_lsm9ds1.h"
#include "moladis/core/device.h"
#include "moladis/core/imu_detect.h"
#include "moladis/core/inputs.h"
#include "oled_display.h"

namespace moladis {
namespace app {

namespace {

constexpr uint8_t kFirmware[3] = {1, 0, 0};
constexpr const char* kFirmwareText = "1.0.0";
// Longer than the slowest legitimate loop pass (the on-device pipeline, ~0.5 s at 64 MHz),
// short enough that a stack stuck in HCI::sendAclPkt (ArduinoBLE issue #45) recovers soon.
constexpr uint32_t kWatchdogTimeoutMs = 8000;

class PinMotor final : public core::Motor {
 public:
  void set(bool on) override { digitalWrite(board::kMotor, on ? HIGH : LOW); }
};

class MillisClock final : public core::Clock {
 public:
  uint32_t nowMs() const override { return static_cast<uint32_t>(millis()); }
};

// The IMU's identity registers on the internal bus, for core::detectImu.
class WireRegisterReader final : public core::RegisterReader {
 public:
  explicit WireRegisterReader(TwoWire& wire) : wire_(wire) {}
  bool readRegister(uint8_t address, uint8_t reg, uint8_t* value) override {
    wire_.beginTransmission(address);
    wire_.write(reg);
    if (wire_.endTransmission(false) != 0) return false;
    if (wire_.requestFrom(address, static_cast<size_t>(1)) != 1) return false;
    *value = static_cast<uint8_t>(wire_.read());
    return true;
  }

 private:
  TwoWire& wire_;
};

// Both drivers are in the image; only the one whose chip answers is constructed, in storage
// the two share (issue 10's RAM budget: 624 B saved; they are never alive together).
constexpr size_t kImuBytes = sizeof(Lsm9ds1Imu) > sizeof(Bmi270Imu) ? sizeof(Lsm9ds1Imu) : sizeof(Bmi270Imu);
constexpr size_t kImuAlign = alignof(Lsm9ds1Imu) > alignof(Bmi270Imu) ? alignof(Lsm9ds1Imu) : alignof(Bmi270Imu);
alignas(kImuAlign) unsigned char imu_storage[kImuBytes];
core::Imu* imu = nullptr;
// The optional high-g add-on on the external bus, shared with the OLED.
HighGI2c highg(Wire);
core::HighGDetection highg_found = {core::HighGKind::None, 0};
core::ImuKind imu_kind = core::ImuKind::None;

// All large buffers are static: 128 KB of captures, 39 KB of pipeline scratch (see
// lib/core/src/moladis/core/capture_store.h for the budget). Nothing is allocated later.
core::CaptureStore store;
core::PipelineScratch scratch;
ArduinoBleLink link;
FlashVault vault(FlashVault::kMirrorStart, FlashVault::kMirrorRegionBytes, FlashVault::kMirrorRegions);
// Continuous mode's throws (session_vault.h): 22 x 20 KB below the mirror, and the settings
// record's two pages right below them (settings_store.h: the mode survives a reset).
FlashVault session_flash(FlashVault::kSessionStart, core::kSessionVaultRegionBytes, core::kSessionVaultRegions,
                         FlashVault::kSettingsPages);
FlashSettingsPages settings_pages(session_flash);
OledDisplay display;
PinMotor motor;
MillisClock clock_ms;
core::Device* device = nullptr;
core::Debouncer left_button;
core::Debouncer right_button;
uint32_t last_battery_ms = 0;

uint8_t readBatteryPercent() {
#if defined(MOLADIS_BATTERY_SENSE)
  // The SAADC's internal 0.6 V reference with gain 1/4 (2.4 V full scale), not VDD: VDD
  // follows the battery through the diode, so a VDD-referenced reading hardly moves. The
  // 2 x 100 kOhm divider puts a full 4.2 V cell at 2.1 V, inside that range.
  const uint32_t raw = static_cast<uint32_t>(analogRead(board::kBatterySense));
  const uint32_t mv = raw * board::kAdcFullScaleMv * board::kBatteryDividerRatio / 4095u;
  return core::batteryPercentFromMillivolts(mv);
#else
  return frame_spec::kBatteryUnknown;  // no divider wired: say so rather than guess
#endif
}

[[noreturn]] void halt(const char* why) {
  Serial.println(why);
  for (;;) {
    digitalWrite(board::kMotor, LOW);
    delay(1000);
  }
}

// Heap left after BLE.begin() (Cordio's HCI buffers are allocated there), from mbed's own
// statistics (MBED_ALL_STATS_ENABLED in the core's mbed_config.h).
uint32_t freeHeapBytes() {
  mbed_stats_heap_t heap = {};
  mbed_stats_heap_get(&heap);
  return heap.reserved_size > heap.current_size ? heap.reserved_size - heap.current_size : 0;
}

bool startImu() {
  Wire1.begin();
  WireRegisterReader bus(Wire1);
  imu_kind = core::detectImu(bus);
  switch (imu_kind) {
    case core::ImuKind::Lsm9ds1: {
      Lsm9ds1Imu* lsm9ds1 = new (imu_storage) Lsm9ds1Imu(Wire1);
      imu = lsm9ds1;
      return lsm9ds1->begin();
    }
    case core::ImuKind::Bmi270Bmm150: {
      Bmi270Imu* bmi270 = new (imu_storage) Bmi270Imu(Wire1);
      imu = bmi270;
      return bmi270->begin();
    }
    case core::ImuKind::None:
      break;
  }
  return false;
}

}  // namespace

void setup() {
  pinMode(board::kButtonLeft, INPUT_PULLDOWN);
  pinMode(board::kButtonRight, INPUT_PULLDOWN);
  pinMode(board::kMotor, OUTPUT);
  digitalWrite(board::kMotor, LOW);
  analogReadResolution(12);
#if defined(MOLADIS_BATTERY_SENSE)
  analogReference(AR_INTERNAL2V4);
#endif
  Serial.begin(115200);
  Wire.begin();
  Wire.setClock(400000);
  display.begin(board::kOledAddress);
  if (!startImu()) {
    Serial.print("IMU: ");
    Serial.println(core::imuKindName(imu_kind));
    halt(imu_kind == core::ImuKind::None ? "no IMU answered (LSM9DS1 or BMI270)"
                                         : "IMU found but its set-up failed");
  }

  if (digitalRead(board::kButtonLeft) == HIGH && digitalRead(board::kButtonRight) == HIGH) {
    runCalibrationMode(*imu, static_cast<uint32_t>(millis()));
    halt("calibration done: paste the values, rebuild, flash");
  }

  if (!link.begin(core::imuKindName(imu_kind), kFirmwareText)) halt("BLE did not start");
  Serial.print("IMU ");
  Serial.print(core::imuKindName(imu_kind));
  Serial.print(", free heap after BLE.begin(): ");
  const uint32_t free_heap_after_ble = freeHeapBytes();  // also reported in the status (v2)
  Serial.println(free_heap_after_ble);
  core::DeviceIdentity identity = {};
  link.deviceId(identity.device_id);
  for (int i = 0; i < 3; ++i) identity.firmware[i] = kFirmware[i];
  // Placement-new into static storage: constructed once, at start-up.
  alignas(core::Device) static uint8_t device_storage[sizeof(core::Device)];
  device = new (device_storage) core::Device(*imu, link, clock_ms, display, motor, store, scratch,
                                             identity, deviceCalibration());
  // Held captures that a reset or power loss left in flash are held (and sent) again.
  if (vault.begin(core::vaultRecordBytes())) {
    device->attachVault(&vault);
    Serial.print("captures restored from flash: ");
    Serial.println(static_cast<unsigned int>(device->restoreFromVault()));
  } else {
    Serial.println("flash vault unavailable: held captures live in RAM only");
  }
  // The add-on, if one answers on Wire: absent means single-IMU mode, exactly as before. Before
  // the mode is restored: continuous mode sets up the add-on's ring when it starts.
  {
    WireRegisterReader external(Wire);
    highg_found = core::detectHighG(external);
  }
  Serial.print("high-g add-on: ");
  Serial.print(core::highGKindName(highg_found.kind));
  core::HighGKind highg_in_use = core::HighGKind::None;
  if (highg_found.kind != core::HighGKind::None) {
    if (highg.begin(highg_found)) {
      device->attachHighG(&highg);
      highg_in_use = highg_found.kind;
    } else {
      Serial.print(" (found, but its set-up failed: not used)");
    }
  }
  Serial.println();
  // The session vault's flash is checked and mounted at boot whatever the mode: what a session
  // left there (through a power loss too) is held again once set_mode continuous starts.
  // The mode comes back from the settings record (button when none): a wristband left in
  // continuous mode keeps finding throws after a reset, without a phone.
  if (session_flash.begin(core::kVaultBlockBytes)) {
    {
      // A look at what it holds, for the serial port; the device mounts its own copy (in RAM it
      // lends itself) each time continuous mode starts.
      core::SessionVault probe(session_flash, core::kSessionVaultRegions);
      Serial.print("session vault: throws held ");
      Serial.print(static_cast<unsigned int>(probe.mount()));
      Serial.print(" of ");
      Serial.println(static_cast<unsigned int>(probe.capacity()));
    }
    device->attachSessionFlash(&session_flash, core::kSessionVaultRegions);
    device->attachSettingsFlash(&settings_pages);
    const core::CommandResult restored = device->restoreMode();
    Serial.print("mode at boot: ");
    Serial.print(device->mode() == frame_spec::DeviceMode::Continuous ? "continuous" : "button");
    if (restored != core::CommandResult::Ok) Serial.print(" (the stored continuous mode was refused)");
    Serial.println();
  } else {
    Serial.println("session vault unavailable: continuous mode refused");
  }
  device->setBootReport(core::BootReport{imu_kind, highg_in_use, free_heap_after_ble});
  link.attach(device);
  device->setBatteryPercent(readBatteryPercent());
  mbed::Watchdog::get_instance().start(kWatchdogTimeoutMs);
}

void loop() {
  mbed::Watchdog::get_instance().kick();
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

}  // namespace app
}  // namespace moladis
