#include "moladis/frame_spec/throw_summary.h"

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {

namespace {
bool hasInterval(uint16_t low, uint16_t high) { return low != kNoSpeed || high != kNoSpeed; }
}  // namespace

size_t throwSummaryEncode(const ThrowSummary& s, uint8_t out[kThrowSummaryBytes]) {
  if (s.summary_version != spec::kSummaryVersion) return 0;
  out[spec::kSummaryAtSummaryVersion] = s.summary_version;
  out[spec::kSummaryAtFlags] = static_cast<uint8_t>(
      (s.detected ? spec::kSummaryFlagDetected : 0) |
      (hasInterval(s.peak_speed_low_cmps, s.peak_speed_high_cmps) ? spec::kSummaryFlagHasInterval : 0));
  writeU16(out + spec::kSummaryAtThrowId, s.throw_id);
  writeU64(out + spec::kSummaryAtReleaseUnixMs, s.release_unix_ms);
  writeU16(out + spec::kSummaryAtPeakSpeedCmps, s.peak_speed_cmps);
  writeU16(out + spec::kSummaryAtPeakSpeedLowCmps, s.peak_speed_low_cmps);
  writeU16(out + spec::kSummaryAtPeakSpeedHighCmps, s.peak_speed_high_cmps);
  writeU16(out + spec::kSummaryAtSampleCount, s.sample_count);
  return kThrowSummaryBytes;
}

FrameError throwSummaryDecode(const uint8_t* data, size_t len, ThrowSummary* s) {
  if (len != kThrowSummaryBytes) return frameError(FrameResult::BadLength, 0);
  if (data[spec::kSummaryAtSummaryVersion] != spec::kSummaryVersion) return frameError(FrameResult::UnknownVersion, 0);
  const uint8_t flags = data[spec::kSummaryAtFlags];
  if (flags & ~spec::kSummaryFlagsKnown) return frameError(FrameResult::BadField, spec::kSummaryAtFlags);
  const uint16_t low = readU16(data + spec::kSummaryAtPeakSpeedLowCmps);
  const uint16_t high = readU16(data + spec::kSummaryAtPeakSpeedHighCmps);
  if (((flags & spec::kSummaryFlagHasInterval) != 0) != hasInterval(low, high)) {
    return frameError(FrameResult::BadField, spec::kSummaryAtFlags);
  }
  s->summary_version = data[spec::kSummaryAtSummaryVersion];
  s->detected = (flags & spec::kSummaryFlagDetected) != 0;
  s->throw_id = readU16(data + spec::kSummaryAtThrowId);
  s->release_unix_ms = readU64(data + spec::kSummaryAtReleaseUnixMs);
  s->peak_speed_cmps = readU16(data + spec::kSummaryAtPeakSpeedCmps);
  s->peak_speed_low_cmps = low;
  s->peak_speed_high_cmps = high;
  s->sample_count = readU16(data + spec::kSummaryAtSampleCount);
  return frameOk();
}

}  // namespace frame_spec
}  // namespace moladis
