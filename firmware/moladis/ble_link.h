// The GATT profile of SPEC 2 on ArduinoBLE, as the core's BleLink.
#pragma once

#include <ArduinoBLE.h>

#include "moladis/core/device.h"
#include "moladis/core/ports.h"

namespace moladis {

class ArduinoBleLink final : public core::BleLink {
 public:
  // Starts the BLE stack, adds the services and advertises as MOLADIS-xxxx.
  // `model_name` goes to Device Information's Model Number ("LSM9DS1", "BMI270_BMM150").
  bool begin(const char* model_name, const char* firmware_revision);
  // Commands and connection events go to `device` from now on.
  void attach(core::Device* device) { device_ = device; }
  // BLE address in transmitted byte order (the session header's device_id).
  void deviceId(uint8_t out[6]) const;
  void setBatteryPercent(uint8_t percent);
  // BLE events (commands arrive here), then the negotiated MTU, at most every 50 ms: status
  // is built on every loop and asking ATT each time would cost the capture loop.
  void poll();

  bool connected() const override;
  uint16_t mtu() const override;
  bool notifyData(const uint8_t* value, size_t len) override;
  void publishStatus(const uint8_t* value, size_t len) override;
  void publishThrow(const uint8_t* value, size_t len) override;

 private:
  uint16_t negotiatedMtu() const;
  void refreshMtu();
  // ATT's handle of `central`'s connection, 0xFFFF when ATT does not know it. Builds a String
  // (heap), so it runs once per connection, never from the 50 ms MTU poll.
  static uint16_t connectionHandleOf(BLEDevice& central);

  static void onConnected(BLEDevice central);
  static void onDisconnected(BLEDevice central);
  static void onControlWritten(BLEDevice central, BLECharacteristic characteristic);

  core::Device* device_ = nullptr;
  uint8_t battery_pct_ = 255;
  uint16_t mtu_ = 23;  // a stale value is at worst smaller (23 before the exchange): safe
  uint32_t mtu_checked_ms_ = 0;
  uint16_t connection_handle_ = 0xFFFF;  // found at connect; the MTU poll reads ATT by it
};

}  // namespace moladis
