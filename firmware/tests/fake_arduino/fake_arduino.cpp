// Definitions for firmware/host's Arduino and ArduinoBLE stand-ins, driven by
// fakeble::Controller (fake_ble.h): enough of the real libraries' behaviour for the sketch's
// ArduinoBleLink and the core's Device to meet the real stack's re-entrancy on the host.
#include <Arduino.h>
#include <ArduinoBLE.h>
#include <utility/ATT.h>

#include <stdio.h>
#include <string.h>

#include <map>
#include <string>

#include "fake_ble.h"

// ---------------------------------------------------------------------------------------
// Arduino core

unsigned long millis(void) { return fakeble::controller().now_ms; }
unsigned long micros(void) { return fakeble::controller().now_ms * 1000ul; }
void delay(unsigned long ms) { fakeble::controller().now_ms += static_cast<uint32_t>(ms); }

String::String(const char* cstr) { snprintf(_buffer, sizeof _buffer, "%s", cstr ? cstr : ""); }
const char* String::c_str() const { return _buffer; }
unsigned int String::length() const { return static_cast<unsigned int>(strlen(_buffer)); }
char String::charAt(unsigned int index) const { return index < length() ? _buffer[index] : 0; }

// ---------------------------------------------------------------------------------------
// ArduinoBLE

class BLELocalCharacteristic {
 public:
  std::string uuid;
  uint8_t properties = 0;
  int value_size = 0;
  bool fixed_length = false;
  fakeble::Bytes value;
  bool subscribed = false;  // CCCD notify bit of the connected central
  BLECharacteristicEventHandler written_handler = nullptr;
};

struct FakeBleAccess {
  static BLELocalCharacteristic* local(const BLECharacteristic& c) { return c._local; }
  static void bind(BLECharacteristic& c, BLELocalCharacteristic* l) { c._local = l; }
  static BLEDevice central() {
    BLEDevice d;
    const fakeble::Controller& ctl = fakeble::controller();
    memcpy(d._address, ctl.address, 6);
    d._addressType = 0;
    d._valid = ctl.connected;
    return d;
  }
  static String address(const BLEDevice& d) {
    char text[18];
    snprintf(text, sizeof text, "%02x:%02x:%02x:%02x:%02x:%02x", d._address[5], d._address[4],
             d._address[3], d._address[2], d._address[1], d._address[0]);
    return String(text);
  }
  static bool valid(const BLEDevice& d) { return d._valid; }
};

namespace {

std::map<std::string, BLELocalCharacteristic*>& characteristics() {
  static std::map<std::string, BLELocalCharacteristic*> all;  // by uuid; never freed (statics)
  return all;
}

BLEDeviceEventHandler device_handlers[BLEDeviceLastEvent] = {};

BLELocalCharacteristic* registerCharacteristic(const char* uuid, uint8_t properties,
                                               int value_size, bool fixed) {
  BLELocalCharacteristic*& slot = characteristics()[uuid];
  if (slot == nullptr) slot = new BLELocalCharacteristic();
  slot->uuid = uuid;
  slot->properties = properties;
  slot->value_size = value_size;
  slot->fixed_length = fixed;
  return slot;
}

// Runs a sketch handler as ArduinoBLE does: from inside poll(), maybe inside a spin.
template <typename F>
void dispatch(F&& call) {
  fakeble::Controller& ctl = fakeble::controller();
  if (ctl.spin_depth > 0) ++ctl.reentrant_dispatches;
  ++ctl.handler_depth;
  call();
  --ctl.handler_depth;
}

}  // namespace

BLECharacteristic::BLECharacteristic() = default;
BLECharacteristic::BLECharacteristic(const char* uuid, uint8_t properties, int valueSize, bool fixedLength) {
  FakeBleAccess::bind(*this, registerCharacteristic(uuid, properties, valueSize, fixedLength));
}
BLECharacteristic::BLECharacteristic(const char* uuid, uint8_t properties, const char* value) {
  const int n = static_cast<int>(strlen(value));
  FakeBleAccess::bind(*this, registerCharacteristic(uuid, properties, n, true));
  _local->value.assign(value, value + n);
}
BLECharacteristic::~BLECharacteristic() = default;
int BLECharacteristic::valueSize() const { return _local ? _local->value_size : 0; }
const uint8_t* BLECharacteristic::value() const { return _local ? _local->value.data() : nullptr; }
int BLECharacteristic::valueLength() const { return _local ? static_cast<int>(_local->value.size()) : 0; }
bool BLECharacteristic::written() { return false; }
bool BLECharacteristic::subscribed() { return _local && _local->subscribed; }
void BLECharacteristic::setEventHandler(int event, BLECharacteristicEventHandler handler) {
  if (_local && event == BLEWritten) _local->written_handler = handler;
}
BLECharacteristic::operator bool() const { return _local != nullptr; }
int BLECharacteristic::writeValue(const char* value) {
  return writeValue(reinterpret_cast<const uint8_t*>(value), static_cast<int>(strlen(value)));
}

// BLELocalCharacteristic::writeValue: store (cut to the value size), then notify through
// ATT::handleNotify when subscribed, which cuts to MTU - 3 and calls HCI::sendAclPkt.
int BLECharacteristic::writeValue(const uint8_t value[], int length) {
  if (_local == nullptr) return 0;
  const int stored = length < _local->value_size ? length : _local->value_size;
  _local->value.assign(value, value + stored);
  fakeble::Controller& ctl = fakeble::controller();
  if ((_local->properties & BLENotify) && _local->subscribed) {
    if (!ctl.connected) return 0;  // no peer: handleNotify sends nothing
    const int room = ctl.mtu - 3;
    const int sent = stored < room ? stored : room;
    if (sent < stored) ++ctl.truncated;
    ctl.sendAcl(_local->uuid, fakeble::Bytes(value, value + sent));
    return sent;
  }
  return stored;
}

BLEUnsignedCharCharacteristic::BLEUnsignedCharCharacteristic(const char* uuid, unsigned char properties)
    : BLECharacteristic(uuid, properties, 1, true) {}
int BLEUnsignedCharCharacteristic::writeValue(unsigned char value) {
  return BLECharacteristic::writeValue(&value, 1);
}

BLEService::BLEService() = default;
BLEService::BLEService(const char*) {}
BLEService::~BLEService() = default;
void BLEService::addCharacteristic(BLECharacteristic&) {}

BLEDevice::BLEDevice() = default;
BLEDevice::~BLEDevice() = default;
void BLEDevice::poll() { fakeble::controller().poll(); }
bool BLEDevice::connected() const { return _valid && fakeble::controller().connected; }
bool BLEDevice::disconnect() { return false; }
String BLEDevice::address() const { return FakeBleAccess::address(*this); }
BLEDevice::operator bool() const { return _valid; }

class FakeLocalDevice : public BLELocalDevice {};
FakeLocalDevice fake_local_device;
BLELocalDevice& BLE = fake_local_device;

int BLELocalDevice::begin() { return 1; }
void BLELocalDevice::end() {}
void BLELocalDevice::poll() { fakeble::controller().poll(); }
bool BLELocalDevice::connected() const { return fakeble::controller().connected; }
String BLELocalDevice::address() const { return String("c0:ff:ee:00:12:34"); }
void BLELocalDevice::setAdvertisedService(const BLEService&) {}
void BLELocalDevice::setLocalName(const char*) {}
void BLELocalDevice::setDeviceName(const char*) {}
void BLELocalDevice::addService(BLEService&) {}
int BLELocalDevice::advertise() {
  fakeble::Controller& ctl = fakeble::controller();
  ++ctl.advertise_calls;
  if (ctl.handler_depth > 0) ++ctl.advertise_in_handler;
  ctl.advertising = true;
  return 1;
}
void BLELocalDevice::stopAdvertise() { fakeble::controller().advertising = false; }
void BLELocalDevice::setEventHandler(BLEDeviceEvent event, BLEDeviceEventHandler handler) {
  device_handlers[event] = handler;
}
void BLELocalDevice::setConnectionInterval(uint16_t, uint16_t) {}

class FakeAtt : public ATTClass {};
FakeAtt fake_att;
ATTClass& ATT = fake_att;

uint16_t ATTClass::connectionHandle(uint8_t type, const uint8_t address[6]) const {
  const fakeble::Controller& ctl = fakeble::controller();
  if (!ctl.connected || type != 0 || memcmp(address, ctl.address, 6) != 0) return 0xFFFF;
  return ctl.handle;
}
uint16_t ATTClass::mtu(uint16_t handle) const {
  const fakeble::Controller& ctl = fakeble::controller();
  return ctl.connected && handle == ctl.handle ? ctl.mtu : 23;
}

// ---------------------------------------------------------------------------------------
// The controller and the central

namespace fakeble {

Controller& controller() {
  static Controller c;
  return c;
}

void Controller::reset() {
  const int keep_connection = connection;
  *this = Controller();
  connection = keep_connection;  // new connections never reuse an old number
  for (auto& entry : characteristics()) entry.second->subscribed = false;
}

void Controller::sendAcl(const std::string& uuid, const Bytes& value) {
  ++spin_depth;
  uint64_t idle = 0;
  while (pending_pkt >= max_pkt) {
    ++spins;
    const int before = pending_pkt;
    poll();
    if (pending_pkt >= before && ++idle > 100000) {
      hung = true;  // the real one would spin forever (the watchdog's job)
      break;
    }
  }
  --spin_depth;
  ++pending_pkt;
  ++packets_sent;
  in_flight.push_back(Packet{connection, uuid, value});
}

void Controller::poll() {
  ++poll_depth;
  if (poll_depth > max_poll_depth) max_poll_depth = poll_depth;
  now_ms += 1;
  // HCI Number Of Completed Packets: some of the oldest packets leave the controller.
  const size_t done = in_flight.empty() || !completes_packets ? 0 : rng() % (in_flight.size() + 1);
  for (size_t i = 0; i < done; ++i) {
    Packet p = in_flight.front();
    in_flight.pop_front();
    pending_pkt = pending_pkt > 1 ? pending_pkt - 1 : 0;  // HCI::handleNumCompPkts
    if (p.characteristic.empty()) {
      if (p.connection == connection && write_responses_pending > 0) --write_responses_pending;
    } else if (connected && p.connection == connection && on_notification) {
      on_notification(p.characteristic, p.value);
    }
  }
  if (central) central();
  --poll_depth;
}

void Controller::connect() {
  if (connected) return;
  connected = true;
  ++connection;
  handle = static_cast<uint16_t>(connection & 0x0FFF);
  mtu = 23;
  write_responses_pending = 0;
  advertising = false;
  if (device_handlers[BLEConnected]) {
    dispatch([] { device_handlers[BLEConnected](FakeBleAccess::central()); });
  }
}

void Controller::disconnect() {
  if (!connected) return;
  // ATT::removeConnection: the peer goes, subscriptions are cleared; _pendingPkt stays.
  const BLEDevice gone = FakeBleAccess::central();
  connected = false;
  handle = 0xFFFF;
  for (auto& entry : characteristics()) entry.second->subscribed = false;
  write_responses_pending = 0;
  advertising = true;  // HCI re-enables advertising by itself after a disconnection
  if (device_handlers[BLEDisconnected]) {
    dispatch([&gone] { device_handlers[BLEDisconnected](gone); });
  }
}

void Controller::subscribe(const std::string& uuid, bool on) {
  auto it = characteristics().find(uuid);
  if (connected && it != characteristics().end()) it->second->subscribed = on;
}

void Controller::exchangeMtu(uint16_t new_mtu) {
  if (!connected) return;
  // ATT::handleMtuReq: min(requested, 512 - ArduinoBLE's limit), then the response packet.
  mtu = new_mtu < 23 ? 23 : (new_mtu > 512 ? 512 : new_mtu);
  sendAcl("", Bytes{0x03});
}

bool Controller::write(const std::string& uuid, const Bytes& value) {
  if (!connected || write_responses_pending > 0) return false;
  auto it = characteristics().find(uuid);
  if (it == characteristics().end()) return false;
  BLELocalCharacteristic* c = it->second;
  // ATT::handleWriteReq -> BLELocalCharacteristic::writeValue(device, ...): value stored,
  // BLEWritten handler called, then the write response goes out (and may spin).
  const size_t n = value.size() < static_cast<size_t>(c->value_size) ? value.size() : c->value_size;
  c->value.assign(value.begin(), value.begin() + static_cast<long>(n));
  ++writes_dispatched;
  ++write_responses_pending;
  if (c->written_handler) {
    BLECharacteristic handle;
    FakeBleAccess::bind(handle, c);
    dispatch([c, &handle] { c->written_handler(FakeBleAccess::central(), handle); });
  }
  if (connected) sendAcl("", Bytes{0x13});
  return true;
}

}  // namespace fakeble
