#include "moladis/frame_spec/control_command.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {
namespace {

struct OpInfo {
  const char* name;
  uint8_t bytes;  // op byte included
};

// Indexed by op - 1 (SPEC 6, spec.json "commands").
constexpr OpInfo kOps[] = {
    {"start_capture", 1}, {"start_transfer", 3}, {"resend", 7}, {"ack", 7}, {"set_time", 9}, {"abort", 1},
};
constexpr uint8_t kOpCount = sizeof(kOps) / sizeof(kOps[0]);
// Signed captures (SPEC 13): op 0x10, outside the table's run.
constexpr OpInfo kSetSecret = {"set_secret", static_cast<uint8_t>(kCommandBytesMax)};

const OpInfo* opInfo(uint8_t op) {
  if (op >= 1 && op <= kOpCount) return &kOps[op - 1];
  return op == kSetSecretOp ? &kSetSecret : nullptr;
}

}  // namespace

const char* commandOpName(uint8_t op) { return opInfo(op) ? opInfo(op)->name : nullptr; }

bool commandOpFromName(const char* name, uint8_t* out) {
  for (uint8_t i = 0; i < kOpCount; ++i) {
    if (strcmp(kOps[i].name, name) == 0) {
      *out = static_cast<uint8_t>(i + 1);
      return true;
    }
  }
  if (strcmp(kSetSecret.name, name) == 0) {
    *out = kSetSecretOp;
    return true;
  }
  return false;
}

size_t commandBytes(uint8_t op) { return opInfo(op) ? opInfo(op)->bytes : 0; }

size_t commandEncode(const ControlCommand& c, uint8_t* out, size_t capacity) {
  const uint8_t op = static_cast<uint8_t>(c.op);
  const size_t len = commandBytes(op);
  if (len == 0 || capacity < len) return 0;
  out[0] = op;
  switch (c.op) {
    case CommandOp::StartTransfer: writeU16(out + 1, c.capture_id); break;
    case CommandOp::Resend:
      writeU16(out + 1, c.capture_id);
      writeU16(out + 3, c.from_seq);
      writeU16(out + 5, c.to_seq);
      break;
    case CommandOp::Ack:
      writeU16(out + 1, c.capture_id);
      writeU32(out + 3, c.crc32);
      break;
    case CommandOp::SetTime: writeU64(out + 1, c.unix_ms); break;
    case CommandOp::SetSecret:
      writeU32(out + 1, c.key_id);
      memcpy(out + 5, c.secret, kDeviceSecretBytes);
      break;
    case CommandOp::StartCapture:
    case CommandOp::Abort: break;
  }
  return len;
}

FrameError commandDecode(const uint8_t* data, size_t len, ControlCommand* c) {
  // An empty write has no op to be unknown; it is a command of the wrong length.
  if (len == 0) return frameError(FrameResult::BadLength, 0);
  const size_t expected = commandBytes(data[0]);
  if (expected == 0) return frameError(FrameResult::UnknownCommand, 0);
  if (len != expected) return frameError(FrameResult::BadLength, 0);
  memset(c, 0, sizeof *c);
  c->op = static_cast<CommandOp>(data[0]);
  switch (c->op) {
    case CommandOp::StartTransfer: c->capture_id = readU16(data + 1); break;
    case CommandOp::Resend:
      c->capture_id = readU16(data + 1);
      c->from_seq = readU16(data + 3);
      c->to_seq = readU16(data + 5);
      break;
    case CommandOp::Ack:
      c->capture_id = readU16(data + 1);
      c->crc32 = readU32(data + 3);
      break;
    case CommandOp::SetTime: c->unix_ms = readU64(data + 1); break;
    case CommandOp::SetSecret:
      c->key_id = readU32(data + 1);
      memcpy(c->secret, data + 5, kDeviceSecretBytes);
      break;
    case CommandOp::StartCapture:
    case CommandOp::Abort: break;
  }
  return frameOk();
}

}  // namespace frame_spec
}  // namespace moladis
