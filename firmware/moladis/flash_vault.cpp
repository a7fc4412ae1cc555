#include "flash_vault.h"

namespace moladis {

bool FlashVault::begin(uint32_t record_bytes) {
  // mbed's own end of the image in flash (drivers/FlashIAP.h: code, then initialised data).
  const uint32_t image_end = FLASHIAP_APP_ROM_END_ADDR;
  if (image_end > start_ - regionsOffset()) return false;
  if (record_bytes > region_bytes_) return false;
  if (flash_.init() != 0) return false;
  // 4 KB pages and 4-byte words on the nRF52840: the core's 256-byte blocks are aligned.
  if (region_bytes_ % flash_.get_erase_size() != 0 || core::kVaultBlockBytes % flash_.get_program_size() != 0) {
    return false;
  }
  ready_ = true;
  return true;
}

// Page erases halt the CPU (~85 ms a page on the nRF52840): the core calls erase() only right
// after processing a throw, when the IMU is not being read anyway (device_continuous.cpp).
bool FlashVault::erase(uint8_t slot) {
  if (!ready_ || slot >= regions_) return false;
  return flash_.erase(regionsOffset() + static_cast<mbed::bd_addr_t>(slot) * region_bytes_, region_bytes_) == 0;
}

bool FlashVault::program(uint8_t slot, uint32_t offset, const uint8_t* data, uint32_t len) {
  if (!ready_ || slot >= regions_ || offset + len > region_bytes_) return false;
  return flash_.program(data, regionsOffset() + static_cast<mbed::bd_addr_t>(slot) * region_bytes_ + offset, len) == 0;
}

bool FlashVault::read(uint8_t slot, uint32_t offset, uint8_t* out, uint32_t len) {
  if (!ready_ || slot >= regions_ || offset + len > region_bytes_) return false;
  return flash_.read(out, regionsOffset() + static_cast<mbed::bd_addr_t>(slot) * region_bytes_ + offset, len) == 0;
}

bool FlashVault::erasePage(uint8_t page) {
  if (!ready_ || page >= prefix_pages_) return false;
  return flash_.erase(static_cast<mbed::bd_addr_t>(page) * kPageBytes, kPageBytes) == 0;
}

bool FlashVault::programPage(uint8_t page, uint32_t offset, const uint8_t* data, uint32_t len) {
  if (!ready_ || page >= prefix_pages_ || offset + len > kPageBytes) return false;
  return flash_.program(data, static_cast<mbed::bd_addr_t>(page) * kPageBytes + offset, len) == 0;
}

bool FlashVault::readPage(uint8_t page, uint32_t offset, uint8_t* out, uint32_t len) {
  if (!ready_ || page >= prefix_pages_ || offset + len > kPageBytes) return false;
  return flash_.read(out, static_cast<mbed::bd_addr_t>(page) * kPageBytes + offset, len) == 0;
}

}  // namespace moladis
