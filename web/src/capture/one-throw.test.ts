import { describe, expect, it } from "vitest";
import { previousRefusedWords, previousServerWords, previousWords, startAllowed } from "./one-throw";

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

  it("gives the server's number and range for a throw no longer on screen", () => {
    const detail = { peak_speed_mps: 21.09, peak_speed_low_mps: 21.03, peak_speed_high_mps: 21.45, peak_speed_reconstructed: true };
    expect(previousServerWords("Ben", detail, "mps")).toBe("Previous throw (Ben): release speed ≈21.09 m/s, likely between 21.03 and 21.45 m/s, from the server.");
    expect(previousServerWords("Ben", { peak_speed_mps: 17.5, peak_speed_low_mps: null, peak_speed_high_mps: null, peak_speed_reconstructed: false }, "kmh")).toBe("Previous throw (Ben): release speed 63.0 km/h, from the server.");
    expect(previousRefusedWords("Ben", "athlete not found")).toContain("the server refused it (athlete not found)");
  });
});
