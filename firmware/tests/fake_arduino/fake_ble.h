// Host fake of ArduinoBLE with the real stack's semantics where they matter to the device
// (ArduinoBLE 1.3.7 / 2.0.1, src/utility/HCI.cpp, ATT.cpp, local/BLELocalCharacteristic.cpp):
// - writeValue() on a subscribed characteristic spins in `while (pending >= max) poll();`
//   (HCI::sendAclPkt) and returns the length it sent; it never reports "busy";
// - that poll() completes packets and dispatches the central's control writes, MTU
//   exchanges, connects and disconnects into the sketch's handlers, re-entrantly;
// - a write request's response is itself a packet (so it can spin inside the handler's poll);
// - notifications are cut to MTU - 3 (ATT::handleNotify);
// - a disconnect clears subscriptions and the peer but not the in-flight count (ArduinoBLE
//   issue #45); the controller completes the old connection's packets later, delivering none.
// The central's behaviour is a callback run from every poll().
#pragma once

#include <stdint.h>

#include <deque>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace fakeble {

using Bytes = std::vector<uint8_t>;

struct Packet {
  int connection;           // connection it was sent on
  std::string characteristic;  // uuid of the notified characteristic; "" = ATT response
  Bytes value;
};

struct Controller {
  // --- what the central and the controller do -------------------------------------
  std::mt19937 rng{1};
  int max_pkt = 4;                 // HCI LE buffer count the controller reported
  // false: the controller never reports completed packets again (ArduinoBLE issue #45).
  bool completes_packets = true;
  int pending_pkt = 0;             // HCI::_pendingPkt
  std::deque<Packet> in_flight;
  bool connected = false;
  int connection = 0;              // increments with each connection
  uint16_t handle = 0xFFFF;
  uint16_t mtu = 23;
  uint8_t address[6] = {0x11, 0x22, 0x33, 0x44, 0x55, 0x66};  // central, transmitted order
  uint32_t now_ms = 1000;
  bool advertising = false;
  // Called from every poll() after packets completed: the central's script.
  std::function<void()> central;
  // A notification the central received (current connection only).
  std::function<void(const std::string& uuid, const Bytes& value)> on_notification;

  // Central actions: dispatch into the sketch's handlers now, as HCI/ATT would in poll().
  void connect();
  void disconnect();
  void subscribe(const std::string& uuid, bool on);
  void exchangeMtu(uint16_t new_mtu);
  // Write request on a characteristic; false when a previous write has not been answered.
  bool write(const std::string& uuid, const Bytes& value);
  bool writeInFlight() const { return write_responses_pending > 0; }

  // --- what the tests check ------------------------------------------------------
  int handler_depth = 0;                 // >0 while a sketch handler runs
  int advertise_in_handler = 0;          // BLE.advertise() calls from inside a handler
  int advertise_calls = 0;
  int max_poll_depth = 0;
  int poll_depth = 0;
  uint64_t spins = 0;                    // poll() calls made by the sendAclPkt spin
  uint64_t packets_sent = 0;
  uint64_t truncated = 0;                // notifications cut to MTU - 3
  uint64_t writes_dispatched = 0;
  uint64_t reentrant_dispatches = 0;     // handler calls made from inside a writeValue spin
  int write_responses_pending = 0;
  int spin_depth = 0;
  bool hung = false;                     // a spin that made no progress for kSpinLimit polls

  void reset();
  void poll();                           // BLE.poll(): HCI events, then the central
  // HCI::sendAclPkt: spin while the controller is full, then queue the packet.
  void sendAcl(const std::string& uuid, const Bytes& value);
};

Controller& controller();

}  // namespace fakeble
