#include "moladis/core/settings_store.h"

#include <string.h>

#include "moladis/frame_spec/crc32.h"

namespace moladis {
namespace core {
namespace {

constexpr uint8_t kMagic[4] = {'M', 'L', 'S', 'E'};
constexpr uint8_t kLayout = 1;
constexpr uint32_t kRecordBytes = 16;

struct Record {
  uint32_t seq;
  uint8_t mode;
};

uint32_t get32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 | static_cast<uint32_t>(p[2]) << 16 |
         static_cast<uint32_t>(p[3]) << 24;
}
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

bool decode(const uint8_t* b, Record* out) {
  if (memcmp(b, kMagic, sizeof kMagic) != 0 || b[8] != kLayout) return false;
  if (get32(b + 12) != frame_spec::crc32(b, 12)) return false;
  if (b[9] > static_cast<uint8_t>(frame_spec::DeviceMode::Continuous)) return false;
  out->seq = get32(b + 4);
  out->mode = b[9];
  return out->seq != 0;
}

bool erased(const uint8_t* b, uint32_t len) {
  for (uint32_t i = 0; i < len; ++i) {
    if (b[i] != 0xFF) return false;
  }
  return true;
}

// What the two regions hold: the newest valid record and where it is, and in each region the
// block after the last one that is not erased (where that region's next record can go).
struct Scan {
  bool found = false;
  Record newest = {};
  uint8_t region = 0;
  uint32_t next_block[kSettingsRegions] = {};
};

bool scan(CaptureVault& flash, Scan* out) {
  const uint32_t blocks = flash.regionBytes() / kVaultBlockBytes;
  uint8_t block[kVaultBlockBytes];
  for (uint8_t r = 0; r < kSettingsRegions; ++r) {
    for (uint32_t i = 0; i < blocks; ++i) {
      if (!flash.read(r, i * kVaultBlockBytes, block, sizeof block)) return false;
      if (erased(block, sizeof block)) continue;
      out->next_block[r] = i + 1;
      Record rec;
      if (decode(block, &rec) && (!out->found || static_cast<int32_t>(rec.seq - out->newest.seq) > 0)) {
        out->found = true;
        out->newest = rec;
        out->region = r;
      }
    }
  }
  return true;
}

}  // namespace

bool settingsLoad(CaptureVault& flash, StoredSettings* out) {
  Scan s;
  if (!scan(flash, &s) || !s.found) return false;
  out->mode = static_cast<frame_spec::DeviceMode>(s.newest.mode);
  return true;
}

bool settingsSave(CaptureVault& flash, const StoredSettings& settings) {
  Scan s;
  if (!scan(flash, &s)) return false;
  const uint32_t blocks = flash.regionBytes() / kVaultBlockBytes;
  uint8_t region = s.found ? s.region : 0;
  uint32_t at = s.next_block[region];
  if (at >= blocks) {
    // The newest record's region is full: the other one is erased, never the newest's.
    region = static_cast<uint8_t>(region ^ 1u);
    if (!flash.erase(region)) return false;
    at = 0;
  }
  uint8_t block[kVaultBlockBytes];
  memset(block, 0xFF, sizeof block);
  memcpy(block, kMagic, sizeof kMagic);
  put32(block + 4, s.found ? s.newest.seq + 1u : 1u);
  block[8] = kLayout;
  block[9] = static_cast<uint8_t>(settings.mode);
  block[10] = block[11] = 0;
  put32(block + 12, frame_spec::crc32(block, 12));
  static_assert(kRecordBytes <= kVaultBlockBytes, "one record a block");
  if (!flash.program(region, at * kVaultBlockBytes, block, sizeof block)) return false;
  uint8_t back[kRecordBytes];
  Record rec;
  return flash.read(region, at * kVaultBlockBytes, back, sizeof back) && decode(back, &rec) &&
         rec.mode == block[9];
}

}  // namespace core
}  // namespace moladis
