import { describe, expect, it } from "vitest";
import { decodeLegacyLog, encodeLegacyLog } from "../frame-spec";
import { indexAtTime } from "../scene/path-data";
import { LEGACY_SAMPLE_RATE_HZ, pathFromLegacy, pathFromServer, peakSpeed_mps } from "./session-path";

describe("pathFromServer", () => {
  const arrays = {
    time_s: [0, 0.5, 1, 1.5],
    x_m: [0, 1, 2, 3],
    y_m: [0, 0, 0, 0],
    z_m: [0, 0.5, 1.2, 0.8],
    vx_mps: [0, 0, 0, 0],
    vy_mps: [0, 0, 0, 0],
    vz_mps: [0, 0, 0, 0],
    speed_mps: [0, 5, 9, 20],
  };
  it("puts the release at the server's peak time, not the largest speed, and the ground under it", () => {
    const path = pathFromServer(arrays, { peak_time_s: 0.98, release_height_m: 1.5 }, "t");
    expect(path.release_index).toBe(2);
    expect(peakSpeed_mps(path)).toBe(9);
    expect(path.ground_z_m).toBeCloseTo(1.2 - 1.5, 9);
  });
  it("leaves the ground unknown without a release height", () => {
    expect(pathFromServer(arrays, { peak_time_s: 1.5, release_height_m: null }, "t").ground_z_m).toBeNull();
  });
  it("indexAtTime finds the sample at or before a time", () => {
    const path = pathFromServer(arrays, { peak_time_s: 1.5, release_height_m: null }, "t");
    expect([indexAtTime(path, -1), indexAtTime(path, 0.7), indexAtTime(path, 1), indexAtTime(path, 9)]).toEqual([0, 1, 2, 3]);
  });
});

it("pathFromLegacy converts hundredths to metres and numbers samples at the thesis rate", () => {
  const legacy = decodeLegacyLog(encodeLegacyLog([[0, 0, 0, 0], [12, -34, 150, 1234], [20, -40, 160, 980]]));
  const path = pathFromLegacy(legacy);
  expect(Array.from(path.x_m)).toEqual([0, 0.12, 0.2]);
  expect(Array.from(path.y_m)).toEqual([0, -0.34, -0.4]);
  expect(path.speed_mps[1]).toBeCloseTo(12.34, 9);
  expect(path.release_index).toBe(1);
  expect(path.time_s[2]).toBeCloseTo(2 / LEGACY_SAMPLE_RATE_HZ, 12);
});
