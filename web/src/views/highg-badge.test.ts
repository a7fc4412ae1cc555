import { describe, expect, it } from "vitest";
import { HIGHG_TITLE, highgBadge } from "./highg-badge";

describe("highgBadge", () => {
  it("marks a peak the add-on measured", () => {
    const html = highgBadge({ accel_source: "highg" });
    expect(html).toContain(">high-g</span>");
    expect(html).toContain('data-role="highg"');
    expect(html).toContain(HIGHG_TITLE);
  });
  it("says nothing for the IMU alone or an unprocessed row", () => {
    expect(highgBadge({ accel_source: "imu" })).toBe("");
    expect(highgBadge({ accel_source: null })).toBe("");
    expect(highgBadge({})).toBe("");
  });
});
