// The live page's words for status version 3: mode, held of capacity, a full vault.
import { describe, expect, it } from "vitest";
import { heldWords, modeSwitchWords, modeWords, vaultFullWords } from "./live-words";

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
});
