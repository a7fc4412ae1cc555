import { expect, it } from "vitest";
import { pathFromArrays } from "../scene/path-data";
import { releaseFromPath } from "./release";

it("release height is from the start position and the angle from the velocity at release", () => {
  // The positions rise along a 45° chord around the peak, but the hand's velocity at the release
  // sample points 30° up: the angle is the velocity's (ALGORITHM.md step 11.4), not the chord's.
  const up30 = Math.tan(Math.PI / 6);
  const path = pathFromArrays({
    time_s: [0, 0.1, 0.2, 0.3], x_m: [0, 0.1, 0.2, 0.3], y_m: [0, 0, 0, 0], z_m: [0.2, 0.3, 0.4, 0.5],
    speed_mps: [0, 1, 3, 1], vx_mps: [0, 1, 2, 1], vy_mps: [0, 0, 0, 0], vz_mps: [0, 1, 2 * up30, 1],
  });
  const r = releaseFromPath(path);
  expect(r.height_above_start_m).toBeCloseTo(0.2, 12);
  expect(r.angle_deg).toBeCloseTo(30, 9);
});

it("the angle is the same number the server computes from the same velocity", () => {
  // Server: degrees(atan2(vz, hypot(vx, vy))) of v at the peak; here a throw going back-left and down.
  const path = pathFromArrays({
    time_s: [0, 0.1, 0.2], x_m: [0, 0, 0], y_m: [0, 0, 0], z_m: [0, 0, 0], speed_mps: [0, 5, 1],
    vx_mps: [0, -3, 0], vy_mps: [0, -4, 0], vz_mps: [0, -1, 0],
  });
  expect(releaseFromPath(path).angle_deg).toBeCloseTo((Math.atan2(-1, 5) * 180) / Math.PI, 12);
});

it("a path without velocity (a legacy thesis log) has no angle rather than a guessed one", () => {
  const path = pathFromArrays({ time_s: [0, 0.1, 0.2], x_m: [0, 0.1, 0.2], y_m: [0, 0, 0], z_m: [0, 0.1, 0.2], speed_mps: [0, 2, 1] });
  expect(releaseFromPath(path).angle_deg).toBeNull();
});
