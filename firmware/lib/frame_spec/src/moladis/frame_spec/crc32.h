// CRC-32 of SPEC 4.4: IEEE 802.3 as zlib computes it (reflected, poly 0xEDB88320,
// init and final XOR 0xFFFFFFFF). Incremental, so a stream can be hashed in pieces.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace moladis {
namespace frame_spec {

class Crc32 {
 public:
  void update(const uint8_t* data, size_t len);
  void update(uint8_t byte) { update(&byte, 1); }
  uint32_t value() const { return state_ ^ 0xFFFFFFFFu; }
  void reset() { state_ = 0xFFFFFFFFu; }

 private:
  uint32_t state_ = 0xFFFFFFFFu;
};

// One-shot: crc32(data) == zlib.crc32(data).
uint32_t crc32(const uint8_t* data, size_t len);

}  // namespace frame_spec
}  // namespace moladis
