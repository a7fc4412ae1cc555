// Commands written to the `control` characteristic (SPEC section 6).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/frame_result.h"
#include "moladis/frame_spec/signature.h"
#include "moladis/frame_spec/spec_constants.h"

namespace moladis {
namespace frame_spec {

// Values from spec_constants.h (spec.json "commands" and "vault.commands").
enum class CommandOp : uint8_t {
  StartCapture = spec::kOpStartCapture, StartTransfer = spec::kOpStartTransfer, Resend = spec::kOpResend,
  Ack = spec::kOpAck, SetTime = spec::kOpSetTime, Abort = spec::kOpAbort,
  SetSecret = spec::kOpSetSecret,  // signed captures (SPEC 13)
  SetMode = spec::kOpSetMode, DeleteThrow = spec::kOpDeleteThrow, ListHeld = spec::kOpListHeld,
};

constexpr uint16_t kOldestCapture = 0xFFFF;   // start_transfer capture_id: the oldest held
constexpr uint16_t kLastSeq = 0xFFFF;         // resend to_seq: up to the last notification
constexpr size_t kCommandBytesMax = spec::kCommandBytesMax;  // set_secret: op + u32 + 32 bytes

// Only the fields of `op` are meaningful (SPEC 6); the others are ignored by the encoder
// and zeroed by the decoder.
struct ControlCommand {
  CommandOp op;
  uint16_t capture_id;            // start_transfer, resend, ack
  uint16_t from_seq;              // resend
  uint16_t to_seq;                // resend, inclusive
  uint32_t crc32;                 // ack
  uint64_t unix_ms;               // set_time
  uint32_t key_id;                // set_secret (0 = forget the secret)
  uint8_t secret[kDeviceSecretBytes];  // set_secret
  uint8_t mode;                   // set_mode (DeviceMode of status.h)
  uint16_t throw_id;              // delete_throw
};

// "start_capture", ...; nullptr for an unknown op.
const char* commandOpName(uint8_t op);
bool commandOpFromName(const char* name, uint8_t* out);

// Length of the command with this op, body included; 0 for an unknown op.
size_t commandBytes(uint8_t op);

// Writes the command and returns its length; 0 for an unknown op or too small a buffer.
size_t commandEncode(const ControlCommand& command, uint8_t* out, size_t capacity);

// Errors: BadLength at 0 (empty, or wrong length for the op), UnknownCommand at 0.
FrameError commandDecode(const uint8_t* data, size_t len, ControlCommand* command);

}  // namespace frame_spec
}  // namespace moladis
