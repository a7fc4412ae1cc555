// The thesis device's 20-byte ASCII notifications (SPEC section 8): x, y, z (m) and speed
// (m/s), five characters each as dtostrf(v, 5, 2) writes them. Values are kept as integer
// hundredths so nothing is rounded.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/frame_result.h"

namespace moladis {
namespace frame_spec {

constexpr size_t kLegacyFrameBytes = 20;
constexpr size_t kLegacyFieldChars = 5;

struct LegacySample {
  int32_t x_cm;
  int32_t y_cm;
  int32_t z_cm;
  int32_t speed_cmps;
};

// One 20-byte frame. Errors: LegacyBadLength at 0 when len != 20, LegacyMalformed at the
// first byte of the first field not matching ^ *-?[0-9]+\.[0-9]{2}$.
FrameError legacyFrameDecode(const uint8_t* frame, size_t len, LegacySample* sample);

// Writes the frame as dtostrf(v, 5, 2) would (" 1.23", "-0.50"); ValueOutOfRange (offset =
// field index) for a value that needs more than 5 characters (below -999 or above 9999).
FrameError legacyFrameEncode(const LegacySample& sample, uint8_t out[kLegacyFrameBytes]);

class LegacyVisitor {
 public:
  virtual void onLegacySample(uint32_t index, const LegacySample& sample) = 0;

 protected:
  ~LegacyVisitor() = default;
};

struct LegacyDecodeResult {
  FrameError error;               // offset in the log
  uint32_t notifications;         // valid when error.ok()
};

// A legacy capture log (u16 length + 20-byte value per record). All records are framed
// first (EmptyLog, Truncated, LegacyBadLength), then the fields are parsed front to back;
// the visitor sees samples only once framing passed.
LegacyDecodeResult legacyLogDecode(const uint8_t* log, size_t len, LegacyVisitor& visitor);

}  // namespace frame_spec
}  // namespace moladis
