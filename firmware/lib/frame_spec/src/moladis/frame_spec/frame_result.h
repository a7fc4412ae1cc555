// Result codes of every codec call, one per error code of SPEC section 11.
#pragma once

#include <stdint.h>

namespace moladis {
namespace frame_spec {

// Order and names follow spec.json "error_codes"; Ok is the absence of an error.
enum class FrameResult : uint8_t {
  Ok = 0,
  EmptyLog,
  Truncated,
  BadLength,
  DuplicateSequence,
  SequenceGap,
  MissingHeader,
  UnknownVersion,
  UnknownFrameType,
  UnexpectedFrame,
  BadField,
  SampleIndexMismatch,
  CountMismatch,
  CrcMismatch,
  Incomplete,
  TrailingData,
  LegacyBadLength,
  LegacyMalformed,
  UnknownCommand,
  ValueOutOfRange,
  BadHex,
  // Not a spec code: the caller's LogDecoder workspace has fewer seq slots than the log needs.
  // Never returned with a workspace of kSeqSlotsFull slots.
  CapacityExceeded,
};

// The spec's error-code string ("truncated", ...); "ok" for Ok.
const char* frameResultName(FrameResult result);

// Inverse of frameResultName; false when `name` is not a known code.
bool frameResultFromName(const char* name, FrameResult* out);

// A result and the byte offset in the input where it was found (0 for Ok).
struct FrameError {
  FrameResult result;
  uint32_t offset;
  bool ok() const { return result == FrameResult::Ok; }
};

inline FrameError frameOk() { return FrameError{FrameResult::Ok, 0}; }
inline FrameError frameError(FrameResult result, uint32_t offset) { return FrameError{result, offset}; }

}  // namespace frame_spec
}  // namespace moladis
