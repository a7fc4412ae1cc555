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

constexpr uint8_t kSessionVaultRegionsMax = 64;

// What the vault keeps about a throw besides its samples.
struct VaultThrowInfo {
  uint16_t throw_id;
  uint32_t seq;                   // write order: oldest first on sync
  uint32_t sample_count;
  uint32_t stored_bytes;          // head + body as written (before rounding to blocks)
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
               const PackedSample* samples, uint32_t count, uint8_t* scratch, uint32_t scratch_bytes);

  // Held throw ids, oldest first; returns how many were written (at most max).
  uint8_t listOldestFirst(uint16_t* ids, uint8_t max) const;
  bool info(uint16_t throw_id, VaultThrowInfo* out) const;

  // Reads a held throw back (samples up to `max_samples`); false when it is not held or its
  // bytes no longer check out.
  bool load(uint16_t throw_id, frame_spec::SessionHeader* header, CaptureSummary* summary, PackedSample* samples,
            uint32_t max_samples, uint8_t* scratch, uint32_t scratch_bytes);

  // Forgets a held throw (after the right ACK, or delete_throw). False when not held or on a
  // flash error (then it stays held).
  bool remove(uint16_t throw_id);

 private:
  struct Entry {
    bool held;
    uint16_t throw_id;
    uint32_t seq;
    uint32_t sample_count;
    uint32_t stored_bytes;
  };
  int findRegion(uint16_t throw_id) const;
  int freeRegion() const;         // the free region after the newest, for even wear; -1 if none

  CaptureVault& flash_;
  uint8_t regions_;
  uint32_t next_seq_ = 1;
  Entry entries_[kSessionVaultRegionsMax] = {};
};

}  // namespace core
}  // namespace moladis
