// The session vault: throws kept in flash until the phone acknowledges (or deletes) them, so a
// whole training session survives on the wristband and through a power loss.
//
// Flash layout: `regions` equal regions of the CaptureVault port (internal flash on the device,
// erase = 0xFF, program clears bits, 256-byte blocks). One throw per region:
//   block 0        head: magic "MLS1", seq (u32, larger = newer), throw_id, body length, CRC-32
//                  of the body, CRC-32 of the head; written LAST
//   blocks 1..     body: SessionHeader, CaptureSummary, sample count, then the samples
//                  compressed by window_codec.h
// Record-then-head: a region is erased, its body programmed, and only then its head, so a power
// loss at any step leaves either the whole record or no valid one; a held region is never erased
// (a new throw goes only to a free region), so no power loss can touch what is already kept.
// Forgetting a throw programs its head to zeros (no erase: microseconds, radio link up).
// Full: every region holds an unacknowledged throw -> put() refuses (Full); nothing is
// overwritten, the device shows "vault full" and keeps detecting without keeping.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/core/capture_store.h"
#include "moladis/core/capture_vault.h"
#include "moladis/frame_spec/session.h"

namespace moladis {
namespace core {

// The device's vault: 22 regions of 20 KB (5 nRF52840 pages) at 0x72000-0xDFFFF (VAULT.md).
constexpr uint8_t kSessionVaultRegionsMax = 22;
constexpr uint8_t kSessionVaultRegions = 22;
constexpr uint32_t kSessionVaultRegionBytes = 20480;
constexpr uint32_t kThrowSummaryValueBytes = 20;  // SPEC 7.1, frame_spec::kThrowSummaryBytes

// What the device stores beside a throw's samples, so a held throw can be listed and
// acknowledged without decoding it: the 20-byte summary it published, and the CRC-32 of its
// session stream (what the right ACK repeats).
struct VaultThrowMeta {
  uint8_t summary[kThrowSummaryValueBytes];
  uint32_t stream_crc32;
};

// What the vault keeps about a throw besides its samples.
struct VaultThrowInfo {
  uint16_t throw_id;
  uint32_t seq;                   // write order: oldest first on sync
  uint32_t sample_count;
  uint32_t stored_bytes;          // head + body as written (before rounding to blocks), read from flash
};

enum class VaultPut : uint8_t { Ok, Full, TooBig, FlashError };

class SessionVault {
 public:
  // `regions` <= kSessionVaultRegionsMax regions of flash.regionBytes() each.
  SessionVault(CaptureVault& flash, uint8_t regions);

  // Reads every region's head (and checks its body CRC): call once at boot. Returns the count held.
  uint8_t mount();

  uint8_t capacity() const { return regions_; }
  uint8_t held() const;
  bool full() const { return held() == regions_; }

  // Keeps one throw. `scratch` receives the compressed body before it is programmed (on the
  // device: the pipeline's scratch, idle once a capture is processed); TooBig when the
  // compressed window does not fit a region or the scratch.
  VaultPut put(uint16_t throw_id, const frame_spec::SessionHeader& header, const CaptureSummary& summary,
               const PackedSample* samples, uint32_t count, uint8_t* scratch, uint32_t scratch_bytes,
               const VaultThrowMeta& meta = VaultThrowMeta{});

  // Held throw ids, oldest first; returns how many were written (at most max).
  uint8_t listOldestFirst(uint16_t* ids, uint8_t max) const;
  bool info(uint16_t throw_id, VaultThrowInfo* out) const;
  bool holds(uint16_t throw_id) const { return findRegion(throw_id) >= 0; }
  // The oldest held throw's id; false when none is held.
  bool oldest(uint16_t* throw_id) const { return listOldestFirst(throw_id, 1) == 1; }
  // The meta a held throw was put with, read from flash (its body CRC was checked at mount).
  bool meta(uint16_t throw_id, VaultThrowMeta* out);

  // Reads a held throw back (samples up to `max_samples`); false when it is not held or its
  // bytes no longer check out.
  bool load(uint16_t throw_id, frame_spec::SessionHeader* header, CaptureSummary* summary, PackedSample* samples,
            uint32_t max_samples, uint8_t* scratch, uint32_t scratch_bytes);

  // Forgets a held throw (after the right ACK, or delete_throw). False when not held or on a
  // flash error (then it stays held).
  bool remove(uint16_t throw_id);

 private:
  // 8 bytes: the sketch's static RAM has next to nothing to spare (arduino/RAM.md).
  struct Entry {
    uint32_t seq;                 // 0 = the region holds no throw
    uint16_t throw_id;
    uint16_t sample_count;        // <= kCaptureSamples
  };
  static Entry entryOf(uint16_t throw_id, uint32_t seq, uint32_t samples);
  int findRegion(uint16_t throw_id) const;
  int freeRegion() const;         // the free region after the newest, for even wear; -1 if none

  CaptureVault& flash_;
  uint8_t regions_;
  uint32_t next_seq_ = 1;
  Entry entries_[kSessionVaultRegionsMax] = {};
};

}  // namespace core
}  // namespace moladis
