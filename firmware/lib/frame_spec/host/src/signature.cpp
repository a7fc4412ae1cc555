#include "moladis/frame_spec/host/signature.h"

#include <string.h>

namespace moladis {
namespace frame_spec {
namespace host {
namespace {

std::string hexOf(const uint8_t* p, size_t n) { return hexEncode(Bytes(p, p + n)); }

FrameError fail(FrameResult r, std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return frameError(r, 0);
}

// A JSON string of exactly `n` bytes in hex; BadField when it is not hex, ValueOutOfRange
// when it is hex of another length.
FrameError hexField(const Json* v, const char* where, uint8_t* out, size_t n, std::string* why) {
  Bytes bytes;
  if (v == nullptr || v->kind != Json::Kind::String || !hexDecode(v->text, &bytes)) {
    return fail(FrameResult::BadField, why, std::string(where) + ": expected a hex string");
  }
  if (bytes.size() != n) {
    return fail(FrameResult::ValueOutOfRange, why,
                std::string(where) + ": expected " + std::to_string(n) + " bytes, got " + std::to_string(bytes.size()));
  }
  memcpy(out, bytes.data(), n);
  return frameOk();
}

FrameError keyId(const Json* v, const char* where, uint64_t min, uint32_t* out, std::string* why) {
  uint64_t id = 0;
  if (v == nullptr || !v->isInt()) return fail(FrameResult::BadField, why, std::string(where) + ": expected an integer");
  if (!v->toUint64(0xFFFFFFFFu, &id) || id < min) {
    return fail(FrameResult::ValueOutOfRange, why, std::string(where) + ": out of range");
  }
  *out = static_cast<uint32_t>(id);
  return frameOk();
}

}  // namespace

void appendSignatureJson(std::string* out, const Session& s) {
  if (!s.has_signature) return;
  out->append(",\"signature\":{\"hmac\":\"");
  out->append(hexOf(s.signature.hmac, kHmacBytes));
  out->append("\",\"key_id\":");
  appendUint(out, s.signature.key_id);
  out->push_back('}');
}

FrameError signatureFromJson(const Json& json, Session* s, std::string* why) {
  const Json* sj = json.find("signature");
  if (sj == nullptr) return frameOk();
  if (sj->kind != Json::Kind::Object) return fail(FrameResult::BadField, why, "session.signature: expected an object");
  FrameError e = hexField(sj->find("hmac"), "session.signature.hmac", s->signature.hmac, kHmacBytes, why);
  if (e.ok()) e = keyId(sj->find("key_id"), "session.signature.key_id", 1, &s->signature.key_id, why);
  if (!e.ok()) return e;
  s->has_signature = true;
  s->header.flags = static_cast<uint8_t>(s->header.flags | kFlagSigned);
  return frameOk();
}

std::string setSecretJson(const ControlCommand& c) {
  std::string out("\"key_id\":");
  appendUint(&out, c.key_id);
  out.append(",\"op\":\"set_secret\",\"secret\":\"");
  out.append(hexOf(c.secret, kDeviceSecretBytes));
  out.push_back('"');
  return out;
}

FrameError setSecretFromJson(const Json& json, ControlCommand* c, std::string* why) {
  FrameError e = keyId(json.find("key_id"), "command.key_id", 0, &c->key_id, why);
  if (e.ok()) e = hexField(json.find("secret"), "command.secret", c->secret, kDeviceSecretBytes, why);
  return e;
}

std::string verifyAnswer(const Bytes& data) {
  if (data.size() < kDeviceSecretBytes) return errorJson(frameError(FrameResult::BadLength, 0));
  const Bytes log(data.begin() + kDeviceSecretBytes, data.end());
  Session s;
  const FrameError e = decodeLog(log, &s);
  if (!e.ok()) return errorJson(e);
  const char* verdict = "absent";
  if (s.has_signature) {
    uint8_t mac[kHmacBytes];
    hmacSha256(data.data(), kDeviceSecretBytes, s.signed_message.data(), s.signed_message.size(), mac);
    verdict = hmacEqual(mac, s.signature.hmac) ? "valid" : "invalid";
  }
  return "{\"ok\":true,\"session\":" + sessionJson(s) + ",\"verdict\":\"" + verdict + "\"}";
}

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis
