#include "moladis/core/capture_vault.h"

#include <string.h>

#include "moladis/frame_spec/crc32.h"
#include "moladis/frame_spec/session_encoder.h"

namespace moladis {
namespace core {

namespace {

constexpr uint8_t kMagic[4] = {'M', 'L', 'V', '1'};
// Changes whenever what is stored changes shape: a record of another layout is not loaded.
constexpr uint32_t kLayoutStamp = static_cast<uint32_t>(
    sizeof(frame_spec::SessionHeader) * 131u + sizeof(PackedSample) * 17u +
    sizeof(frame_spec::TrajectorySample) * 7u + sizeof(CaptureSummary) * 3u + kCaptureSamples +
    kTrajSamples);

struct RecordHead {
  uint8_t magic[4];
  uint32_t layout;
  uint32_t body_bytes;
  uint32_t body_crc;
  uint32_t head_crc;              // of the fields above
};

// The body, in order: fixed part, then the samples actually captured.
struct BodyFixed {
  frame_spec::SessionHeader header;
  uint32_t sample_count;
  uint32_t long_gaps;
  uint32_t traj_count;
  uint32_t crc32;
  CaptureSummary summary;
};

uint32_t bodyBytes(uint32_t samples, uint32_t traj) {
  return static_cast<uint32_t>(sizeof(BodyFixed) + samples * sizeof(PackedSample) +
                               traj * sizeof(frame_spec::TrajectorySample));
}

uint32_t roundUp(uint32_t n) { return (n + kVaultBlockBytes - 1) / kVaultBlockBytes * kVaultBlockBytes; }

// Streams the body through one block of staging, so no 64 KB copy is needed.
class BlockWriter {
 public:
  BlockWriter(CaptureVault& vault, uint8_t index) : vault_(vault), index_(index) {}
  void put(const void* data, uint32_t len) {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    crc_.update(p, len);
    while (len > 0 && ok_) {
      const uint32_t n = len < kVaultBlockBytes - used_ ? len : kVaultBlockBytes - used_;
      memcpy(block_ + used_, p, n);
      used_ += n;
      p += n;
      len -= n;
      if (used_ == kVaultBlockBytes) flush();
    }
  }
  bool finish() {
    if (used_ > 0) flush();
    return ok_;
  }
  uint32_t crc() const { return crc_.value(); }

 private:
  void flush() {
    memset(block_ + used_, 0xFF, kVaultBlockBytes - used_);
    ok_ = ok_ && vault_.program(index_, offset_, block_, kVaultBlockBytes);
    offset_ += kVaultBlockBytes;
    used_ = 0;
  }
  CaptureVault& vault_;
  uint8_t index_;
  uint8_t block_[kVaultBlockBytes];
  uint32_t used_ = 0;
  uint32_t offset_ = kVaultBlockBytes;  // block 0 is the head, written last
  frame_spec::Crc32 crc_;
  bool ok_ = true;
};

class BlockReader {
 public:
  BlockReader(CaptureVault& vault, uint8_t index) : vault_(vault), index_(index) {}
  bool get(void* out, uint32_t len) {
    uint8_t* p = static_cast<uint8_t*>(out);
    const uint32_t total = len;
    uint8_t* start = p;
    while (len > 0 && ok_) {
      if (pos_ == kVaultBlockBytes) {
        ok_ = vault_.read(index_, offset_, block_, kVaultBlockBytes);
        offset_ += kVaultBlockBytes;
        pos_ = 0;
      }
      const uint32_t n = len < kVaultBlockBytes - pos_ ? len : kVaultBlockBytes - pos_;
      memcpy(p, block_ + pos_, n);
      pos_ += n;
      p += n;
      len -= n;
    }
    if (ok_) crc_.update(start, total);
    return ok_;
  }
  uint32_t crc() const { return crc_.value(); }

 private:
  CaptureVault& vault_;
  uint8_t index_;
  uint8_t block_[kVaultBlockBytes];
  uint32_t pos_ = kVaultBlockBytes;
  uint32_t offset_ = kVaultBlockBytes;
  frame_spec::Crc32 crc_;
  bool ok_ = true;
};

uint32_t headCrc(const RecordHead& h) {
  return frame_spec::crc32(reinterpret_cast<const uint8_t*>(&h), offsetof(RecordHead, head_crc));
}

}  // namespace

uint32_t vaultRecordBytes() { return kVaultBlockBytes + roundUp(bodyBytes(kCaptureSamples, kTrajSamples)); }

bool vaultSave(CaptureVault& vault, uint8_t index, const CaptureSlot& slot) {
  if (slot.sample_count > kCaptureSamples || slot.traj_count > kTrajSamples) return false;
  const uint32_t body = bodyBytes(slot.sample_count, slot.traj_count);
  if (kVaultBlockBytes + roundUp(body) > vault.regionBytes()) return false;
  if (!vault.erase(index)) return false;
  BodyFixed fixed;
  memset(&fixed, 0, sizeof fixed);  // padding too: it is hashed
  fixed.header = slot.header;
  fixed.sample_count = slot.sample_count;
  fixed.long_gaps = slot.long_gaps;
  fixed.traj_count = slot.traj_count;
  fixed.crc32 = slot.crc32;
  fixed.summary = slot.summary;
  BlockWriter w(vault, index);
  w.put(&fixed, sizeof fixed);
  w.put(slot.raw, slot.sample_count * static_cast<uint32_t>(sizeof(PackedSample)));
  w.put(slot.traj, slot.traj_count * static_cast<uint32_t>(sizeof(frame_spec::TrajectorySample)));
  if (!w.finish()) return false;
  uint8_t block[kVaultBlockBytes];
  memset(block, 0xFF, sizeof block);
  RecordHead head;
  memset(&head, 0, sizeof head);
  memcpy(head.magic, kMagic, sizeof kMagic);
  head.layout = kLayoutStamp;
  head.body_bytes = body;
  head.body_crc = w.crc();
  head.head_crc = headCrc(head);
  memcpy(block, &head, sizeof head);
  return vault.program(index, 0, block, kVaultBlockBytes);
}

bool vaultLoad(CaptureVault& vault, uint8_t index, CaptureSlot* slot) {
  uint8_t block[kVaultBlockBytes];
  if (!vault.read(index, 0, block, kVaultBlockBytes)) return false;
  RecordHead head;
  memcpy(&head, block, sizeof head);
  if (memcmp(head.magic, kMagic, sizeof kMagic) != 0 || head.layout != kLayoutStamp ||
      head.head_crc != headCrc(head)) {
    return false;
  }
  BlockReader r(vault, index);
  BodyFixed fixed;
  if (!r.get(&fixed, sizeof fixed)) return false;
  if (fixed.sample_count > kCaptureSamples || fixed.traj_count > kTrajSamples ||
      bodyBytes(fixed.sample_count, fixed.traj_count) != head.body_bytes) {
    return false;
  }
  if (!r.get(slot->raw, fixed.sample_count * static_cast<uint32_t>(sizeof(PackedSample))) ||
      !r.get(slot->traj, fixed.traj_count * static_cast<uint32_t>(sizeof(frame_spec::TrajectorySample))) ||
      r.crc() != head.body_crc) {
    return false;
  }
  slot->header = fixed.header;
  slot->sample_count = fixed.sample_count;
  slot->long_gaps = fixed.long_gaps;
  slot->traj_count = fixed.traj_count;
  slot->crc32 = fixed.crc32;
  slot->summary = fixed.summary;
  slot->transfer_chunk_bytes = 0;  // a new connection starts the transfer afresh
  slot->highg.reset();
  if (slot->header.hasHighG()) {
    // The flash region (64 KB a slot) holds the IMU part only: after a reset a dual capture is
    // sent as the v1 capture it contains, so its CRC (what the ACK must repeat) is recomputed.
    slot->header.spec_version = frame_spec::kSpecVersion;
    frame_spec::SessionEncoder hasher(slot->header, *slot, frame_spec::kChunkBytesMax);
    if (!hasher.begin().ok()) return false;
    slot->crc32 = hasher.crc32();
  }
  return true;
}

bool vaultForget(CaptureVault& vault, uint8_t index) {
  uint8_t zeros[kVaultBlockBytes];
  memset(zeros, 0, sizeof zeros);
  return vault.program(index, 0, zeros, kVaultBlockBytes);
}

}  // namespace core
}  // namespace moladis
