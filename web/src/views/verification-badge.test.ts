import { describe, expect, it } from "vitest";
import { includeToggleHtml, verificationBadge } from "./verification-badge";

describe("verification badge (issue 24 row 11)", () => {
  it("says signed for a verified throw and offers no switch", () => {
    expect(verificationBadge({ verification: "verified" })).toContain('data-value="verified"');
    expect(includeToggleHtml({ verification: "verified" })).toBe("");
  });
  it("marks an unverified throw and whether it counts", () => {
    const left = verificationBadge({ verification: "unsigned", include_unverified: false });
    expect(left).toContain('data-counted="false"');
    expect(left).toContain("not counted");
    const inc = verificationBadge({ verification: "unknown_key", include_unverified: true });
    expect(inc).toContain('data-counted="true"');
    expect(inc).not.toContain("not counted");
    expect(includeToggleHtml({ verification: "unsigned", include_unverified: false })).toContain('data-include="true"');
    expect(includeToggleHtml({ verification: "unsigned", include_unverified: true })).toContain('data-include="false"');
  });
  it("leaves simulated throws and rows without the field to their own badge", () => {
    expect(verificationBadge({ simulated: true, verification: "simulated" })).toBe("");
    expect(verificationBadge({})).toBe("");
  });
});
