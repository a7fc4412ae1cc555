import { describe, expect, it } from "vitest";
import { alignAtRelease, headingAt } from "./align";
import { pathFromArrays } from "./path-data";

// Two made-up throws: the second released later, elsewhere, heading along +y and 0.2 m higher
// above its own start position.
const main = pathFromArrays({ time_s: [0, 1, 2, 3], x_m: [0, 1, 2, 3], y_m: [0, 0, 0, 0], z_m: [0, 0.5, 1.0, 0.8], speed_mps: [0, 5, 20, 4] });
const other = pathFromArrays({ time_s: [0, 1, 2, 3, 4], x_m: [5, 5, 5, 5, 5], y_m: [0, 1, 2, 3, 4], z_m: [2, 2.3, 2.6, 3.2, 2.9], speed_mps: [0, 4, 9, 21, 3] });

describe("alignAtRelease", () => {
  const aligned = alignAtRelease(main, other);
  it("releases at the same time and place, in the same horizontal direction", () => {
    expect(aligned.release_index).toBe(3);
    expect(aligned.time_s[3]).toBeCloseTo(main.time_s[2]!, 12);
    expect(aligned.x_m[3]).toBeCloseTo(main.x_m[2]!, 9);
    expect(aligned.y_m[3]).toBeCloseTo(main.y_m[2]!, 9);
    expect(headingAt(aligned, 3)).toBeCloseTo(headingAt(main, 2), 9);
  });
  it("keeps each release height above its own start: the release points differ by it", () => {
    const mainHeight = main.z_m[2]! - main.start_z_m; // 1.0
    const otherHeight = other.z_m[3]! - other.start_z_m; // 1.2
    expect(aligned.z_m[3]! - aligned.start_z_m).toBeCloseTo(otherHeight, 9);
    expect(aligned.z_m[3]! - main.z_m[2]!).toBeCloseTo(otherHeight - mainHeight, 9);
  });
  it("keeps the shape: distances along the path are unchanged", () => {
    const step = (p: typeof main, i: number) => Math.hypot(p.x_m[i + 1]! - p.x_m[i]!, p.y_m[i + 1]! - p.y_m[i]!, p.z_m[i + 1]! - p.z_m[i]!);
    for (let i = 0; i < 4; i++) expect(step(aligned, i)).toBeCloseTo(step(other, i), 9);
    expect(Array.from(aligned.speed_mps)).toEqual(Array.from(other.speed_mps));
  });
});
