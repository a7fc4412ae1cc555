#include "moladis/core/session_vault.h"

#include <stddef.h>
#include <string.h>

#include "moladis/core/window_codec.h"
#include "moladis/frame_spec/crc32.h"

namespace moladis {
namespace core {

namespace {

constexpr uint8_t kMagic[4] = {'M', 'L', 'S', '1'};
// A record of another body layout is not loaded (the firmware changed shape).
constexpr uint32_t kLayout = static_cast<uint32_t>(sizeof(frame_spec::SessionHeader) * 131u +
                                                   sizeof(CaptureSummary) * 7u + kWindowChannels +
                                                   sizeof(VaultThrowMeta) * 1009u);

struct Head {
  uint8_t magic[4];
  uint32_t layout;
  uint32_t seq;
  uint32_t body_bytes;
  uint32_t body_crc;
  uint32_t sample_count;
  uint16_t throw_id;
  uint16_t reserved;
  uint32_t head_crc;              // of the fields above
};

struct BodyFixed {
  frame_spec::SessionHeader header;
  CaptureSummary summary;
  VaultThrowMeta meta;
  uint32_t sample_count;
  uint32_t coded_bytes;
};

// After the IMU's coded samples, when the header carries the add-on (spec_version 2): its window
// (highg.h), the frame times as HighGWindow::frameTime gives them, then its coded samples.
struct HighGTrailer {
  uint32_t count;
  int32_t frame_t_us[kHighGFrames];
  uint32_t coded_bytes;
};

uint32_t headCrc(const Head& h) {
  return frame_spec::crc32(reinterpret_cast<const uint8_t*>(&h), offsetof(Head, head_crc));
}

uint32_t roundUp(uint32_t n) { return (n + kVaultBlockBytes - 1) / kVaultBlockBytes * kVaultBlockBytes; }

bool readHead(CaptureVault& flash, uint8_t region, Head* head) {
  uint8_t block[kVaultBlockBytes];
  if (!flash.read(region, 0, block, kVaultBlockBytes)) return false;
  memcpy(head, block, sizeof *head);
  return memcmp(head->magic, kMagic, sizeof kMagic) == 0 && head->layout == kLayout &&
         head->head_crc == headCrc(*head) && kVaultBlockBytes + head->body_bytes <= flash.regionBytes();
}

// CRC of the body as stored, read back block by block.
bool bodyCrc(CaptureVault& flash, uint8_t region, uint32_t body_bytes, uint32_t* crc) {
  frame_spec::Crc32 c;
  uint8_t block[kVaultBlockBytes];
  for (uint32_t off = 0; off < body_bytes; off += kVaultBlockBytes) {
    if (!flash.read(region, kVaultBlockBytes + off, block, kVaultBlockBytes)) return false;
    const uint32_t n = body_bytes - off < kVaultBlockBytes ? body_bytes - off : kVaultBlockBytes;
    c.update(block, n);
  }
  *crc = c.value();
  return true;
}

}  // namespace

SessionVault::Entry SessionVault::entryOf(uint16_t throw_id, uint32_t seq, uint32_t samples) {
  SessionVault::Entry e = {};
  e.seq = seq;
  e.throw_id = throw_id;
  e.sample_count = static_cast<uint16_t>(samples);
  return e;
}

SessionVault::SessionVault(CaptureVault& flash, uint8_t regions)
    : flash_(flash), regions_(regions > kSessionVaultRegionsMax ? kSessionVaultRegionsMax : regions) {}

uint8_t SessionVault::mount() {
  next_seq_ = 1;
  last_written_ = -1;
  for (uint8_t r = 0; r < regions_; ++r) {
    Entry& e = entries_[r];
    e = Entry{};
    Head head;
    uint32_t crc = 0;
    if (!readHead(flash_, r, &head) || !bodyCrc(flash_, r, head.body_bytes, &crc) || crc != head.body_crc) continue;
    if (head.seq == 0) continue;  // 0 means free in the table; put() never writes it
    e = entryOf(head.throw_id, head.seq, head.sample_count);
    if (head.seq >= next_seq_) {
      next_seq_ = head.seq + 1;
      last_written_ = static_cast<int8_t>(r);
    }
  }
  erase_ahead_due_ = true;
  return held();
}

uint8_t SessionVault::held() const {
  uint8_t n = 0;
  for (uint8_t r = 0; r < regions_; ++r) n += entries_[r].seq != 0 ? 1 : 0;
  return n;
}

int SessionVault::findRegion(uint16_t throw_id) const {
  for (uint8_t r = 0; r < regions_; ++r) {
    if (entries_[r].seq != 0 && entries_[r].throw_id == throw_id) return r;
  }
  return -1;
}

int SessionVault::freeRegion() const {
  for (uint8_t i = 1; i <= regions_; ++i) {
    const int r = (last_written_ + i + regions_) % regions_;
    if (entries_[r].seq == 0) return r;
  }
  return -1;
}

bool SessionVault::regionBlank(uint8_t region) const {
  uint32_t block[kVaultBlockBytes / 4];
  for (uint32_t off = 0; off < flash_.regionBytes(); off += kVaultBlockBytes) {
    if (!flash_.read(region, off, reinterpret_cast<uint8_t*>(block), kVaultBlockBytes)) return false;
    for (uint32_t w : block) {
      if (w != 0xFFFFFFFFu) return false;
    }
  }
  return true;
}

bool SessionVault::eraseAhead() {
  if (!erase_ahead_due_) return true;
  erase_ahead_due_ = false;
  const int region = freeRegion();
  if (region < 0) return true;
  const uint8_t r = static_cast<uint8_t>(region);
  return regionBlank(r) || flash_.erase(r);
}

VaultPut SessionVault::put(uint16_t throw_id, const frame_spec::SessionHeader& header, const CaptureSummary& summary,
                           const PackedSample* samples, uint32_t count, uint8_t* scratch, uint32_t scratch_bytes,
                           const VaultThrowMeta& meta, const HighGWindow* highg) {
  const int region = freeRegion();
  if (region < 0) return VaultPut::Full;
  if (scratch_bytes < sizeof(BodyFixed) || count > 0xFFFFu || flash_.regionBytes() > 0xFFFFu) return VaultPut::TooBig;
  const uint32_t room = flash_.regionBytes() - kVaultBlockBytes;
  const uint32_t limit = (room < scratch_bytes ? room : scratch_bytes) - static_cast<uint32_t>(sizeof(BodyFixed));
  const uint32_t coded = windowEncode(samples, count, scratch + sizeof(BodyFixed), limit);
  if (coded == 0 && count > 0) return VaultPut::TooBig;
  uint32_t trailer_bytes = 0;
  if (header.hasHighG() && highg != nullptr) {
    // The add-on's window is a cut one (HighGRing::cut, forward view): samples()[0, count).
    HighGTrailer t;
    memset(&t, 0, sizeof t);
    t.count = highg->count();
    for (uint32_t f = 0; f < highg->frames() && f < kHighGFrames; ++f) highg->frameTime(f, &t.frame_t_us[f]);
    const uint32_t at = static_cast<uint32_t>(sizeof(BodyFixed)) + coded;
    if (at + sizeof t >= sizeof(BodyFixed) + limit) return VaultPut::TooBig;
    t.coded_bytes = highgWindowEncode(highg->samples(), t.count, scratch + at + sizeof t,
                                      static_cast<uint32_t>(sizeof(BodyFixed)) + limit - at - static_cast<uint32_t>(sizeof t));
    if (t.coded_bytes == 0 && t.count > 0) return VaultPut::TooBig;
    memcpy(scratch + at, &t, sizeof t);
    trailer_bytes = static_cast<uint32_t>(sizeof t) + t.coded_bytes;
  }
  BodyFixed fixed;
  memset(&fixed, 0, sizeof fixed);  // padding too: it is hashed
  fixed.header = header;
  fixed.summary = summary;
  fixed.meta = meta;
  fixed.sample_count = count;
  fixed.coded_bytes = coded;
  memcpy(scratch, &fixed, sizeof fixed);
  const uint32_t body = static_cast<uint32_t>(sizeof fixed) + coded + trailer_bytes;
  const uint32_t padded = roundUp(body);
  // Pad the last block with 0xFF (what erased flash reads): programming it changes nothing.
  for (uint32_t i = body; i < padded && i < scratch_bytes; ++i) scratch[i] = 0xFF;
  uint8_t block[kVaultBlockBytes];
  const uint8_t r = static_cast<uint8_t>(region);
  // Erased ahead (eraseAhead) when it reads blank: programming alone is enough. Anything else
  // (a forgotten record, a torn erase or program, garbage) is erased here.
  if (!regionBlank(r) && !flash_.erase(r)) return VaultPut::FlashError;
  for (uint32_t off = 0; off < padded; off += kVaultBlockBytes) {
    memset(block, 0xFF, sizeof block);
    const uint32_t n = body - off < kVaultBlockBytes ? body - off : kVaultBlockBytes;
    memcpy(block, scratch + off, n);
    if (!flash_.program(r, kVaultBlockBytes + off, block, kVaultBlockBytes)) return VaultPut::FlashError;
  }
  Head head;
  memset(&head, 0, sizeof head);
  memcpy(head.magic, kMagic, sizeof kMagic);
  head.layout = kLayout;
  head.seq = next_seq_;
  head.body_bytes = body;
  head.body_crc = frame_spec::crc32(scratch, body);
  head.sample_count = count;
  head.throw_id = throw_id;
  head.head_crc = headCrc(head);
  memset(block, 0xFF, sizeof block);
  memcpy(block, &head, sizeof head);
  if (!flash_.program(r, 0, block, kVaultBlockBytes)) return VaultPut::FlashError;
  entries_[r] = entryOf(throw_id, next_seq_, count);
  ++next_seq_;
  last_written_ = static_cast<int8_t>(r);
  erase_ahead_due_ = true;
  return VaultPut::Ok;
}

uint8_t SessionVault::listOldestFirst(uint16_t* ids, uint8_t max) const {
  uint8_t n = 0;
  uint32_t after = 0;
  while (n < max) {
    int best = -1;
    for (uint8_t r = 0; r < regions_; ++r) {
      if (entries_[r].seq != 0 && entries_[r].seq > after && (best < 0 || entries_[r].seq < entries_[best].seq)) best = r;
    }
    if (best < 0) break;
    ids[n++] = entries_[best].throw_id;
    after = entries_[best].seq;
  }
  return n;
}

bool SessionVault::info(uint16_t throw_id, VaultThrowInfo* out) const {
  const int r = findRegion(throw_id);
  if (r < 0) return false;
  Head head;
  const uint32_t stored = readHead(flash_, static_cast<uint8_t>(r), &head) ? kVaultBlockBytes + head.body_bytes : 0;
  *out = VaultThrowInfo{throw_id, entries_[r].seq, entries_[r].sample_count, stored};
  return true;
}

bool SessionVault::load(uint16_t throw_id, frame_spec::SessionHeader* header, CaptureSummary* summary,
                        PackedSample* samples, uint32_t max_samples, uint8_t* scratch, uint32_t scratch_bytes,
                        HighGWindow* highg) {
  const int region = findRegion(throw_id);
  if (region < 0) return false;
  const uint8_t r = static_cast<uint8_t>(region);
  Head head;
  if (!readHead(flash_, r, &head) || head.throw_id != throw_id || roundUp(head.body_bytes) > scratch_bytes) return false;
  for (uint32_t off = 0; off < head.body_bytes; off += kVaultBlockBytes) {
    if (!flash_.read(r, kVaultBlockBytes + off, scratch + off, kVaultBlockBytes)) return false;
  }
  if (frame_spec::crc32(scratch, head.body_bytes) != head.body_crc) return false;
  BodyFixed fixed;
  memcpy(&fixed, scratch, sizeof fixed);
  if (fixed.sample_count > max_samples || sizeof fixed + fixed.coded_bytes > head.body_bytes) return false;
  const uint32_t at = static_cast<uint32_t>(sizeof fixed) + fixed.coded_bytes;
  if (fixed.header.hasHighG()) {
    HighGTrailer t;
    if (at + sizeof t > head.body_bytes) return false;
    memcpy(&t, scratch + at, sizeof t);
    if (t.count > kHighGWindowSamples || at + sizeof t + t.coded_bytes != head.body_bytes) return false;
    if (highg != nullptr) {
      if (!highgWindowDecode(scratch + at + sizeof t, t.coded_bytes, highg->samples(), t.count)) return false;
      highg->frozenAs(t.count, t.frame_t_us);
    }
  } else if (at != head.body_bytes) {
    return false;
  }
  if (!windowDecode(scratch + sizeof fixed, fixed.coded_bytes, samples, fixed.sample_count)) return false;
  *header = fixed.header;
  *summary = fixed.summary;
  return true;
}

bool SessionVault::meta(uint16_t throw_id, VaultThrowMeta* out) {
  const int r = findRegion(throw_id);
  if (r < 0) return false;
  constexpr uint32_t kFixedBlocks = (sizeof(BodyFixed) + kVaultBlockBytes - 1) / kVaultBlockBytes;
  uint8_t blocks[kFixedBlocks * kVaultBlockBytes];
  for (uint32_t b = 0; b < kFixedBlocks; ++b) {
    if (!flash_.read(static_cast<uint8_t>(r), kVaultBlockBytes * (1 + b), blocks + b * kVaultBlockBytes, kVaultBlockBytes)) {
      return false;
    }
  }
  BodyFixed fixed;
  memcpy(&fixed, blocks, sizeof fixed);
  *out = fixed.meta;
  return true;
}

bool SessionVault::remove(uint16_t throw_id) {
  const int r = findRegion(throw_id);
  if (r < 0) return false;
  uint8_t zeros[kVaultBlockBytes];
  memset(zeros, 0, sizeof zeros);
  if (!flash_.program(static_cast<uint8_t>(r), 0, zeros, kVaultBlockBytes)) return false;
  entries_[r].seq = 0;  // 0 = free
  return true;
}

}  // namespace core
}  // namespace moladis
