// Every case of shared/frame_spec/clipping_vectors.json (SPEC 4.6), the cases the server's
// tests run through its own detector too.
import { readFileSync } from "node:fs";
import { resolve } from "node:path";
import { describe, expect, it } from "vitest";
import { SPEC_DIR } from "../frame-spec/test-support";
import { clippedSamples } from "./saturation";

interface ClipCase {
  name: string;
  why: string;
  accel_range_g: number;
  values_g: number[];
  clipped: number[];
}

const cases = (JSON.parse(readFileSync(resolve(SPEC_DIR, "clipping_vectors.json"), "utf8")) as { cases: ClipCase[] }).cases;

describe("SPEC 4.6 saturation vectors", () => {
  it("has cases (a missing or empty file fails)", () => {
    expect(cases.length).toBeGreaterThanOrEqual(6);
  });
  for (const c of cases) {
    it(`${c.name}: ${c.why}`, () => {
      const mask = clippedSamples(c.values_g, c.accel_range_g);
      expect(mask.flatMap((m, k) => (m ? [k] : []))).toEqual(c.clipped);
    });
  }
});
