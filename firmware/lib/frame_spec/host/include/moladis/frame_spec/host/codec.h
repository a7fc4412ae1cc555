// Host-side convenience over the device codec: whole sessions in std::vector, their
// canonical JSON (SPEC section 9) and back, hex. Used by the testee and the tests.
#pragma once

#include <stdint.h>

#include <string>
#include <vector>

#include "moladis/frame_spec/frame_spec.h"
#include "moladis/frame_spec/host/json.h"

namespace moladis {
namespace frame_spec {
namespace host {

using Bytes = std::vector<uint8_t>;

struct Session {
  SessionHeader header{};
  std::vector<RawSample> raw;
  std::vector<TrajectorySample> trajectory;
  // High-g add-on (header.hasHighG()): samples, and each HighGSamples frame's t_first_us.
  std::vector<HighGSample> highg;
  std::vector<int32_t> highg_frame_t_us;
  SessionEnd end{};
  // Signed captures (SPEC 13): the Signature, and (decoded sessions) the bytes its HMAC covers.
  bool has_signature = false;
  Signature signature{};
  Bytes signed_message;
  uint32_t chunk_bytes = 0;
  uint32_t notifications = 0;
};

struct LegacyLog {
  std::vector<LegacySample> samples;
  uint32_t notifications = 0;
};

// Decoders: all-or-nothing (the output is cleared on error). Not thread-safe: decodeLog
// shares one 256 KiB seq table.
FrameError decodeLog(const Bytes& log, Session* session);
FrameError decodeLegacyLog(const Bytes& log, LegacyLog* legacy);

// Canonical JSON objects (the "session" / "status" / "command" values of SPEC section 10).
std::string sessionJson(const Session& session);
std::string legacyJson(const LegacyLog& legacy);
std::string statusJson(const DeviceStatus& status);
std::string commandJson(const ControlCommand& command);
// Canonical JSON of a throw summary (SPEC 7.1): keys in code-point order (vault_json.cpp).
std::string throwSummaryJson(const ThrowSummary& summary);

// From canonical JSON back to values, as an encoder sees them. Errors: BadField (a key
// missing or of the wrong JSON type), ValueOutOfRange (anything the wire cannot carry or a
// decoder would refuse: a number that does not fit its field, an unknown name, spec_version
// other than 1 or 2, raw/trajectory/high-g lengths that disagree with the header), UnknownCommand for a
// command op. `why` says which. The same codes as the Python encoder (testee-py --encode).
FrameError sessionFromJson(const Json& json, Session* session, std::string* why);
FrameError legacyFromJson(const Json& json, LegacyLog* legacy, std::string* why);
FrameError statusFromJson(const Json& json, DeviceStatus* status, std::string* why);
FrameError commandFromJson(const Json& json, ControlCommand* command, std::string* why);

// The canonical capture log of a session (SPEC section 9) cut into chunk_bytes chunks.
FrameError encodeLog(const Session& session, uint32_t chunk_bytes, Bytes* log);
FrameError encodeLegacyLog(const LegacyLog& legacy, Bytes* log);

// Hex per SPEC 10: an even number of [0-9a-fA-F], nothing else.
bool hexDecode(const std::string& hex, Bytes* out);
std::string hexEncode(const Bytes& bytes);

std::string errorJson(FrameError error);

// One testee answer (SPEC 10) for a line without its '\n'.
std::string testeeAnswer(const std::string& line);
// --encode mode: `{"session":S,"chunk_bytes":N}` -> the hex log, or an error JSON line;
// without chunk_bytes, the session's transport.chunk_bytes.
std::string testeeEncode(const std::string& line);

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis
