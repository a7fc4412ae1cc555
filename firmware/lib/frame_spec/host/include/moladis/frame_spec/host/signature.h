// Host side of signed captures (SPEC 13): the canonical JSON of a Signature and of
// set_secret, and the testee's `verify:` answer. codec.cpp calls these at the few points
// where a signed capture differs.
#pragma once

#include <string>

#include "moladis/frame_spec/host/codec.h"

namespace moladis {
namespace frame_spec {
namespace host {

// `,"signature":{"hmac":"..","key_id":N}` when the session is signed, else nothing.
void appendSignatureJson(std::string* out, const Session& session);
// Reads the optional top-level "signature" (and sets header flags bit 1 when present).
// Errors: BadField (wrong JSON types, hmac not hex), ValueOutOfRange (key_id 0 or above
// u32, hmac not 32 bytes), as testee-py --encode.
FrameError signatureFromJson(const Json& session_json, Session* session, std::string* why);

// set_secret's canonical members after `{` ("key_id":N,"op":"set_secret","secret":"hex").
std::string setSecretJson(const ControlCommand& command);
FrameError setSecretFromJson(const Json& json, ControlCommand* command, std::string* why);

// `verify:` (SPEC 13.5): 32-byte secret, then a capture log.
std::string verifyAnswer(const Bytes& data);

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis
