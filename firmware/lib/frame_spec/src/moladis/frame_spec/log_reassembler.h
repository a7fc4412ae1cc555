// Live reassembly of `data` notifications on the receiving side (SPEC 3 and 5): what the
// browser does, in C++ for host tools and tests (the device simulator's receiver). It writes
// the capture log in arrival order with each seq once, dropping exact duplicates, and says
// which seqs to ask for with RESEND. It tracks progress only; LogDecoder is the full check.
// No heap: the caller lends the log buffer and a seq table.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/session.h"

namespace moladis {
namespace frame_spec {

enum class PushResult : uint8_t {
  New,         // first copy of this seq; appended to the log
  Duplicate,   // byte-identical to the stored copy; dropped
  Conflict,    // same seq, different bytes; the first copy is kept, this one dropped
  Invalid,     // length outside 3..244: not a notification of this spec; dropped
  Full,        // the log buffer or the seq table cannot take it; dropped
};

struct SeqRange {
  uint16_t from_seq;
  uint16_t to_seq;             // inclusive; kLastSeqOpen = "up to the last" (RESEND's 0xFFFF)
};

constexpr uint16_t kLastSeqOpen = 0xFFFF;

class LogReassembler {
 public:
  // `log_buffer` receives the capture log (u16 length + value per record); `seq_slots` one
  // u32 per seq the transfer may use (kMaxNotifications covers every transfer).
  LogReassembler(uint8_t* log_buffer, size_t log_capacity, uint32_t* seq_slots, uint32_t slot_count);

  PushResult push(const uint8_t* value, size_t len);

  // The header has arrived (seqs covering its 141 bytes) and is one this spec can decode;
  // the transfer then has a known length: the canonical layout of SPEC 9.
  bool headerKnown() const { return expected_ != 0; }
  const SessionHeader& header() const { return header_; }
  // Notifications the canonical encoder sends for the header; 0 while unknown.
  uint32_t expectedNotifications() const { return expected_; }
  uint32_t notificationsReceived() const { return received_; }
  uint32_t duplicates() const { return duplicates_; }
  uint32_t conflicts() const { return conflicts_; }

  // Every notification the header implies has arrived.
  bool complete() const { return expected_ != 0 && contiguous_ >= expected_; }

  // Missing seqs as inclusive ranges, ascending, for RESEND: the holes below the highest seq
  // seen, then the tail (to kLastSeqOpen) while the transfer is not known to be complete.
  // Writes at most `max` ranges and returns how many there are in all.
  size_t missingRanges(SeqRange* out, size_t max) const;

  const uint8_t* log() const { return log_; }
  size_t logBytes() const { return used_; }

  // Forget everything (a restarted transfer, e.g. after RESEND answered mtu_changed).
  void reset();

 private:
  bool streamByteAt(uint32_t pos, uint8_t* out) const;
  void learnHeader();

  uint8_t* log_;
  size_t capacity_;
  uint32_t* slots_;
  uint32_t slot_count_;
  size_t used_ = 0;
  uint32_t received_ = 0;
  uint32_t duplicates_ = 0;
  uint32_t conflicts_ = 0;
  int32_t highest_ = -1;
  uint32_t contiguous_ = 0;    // seqs 0 .. contiguous_-1 are all present
  uint32_t chunk_bytes_ = 0;   // from seq 0
  uint32_t expected_ = 0;
  SessionHeader header_{};
};

}  // namespace frame_spec
}  // namespace moladis
