import { describe, expect, it } from "vitest";
import { rowShown } from "./throw-cleanup";

describe("throw clean-up filter", () => {
  it("shows every row, only the real ones, or only the simulated ones", () => {
    expect([rowShown(true, ""), rowShown(false, "")]).toEqual([true, true]);
    expect([rowShown(true, "real"), rowShown(false, "real")]).toEqual([false, true]);
    expect([rowShown(true, "simulated"), rowShown(false, "simulated")]).toEqual([true, false]);
  });
});
