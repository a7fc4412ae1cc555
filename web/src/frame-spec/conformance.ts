/**
 * The answers of the conformance testee (SPEC §10), one input line to one output line.
 * testee.ts wires them to stdin/stdout.
 */

import { fromHex, toHex } from "./bytes.js";
import { canonicalJson, parseJson, type JsonValue } from "./canonical-json.js";
import { decodeCaptureLog, encodeCaptureLog } from "./capture-log.js";
import { commandToCanonical, legacyToCanonical, sessionFromCanonical, statusToCanonical, toCanonical } from "./canonical.js";
import { decodeCommand } from "./commands.js";
import { FrameError } from "./errors.js";
import { decodeLegacyLog } from "./legacy.js";
import { verifySignature, DEVICE_SECRET_BYTES } from "./signature.js";
import { decodeStatus } from "./status.js";
import { decodeThrowSummary } from "./throw-summary.js";

const KINDS: Record<string, (bytes: Uint8Array) => JsonValue> = {
  log: (b) => ({ ok: true, session: toCanonical(decodeCaptureLog(b)) }),
  legacy: (b) => ({ ok: true, session: legacyToCanonical(decodeLegacyLog(b)) }),
  status: (b) => ({ ok: true, status: statusToCanonical(decodeStatus(b)) }),
  command: (b) => ({ ok: true, command: commandToCanonical(decodeCommand(b)) }),
  // SPEC §13.5: the 32-byte secret, then a capture log.
  verify: (b) => {
    if (b.length < DEVICE_SECRET_BYTES) {
      throw new FrameError("bad_length", 0, `verify: expected a ${DEVICE_SECRET_BYTES}-byte secret first, got ${b.length} bytes`);
    }
    const session = decodeCaptureLog(b.subarray(DEVICE_SECRET_BYTES));
    return { ok: true, session: toCanonical(session), verdict: verifySignature(session, b.subarray(0, DEVICE_SECRET_BYTES)) };
  },
  throw_summary: (b) => ({ ok: true, throw_summary: { ...decodeThrowSummary(b) } }),
};

function failure(code: string, offset: number): string {
  return canonicalJson({ error: code, offset, ok: false });
}

export function answerDecode(line: string): string {
  const colon = line.indexOf(":");
  const kind = colon < 0 ? "log" : line.slice(0, colon);
  const decode = Object.hasOwn(KINDS, kind) ? KINDS[kind] : undefined;
  const bytes = fromHex(colon < 0 ? line : line.slice(colon + 1));
  if (decode === undefined || bytes === null) return failure("bad_hex", 0);
  try {
    return canonicalJson(decode(bytes));
  } catch (e) {
    if (e instanceof FrameError) return failure(e.code, e.offset);
    // Not a FrameError is a codec bug: answer something no other testee will match.
    process.stderr.write(`testee-ts: internal error on ${line.slice(0, 80)}: ${String(e)}\n`);
    return failure("internal_error", 0);
  }
}

export function answerEncode(line: string): string {
  try {
    const input = parseJson(line);
    if (typeof input !== "object" || input === null || Array.isArray(input)) {
      throw new FrameError("bad_field", 0, 'expected {"session":...,"chunk_bytes":N}');
    }
    const chunk = input.chunk_bytes;
    if (chunk !== undefined && typeof chunk !== "number") {
      throw new FrameError("bad_field", 0, "chunk_bytes must be an integer");
    }
    return toHex(encodeCaptureLog(sessionFromCanonical(input.session ?? null), chunk));
  } catch (e) {
    if (e instanceof FrameError) return failure(e.code, e.offset);
    process.stderr.write(`testee-ts: internal error in --encode: ${String(e)}\n`);
    return failure("internal_error", 0);
  }
}
