// The `status` characteristic value (SPEC section 7): 14 bytes in version 1, 18 in version 2
// (imu, highg, free_heap_bytes appended), 20 in version 3 (vault_flags: mode, vault full, storage
// error; vault_capacity) -- 20 bytes is what one notification carries at the minimum MTU. The device writes version 3; decoders accept all three. Sizes, offsets and names
// come from spec_constants.h (generated from spec.json).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/frame_result.h"
#include "moladis/frame_spec/spec_constants.h"

namespace moladis {
namespace frame_spec {

constexpr uint8_t kStatusVersion = spec::kStatusVersionMax;  // what the device writes
constexpr size_t kStatusBytes = spec::kStatusBytesV3;      // version 3, 20 bytes (and the buffer size)
constexpr size_t kStatusBytesV2 = spec::kStatusBytesV2;    // version 2, still decoded
constexpr size_t kStatusBytesV1 = spec::kStatusBytesV1;    // version 1, still decoded
constexpr uint16_t kFreeHeapUnknown = spec::kFreeHeapUnknown;  // not measured; 65535 = that or more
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

// status.mode (version 3).
enum class DeviceMode : uint8_t { Button = 0, Continuous = 1 };
static_assert(spec::kModesCount == 2, "spec.json vault.modes changed: update DeviceMode");

// status.imu (version 2): the IMU found at boot.
enum class StatusImu : uint8_t { Unknown = 0, Lsm9ds1 = 1, Bmi270Bmm150 = 2 };
// status.highg (version 2): the high-g add-on found at boot.
enum class StatusHighG : uint8_t { None = 0, Adxl375 = 1, H3lis331dl = 2 };

// "unknown", "LSM9DS1", "BMI270_BMM150"; nullptr above 2.
const char* statusImuName(uint8_t imu);
// "none", "ADXL375", "H3LIS331DL"; nullptr above 2.
const char* statusHighGName(uint8_t highg);
bool statusImuFromName(const char* name, uint8_t* out);
bool statusHighGFromName(const char* name, uint8_t* out);
// Saturates at 65535 (the field is a u16).
uint16_t freeHeapField(uint32_t free_heap_bytes);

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
  // Version 2 only (left 0 when a version-1 value is decoded):
  uint8_t imu;                    // StatusImu
  uint8_t highg;                  // StatusHighG
  uint16_t free_heap_bytes;       // kFreeHeapUnknown = not measured; 65535 = 65535 or more
  // Version 3 only (left 0 when a version-1 or 2 value is decoded):
  uint8_t vault_flags;            // spec::kVaultFlagContinuous | kVaultFlagFull | kVaultFlagStorageError
  uint8_t vault_capacity;         // throws the vault can hold (0: no vault); captures_held counts them
};

// Writes the version `status.status_version` names (1: 14 bytes, 2: 18, 3: 20) and returns the
// length; 0 (nothing written) for any other version.
size_t statusEncode(const DeviceStatus& status, uint8_t out[kStatusBytes]);

// Checks in SPEC 7's order: length not 14, 18 or 20 -> BadLength at 0; version not 1..3 ->
// UnknownVersion at 0; length not that version's -> BadLength at 0; BadField at 1 (state),
// 11 (last_result), then from version 2 at 14 (imu) and 15 (highg), then for version 3 at 18
// (unknown vault_flags bits).
FrameError statusDecode(const uint8_t* data, size_t len, DeviceStatus* status);

}  // namespace frame_spec
}  // namespace moladis
