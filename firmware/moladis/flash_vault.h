// The core's CaptureVault on the nRF52840's internal flash, through mbed's FlashIAPBlockDevice,
// in equal regions. Two of them in the sketch (firmware/VAULT.md, "Flash layout"):
//   the button captures' mirror: the top 128 KB (0xE0000-0xFFFFF), 64 KB per capture slot;
//   the session vault (continuous mode): 22 regions of 20 KB at 0x72000-0xDFFFF.
// The sketch's image starts at 0x10000 (after the bootloader) and must end below the lower one;
// begin() checks that against the linker's symbols and refuses otherwise.
#pragma once

// mbed_config.h first: FlashIAPBlockDevice.h takes its defaults from it, and Arduino.h
// does not include it.
#include <mbed_config.h>
#include <FlashIAPBlockDevice.h>

#include "moladis/core/capture_vault.h"
#include "moladis/core/session_vault.h"

namespace moladis {

class FlashVault final : public core::CaptureVault {
 public:
  static constexpr uint32_t kMirrorRegionBytes = 64u * 1024u;
  static constexpr uint8_t kMirrorRegions = 2;
  static constexpr uint32_t kMirrorStart = 0x100000u - kMirrorRegions * kMirrorRegionBytes;
  static constexpr uint32_t kSessionStart = 0x72000u;
  static_assert(kSessionStart + core::kSessionVaultRegions * core::kSessionVaultRegionBytes == kMirrorStart,
                "the session vault ends where the mirror starts (VAULT.md)");

  FlashVault(uint32_t start, uint32_t region_bytes, uint8_t regions)
      : flash_(start, static_cast<uint32_t>(regions) * region_bytes),
        start_(start),
        region_bytes_(region_bytes),
        regions_(regions) {}
  // False when the image overlaps the area, the flash does not start, a record of
  // `record_bytes` would not fit a region or the regions are not whole pages; the sketch then
  // runs without this store and says so on the serial port.
  bool begin(uint32_t record_bytes);

  uint32_t regionBytes() const override { return region_bytes_; }
  bool erase(uint8_t slot) override;
  bool program(uint8_t slot, uint32_t offset, const uint8_t* data, uint32_t len) override;
  bool read(uint8_t slot, uint32_t offset, uint8_t* out, uint32_t len) override;

 private:
  FlashIAPBlockDevice flash_;
  uint32_t start_;
  uint32_t region_bytes_;
  uint8_t regions_;
  bool ready_ = false;
};

}  // namespace moladis
