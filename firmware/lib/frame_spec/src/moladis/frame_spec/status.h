// The 14-byte `status` characteristic value (SPEC section 7).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/frame_result.h"

namespace moladis {
namespace frame_spec {

constexpr size_t kStatusBytes = 14;
constexpr uint8_t kStatusVersion = 1;
constexpr uint16_t kNoCapture = 0xFFFF;       // oldest_capture_id when none is held
constexpr uint16_t kNoPeakSpeed = 0xFFFF;     // last_peak_speed_cmps when none
constexpr uint8_t kBatteryUnknown = 255;

enum class DeviceState : uint8_t {
  Idle = 0, Stabilising, Capturing, Processing, Ready, Transferring, Acknowledged, Error,
};

// Outcome of the last control command.
enum class CommandResult : uint8_t {
  Ok = 0, UnknownCommand, BadLength, NoSuchCapture, Busy, MtuChanged, CrcMismatch, BadRange,
};

// "idle", ...; nullptr above Error.
const char* deviceStateName(uint8_t state);
// "ok", "unknown_command", ...; nullptr above BadRange.
const char* commandResultName(uint8_t result);
// Inverses; false when unknown.
bool deviceStateFromName(const char* name, uint8_t* out);
bool commandResultFromName(const char* name, uint8_t* out);

struct DeviceStatus {
  uint8_t status_version;         // kStatusVersion
  uint8_t state;                  // DeviceState
  uint8_t battery_pct;            // kBatteryUnknown = unknown
  uint8_t firmware[3];            // major, minor, patch
  uint16_t mtu;                   // negotiated ATT MTU, 23 when unknown
  uint8_t captures_held;
  uint16_t oldest_capture_id;     // kNoCapture = none
  uint8_t last_result;            // CommandResult
  uint16_t last_peak_speed_cmps;  // kNoPeakSpeed = none
};

void statusEncode(const DeviceStatus& status, uint8_t out[kStatusBytes]);

// Errors: BadLength at 0, UnknownVersion at 0, BadField at 1 (state) or 11 (last_result).
FrameError statusDecode(const uint8_t* data, size_t len, DeviceStatus* status);

}  // namespace frame_spec
}  // namespace moladis
