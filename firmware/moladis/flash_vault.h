// The core's CaptureVault on the nRF52840's internal flash, through mbed's FlashIAPBlockDevice,
// in equal regions. Two of them in the sketch (firmware/VAULT.md, "Flash layout"):
//   the button captures' mirror: the top 128 KB (0xE0000-0xFFFFF), 64 KB per capture slot;
//   the session vault (continuous mode): 22 regions of 20 KB at 0x72000-0xDFFFF, and in front of
//   it, on the same block device, the settings record's two 4 KB pages at 0x70000-0x71FFF
//   (settings_store.h; FlashSettingsPages below).
// The sketch's image starts at 0x10000 (after the bootloader) and must end below the lowest;
// begin() checks that against the linker's symbols and refuses otherwise.
#pragma once

// mbed_config.h first: FlashIAPBlockDevice.h takes its defaults from it, and Arduino.h
// does not include it.
#include <mbed_config.h>
#include <FlashIAPBlockDevice.h>

#include "moladis/core/capture_vault.h"
#include "moladis/core/session_vault.h"
#include "moladis/core/settings_store.h"

namespace moladis {

class FlashVault final : public core::CaptureVault {
 public:
  static constexpr uint32_t kMirrorRegionBytes = 64u * 1024u;
  static constexpr uint8_t kMirrorRegions = 2;
  static constexpr uint32_t kMirrorStart = 0x100000u - kMirrorRegions * kMirrorRegionBytes;
  static constexpr uint32_t kSessionStart = 0x72000u;
  static_assert(kSessionStart + core::kSessionVaultRegions * core::kSessionVaultRegionBytes == kMirrorStart,
                "the session vault ends where the mirror starts (VAULT.md)");

  static constexpr uint32_t kPageBytes = 4096;
  static constexpr uint8_t kSettingsPages = core::kSettingsRegions;
  static_assert(core::kSettingsRegionBytes == kPageBytes, "a settings region is one page");

  // `prefix_pages` pages right below `start` are on the same block device, outside the regions
  // (the settings pages: one FlashIAP device less of the sketch's tight static RAM).
  FlashVault(uint32_t start, uint32_t region_bytes, uint8_t regions, uint8_t prefix_pages = 0)
      : flash_(start - prefix_pages * kPageBytes, static_cast<uint32_t>(regions) * region_bytes + prefix_pages * kPageBytes),
        start_(start),
        region_bytes_(region_bytes),
        regions_(regions),
        prefix_pages_(prefix_pages) {}
  // False when the image overlaps the area, the flash does not start, a record of
  // `record_bytes` would not fit a region or the regions are not whole pages; the sketch then
  // runs without this store and says so on the serial port.
  bool begin(uint32_t record_bytes);

  uint32_t regionBytes() const override { return region_bytes_; }
  bool erase(uint8_t slot) override;
  bool program(uint8_t slot, uint32_t offset, const uint8_t* data, uint32_t len) override;
  bool read(uint8_t slot, uint32_t offset, uint8_t* out, uint32_t len) override;

  // The prefix pages, page by page.
  bool erasePage(uint8_t page);
  bool programPage(uint8_t page, uint32_t offset, const uint8_t* data, uint32_t len);
  bool readPage(uint8_t page, uint32_t offset, uint8_t* out, uint32_t len);

 private:
  uint32_t regionsOffset() const { return prefix_pages_ * kPageBytes; }  // region 0 in the block device
  FlashIAPBlockDevice flash_;
  uint32_t start_;
  uint32_t region_bytes_;
  uint8_t regions_;
  uint8_t prefix_pages_;
  bool ready_ = false;
};

// The settings record's regions (settings_store.h): a FlashVault's prefix pages.
class FlashSettingsPages final : public core::CaptureVault {
 public:
  explicit FlashSettingsPages(FlashVault& vault) : vault_(vault) {}
  uint32_t regionBytes() const override { return core::kSettingsRegionBytes; }
  bool erase(uint8_t page) override { return vault_.erasePage(page); }
  bool program(uint8_t page, uint32_t offset, const uint8_t* data, uint32_t len) override {
    return vault_.programPage(page, offset, data, len);
  }
  bool read(uint8_t page, uint32_t offset, uint8_t* out, uint32_t len) override {
    return vault_.readPage(page, offset, out, len);
  }

 private:
  FlashVault& vault_;
};

}  // namespace moladis
