#include "moladis/frame_spec/log_reassembler.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {
namespace {

constexpr uint32_t kNoRecord = 0xFFFFFFFFu;
constexpr uint32_t kHeaderFrameBytes = kFrameHeaderBytes + kHeaderV2BodyBytes;  // room for either version

}  // namespace

LogReassembler::LogReassembler(uint8_t* log_buffer, size_t log_capacity, uint32_t* seq_slots, uint32_t slot_count)
    : log_(log_buffer), capacity_(log_capacity), slots_(seq_slots), slot_count_(slot_count) {
  for (uint32_t i = 0; i < slot_count_; ++i) slots_[i] = kNoRecord;
}

void LogReassembler::reset() {
  for (int32_t i = 0; i <= highest_; ++i) slots_[i] = kNoRecord;
  used_ = 0;
  received_ = duplicates_ = conflicts_ = 0;
  highest_ = -1;
  contiguous_ = chunk_bytes_ = expected_ = 0;
  header_ = SessionHeader{};
}

PushResult LogReassembler::push(const uint8_t* value, size_t len) {
  if (len < kRecordLengthMin || len > kRecordLengthMax) return PushResult::Invalid;
  const uint32_t seq = readU16(value);
  if (seq >= slot_count_) return PushResult::Full;
  if (slots_[seq] != kNoRecord) {
    const uint8_t* stored = log_ + slots_[seq];
    if (readU16(stored) == len && memcmp(stored + 2, value, len) == 0) {
      ++duplicates_;
      return PushResult::Duplicate;
    }
    ++conflicts_;
    return PushResult::Conflict;
  }
  if (capacity_ - used_ < 2 + len) return PushResult::Full;
  slots_[seq] = static_cast<uint32_t>(used_);
  writeU16(log_ + used_, static_cast<uint16_t>(len));
  memcpy(log_ + used_ + 2, value, len);
  used_ += 2 + len;
  ++received_;
  if (static_cast<int32_t>(seq) > highest_) highest_ = static_cast<int32_t>(seq);
  if (seq == 0) chunk_bytes_ = static_cast<uint32_t>(len - kSeqBytes);
  while (contiguous_ < slot_count_ && slots_[contiguous_] != kNoRecord) ++contiguous_;
  if (expected_ == 0) learnHeader();
  return PushResult::New;
}

bool LogReassembler::streamByteAt(uint32_t pos, uint8_t* out) const {
  const uint32_t seq = pos / chunk_bytes_;
  if (seq >= contiguous_) return false;
  const uint32_t rec = slots_[seq];
  const uint32_t within = pos % chunk_bytes_;
  if (within >= readU16(log_ + rec) - kSeqBytes) return false;  // past a short chunk
  *out = log_[rec + 2 + kSeqBytes + within];
  return true;
}

void LogReassembler::learnHeader() {
  if (chunk_bytes_ == 0) return;
  uint8_t frame[kHeaderFrameBytes];
  for (uint32_t p = 0; p < kFrameHeaderBytes + 1; ++p) {
    if (!streamByteAt(p, &frame[p])) return;
  }
  const uint8_t version = frame[kFrameHeaderBytes];
  const uint32_t body = version == kSpecVersionHighG ? kHeaderV2BodyBytes : kHeaderBodyBytes;
  if (frame[0] != static_cast<uint8_t>(FrameType::SessionHeader) || readU16(frame + 1) != body ||
      (version != kSpecVersion && version != kSpecVersionHighG)) {
    return;
  }
  for (uint32_t p = kFrameHeaderBytes + 1; p < kFrameHeaderBytes + body; ++p) {
    if (!streamByteAt(p, &frame[p])) return;
  }
  SessionHeader h;
  headerBodyParse(frame + kFrameHeaderBytes, &h);
  if (h.hasHighG()) highGBlockParse(frame + kFrameHeaderBytes + kHeaderBodyBytes, &h.highg);
  if (headerCheck(h) != FrameResult::Ok) return;
  const uint64_t notifications = (sessionLayout(h).stream_bytes + chunk_bytes_ - 1) / chunk_bytes_;
  if (notifications > kMaxNotifications) return;
  header_ = h;
  expected_ = static_cast<uint32_t>(notifications);
}

size_t LogReassembler::missingRanges(SeqRange* out, size_t max) const {
  size_t n = 0;
  auto add = [&](uint32_t from, uint32_t to) {
    if (n < max) out[n] = SeqRange{static_cast<uint16_t>(from), static_cast<uint16_t>(to)};
    ++n;
  };
  const uint32_t top = highest_ < 0 ? 0 : static_cast<uint32_t>(highest_);
  for (uint32_t s = contiguous_; s < top;) {
    if (slots_[s] != kNoRecord) {
      ++s;
      continue;
    }
    const uint32_t from = s;
    while (s < top && slots_[s] == kNoRecord) ++s;
    add(from, s - 1);
  }
  const uint32_t next = highest_ < 0 ? 0 : top + 1;
  if (!complete() && (expected_ == 0 || next < expected_) && next <= kLastSeqOpen) add(next, kLastSeqOpen);
  return n;
}

}  // namespace frame_spec
}  // namespace moladis
