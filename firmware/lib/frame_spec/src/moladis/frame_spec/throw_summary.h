// The throw summary (the `throws` characteristic, SPEC 7.1): 20 bytes about one held throw, so
// one fits a notification at the minimum MTU. Layout from spec_constants.h (spec.json "vault").
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/frame_result.h"
#include "moladis/frame_spec/spec_constants.h"

namespace moladis {
namespace frame_spec {

constexpr size_t kThrowSummaryBytes = spec::kSummaryBytes;
constexpr uint16_t kNoSpeed = spec::kSummaryNoSpeed;

struct ThrowSummary {
  uint8_t summary_version;        // spec::kSummaryVersion
  bool detected;                  // false: taken with the button or start_capture
  uint16_t throw_id;              // the capture_id of start_transfer / ack / delete_throw
  uint64_t release_unix_ms;       // 0 = the device clock was never set
  uint16_t peak_speed_cmps;       // kNoSpeed = none
  uint16_t peak_speed_low_cmps;   // kNoSpeed for both bounds = no interval
  uint16_t peak_speed_high_cmps;
  uint16_t sample_count;          // raw samples of the window
};

// has_interval is written from the bounds. Returns kThrowSummaryBytes, or 0 for another version.
size_t throwSummaryEncode(const ThrowSummary& s, uint8_t out[kThrowSummaryBytes]);

// BadLength at 0; UnknownVersion at 0; BadField at 1 (unknown flag bits, or has_interval that
// disagrees with the bounds).
FrameError throwSummaryDecode(const uint8_t* data, size_t len, ThrowSummary* s);

}  // namespace frame_spec
}  // namespace moladis
