/**
 * Signed captures (SPEC §13): constants against spec.json, HMAC-SHA256 against RFC 4231's
 * published values, signing through the canonical encoder and checking what the decoder
 * hands back, and the stream length the transfer uses to ask for a lost last notification.
 */

import { describe, expect, it } from "vitest";

import { fromHex, toHex } from "./bytes.js";
import { decodeCaptureLog, encodeCaptureLog } from "./capture-log.js";
import { decodeCommand, encodeCommand } from "./commands.js";
import { canonicalStreamBytes, encodeSessionStream, readHeaderBody } from "./frame-codec.js";
import {
  DEVICE_SECRET_BYTES,
  FLAG_SIGNED,
  HMAC_BYTES,
  SET_SECRET_OP,
  SIGNATURE_BODY_BYTES,
  SIGNATURE_FRAME_TYPE,
  generateDeviceSecret,
  hmacSha256,
  verifySignature,
} from "./signature.js";
import { makeSession, readSpecJson } from "./test-support.js";

const TEST_SECRET = Uint8Array.from({ length: 32 }, (_, i) => i);
const ascii = (s: string) => new TextEncoder().encode(s);

function signedSession(secret: Uint8Array, keyId: number) {
  const s = makeSession({ sampleCount: 40, trajStride: 4 });
  // What a device does: the HMAC covers everything before the Signature frame.
  const placeholder = { ...s, signature: { key_id: keyId, hmac: "00".repeat(HMAC_BYTES) } };
  const stream = encodeSessionStream(placeholder);
  const signedBytes = stream.length - 3 - SIGNATURE_BODY_BYTES - 15;
  return { ...s, signature: { key_id: keyId, hmac: toHex(hmacSha256(secret, stream.subarray(0, signedBytes))) }, transport: { chunk_bytes: 18, notifications: 0 } };
}

describe("signed captures (SPEC §13)", () => {
  it("constants match spec.json signed_captures", () => {
    const spec = readSpecJson() as any;
    const sc = spec.signed_captures;
    expect(SIGNATURE_FRAME_TYPE).toBe(sc.frame_type);
    expect(SIGNATURE_BODY_BYTES).toBe(sc.signature.body_bytes);
    expect(HMAC_BYTES).toBe(sc.hmac_bytes);
    expect(DEVICE_SECRET_BYTES).toBe(sc.secret_bytes);
    expect(SET_SECRET_OP).toBe(sc.commands.set_secret.op);
    expect(FLAG_SIGNED).toBe(spec.session_header.flags.signed);
  });

  it("HMAC-SHA256 of a 32-byte secret gives what Python's hmac (OpenSSL) gives", () => {
    // hmacSha256 takes the device's 32-byte secrets only (RFC 4231's keys are 4..131 bytes;
    // firmware's signature_test.cpp checks all of them), so a key that is not 32 bytes is refused.
    expect(() => hmacSha256(ascii("Jefe"), ascii("x"))).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
    const key = new Uint8Array(32).fill(0xaa);
    // python -c "import hmac,hashlib; print(hmac.new(b'\xaa'*32, b'\xdd'*50, hashlib.sha256).hexdigest())"
    expect(toHex(hmacSha256(key, new Uint8Array(50).fill(0xdd)))).toBe(
      "cdcb1220d1ecccea91e53aba3092f962e549fe6ce9ed7fdc43191fbde45c30b0",
    );
  });

  it("a signed capture decodes with its signature and verifies with its secret only", () => {
    const s = signedSession(TEST_SECRET, 77);
    const log = encodeCaptureLog(s, 18);
    const d = decodeCaptureLog(log);
    expect(d.signature).toEqual(s.signature);
    expect(verifySignature(d, TEST_SECRET)).toBe("valid");
    const other = TEST_SECRET.slice();
    other[31] = other[31]! ^ 1;
    expect(verifySignature(d, other)).toBe("invalid");
    const unsigned = decodeCaptureLog(encodeCaptureLog({ ...makeSession({ sampleCount: 4 }), transport: { chunk_bytes: 242 } }));
    expect(verifySignature(unsigned, TEST_SECRET)).toBe("absent");
    expect(encodeCaptureLog(d, 18)).toEqual(log);
  });

  it("the header alone gives a signed stream's length (the transfer asks for a lost last notification by it)", () => {
    const s = signedSession(TEST_SECRET, 1);
    const stream = encodeSessionStream(s);
    const header = readHeaderBody(stream.subarray(3, 3 + 138));
    expect(typeof header).toBe("object");
    expect(canonicalStreamBytes(header as any)).toBe(stream.length);
  });

  it("set_secret round-trips and refuses a short secret", () => {
    const secret = toHex(generateDeviceSecret());
    const bytes = encodeCommand({ op: "set_secret", key_id: 9, secret });
    expect(bytes.length).toBe(37);
    expect(decodeCommand(bytes)).toEqual({ op: "set_secret", key_id: 9, secret });
    expect(() => encodeCommand({ op: "set_secret", key_id: 9, secret: "00" })).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });

  it("device secrets are 32 fresh random bytes", () => {
    const a = generateDeviceSecret();
    const b = generateDeviceSecret();
    expect(a.length).toBe(32);
    expect(toHex(a)).not.toBe(toHex(b));
    expect(fromHex(toHex(a))).toEqual(a);
  });
});
