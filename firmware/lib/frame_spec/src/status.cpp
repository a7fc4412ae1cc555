#include "moladis/frame_spec/status.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {
namespace {

constexpr const char* kStates[] = {"idle",  "stabilising",  "capturing",    "processing",
                                   "ready", "transferring", "acknowledged", "error"};
constexpr const char* kResults[] = {"ok",          "unknown_command", "bad_length",   "no_such_capture",
                                    "busy",        "mtu_changed",     "crc_mismatch", "bad_range"};
constexpr uint8_t kNameCount = 8;

bool indexOf(const char* const* names, const char* name, uint8_t* out) {
  for (uint8_t i = 0; i < kNameCount; ++i) {
    if (strcmp(names[i], name) == 0) {
      *out = i;
      return true;
    }
  }
  return false;
}

}  // namespace

const char* deviceStateName(uint8_t state) { return state < kNameCount ? kStates[state] : nullptr; }
const char* commandResultName(uint8_t result) { return result < kNameCount ? kResults[result] : nullptr; }
bool deviceStateFromName(const char* name, uint8_t* out) { return indexOf(kStates, name, out); }
bool commandResultFromName(const char* name, uint8_t* out) { return indexOf(kResults, name, out); }

void statusEncode(const DeviceStatus& s, uint8_t out[kStatusBytes]) {
  out[0] = s.status_version;
  out[1] = s.state;
  out[2] = s.battery_pct;
  memcpy(out + 3, s.firmware, 3);
  writeU16(out + 6, s.mtu);
  out[8] = s.captures_held;
  writeU16(out + 9, s.oldest_capture_id);
  out[11] = s.last_result;
  writeU16(out + 12, s.last_peak_speed_cmps);
}

FrameError statusDecode(const uint8_t* data, size_t len, DeviceStatus* s) {
  if (len != kStatusBytes) return frameError(FrameResult::BadLength, 0);
  if (data[0] != kStatusVersion) return frameError(FrameResult::UnknownVersion, 0);
  if (data[1] >= kNameCount) return frameError(FrameResult::BadField, 1);
  if (data[11] >= kNameCount) return frameError(FrameResult::BadField, 11);
  s->status_version = data[0];
  s->state = data[1];
  s->battery_pct = data[2];
  memcpy(s->firmware, data + 3, 3);
  s->mtu = readU16(data + 6);
  s->captures_held = data[8];
  s->oldest_capture_id = readU16(data + 9);
  s->last_result = data[11];
  s->last_peak_speed_cmps = readU16(data + 12);
  return frameOk();
}

}  // namespace frame_spec
}  // namespace moladis
