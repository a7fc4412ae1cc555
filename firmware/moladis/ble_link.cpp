#include "ble_link.h"

#include <utility/ATT.h>

#include "moladis/core/identity.h"
#include "moladis/frame_spec/control_command.h"
#include "moladis/frame_spec/session.h"
#include "moladis/frame_spec/status.h"
#include "moladis/frame_spec/throw_summary.h"

namespace moladis {

namespace {

// SPEC 2 (shared/frame_spec/spec.json "gatt").
BLEService moladisService("4d4f4c41-0001-4a8e-9c1b-2f5d3e7a6b10");
BLECharacteristic dataCharacteristic("4d4f4c41-0002-4a8e-9c1b-2f5d3e7a6b10", BLENotify,
                                     static_cast<int>(frame_spec::kRecordLengthMax), false);
BLECharacteristic controlCharacteristic("4d4f4c41-0003-4a8e-9c1b-2f5d3e7a6b10", BLEWrite,
                                        static_cast<int>(frame_spec::kCommandBytesMax), false);
BLECharacteristic statusCharacteristic("4d4f4c41-0004-4a8e-9c1b-2f5d3e7a6b10",
                                       BLERead | BLENotify,
                                       static_cast<int>(frame_spec::kStatusBytes), true);
// SPEC 7.1: one throw summary per notification (spec.json "vault.gatt").
BLECharacteristic throwsCharacteristic("4d4f4c41-0005-4a8e-9c1b-2f5d3e7a6b10", BLERead | BLENotify,
                                       static_cast<int>(frame_spec::kThrowSummaryBytes), true);

BLEService deviceInformationService("180A");
BLECharacteristic manufacturerName("2A29", BLERead, "MOLADIS");
BLECharacteristic* modelNumber = nullptr;       // value known at begin()
BLECharacteristic* firmwareRevision = nullptr;

BLEService batteryService("180F");
BLEUnsignedCharCharacteristic batteryLevel("2A19", BLERead | BLENotify);

ArduinoBleLink* instance = nullptr;
char localName[16] = "MOLADIS-0000";

}  // namespace

bool ArduinoBleLink::begin(const char* model_name, const char* firmware_revision) {
  instance = this;
  if (!BLE.begin()) return false;
  // Statics with values only known now; created once, never freed (start-up only).
  static BLECharacteristic model("2A24", BLERead, model_name);
  static BLECharacteristic firmware("2A26", BLERead, firmware_revision);
  modelNumber = &model;
  firmwareRevision = &firmware;

  uint8_t id[6];
  deviceId(id);
  core::advertisedName(id, localName, sizeof localName);
  BLE.setLocalName(localName);
  BLE.setDeviceName(localName);
  BLE.setAdvertisedService(moladisService);
  // Ask for a short interval (7.5-15 ms): a 6 s capture is ~265 notifications at MTU 247.
  BLE.setConnectionInterval(6, 12);

  moladisService.addCharacteristic(dataCharacteristic);
  moladisService.addCharacteristic(controlCharacteristic);
  moladisService.addCharacteristic(statusCharacteristic);
  moladisService.addCharacteristic(throwsCharacteristic);
  BLE.addService(moladisService);
  deviceInformationService.addCharacteristic(manufacturerName);
  deviceInformationService.addCharacteristic(*modelNumber);
  deviceInformationService.addCharacteristic(*firmwareRevision);
  BLE.addService(deviceInformationService);
  batteryService.addCharacteristic(batteryLevel);
  BLE.addService(batteryService);
  batteryLevel.writeValue(battery_pct_);

  BLE.setEventHandler(BLEConnected, onConnected);
  BLE.setEventHandler(BLEDisconnected, onDisconnected);
  controlCharacteristic.setEventHandler(BLEWritten, onControlWritten);
  return BLE.advertise() != 0;
}

void ArduinoBleLink::deviceId(uint8_t out[6]) const {
  for (int i = 0; i < 6; ++i) out[i] = 0;
  core::deviceIdFromAddress(BLE.address().c_str(), out);
}

void ArduinoBleLink::setBatteryPercent(uint8_t percent) {
  if (percent == battery_pct_) return;
  battery_pct_ = percent;
  batteryLevel.writeValue(percent);
}

bool ArduinoBleLink::connected() const { return BLE.connected(); }

void ArduinoBleLink::poll() {
  BLE.poll();
  const uint32_t now = static_cast<uint32_t>(millis());
  if (now - mtu_checked_ms_ >= 50u) {
    mtu_checked_ms_ = now;
    refreshMtu();
  }
}

void ArduinoBleLink::refreshMtu() { mtu_ = negotiatedMtu(); }

uint16_t ArduinoBleLink::mtu() const { return mtu_; }

uint16_t ArduinoBleLink::negotiatedMtu() const {
  // The exchange may finish after the connect event, so ATT is asked again on every refresh;
  // by handle, so the loop never allocates (central.address() is a heap String).
  if (connection_handle_ == 0xFFFF) return 23;
  return ATT.mtu(connection_handle_);
}

uint16_t ArduinoBleLink::connectionHandleOf(BLEDevice& central) {
  // ArduinoBLE keeps the negotiated MTU per connection in ATT but has no public accessor on
  // BLEDevice: find the central's connection handle by its address (public or random).
  if (!central) return 0xFFFF;
  uint8_t lsb_first[6];  // ATT keeps addresses in transmitted order, as device_id
  if (!core::deviceIdFromAddress(central.address().c_str(), lsb_first)) return 0xFFFF;
  for (uint8_t type = 0; type < 2; ++type) {
    const uint16_t handle = ATT.connectionHandle(type, lsb_first);
    if (handle != 0xFFFF) return handle;
  }
  return 0xFFFF;
}

bool ArduinoBleLink::notifyData(const uint8_t* value, size_t len) {
  // Before the app subscribes a notification goes nowhere: hold it back.
  if (!dataCharacteristic.subscribed()) return false;
  return dataCharacteristic.writeValue(value, static_cast<int>(len)) > 0;
}

void ArduinoBleLink::publishStatus(const uint8_t* value, size_t len) {
  statusCharacteristic.writeValue(value, static_cast<int>(len));
}

void ArduinoBleLink::publishThrow(const uint8_t* value, size_t len) {
  throwsCharacteristic.writeValue(value, static_cast<int>(len));
}

void ArduinoBleLink::onConnected(BLEDevice central) {
  if (instance == nullptr) return;
  instance->connection_handle_ = connectionHandleOf(central);
  instance->refreshMtu();
  if (instance->device_ != nullptr) instance->device_->onConnected();
}

void ArduinoBleLink::onDisconnected(BLEDevice) {
  if (instance != nullptr) {
    instance->mtu_ = 23;
    instance->connection_handle_ = 0xFFFF;
  }
  if (instance != nullptr && instance->device_ != nullptr) instance->device_->onDisconnected();
  // No BLE.advertise() here: ArduinoBLE is still parsing this event, and its HCI layer
  // re-enables advertising by itself after a disconnection (HCI.cpp, EVT_DISCONN_COMPLETE).
}

void ArduinoBleLink::onControlWritten(BLEDevice central, BLECharacteristic characteristic) {
  if (instance == nullptr || instance->device_ == nullptr) return;
  if (instance->connection_handle_ == 0xFFFF) {  // not found at connect: once more, by address
    instance->connection_handle_ = connectionHandleOf(central);
  }
  instance->refreshMtu();  // START_TRANSFER fixes chunk_bytes from it
  instance->device_->onControlWrite(characteristic.value(),
                                    static_cast<size_t>(characteristic.valueLength()));
}

}  // namespace moladis
