// Whole capture logs: decoding, encoding, hex, and the conformance testee's answers. The JSON
// forms are codec_json_write.cpp (sessions -> JSON) and codec_json_read.cpp (JSON -> sessions).
#include "moladis/frame_spec/host/codec.h"
#include "moladis/frame_spec/host/signature.h"

#include "codec_detail.h"

#include <string.h>

#include <limits>
#include <memory>
#include <type_traits>

namespace moladis {
namespace frame_spec {
namespace host {
namespace detail {

int hexDigit(unsigned char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace detail

using detail::hexDigit;

namespace {

// ---- decoding -------------------------------------------------------------------------

class CollectingVisitor : public SessionVisitor {
 public:
  explicit CollectingVisitor(Session* s) : s_(s) {}
  void onHeader(const SessionHeader& header) override {
    s_->header = header;
    // Reserve from the header only within reason: a corrupt sample_count must not allocate GBs.
    const uint32_t n = header.sample_count < 1u << 20 ? header.sample_count : 1u << 20;
    s_->raw.reserve(n);
  }
  void onRawSample(uint32_t, const RawSample& sample) override { s_->raw.push_back(sample); }
  void onTrajectorySample(uint32_t, const TrajectorySample& sample) override { s_->trajectory.push_back(sample); }
  void onHighGFrame(uint32_t, int32_t t_first_us) override { s_->highg_frame_t_us.push_back(t_first_us); }
  void onHighGSample(uint32_t, const HighGSample& sample) override { s_->highg.push_back(sample); }
  void onEnd(const SessionEnd& end) override { s_->end = end; }
  void onSignature(const Signature& signature, const StreamBytes& stream, uint32_t signed_bytes) override {
    s_->has_signature = true;
    s_->signature = signature;
    s_->signed_message.resize(signed_bytes);
    stream.read(0, s_->signed_message.data(), signed_bytes);
  }

 private:
  Session* s_;
};

class LegacyCollector : public LegacyVisitor {
 public:
  explicit LegacyCollector(LegacyLog* l) : l_(l) {}
  void onLegacySample(uint32_t, const LegacySample& sample) override { l_->samples.push_back(sample); }

 private:
  LegacyLog* l_;
};

LogDecoder& sharedDecoder() {
  static std::unique_ptr<uint32_t[]> slots(new uint32_t[kSeqSlotsFull]);
  static LogDecoder decoder(slots.get(), kSeqSlotsFull);
  return decoder;
}

class VectorSource : public SampleSource {
 public:
  explicit VectorSource(const Session& s) : s_(s) {}
  bool rawSample(uint32_t index, RawSample* out) const override {
    if (index >= s_.raw.size()) return false;
    *out = s_.raw[index];
    return true;
  }
  bool trajectorySample(uint32_t index, TrajectorySample* out) const override {
    if (index >= s_.trajectory.size()) return false;
    *out = s_.trajectory[index];
    return true;
  }
  bool highGSample(uint32_t index, HighGSample* out) const override {
    if (index >= s_.highg.size()) return false;
    *out = s_.highg[index];
    return true;
  }
  bool highGFrameTime(uint32_t frame, int32_t* t_first_us) const override {
    if (frame >= s_.highg_frame_t_us.size()) return false;
    *t_first_us = s_.highg_frame_t_us[frame];
    return true;
  }

 private:
  const Session& s_;
};

void appendRecord(Bytes* log, const uint8_t* value, size_t len) {
  log->push_back(static_cast<uint8_t>(len));
  log->push_back(static_cast<uint8_t>(len >> 8));
  log->insert(log->end(), value, value + len);
}

}  // namespace

FrameError decodeLog(const Bytes& log, Session* session) {
  *session = Session();
  CollectingVisitor visitor(session);
  const LogDecodeResult r = sharedDecoder().decode(log.data(), log.size(), visitor);
  if (!r.error.ok()) {
    *session = Session();
    return r.error;
  }
  session->chunk_bytes = r.chunk_bytes;
  session->notifications = r.notifications;
  return r.error;
}

FrameError decodeLegacyLog(const Bytes& log, LegacyLog* legacy) {
  *legacy = LegacyLog();
  LegacyCollector visitor(legacy);
  const LegacyDecodeResult r = legacyLogDecode(log.data(), log.size(), visitor);
  if (!r.error.ok()) {
    *legacy = LegacyLog();
    return r.error;
  }
  legacy->notifications = r.notifications;
  return r.error;
}

FrameError encodeLog(const Session& s, uint32_t chunk_bytes, Bytes* log) {
  log->clear();
  if (chunk_bytes == 0 || chunk_bytes > kChunkBytesMax) return frameError(FrameResult::ValueOutOfRange, 0);
  if (s.raw.size() != s.header.sample_count || s.trajectory.size() != trajectoryCount(s.header)) {
    return frameError(FrameResult::ValueOutOfRange, 0);
  }
  const VectorSource source(s);
  SessionEncoder encoder(s.header, source, static_cast<uint8_t>(chunk_bytes));
  if (s.has_signature) encoder.setSignature(&s.signature);
  const FrameError e = encoder.begin();
  if (!e.ok()) return e;
  log->reserve(encoder.streamBytes() + encoder.notificationCount() * 4);
  uint8_t value[kNotificationBytesMax];
  for (uint32_t k = 0; k < encoder.notificationCount(); ++k) {
    const size_t n = encoder.notification(k, value, sizeof value);
    if (n == 0) return frameError(FrameResult::BadField, k);
    appendRecord(log, value, n);
  }
  return frameOk();
}

FrameError encodeLegacyLog(const LegacyLog& l, Bytes* log) {
  log->clear();
  uint8_t frame[kLegacyFrameBytes];
  for (size_t i = 0; i < l.samples.size(); ++i) {
    const FrameError e = legacyFrameEncode(l.samples[i], frame);
    if (!e.ok()) return frameError(e.result, static_cast<uint32_t>(i));
    appendRecord(log, frame, sizeof frame);
  }
  return frameOk();
}

bool hexDecode(const std::string& hex, Bytes* out) {
  out->clear();
  if (hex.size() % 2 != 0) return false;
  out->resize(hex.size() / 2);
  for (size_t i = 0; i < out->size(); ++i) {
    const int hi = hexDigit(static_cast<unsigned char>(hex[2 * i]));
    const int lo = hexDigit(static_cast<unsigned char>(hex[2 * i + 1]));
    if (hi < 0 || lo < 0) {
      out->clear();
      return false;
    }
    (*out)[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return true;
}

std::string hexEncode(const Bytes& bytes) {
  static const char kHex[] = "0123456789abcdef";
  std::string out(bytes.size() * 2, '0');
  for (size_t i = 0; i < bytes.size(); ++i) {
    out[2 * i] = kHex[bytes[i] >> 4];
    out[2 * i + 1] = kHex[bytes[i] & 15];
  }
  return out;
}

std::string errorJson(FrameError e) {
  std::string out("{\"error\":\"");
  out.append(frameResultName(e.result));
  out.append("\",\"offset\":");
  appendUint(&out, e.offset);
  out.append(",\"ok\":false}");
  return out;
}

std::string testeeAnswer(const std::string& line) {
  std::string kind = "log";
  std::string text = line;
  const size_t colon = line.find(':');
  if (colon != std::string::npos) {
    kind = line.substr(0, colon);
    text = line.substr(colon + 1);
  }
  Bytes data;
  const bool known = kind == "log" || kind == "legacy" || kind == "status" || kind == "command" || kind == "verify" ||
                     kind == "throw_summary";
  if (!known || !hexDecode(text, &data)) return errorJson(frameError(FrameResult::BadHex, 0));
  if (kind == "verify") return verifyAnswer(data);

  if (kind == "log") {
    Session s;
    const FrameError e = decodeLog(data, &s);
    return e.ok() ? "{\"ok\":true,\"session\":" + sessionJson(s) + "}" : errorJson(e);
  }
  if (kind == "legacy") {
    LegacyLog l;
    const FrameError e = decodeLegacyLog(data, &l);
    return e.ok() ? "{\"ok\":true,\"session\":" + legacyJson(l) + "}" : errorJson(e);
  }
  if (kind == "status") {
    DeviceStatus st;
    const FrameError e = statusDecode(data.data(), data.size(), &st);
    return e.ok() ? "{\"ok\":true,\"status\":" + statusJson(st) + "}" : errorJson(e);
  }
  if (kind == "throw_summary") {
    ThrowSummary t;
    const FrameError e = throwSummaryDecode(data.data(), data.size(), &t);
    return e.ok() ? "{\"ok\":true,\"throw_summary\":" + throwSummaryJson(t) + "}" : errorJson(e);
  }
  ControlCommand c;
  const FrameError e = commandDecode(data.data(), data.size(), &c);
  return e.ok() ? "{\"command\":" + commandJson(c) + ",\"ok\":true}" : errorJson(e);
}

std::string testeeEncode(const std::string& line) {
  Json request;
  std::string why;
  if (!jsonParse(line, &request, &why) || request.kind != Json::Kind::Object) {
    return errorJson(frameError(FrameResult::BadField, 0));
  }
  const Json* sj = request.find("session");
  const Json* cb = request.find("chunk_bytes");
  if (sj == nullptr || sj->kind != Json::Kind::Object) return errorJson(frameError(FrameResult::BadField, 0));
  Bytes log;
  FrameError e = frameOk();
  if (sj->find("legacy") != nullptr) {
    LegacyLog l;
    e = legacyFromJson(*sj, &l, &why);
    if (e.ok()) e = encodeLegacyLog(l, &log);
  } else {
    Session s;
    e = sessionFromJson(*sj, &s, &why);
    if (!e.ok()) return errorJson(e);
    // Without chunk_bytes the session's own transport.chunk_bytes applies (as testee-py does).
    uint64_t chunk = s.chunk_bytes;
    if (cb != nullptr) {
      if (!cb->isInt()) return errorJson(frameError(FrameResult::BadField, 0));
      if (!cb->toUint64(kChunkBytesMax, &chunk) || chunk == 0) return errorJson(frameError(FrameResult::ValueOutOfRange, 0));
    } else if (sj->find("transport") == nullptr) {
      chunk = kChunkBytesMax;  // the default of testee-py's Transport
    }
    e = encodeLog(s, static_cast<uint32_t>(chunk), &log);
  }
  return e.ok() ? hexEncode(log) : errorJson(e);
}

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis
