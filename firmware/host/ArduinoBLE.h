// Host stand-in: the ArduinoBLE 1.3.x API firmware/moladis uses (src/BLEProperty.h,
// src/BLEDevice.h, src/BLECharacteristic.h, src/BLEService.h, src/BLETypedCharacteristics.h,
// src/local/BLELocalDevice.h). Declarations, plus the private handles the real classes keep
// (BLECharacteristic -> its BLELocalCharacteristic, BLEDevice -> address): the host tests
// link these against tests/fake_arduino/, a fake with the real stack's semantics.
#pragma once

#include "Arduino.h"

enum BLEProperty {
  BLEBroadcast = 0x01,
  BLERead = 0x02,
  BLEWriteWithoutResponse = 0x04,
  BLEWrite = 0x08,
  BLENotify = 0x10,
  BLEIndicate = 0x20,
};

enum BLEDeviceEvent { BLEConnected = 0, BLEDisconnected = 1, BLEDiscovered = 2, BLEDeviceLastEvent };
enum BLECharacteristicEvent { BLESubscribed = 0, BLEUnsubscribed = 1, BLEWritten = 3, BLECharacteristicEventLast };

class BLEDevice;
class BLECharacteristic;
class BLELocalCharacteristic;
struct FakeBleAccess;
typedef void (*BLEDeviceEventHandler)(BLEDevice device);
typedef void (*BLECharacteristicEventHandler)(BLEDevice device, BLECharacteristic characteristic);

class BLECharacteristic {
 public:
  BLECharacteristic();
  BLECharacteristic(const char* uuid, uint8_t properties, int valueSize, bool fixedLength = false);
  BLECharacteristic(const char* uuid, uint8_t properties, const char* value);
  virtual ~BLECharacteristic();
  int valueSize() const;
  const uint8_t* value() const;
  int valueLength() const;
  int writeValue(const uint8_t value[], int length);
  int writeValue(const char* value);
  bool written();
  bool subscribed();
  void setEventHandler(int event, BLECharacteristicEventHandler eventHandler);
  operator bool() const;

 private:
  friend struct FakeBleAccess;
  BLELocalCharacteristic* _local = nullptr;
};

class BLEUnsignedCharCharacteristic : public BLECharacteristic {
 public:
  BLEUnsignedCharCharacteristic(const char* uuid, unsigned char properties);
  int writeValue(unsigned char value);
  unsigned char value(void);
};

class BLEService {
 public:
  BLEService();
  BLEService(const char* uuid);
  virtual ~BLEService();
  const char* uuid() const;
  void addCharacteristic(BLECharacteristic& characteristic);
  operator bool() const;
};

class BLEDevice {
 public:
  BLEDevice();
  virtual ~BLEDevice();
  virtual void poll();
  virtual bool connected() const;
  virtual bool disconnect();
  virtual String address() const;
  virtual operator bool() const;

 private:
  friend struct FakeBleAccess;
  uint8_t _addressType = 0;
  uint8_t _address[6] = {};
  bool _valid = false;
};

class BLELocalDevice {
 public:
  int begin();
  void end();
  void poll();
  void poll(unsigned long timeout);
  bool connected() const;
  bool disconnect();
  String address() const;
  void setAdvertisedService(const BLEService& service);
  void setLocalName(const char* localName);
  void setDeviceName(const char* deviceName);
  void addService(BLEService& service);
  int advertise();
  void stopAdvertise();
  BLEDevice central();
  void setEventHandler(BLEDeviceEvent event, BLEDeviceEventHandler eventHandler);
  void setAdvertisingInterval(uint16_t advertisingInterval);
  void setConnectionInterval(uint16_t minimumConnectionInterval, uint16_t maximumConnectionInterval);
  void setConnectable(bool connectable);
};

extern BLELocalDevice& BLE;
