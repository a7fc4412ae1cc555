// Canonical JSON (SPEC 9) of the throw summary, beside codec_json_write.cpp.
#include <string>

#include "moladis/frame_spec/host/codec.h"

namespace moladis {
namespace frame_spec {
namespace host {

std::string throwSummaryJson(const ThrowSummary& s) {
  const bool interval = s.peak_speed_low_cmps != kNoSpeed || s.peak_speed_high_cmps != kNoSpeed;
  std::string out("{\"detected\":");
  out += s.detected ? "true" : "false";
  out += ",\"has_interval\":";
  out += interval ? "true" : "false";
  out += ",\"peak_speed_cmps\":" + std::to_string(s.peak_speed_cmps);
  out += ",\"peak_speed_high_cmps\":" + std::to_string(s.peak_speed_high_cmps);
  out += ",\"peak_speed_low_cmps\":" + std::to_string(s.peak_speed_low_cmps);
  out += ",\"release_unix_ms\":" + std::to_string(s.release_unix_ms);
  out += ",\"sample_count\":" + std::to_string(s.sample_count);
  out += ",\"summary_version\":" + std::to_string(s.summary_version);
  out += ",\"throw_id\":" + std::to_string(s.throw_id) + "}";
  return out;
}

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis
