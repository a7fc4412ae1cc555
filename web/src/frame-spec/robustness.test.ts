/**
 * Seeded random input: every decoder either returns or throws a FrameError with an offset
 * inside the input, never anything else, and never hangs (the per-test timeout is the hang
 * guard, not a speed target). Decoded sessions survive an encode/decode round trip.
 */

import { readFileSync } from "node:fs";
import { resolve } from "node:path";
import { describe, expect, it } from "vitest";

import { fromHex } from "./bytes.js";
import { decodeCaptureLog, encodeCaptureLog } from "./capture-log.js";
import { answerEncode } from "./conformance.js";
import { sessionToCanonicalJson } from "./canonical.js";
import { decodeCommand } from "./commands.js";
import { FrameError } from "./errors.js";
import { decodeLegacyLog } from "./legacy.js";
import { Reassembler } from "./reassembler.js";
import { decodeStatus } from "./status.js";
import { SPEC_DIR, randInt, recordsOf, logOf, rng } from "./test-support.js";

const TIMEOUT_MS = 60_000;

function validLogs(): Uint8Array[] {
  const dir = resolve(SPEC_DIR, "vectors");
  const index = JSON.parse(readFileSync(resolve(dir, "index.json"), "utf8")) as { vectors: string[] };
  return index.vectors
    .map((n) => JSON.parse(readFileSync(resolve(dir, `${n}.json`), "utf8")) as { kind: string; hex: string; expect: { ok: boolean } })
    .filter((v) => v.kind === "log" && v.expect.ok)
    .map((v) => fromHex(v.hex)!);
}

function mutate(next: () => number, log: Uint8Array, others: Uint8Array[]): Uint8Array {
  const out = log.slice();
  switch (randInt(next, 0, 4)) {
    case 0: // bit flips
      for (let k = randInt(next, 1, 3); k > 0 && out.length > 0; k--) out[randInt(next, 0, out.length - 1)]! ^= 1 << randInt(next, 0, 7);
      return out;
    case 1: // truncation
      return out.slice(0, randInt(next, 0, out.length));
    case 2: {
      // splice with another log
      const other = others[randInt(next, 0, others.length - 1)]!;
      return Uint8Array.from([...out.slice(0, randInt(next, 0, out.length)), ...other.slice(randInt(next, 0, other.length))]);
    }
    case 3: {
      // reordered, dropped or repeated notifications
      const records = recordsOf(log);
      const i = randInt(next, 0, records.length - 1);
      const j = randInt(next, 0, records.length - 1);
      const op = randInt(next, 0, 2);
      if (op === 0) [records[i], records[j]] = [records[j]!, records[i]!];
      else if (op === 1) records.splice(i, 1);
      else records.splice(j, 0, records[i]!);
      return logOf(records);
    }
    default: // random bytes
      return Uint8Array.from({ length: randInt(next, 0, 64) }, () => randInt(next, 0, 255));
  }
}

function outcome(decode: () => unknown, length: number): "ok" | "error" {
  try {
    decode();
    return "ok";
  } catch (e) {
    if (!(e instanceof FrameError)) throw new Error(`not a FrameError: ${String(e)}`, { cause: e });
    expect(e.offset).toBeGreaterThanOrEqual(0);
    expect(e.offset).toBeLessThanOrEqual(length);
    return "error";
  }
}

describe("robustness (seeded)", () => {
  const logs = validLogs();

  it("mutated capture logs: only FrameError; decoded ones round-trip", () => {
    expect(logs.length).toBeGreaterThan(10);
    const next = rng(20261213);
    const seen = { ok: 0, error: 0 };
    for (let n = 0; n < 4000; n++) {
      const input = mutate(next, logs[randInt(next, 0, logs.length - 1)]!, logs);
      let session: ReturnType<typeof decodeCaptureLog> | undefined;
      seen[outcome(() => (session = decodeCaptureLog(input)), input.length)]++;
      if (session !== undefined) {
        const again = decodeCaptureLog(encodeCaptureLog(session));
        expect({ ...again, transport: undefined }).toEqual({ ...session, transport: undefined });
      }
      // The live reassembler gets the same records and must not throw either.
      const r = new Reassembler();
      for (let o = 0; o + 2 <= input.length; ) {
        const L = input[o]! | (input[o + 1]! << 8);
        r.push(input.subarray(o + 2, Math.min(input.length, o + 2 + L)));
        o += 2 + L;
      }
      r.missingRanges();
      r.isComplete();
    }
    // Both outcomes occur, so the mutations exercise the decoder rather than only its first check.
    expect(seen.ok).toBeGreaterThan(0);
    expect(seen.error).toBeGreaterThan(1000);
  }, TIMEOUT_MS);

  it("random bytes to the legacy, status and command decoders: only FrameError", () => {
    const next = rng(7);
    const legacyChars = Uint8Array.from(" -.0123456789x\n", (c) => c.charCodeAt(0));
    for (let n = 0; n < 3000; n++) {
      const status = Uint8Array.from({ length: randInt(next, 12, 15) }, () => randInt(next, 0, 255));
      outcome(() => decodeStatus(status), status.length);
      const cmd = Uint8Array.from({ length: randInt(next, 0, 10) }, () => randInt(next, 0, 8));
      outcome(() => decodeCommand(cmd), cmd.length);
      const records = Array.from({ length: randInt(next, 0, 3) }, () =>
        Uint8Array.from({ length: next() < 0.9 ? 20 : randInt(next, 0, 25) }, () => legacyChars[randInt(next, 0, legacyChars.length - 1)]!),
      );
      const legacy = logOf(records);
      outcome(() => decodeLegacyLog(legacy), legacy.length);
    }
  }, TIMEOUT_MS);

  it("mutated canonical JSON to --encode: an error line or hex, never an exception", () => {
    const next = rng(99);
    const texts = logs.slice(0, 8).map((log) => sessionToCanonicalJson(decodeCaptureLog(log)));
    const alphabet = '{}[],:"-0123456789eE.truefalsnl \\u';
    let errors = 0;
    for (let n = 0; n < 2000; n++) {
      const text = texts[randInt(next, 0, texts.length - 1)]!.split("");
      for (let k = randInt(next, 1, 4); k > 0; k--) {
        text[randInt(next, 0, text.length - 1)] = alphabet[randInt(next, 0, alphabet.length - 1)]!;
      }
      const answer = answerEncode(`{"session":${text.join("")}}`);
      expect(answer).not.toContain("internal_error");
      if (answer.startsWith("{")) errors++;
      else expect(answer).toMatch(/^[0-9a-f]+$/);
    }
    expect(errors).toBeGreaterThan(100);
  }, TIMEOUT_MS);
});
