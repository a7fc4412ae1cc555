#include "moladis/frame_spec/frame_result.h"

#include <string.h>

#include "moladis/frame_spec/spec_constants.h"

namespace moladis {
namespace frame_spec {
namespace {

// FrameResult n (n >= 1) is spec.json's error_codes[n - 1] (generated, spec_constants.h); Ok is
// "ok" and CapacityExceeded, not a spec code, is "capacity_exceeded".
constexpr size_t kSpecCodes = spec::kErrorCodesCount;
static_assert(kSpecCodes + 1 == static_cast<size_t>(FrameResult::CapacityExceeded),
              "spec.json error_codes changed: update FrameResult to match");
constexpr size_t kNameCount = kSpecCodes + 2;

const char* nameAt(size_t i) {
  if (i == 0) return "ok";
  if (i <= kSpecCodes) return spec::kErrorCodes[i - 1];
  return "capacity_exceeded";
}

}  // namespace

const char* frameResultName(FrameResult result) {
  const size_t i = static_cast<size_t>(result);
  return i < kNameCount ? nameAt(i) : "unknown";
}

bool frameResultFromName(const char* name, FrameResult* out) {
  for (size_t i = 0; i < kNameCount; ++i) {
    if (strcmp(nameAt(i), name) == 0) {
      *out = static_cast<FrameResult>(i);
      return true;
    }
  }
  return false;
}

}  // namespace frame_spec
}  // namespace moladis
