#include "moladis/frame_spec/status.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {
namespace {

using spec::kCommandResults;
using spec::kDeviceStates;
using spec::kStatusHighG;
using spec::kStatusImus;
constexpr uint8_t kNameCount = spec::kDeviceStatesCount;
static_assert(spec::kCommandResultsCount == kNameCount, "state and result tables share the bound check");
constexpr uint8_t kPartCount = spec::kStatusImusCount;
static_assert(spec::kStatusHighGCount == kPartCount, "imu and highg tables share the bound check");

bool indexOf(const char* const* names, const char* name, uint8_t* out, uint8_t count = kNameCount) {
  for (uint8_t i = 0; i < count; ++i) {
    if (strcmp(names[i], name) == 0) {
      *out = i;
      return true;
    }
  }
  return false;
}

}  // namespace

const char* deviceStateName(uint8_t state) { return state < kNameCount ? kDeviceStates[state] : nullptr; }
const char* commandResultName(uint8_t result) { return result < kNameCount ? kCommandResults[result] : nullptr; }
bool deviceStateFromName(const char* name, uint8_t* out) { return indexOf(kDeviceStates, name, out); }
bool commandResultFromName(const char* name, uint8_t* out) { return indexOf(kCommandResults, name, out); }

const char* statusImuName(uint8_t imu) { return imu < kPartCount ? kStatusImus[imu] : nullptr; }
const char* statusHighGName(uint8_t highg) { return highg < kPartCount ? kStatusHighG[highg] : nullptr; }
bool statusImuFromName(const char* name, uint8_t* out) { return indexOf(kStatusImus, name, out, kPartCount); }
bool statusHighGFromName(const char* name, uint8_t* out) { return indexOf(kStatusHighG, name, out, kPartCount); }
uint16_t freeHeapField(uint32_t free_heap_bytes) {
  return free_heap_bytes > 0xFFFFu ? static_cast<uint16_t>(0xFFFFu) : static_cast<uint16_t>(free_heap_bytes);
}

namespace {
size_t bytesOfVersion(uint8_t version) {
  switch (version) {
    case 1: return kStatusBytesV1;
    case 2: return kStatusBytesV2;
    case 3: return kStatusBytes;
    default: return 0;
  }
}
}  // namespace

size_t statusEncode(const DeviceStatus& s, uint8_t out[kStatusBytes]) {
  if (bytesOfVersion(s.status_version) == 0) return 0;
  out[0] = s.status_version;
  out[1] = s.state;
  out[2] = s.battery_pct;
  memcpy(out + 3, s.firmware, 3);
  writeU16(out + 6, s.mtu);
  out[8] = s.captures_held;
  writeU16(out + 9, s.oldest_capture_id);
  out[11] = s.last_result;
  writeU16(out + 12, s.last_peak_speed_cmps);
  if (s.status_version == 1) return kStatusBytesV1;
  out[14] = s.imu;
  out[15] = s.highg;
  writeU16(out + 16, s.free_heap_bytes);
  if (s.status_version == 2) return kStatusBytesV2;
  out[spec::kStatusAtVaultFlags] = s.vault_flags;
  out[spec::kStatusAtVaultCapacity] = s.vault_capacity;
  return kStatusBytes;
}

FrameError statusDecode(const uint8_t* data, size_t len, DeviceStatus* s) {
  if (len != kStatusBytesV1 && len != kStatusBytesV2 && len != kStatusBytes) return frameError(FrameResult::BadLength, 0);
  const uint8_t version = data[0];
  if (bytesOfVersion(version) == 0) return frameError(FrameResult::UnknownVersion, 0);
  if (len != bytesOfVersion(version)) return frameError(FrameResult::BadLength, 0);
  if (data[1] >= kNameCount) return frameError(FrameResult::BadField, 1);
  if (data[11] >= kNameCount) return frameError(FrameResult::BadField, 11);
  if (version >= 2 && data[14] >= kPartCount) return frameError(FrameResult::BadField, 14);
  if (version >= 2 && data[15] >= kPartCount) return frameError(FrameResult::BadField, 15);
  if (version == 3) {
    if (data[spec::kStatusAtVaultFlags] & ~spec::kVaultFlagsKnown) {
      return frameError(FrameResult::BadField, spec::kStatusAtVaultFlags);
    }
  }
  *s = DeviceStatus{};
  s->status_version = version;
  s->state = data[1];
  s->battery_pct = data[2];
  memcpy(s->firmware, data + 3, 3);
  s->mtu = readU16(data + 6);
  s->captures_held = data[8];
  s->oldest_capture_id = readU16(data + 9);
  s->last_result = data[11];
  s->last_peak_speed_cmps = readU16(data + 12);
  if (version >= 2) {
    s->imu = data[14];
    s->highg = data[15];
    s->free_heap_bytes = readU16(data + 16);
  }
  if (version == 3) {
    s->vault_flags = data[spec::kStatusAtVaultFlags];
    s->vault_capacity = data[spec::kStatusAtVaultCapacity];
  }
  return frameOk();
}

}  // namespace frame_spec
}  // namespace moladis
