import { describe, expect, it } from "vitest";
import { previousWords, startAllowed } from "./one-throw";

describe("one throw at a time", () => {
  it("refuses Start while the device captures or sends, or a tap is already on its way", () => {
    expect(startAllowed("idle", false, false)).toBe(true);
    expect(startAllowed("ready", false, false)).toBe(true);
    expect(startAllowed(null, false, false)).toBe(true);
    for (const busy of ["stabilising", "capturing", "processing", "transferring"] as const) expect(startAllowed(busy, false, false)).toBe(false);
    expect(startAllowed("idle", true, false)).toBe(false); // a transfer runs
    expect(startAllowed("idle", false, true)).toBe(false); // the first tap's command not answered yet
  });

  it("says where the previous throw went", () => {
    expect(previousWords({ kind: "none" })).toBe("");
    expect(previousWords({ kind: "saved", athlete: "Ana" })).toBe("The previous throw was saved to Ana with the form as it stood.");
    expect(previousWords({ kind: "kept", reason: "not logged in" })).toContain("kept on this phone, not saved yet (not logged in)");
  });
});
