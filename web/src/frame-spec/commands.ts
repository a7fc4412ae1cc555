/** Control commands written to the `control` characteristic (SPEC §6). */

import { ByteWriter, describe, fromHex, toHex, view } from "./bytes.js";
import { FrameError } from "./errors.js";
import { COMMAND_BODY_BYTES, COMMAND_OPS, type CommandName } from "./gatt.js";
import { DEVICE_SECRET_BYTES } from "./signature.js";
import type { Command } from "./types.js";

const NAMES = new Map<number, CommandName>(
  Object.entries(COMMAND_OPS).map(([name, op]) => [op, name as CommandName]),
);

/**
 * Decodes a command. An empty value has no op and is `bad_length` (no op has length 0);
 * an unknown op is `unknown_command`; a known op with the wrong length is `bad_length`.
 */
export function decodeCommand(value: Uint8Array): Command {
  if (value.length === 0) throw new FrameError("bad_length", 0, "command is empty, expected an op byte");
  const name = NAMES.get(value[0]!);
  if (name === undefined) {
    const known = [...NAMES.keys()].map((op) => `0x${op.toString(16).padStart(2, "0")}`).join(", ");
    throw new FrameError("unknown_command", 0, `command op must be one of ${known}, got 0x${value[0]!.toString(16).padStart(2, "0")}`);
  }
  const expected = 1 + COMMAND_BODY_BYTES[name];
  if (value.length !== expected) {
    throw new FrameError("bad_length", 0, `${name} must be ${expected} bytes, got ${value.length}`);
  }
  const dv = view(value);
  switch (name) {
    case "start_capture":
    case "abort":
    case "list_held":
      return { op: name };
    case "set_mode":
      return { op: name, mode: dv.getUint8(1) };
    case "delete_throw":
      return { op: name, throw_id: dv.getUint16(1, true) };
    case "start_transfer":
      return { op: name, capture_id: dv.getUint16(1, true) };
    case "resend":
      return { op: name, capture_id: dv.getUint16(1, true), from_seq: dv.getUint16(3, true), to_seq: dv.getUint16(5, true) };
    case "ack":
      return { op: name, capture_id: dv.getUint16(1, true), crc32: dv.getUint32(3, true) };
    case "set_time":
      return { op: name, unix_ms: dv.getBigUint64(1, true) };
    case "set_secret":
      return { op: name, key_id: dv.getUint32(1, true), secret: toHex(value.subarray(5, 5 + DEVICE_SECRET_BYTES)) };
  }
}

/** Encodes a command for `control.writeValueWithResponse`. */
export function encodeCommand(cmd: Command): Uint8Array {
  const op = COMMAND_OPS[cmd.op];
  if (!Object.hasOwn(COMMAND_OPS, cmd.op) || op === undefined) {
    throw new FrameError("value_out_of_range", 0, `op: expected one of ${Object.keys(COMMAND_OPS).join(", ")}, got ${describe(cmd.op)}`);
  }
  const w = new ByteWriter();
  w.put("u8", "op", op);
  switch (cmd.op) {
    case "start_capture":
    case "abort":
    case "list_held":
      break;
    case "set_mode":
      w.put("u8", "mode", cmd.mode);
      break;
    case "delete_throw":
      w.put("u16", "throw_id", cmd.throw_id);
      break;
    case "start_transfer":
      w.put("u16", "capture_id", cmd.capture_id);
      break;
    case "resend":
      w.put("u16", "capture_id", cmd.capture_id);
      w.put("u16", "from_seq", cmd.from_seq);
      w.put("u16", "to_seq", cmd.to_seq);
      break;
    case "ack":
      w.put("u16", "capture_id", cmd.capture_id);
      w.put("u32", "crc32", cmd.crc32);
      break;
    case "set_time":
      w.putU64("unix_ms", cmd.unix_ms);
      break;
    case "set_secret": {
      w.put("u32", "key_id", cmd.key_id);
      const secret = typeof cmd.secret === "string" ? fromHex(cmd.secret) : null;
      if (secret === null || secret.length !== DEVICE_SECRET_BYTES) {
        throw new FrameError("value_out_of_range", 0, `set_secret secret: expected ${DEVICE_SECRET_BYTES * 2} hex digits, got ${describe(cmd.secret)}`);
      }
      for (const b of secret) w.put("u8", "secret", b);
      break;
    }
  }
  return w.bytes();
}
