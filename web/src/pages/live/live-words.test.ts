// The live page's words for status version 3: mode, held of capacity, a full vault.
import { describe, expect, it } from "vitest";
import { heldWords, modeSwitchWords, modeWords, takenWords, throwTime, vaultFullWords } from "./live-words";

describe("live words for status version 3", () => {
  it("names the mode in a coach's words, and nothing for a device that reports none", () => {
    expect(modeWords("continuous")).toBe("worn: finds each throw by itself");
    expect(modeWords("button")).toContain("button is pressed");
    expect(modeWords(null)).toBeNull();
    expect(modeSwitchWords("continuous")).toBe("Use the button instead");
    expect(modeSwitchWords("button")).toBe("Switch to worn mode");
  });
  it("says held of capacity when the wristband gives one", () => {
    expect(heldWords(3, 22)).toBe("3 of 22");
    expect(heldWords(3, null)).toBe("3");
    expect(heldWords(0, 0)).toBe("0"); // no vault
    expect(heldWords(null, 22)).toBe("–");
  });
  it("says what a full vault means and what to do", () => {
    expect(vaultFullWords(false)).toMatch(/keeps no new throws.*Choose the athlete/);
    expect(vaultFullWords(true)).toMatch(/keeps no new throws.*keep it near this phone/);
  });
  it("says how a throw was taken, and nothing when the wristband did not say", () => {
    expect(takenWords(true)).toBe("found by the wristband");
    expect(takenWords(false)).toBe("taken with the button");
    expect(takenWords(null)).toBeNull();
  });
  it("times a throw by its release on the wristband's clock, and says when it is only the phone's received time", () => {
    const clock = (ms: number) => new Date(ms).toISOString().slice(11, 19);
    const release = Date.UTC(2026, 11, 24, 7, 12, 3);
    expect(throwTime({ release_unix_ms: release, received_ms: release + 9_000 }, clock)).toEqual({ ms: release, source: "wristband", words: "released 07:12:03" });
    expect(throwTime({ release_unix_ms: null, received_ms: release + 9_000 }, clock)).toEqual({ ms: release + 9_000, source: "phone", words: "received 07:12:12" });
  });
});
