import { expect, it } from "vitest";
import { pathFromArrays } from "../scene/path-data";
import { releaseFromPath } from "./release";

it("release height is from the start position and the angle from the velocity at release", () => {
  // rises 0.1 m per 0.1 m forward around the peak: 45°; start at z = 0.2
  const path = pathFromArrays({ time_s: [0, 0.1, 0.2, 0.3], x_m: [0, 0.1, 0.2, 0.3], y_m: [0, 0, 0, 0], z_m: [0.2, 0.3, 0.4, 0.5], speed_mps: [0, 1, 3, 1] });
  const r = releaseFromPath(path);
  expect(r.height_above_start_m).toBeCloseTo(0.2, 12);
  expect(r.angle_deg).toBeCloseTo(45, 9);
});
