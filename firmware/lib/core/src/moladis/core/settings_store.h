// The device's settings kept across a reset or a power loss: today the capture mode set_mode
// chose (SPEC 6), so a wristband left in continuous mode comes back in it (issue 20).
//
// A log of records in two regions of the CaptureVault port (on the device two 4 KB pages of
// internal flash, firmware/VAULT.md "Flash layout"), one record per 256-byte block:
//   magic "MLSE", seq (u32, larger = newer), layout, mode, 2 reserved bytes, CRC-32 of the 12
//   bytes before it; the rest of the block stays erased.
// A save programs the next erased block after the newest record; when its region is full it
// erases the OTHER region first and starts there. The newest valid record is never erased
// before a newer one is whole, so a power cut at any step (the erase, the program, a torn
// program) leaves the previous mode readable, or the new one. No RAM of its own: every call
// scans the two regions (32 small reads), so the sketch's tight static RAM (arduino/RAM.md)
// pays nothing for it.
// Erase cycles: a region is erased once every 16 saves of the other one, so each page takes
// one erase per 32 saves: 10,000 rated cycles = 320,000 mode changes (a save happens only
// when the mode actually changes, not on every set_mode).
#pragma once

#include <stdint.h>

#include "moladis/core/capture_vault.h"
#include "moladis/frame_spec/status.h"

namespace moladis {
namespace core {

constexpr uint8_t kSettingsRegions = 2;
constexpr uint32_t kSettingsRegionBytes = 4096;  // one nRF52840 page each

struct StoredSettings {
  frame_spec::DeviceMode mode;
};

// The newest valid record of `flash` (kSettingsRegions regions) into *out; false when none is
// (never saved, erased, torn, another layout or an unknown mode).
bool settingsLoad(CaptureVault& flash, StoredSettings* out);

// Appends a record. False on a flash error or a record that does not read back; the newest
// record before the call then still reads as it did.
bool settingsSave(CaptureVault& flash, const StoredSettings& settings);

}  // namespace core
}  // namespace moladis
