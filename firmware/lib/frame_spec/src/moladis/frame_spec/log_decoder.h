// Capture-log decoder (SPEC section 5): records -> seq order -> stream -> frames, with the
// normative check order of SPEC 5.1. No heap: the caller lends a table of seq slots and
// receives the session through a visitor, so nothing is copied or concatenated.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/frame_result.h"
#include "moladis/frame_spec/session.h"

namespace moladis {
namespace frame_spec {

// Read access to the reassembled session stream during a decode (the log is not copied).
class StreamBytes {
 public:
  // Copies stream bytes [p, p+n), which lie inside the stream.
  virtual void read(uint32_t p, uint8_t* out, uint32_t n) const = 0;

 protected:
  ~StreamBytes() = default;
};

// Receives a session as it is validated. On an error later in the log the calls made so
// far stand; a caller that needs all-or-nothing discards what it collected.
class SessionVisitor {
 public:
  virtual void onHeader(const SessionHeader& header) { (void)header; }
  virtual void onRawSample(uint32_t index, const RawSample& sample) { (void)index; (void)sample; }
  virtual void onTrajectorySample(uint32_t index, const TrajectorySample& sample) {
    (void)index;
    (void)sample;
  }
  // High-g add-on (spec_version 2): each HighGSamples frame's time, then its samples.
  virtual void onHighGFrame(uint32_t frame, int32_t t_first_us) {
    (void)frame;
    (void)t_first_us;
  }
  virtual void onHighGSample(uint32_t index, const HighGSample& sample) {
    (void)index;
    (void)sample;
  }
  // Signed captures (SPEC 13): the Signature, and the stream whose bytes [0, signed_bytes) its
  // HMAC covers (valid during the call only). The codec checks no HMAC: it holds no key.
  virtual void onSignature(const Signature& signature, const StreamBytes& stream, uint32_t signed_bytes) {
    (void)signature;
    (void)stream;
    (void)signed_bytes;
  }
  virtual void onEnd(const SessionEnd& end) { (void)end; }

 protected:
  ~SessionVisitor() = default;
};

struct LogDecodeResult {
  FrameError error;               // result and offset in the log
  uint32_t chunk_bytes;           // transport facts, valid when error.ok()
  uint32_t notifications;
};

// One slot per possible seq (u16) covers every log.
constexpr uint32_t kSeqSlotsFull = kMaxNotifications;

class LogDecoder {
 public:
  // `seq_slots`: caller's table of `slot_count` u32, reused across decode() calls (the
  // decoder clears what it used). Fewer than kSeqSlotsFull slots make logs with a seq at or
  // above slot_count fail with CapacityExceeded. Offsets are u32: logs below 4 GiB.
  LogDecoder(uint32_t* seq_slots, uint32_t slot_count);

  LogDecodeResult decode(const uint8_t* log, size_t len, SessionVisitor& visitor);

 private:
  uint32_t* slots_;
  uint32_t slot_count_;
  uint32_t dirty_ = 0;            // slots [0, dirty_) may hold entries of the previous log
};

}  // namespace frame_spec
}  // namespace moladis
