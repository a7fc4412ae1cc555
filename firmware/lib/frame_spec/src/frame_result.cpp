#include "moladis/frame_spec/frame_result.h"

#include <string.h>

namespace moladis {
namespace frame_spec {
namespace {

// Indexed by FrameResult; the spec's strings (SPEC section 11, spec.json "error_codes").
constexpr const char* kNames[] = {
    "ok",
    "empty_log",
    "truncated",
    "bad_length",
    "duplicate_sequence",
    "sequence_gap",
    "missing_header",
    "unknown_version",
    "unknown_frame_type",
    "unexpected_frame",
    "bad_field",
    "sample_index_mismatch",
    "count_mismatch",
    "crc_mismatch",
    "incomplete",
    "trailing_data",
    "legacy_bad_length",
    "legacy_malformed",
    "unknown_command",
    "value_out_of_range",
    "bad_hex",
    "capacity_exceeded",
};
constexpr size_t kNameCount = sizeof(kNames) / sizeof(kNames[0]);
static_assert(kNameCount == static_cast<size_t>(FrameResult::CapacityExceeded) + 1,
              "every FrameResult needs a name");

}  // namespace

const char* frameResultName(FrameResult result) {
  const size_t i = static_cast<size_t>(result);
  return i < kNameCount ? kNames[i] : "unknown";
}

bool frameResultFromName(const char* name, FrameResult* out) {
  for (size_t i = 0; i < kNameCount; ++i) {
    if (strcmp(kNames[i], name) == 0) {
      *out = static_cast<FrameResult>(i);
      return true;
    }
  }
  return false;
}

}  // namespace frame_spec
}  // namespace moladis
