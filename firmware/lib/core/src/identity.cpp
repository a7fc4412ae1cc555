#include "moladis/core/identity.h"

namespace moladis {
namespace core {

namespace {

int hexNibble(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

bool deviceIdFromAddress(const char* text, uint8_t device_id[6]) {
  if (text == nullptr) return false;
  uint8_t msb_first[6];
  for (int i = 0; i < 6; ++i) {
    const char* p = text + i * 3;
    const int hi = hexNibble(p[0]);
    const int lo = hi < 0 ? -1 : hexNibble(p[1]);
    if (hi < 0 || lo < 0) return false;
    const char sep = p[2];
    if ((i < 5 && sep != ':') || (i == 5 && sep != '\0')) return false;
    msb_first[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  for (int i = 0; i < 6; ++i) device_id[i] = msb_first[5 - i];  // BLE sends the LSB first
  return true;
}

bool advertisedName(const uint8_t device_id[6], char* out, size_t capacity) {
  static const char kPrefix[] = "MOLADIS-";
  static const char kDigits[] = "0123456789abcdef";
  const size_t prefix = sizeof kPrefix - 1;
  if (capacity < prefix + 5) return false;
  for (size_t i = 0; i < prefix; ++i) out[i] = kPrefix[i];
  out[prefix + 0] = kDigits[device_id[4] >> 4];
  out[prefix + 1] = kDigits[device_id[4] & 15];
  out[prefix + 2] = kDigits[device_id[5] >> 4];
  out[prefix + 3] = kDigits[device_id[5] & 15];
  out[prefix + 4] = '\0';
  return true;
}

}  // namespace core
}  // namespace moladis
