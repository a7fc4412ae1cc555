import { describe, expect, it } from "vitest";
import { releaseHeightWords, UNKNOWN_GROUND } from "./height-words";

describe("releaseHeightWords", () => {
  it("says the height is above the start position when the wrist height is not known", () => {
    expect(releaseHeightWords(-0.03, null)).toEqual({ text: "-0.03 m above the start position (height above the ground unknown)", detail: UNKNOWN_GROUND, value_m: -0.03 });
  });
  it("turns it into height above the ground with the athlete's standing wrist height", () => {
    const words = releaseHeightWords(0.17, 0.85);
    expect(words.text).toBe("1.02 m above the ground");
    expect(words.value_m).toBeCloseTo(1.02, 12);
    expect(words.detail).toBe("0.17 m above the start position; standing wrist height 0.85 m");
  });
  it("has nothing to say without a release height", () => {
    expect(releaseHeightWords(null, 0.85).text).toBe("–");
  });
});
