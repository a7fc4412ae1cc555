// The core's CaptureVault on the nRF52840's internal flash, through mbed's
// FlashIAPBlockDevice: the top 128 KB of the 1 MB flash (0xE0000-0xFFFFF), 64 KB per capture
// slot. The sketch's image starts at 0x10000 (after the bootloader) and must end below
// 0xE0000; begin() checks that against the linker's symbols and refuses otherwise.
#pragma once

// mbed_config.h first: FlashIAPBlockDevice.h takes its defaults from it, and Arduino.h
// does not include it.
#include <mbed_config.h>
#include <FlashIAPBlockDevice.h>

#include "moladis/core/capture_vault.h"

namespace moladis {

class FlashVault final : public core::CaptureVault {
 public:
  static constexpr uint32_t kRegionBytes = 64u * 1024u;
  static constexpr uint32_t kStart = 0x100000u - 2u * kRegionBytes;

  FlashVault() : flash_(kStart, 2u * kRegionBytes) {}
  // False when the image overlaps the region, the flash does not start, or a record would
  // not fit; the sketch then keeps captures in RAM only and says so on the serial port.
  bool begin();

  uint32_t regionBytes() const override { return kRegionBytes; }
  bool erase(uint8_t slot) override;
  bool program(uint8_t slot, uint32_t offset, const uint8_t* data, uint32_t len) override;
  bool read(uint8_t slot, uint32_t offset, uint8_t* out, uint32_t len) override;

 private:
  FlashIAPBlockDevice flash_;
  bool ready_ = false;
};

}  // namespace moladis
