// device-values: status and throw-summary values for the browser tests' wristbands, written by
// the firmware's own codec (firmware/lib/frame_spec: statusEncode, throwSummaryEncode, the
// functions device.cpp's statusBytes() and sendThrow() call), so no test writes these bytes by
// hand. One request per stdin line, one answer per stdout line:
//   status:{...}         the status as canonical JSON (SPEC 9, what the testees print) -> hex
//   throw_summary:{...}  throw_id, detected, release_unix_ms, peak_speed_cmps,
//                        peak_speed_low_cmps, peak_speed_high_cmps, sample_count -> hex
// A request it cannot encode is answered {"error":"..."} naming what was expected and what came.
#include <stdio.h>

#include <iostream>
#include <string>

#include "moladis/frame_spec/host/codec.h"
#include "moladis/frame_spec/status.h"
#include "moladis/frame_spec/throw_summary.h"

namespace {

using moladis::frame_spec::host::Json;
namespace fs = moladis::frame_spec;

std::string hex(const uint8_t* bytes, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s.push_back(digits[bytes[i] >> 4]);
    s.push_back(digits[bytes[i] & 15]);
  }
  return s;
}

std::string error(const std::string& why) {
  std::string out = "{\"error\":";
  moladis::frame_spec::host::appendString(&out, why);
  return out + "}";
}

bool field(const Json& json, const char* name, uint64_t max, uint64_t* out, std::string* why) {
  const Json* v = json.find(name);
  if (v == nullptr || !v->toUint64(max, out)) {
    *why = std::string("throw_summary.") + name + ": expected an integer 0.." + std::to_string(max) + (v ? ", got another value" : ", got nothing");
    return false;
  }
  return true;
}

std::string statusAnswer(const Json& json) {
  fs::DeviceStatus status;
  std::string why;
  const fs::FrameError e = moladis::frame_spec::host::statusFromJson(json, &status, &why);
  if (!e.ok()) return error("status: " + (why.empty() ? std::string(fs::frameResultName(e.result)) : why));
  uint8_t out[fs::kStatusBytes];
  const size_t n = fs::statusEncode(status, out);
  if (n == 0) return error("status: status_version 1..3 expected, got " + std::to_string(status.status_version));
  return hex(out, n);
}

std::string summaryAnswer(const Json& json) {
  fs::ThrowSummary t = {};
  t.summary_version = fs::spec::kSummaryVersion;
  uint64_t id, release, peak, low, high, samples;
  std::string why;
  if (!field(json, "throw_id", 0xFFFF, &id, &why) || !field(json, "release_unix_ms", UINT64_MAX, &release, &why) ||
      !field(json, "peak_speed_cmps", 0xFFFF, &peak, &why) || !field(json, "peak_speed_low_cmps", 0xFFFF, &low, &why) ||
      !field(json, "peak_speed_high_cmps", 0xFFFF, &high, &why) || !field(json, "sample_count", 0xFFFF, &samples, &why)) {
    return error(why);
  }
  const Json* detected = json.find("detected");
  if (detected == nullptr || detected->kind != Json::Kind::Bool) return error("throw_summary.detected: expected true or false");
  t.detected = detected->boolean;
  t.throw_id = static_cast<uint16_t>(id);
  t.release_unix_ms = release;
  t.peak_speed_cmps = static_cast<uint16_t>(peak);
  t.peak_speed_low_cmps = static_cast<uint16_t>(low);
  t.peak_speed_high_cmps = static_cast<uint16_t>(high);
  t.sample_count = static_cast<uint16_t>(samples);
  uint8_t out[fs::kThrowSummaryBytes];
  if (fs::throwSummaryEncode(t, out) == 0) return error("throw_summary: the codec refused it");
  return hex(out, sizeof out);
}

std::string answer(const std::string& line) {
  const size_t colon = line.find(':');
  const std::string kind = colon == std::string::npos ? line : line.substr(0, colon);
  if (kind != "status" && kind != "throw_summary") return error("expected status:{...} or throw_summary:{...}, got \"" + line.substr(0, 40) + "\"");
  Json json;
  std::string why;
  if (!moladis::frame_spec::host::jsonParse(line.substr(colon + 1), &json, &why) || json.kind != Json::Kind::Object) {
    return error(kind + ": expected a JSON object: " + why);
  }
  return kind == "status" ? statusAnswer(json) : summaryAnswer(json);
}

}  // namespace

int main() {
  std::string line;
  while (std::getline(std::cin, line)) {
    const std::string out = answer(line) + "\n";
    fwrite(out.data(), 1, out.size(), stdout);
    fflush(stdout);  // one answer per request: the test waits for it
  }
  return 0;
}
