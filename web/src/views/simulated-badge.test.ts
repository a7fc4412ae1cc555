import { describe, expect, it } from "vitest";
import { isSimulated, simulatedBadge } from "./simulated-badge";

describe("simulated badge", () => {
  it("marks a simulated throw and nothing else", () => {
    expect(simulatedBadge({ simulated: true })).toContain('data-role="simulated"');
    expect(simulatedBadge({ simulated: false })).toBe("");
    expect(simulatedBadge({})).toBe("");
    expect(isSimulated({ simulated: null })).toBe(false);
  });
});
