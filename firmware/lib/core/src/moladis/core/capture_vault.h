// Held captures kept across a reset or a power loss: each store slot has a region of
// non-volatile memory (internal flash on the device, flash_vault.cpp in the sketch) that holds
// a copy of the capture until the app acknowledges it. A record is written body first and its
// 256-byte head (magic, sizes, CRC-32 of the body) last, so a reset in the middle of a write
// leaves no valid record; an ACK clears the head by programming it to zeros (no erase, so it
// costs microseconds with the radio link up).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/core/capture_store.h"

namespace moladis {
namespace core {

constexpr uint32_t kVaultBlockBytes = 256;  // every program/read is whole, aligned blocks

// NOR-flash-like storage: erase() sets a region to 0xFF, program() may only clear bits.
class CaptureVault {
 public:
  virtual uint32_t regionBytes() const = 0;    // capacity of each slot's region
  virtual bool erase(uint8_t slot) = 0;
  virtual bool program(uint8_t slot, uint32_t offset, const uint8_t* data, uint32_t len) = 0;
  virtual bool read(uint8_t slot, uint32_t offset, uint8_t* out, uint32_t len) = 0;

 protected:
  ~CaptureVault() = default;
};

// Bytes a region needs for one full capture (head block + body, rounded up to blocks).
uint32_t vaultRecordBytes();

// Writes `slot` (a processed, held capture) to region `index`. False on a vault error.
bool vaultSave(CaptureVault& vault, uint8_t index, const CaptureSlot& slot);
// Reads region `index` into `slot` (its samples, header, CRC, summary); false when the region
// holds no valid record (erased, cleared by an ACK, half-written, or another firmware layout).
bool vaultLoad(CaptureVault& vault, uint8_t index, CaptureSlot* slot);
// Invalidates region `index` after the right ACK.
bool vaultForget(CaptureVault& vault, uint8_t index);

}  // namespace core
}  // namespace moladis
