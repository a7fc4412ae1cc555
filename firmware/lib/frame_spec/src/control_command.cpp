#include "moladis/frame_spec/control_command.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {
namespace {

// The generated table (spec.json "commands" and every section's "commands"), sorted by op.
const spec::CommandInfo* find(uint8_t op) {
  for (const spec::CommandInfo& c : spec::kCommands) {
    if (c.op == op) return &c;
  }
  return nullptr;
}

}  // namespace

const char* commandOpName(uint8_t op) {
  const spec::CommandInfo* c = find(op);
  return c ? c->name : nullptr;
}

bool commandOpFromName(const char* name, uint8_t* out) {
  for (const spec::CommandInfo& c : spec::kCommands) {
    if (strcmp(c.name, name) == 0) {
      *out = c.op;
      return true;
    }
  }
  return false;
}

size_t commandBytes(uint8_t op) {
  const spec::CommandInfo* c = find(op);
  return c ? c->bytes : 0;
}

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
    case CommandOp::SetMode: out[1] = c.mode; break;
    case CommandOp::DeleteThrow: writeU16(out + 1, c.throw_id); break;
    case CommandOp::StartCapture:
    case CommandOp::Abort:
    case CommandOp::ListHeld: break;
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
    case CommandOp::SetMode: c->mode = data[1]; break;
    case CommandOp::DeleteThrow: c->throw_id = readU16(data + 1); break;
    case CommandOp::StartCapture:
    case CommandOp::Abort:
    case CommandOp::ListHeld: break;
  }
  return frameOk();
}

}  // namespace frame_spec
}  // namespace moladis
