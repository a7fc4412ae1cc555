// A NOR-flash model of the core's CaptureVault port, for the host tests.
#pragma once

#include <gtest/gtest.h>
#include <string.h>

#include <algorithm>
#include <vector>

#include "moladis/core/capture_vault.h"

namespace moladis {
namespace testing {

using core::kVaultBlockBytes;

// NOR flash: erase sets 0xFF, program can only clear bits, aligned whole blocks only. A power
// loss can be scheduled after N more programs: that program and every later one do nothing.
class FakeFlashVault final : public core::CaptureVault {
 public:
  FakeFlashVault() : regions(core::kCaptureSlots, std::vector<uint8_t>(core::vaultRecordBytes(), 0x00)) {}
  uint32_t regionBytes() const override { return core::vaultRecordBytes(); }
  bool erase(uint8_t slot) override {
    if (powered_off() || slot >= regions.size()) return false;
    std::fill(regions[slot].begin(), regions[slot].end(), 0xFF);
    ++erases;
    return true;
  }
  bool program(uint8_t slot, uint32_t offset, const uint8_t* data, uint32_t len) override {
    EXPECT_EQ(offset % kVaultBlockBytes, 0u);
    EXPECT_EQ(len % kVaultBlockBytes, 0u);
    if (slot >= regions.size() || offset + len > regions[slot].size()) return false;
    if (programs_until_power_loss >= 0 && programs_until_power_loss-- == 0) dead = true;
    if (powered_off()) return false;
    for (uint32_t i = 0; i < len; ++i) regions[slot][offset + i] &= data[i];
    ++programs;
    return true;
  }
  bool read(uint8_t slot, uint32_t offset, uint8_t* out, uint32_t len) override {
    if (slot >= regions.size() || offset + len > regions[slot].size()) return false;
    memcpy(out, regions[slot].data() + offset, len);
    return true;
  }
  bool powered_off() const { return dead; }

  std::vector<std::vector<uint8_t>> regions;  // starts as garbage-free zeros: no valid record
  int programs_until_power_loss = -1;
  bool dead = false;
  int erases = 0;
  int programs = 0;
};

}  // namespace testing
}  // namespace moladis
