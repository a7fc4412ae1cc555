import { describe, expect, it } from "vitest";
import { releaseRange } from "./release-range";

describe("the release speed's range for the chart's band", () => {
  it("is the server's interval when both ends are known and apart", () => {
    expect(releaseRange({ peak_speed_low_mps: 21.03, peak_speed_high_mps: 21.45 })).toEqual([21.03, 21.45]);
  });
  it("is none for a missing end or a single point", () => {
    expect(releaseRange({ peak_speed_low_mps: null, peak_speed_high_mps: 21.45 })).toBeNull();
    expect(releaseRange({})).toBeNull();
    expect(releaseRange({ peak_speed_low_mps: 21, peak_speed_high_mps: 21 })).toBeNull();
  });
});
