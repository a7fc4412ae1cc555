/**
 * One case per vector in shared/frame_spec/vectors/index.json, decoded and compared with the
 * vector's expect_line as a string; round-trip vectors are also encoded back to their hex.
 * A name in the index without its file fails (never skips).
 */

import { existsSync, readFileSync } from "node:fs";
import { resolve } from "node:path";
import { describe, expect, it } from "vitest";

import { fromHex, toHex } from "./bytes.js";
import { parseJson, type JsonValue } from "./canonical-json.js";
import { encodeCaptureLog } from "./capture-log.js";
import { commandFromCanonical, legacyFromCanonical, sessionFromCanonical, statusFromCanonical } from "./canonical.js";
import { encodeCommand } from "./commands.js";
import { answerDecode } from "./conformance.js";
import { encodeLegacyLog } from "./legacy.js";
import { encodeStatus } from "./status.js";
import { encodeThrowSummary } from "./throw-summary.js";
import { SPEC_DIR } from "./test-support.js";

const VECTORS = resolve(SPEC_DIR, "vectors");

interface Vector {
  name: string;
  kind: "log" | "legacy" | "status" | "command" | "throw_summary";
  roundtrip: boolean;
  hex: string;
  expect_line: string;
}

const index = JSON.parse(readFileSync(resolve(VECTORS, "index.json"), "utf8")) as {
  valid: number;
  invalid: number;
  vectors: string[];
};

function load(name: string): Vector {
  const path = resolve(VECTORS, `${name}.json`);
  if (!existsSync(path)) throw new Error(`vector file missing: ${path}`);
  return JSON.parse(readFileSync(path, "utf8")) as Vector;
}

function encode(v: Vector): Uint8Array {
  // parseJson, not JSON.parse: u64 values beyond 2^53 must stay exact.
  const expected = parseJson(v.expect_line) as { [k: string]: JsonValue };
  switch (v.kind) {
    case "log":
      return encodeCaptureLog(sessionFromCanonical(expected.session!));
    case "legacy":
      return encodeLegacyLog(legacyFromCanonical(expected.session!).legacy);
    case "status":
      return encodeStatus(statusFromCanonical(expected.status!));
    case "command":
      return encodeCommand(commandFromCanonical(expected.command!));
    case "throw_summary": {
      const t = expected.throw_summary as { [k: string]: JsonValue };
      return encodeThrowSummary({
        summary_version: Number(t.summary_version),
        throw_id: Number(t.throw_id),
        detected: t.detected === true,
        has_interval: t.has_interval === true,
        release_unix_ms: BigInt(t.release_unix_ms as number | bigint),
        peak_speed_cmps: Number(t.peak_speed_cmps),
        peak_speed_low_cmps: Number(t.peak_speed_low_cmps),
        peak_speed_high_cmps: Number(t.peak_speed_high_cmps),
        sample_count: Number(t.sample_count),
      });
    }
  }
  throw new Error(`expected a known vector kind, got ${v.kind}`);
}

describe("vector index", () => {
  it("has at least 25 valid and 12 invalid vectors, counted correctly", () => {
    expect(index.valid).toBeGreaterThanOrEqual(25);
    expect(index.invalid).toBeGreaterThanOrEqual(12);
    expect(index.valid + index.invalid).toBe(index.vectors.length);
    expect(new Set(index.vectors).size).toBe(index.vectors.length);
  });
});

describe("vectors", () => {
  for (const name of index.vectors) {
    it(`${name}: decode`, () => {
      const v = load(name);
      expect(v.name).toBe(name);
      expect(answerDecode(`${v.kind}:${v.hex}`)).toBe(v.expect_line);
    });
    // Whether a vector is round-trip is in its file; read it eagerly so the case list is stable.
    const path = resolve(VECTORS, `${name}.json`);
    const roundtrip = existsSync(path) && (JSON.parse(readFileSync(path, "utf8")) as Vector).roundtrip;
    if (roundtrip) {
      it(`${name}: encode`, () => {
        const v = load(name);
        expect(fromHex(v.hex)).not.toBeNull();
        expect(toHex(encode(v))).toBe(v.hex);
      });
    }
  }
});
