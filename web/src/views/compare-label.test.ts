import { expect, it } from "vitest";
import { compareLabel, compareLabelAttr } from "./compare-label";

it("names the throw a compare checkbox selects", () => {
  const label = compareLabel({ captured_at: "2026-12-16T10:30:00Z", implement_kg: 1.75, peak_speed_mps: 21.456 });
  expect(label.startsWith("Compare the throw of ")).toBe(true);
  expect(label).toContain("1.75 kg");
  expect(label.endsWith("21.46 m/s")).toBe(true);
  expect(label).toContain("2026");
  const other = compareLabel({ captured_at: "2026-12-15T10:30:00Z", implement_kg: 1.75, peak_speed_mps: 21.456 });
  expect(other).not.toBe(label); // two rows never share a label
  // ... not even two throws of the same minute with the same implement and speed
  const sameMinute = compareLabel({ captured_at: "2026-12-16T10:30:07Z", implement_kg: 1.75, peak_speed_mps: 21.456 });
  expect(sameMinute).not.toBe(label);
  expect(compareLabelAttr({ captured_at: "<x>", implement_kg: 1, peak_speed_mps: 1 })).not.toContain("<");
});
