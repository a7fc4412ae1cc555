/**
 * Signed captures (SPEC §13): the Signature frame, the bytes its HMAC covers, `set_secret`,
 * signing and checking. The codec holds no key; the coach's page makes one per device
 * (`generateDeviceSecret`), the server keeps it, and the device signs with it.
 * HMAC-SHA256 is @noble/hashes' (audited, synchronous, so the testee and the decoder stay sync;
 * WebCrypto's is async only).
 */

import { hmac } from "@noble/hashes/hmac.js";
import { sha256 } from "@noble/hashes/sha2.js";
import { ByteWriter, fromHex, toHex } from "./bytes.js";
import { FrameError } from "./errors.js";
import * as S from "./spec-constants.js";

// Signed captures' constants, generated from spec.json "signed_captures" (spec-constants.ts).
export const SIGNATURE_FRAME_TYPE = S.SIGNATURE_FRAME_TYPE;
export const SIGNATURE_BODY_BYTES = S.SIGNATURE_BODY_BYTES; // u32 key_id + 32-byte HMAC-SHA256
export const DEVICE_SECRET_BYTES = S.SECRET_BYTES;
export const HMAC_BYTES = S.HMAC_BYTES;
export const SET_SECRET_OP = S.COMMANDS.set_secret.op;
export const FLAG_SIGNED = S.FLAG_SIGNED; // SessionHeader flags bit 1

export interface Signature {
  key_id: number;
  /** 64 lowercase hex digits. */
  hmac: string;
}

export type Verdict = "valid" | "invalid" | "absent";

export function hmacSha256(secret: Uint8Array, message: Uint8Array): Uint8Array {
  if (secret.length !== DEVICE_SECRET_BYTES) {
    throw new FrameError("value_out_of_range", 0, `device secret: expected ${DEVICE_SECRET_BYTES} bytes, got ${secret.length}`);
  }
  return hmac(sha256, secret, message);
}

/** Reads a Signature body whose frame type is already known (SPEC §5.1 step 5.6). */
export function readSignature(body: Uint8Array, fail: (code: "bad_length" | "bad_field", message: string) => never): Signature {
  if (body.length !== SIGNATURE_BODY_BYTES) {
    fail("bad_length", `Signature body must be ${SIGNATURE_BODY_BYTES} bytes, got ${body.length}`);
  }
  const keyId = new DataView(body.buffer, body.byteOffset, body.length).getUint32(0, true);
  if (keyId === 0) fail("bad_field", "Signature key_id must be 1..4294967295, got 0 (0 names no key)");
  return { key_id: keyId, hmac: toHex(body.subarray(4, 4 + HMAC_BYTES)) };
}

/** Appends the Signature frame (type, len, key_id, hmac). */
export function writeSignatureFrame(w: ByteWriter, sig: Signature): void {
  const mac = typeof sig.hmac === "string" ? fromHex(sig.hmac) : null;
  if (mac === null || mac.length !== HMAC_BYTES) {
    throw new FrameError("value_out_of_range", 0, `signature hmac: expected ${HMAC_BYTES * 2} hex digits, got ${String(sig.hmac)}`);
  }
  if (!Number.isInteger(sig.key_id) || sig.key_id < 1 || sig.key_id > 0xffffffff) {
    throw new FrameError("value_out_of_range", 0, `signature key_id: expected 1..4294967295, got ${String(sig.key_id)}`);
  }
  w.put("u8", "frame type", SIGNATURE_FRAME_TYPE);
  w.put("u16", "frame len", SIGNATURE_BODY_BYTES);
  w.put("u32", "signature key_id", sig.key_id);
  for (const b of mac) w.put("u8", "signature hmac", b);
}

/** Whether a decoded session's Signature matches `secret` (SPEC §13.4). */
export function verifySignature(
  session: { signature?: Signature; signedMessage?: Uint8Array },
  secret: Uint8Array,
): Verdict {
  if (session.signature === undefined) return "absent";
  if (session.signedMessage === undefined) throw new Error("verifySignature needs a decoded session (its signedMessage)");
  const expected = hmacSha256(secret, session.signedMessage);
  const got = fromHex(session.signature.hmac);
  if (got === null || got.length !== expected.length) return "invalid";
  let diff = 0;
  for (let k = 0; k < expected.length; k++) diff |= expected[k]! ^ got[k]!;
  return diff === 0 ? "valid" : "invalid";
}

/** 32 random bytes from the platform's CSPRNG, for `set_secret` and the server's key store. */
export function generateDeviceSecret(): Uint8Array {
  const out = new Uint8Array(DEVICE_SECRET_BYTES);
  globalThis.crypto.getRandomValues(out);
  return out;
}
