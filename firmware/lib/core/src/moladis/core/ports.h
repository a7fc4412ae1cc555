// What the core needs from the hardware, as small interfaces: the Arduino layer implements
// them with the real IMU, ArduinoBLE, millis() and the OLED; the host tests and the device
// simulator implement them with fakes. Calls must return quickly: the capture loop runs
// between them.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/core/sensor.h"

namespace moladis {
namespace core {

// One IMU output in the sensor's own counts, sensor frame.
struct ImuReading {
  uint32_t timestamp_us;          // when it was sampled, microsecond uptime (wraps after 71 min)
  int16_t accel[3];
  int16_t gyro[3];
  int16_t mag[3];                 // latest magnetometer reading, repeated between its updates
};

class Imu {
 public:
  // The next unread sample, or false when none is ready yet.
  virtual bool read(ImuReading* out) = 0;
  virtual const SensorConfig& config() const = 0;

 protected:
  ~Imu() = default;
};

class Clock {
 public:
  virtual uint32_t nowMs() const = 0;  // uptime, wraps after 49 days

 protected:
  ~Clock() = default;
};

// The data and status characteristics of SPEC 2, as the core sees them.
class BleLink {
 public:
  virtual bool connected() const = 0;
  // Negotiated ATT MTU of the current connection; 23 when unknown.
  virtual uint16_t mtu() const = 0;
  // Sends one `data` notification; false when it cannot go now (not subscribed, no
  // connection: try again later). Both calls may block and run the BLE stack's event loop,
  // which calls the device's onControlWrite()/onConnected()/onDisconnected() re-entrantly
  // (ArduinoBLE's writeValue() does); the device queues those until the call returns.
  virtual bool notifyData(const uint8_t* value, size_t len) = 0;
  // Publishes the `status` value (read and notify; 20 bytes in status version 3).
  virtual void publishStatus(const uint8_t* value, size_t len) = 0;
  // Publishes one 20-byte throw summary on `throws` (SPEC 7.1, read and notify); may block and
  // re-enter like the two calls above.
  virtual void publishThrow(const uint8_t* value, size_t len) = 0;

 protected:
  ~BleLink() = default;
};

// What the athlete sees on the OLED.
enum class Screen : uint8_t {
  Idle,           // "MOLADIS", captures held
  Stabilising,    // countdown
  Capturing,
  Processing,
  Ready,          // peak speed of the newest capture, "waiting for Bluetooth"
  Transferring,
  Acknowledged,
  Busy,           // both slots hold unsent captures: send them first
  VaultFull,      // continuous mode, every region of the session vault held: sync to keep throwing
};

struct ScreenInfo {
  Screen screen;
  uint16_t seconds_left;          // Stabilising
  uint16_t peak_speed_cmps;       // Ready/Transferring/Acknowledged: newest capture, 0xFFFF none
  uint8_t captures_held;
  bool connected;
  uint8_t percent;                // Transferring: progress
};

class Display {
 public:
  virtual void show(const ScreenInfo& info) = 0;

 protected:
  ~Display() = default;
};

// Vibration motor (thesis: D2 through an NPN transistor). Patterns live in vibration.h.
class Motor {
 public:
  virtual void set(bool on) = 0;

 protected:
  ~Motor() = default;
};

}  // namespace core
}  // namespace moladis
