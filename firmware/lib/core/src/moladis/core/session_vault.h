// The session vault: throws kept in flash until the phone acknowledges (or deletes) them, so a
// whole training session survives on the wristband and through a power loss.
//
// Flash layout: `regions` equal regions of the CaptureVault port (internal flash on the device,
// erase = 0xFF, program clears bits, 256-byte blocks). One throw per region:
//   block 0        head: magic "MLS1", seq (u32, larger = newer), throw_id, body length, CRC-32
//                  of the body, CRC-32 of the head; written LAST
//   blocks 1..     body: SessionHeader, CaptureSummary, sample count, then the samples
//                  compressed by window_codec.h; with the high-g add-on (header spec_version 2)
//                  its window follows: count, 4 frame times, its samples compressed the same way
// Record-then-head: a region is erased, its body programmed, and only then its head, so a power
// loss at any step leaves either the whole record or no valid one; a held region is never erased
// (a new throw goes only to a free region), so no power loss can touch what is already kept.
// Forgetting a throw programs its head to zeros (no erase: microseconds, radio link up).
// Erase ahead: the region the next put takes is erased beforehand (eraseAhead(), which the device
// runs shortly after publishing a throw, in the same stretch without IMU reads), so a put on a
// region that reads blank programs only: -0.43 s (5 page erases) between the closing still and
// the summary (bench/device-latency.md). Only a free region is ever erased ahead; a put still
// erases a region that does not read blank (a torn erase-ahead, or none done), so neither order
// nor power cut can touch a kept throw.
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
               const VaultThrowMeta& meta = VaultThrowMeta{}, const HighGWindow* highg = nullptr);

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
  // `highg` receives the add-on's window when the throw has one (header spec_version 2); with
  // nullptr it is skipped.
  bool load(uint16_t throw_id, frame_spec::SessionHeader* header, CaptureSummary* summary, PackedSample* samples,
            uint32_t max_samples, uint8_t* scratch, uint32_t scratch_bytes, HighGWindow* highg = nullptr);

  // Forgets a held throw (after the right ACK, or delete_throw). False when not held or on a
  // flash error (then it stays held). Erases nothing, and asks for no erase ahead: an ACK can
  // arrive while the athlete is throwing, when a page erase's stall would cut the samples.
  bool remove(uint16_t throw_id);

  // The region the next put takes, erased now unless it already reads blank (0xFF). Due after
  // mount() and after each put; a no-op (true) when nothing is due or the vault is full. False on
  // a flash error (the put erases again). Every erase is of a free region.
  bool eraseAheadDue() const { return erase_ahead_due_; }
  bool eraseAhead();

 private:
  // 8 bytes: the sketch's static RAM has next to nothing to spare (arduino/RAM.md).
  struct Entry {
    uint32_t seq;                 // 0 = the region holds no throw
    uint16_t throw_id;
    uint16_t sample_count;        // <= kCaptureSamples
  };
  static Entry entryOf(uint16_t throw_id, uint32_t seq, uint32_t samples);
  int findRegion(uint16_t throw_id) const;
  // The first free region after the one written last (at mount: the newest held), for even
  // wear; -1 if none. Not after the newest *held*: once the phone acknowledges the newest throw
  // that would move the next put back to a region nobody erased ahead.
  int freeRegion() const;
  bool regionBlank(uint8_t region) const;

  CaptureVault& flash_;
  uint8_t regions_;
  uint32_t next_seq_ = 1;
  int8_t last_written_ = -1;      // region of the last put (or the newest held at mount)
  bool erase_ahead_due_ = false;
  Entry entries_[kSessionVaultRegionsMax] = {};
};

}  // namespace core
}  // namespace moladis
