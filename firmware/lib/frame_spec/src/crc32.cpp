#include "moladis/frame_spec/crc32.h"

namespace moladis {
namespace frame_spec {
namespace {

// 1 KiB table built at compile time, so it lives in flash on the device.
struct CrcTable {
  uint32_t entries[256];
};

constexpr CrcTable makeTable() {
  CrcTable table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table.entries[i] = c;
  }
  return table;
}

constexpr CrcTable kTable = makeTable();

}  // namespace

void Crc32::update(const uint8_t* data, size_t len) {
  uint32_t c = state_;
  for (size_t i = 0; i < len; ++i) c = kTable.entries[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  state_ = c;
}

uint32_t crc32(const uint8_t* data, size_t len) {
  Crc32 crc;
  crc.update(data, len);
  return crc.value();
}

}  // namespace frame_spec
}  // namespace moladis
