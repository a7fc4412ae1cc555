import { describe, expect, it } from "vitest";
import { decodeLegacyLog, encodeLegacyLog } from "../frame-spec";
import { groundZ_m, indexAtTime, TYPICAL_STANDING_WRIST_HEIGHT_M } from "../scene/path-data";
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
  it("puts the release at the server's peak time, not the largest speed, and the start position below it by the release height", () => {
    const path = pathFromServer(arrays, { peak_time_s: 0.98, release_height_m: 0.3 }, "t");
    expect(path.release_index).toBe(2);
    expect(peakSpeed_mps(path)).toBe(9);
    expect(path.start_z_m).toBeCloseTo(1.2 - 0.3, 9);
    // the ground: the typical standing wrist height below the start, or the athlete's own
    expect(groundZ_m(path)).toBeCloseTo(0.9 - TYPICAL_STANDING_WRIST_HEIGHT_M, 9);
    const own = pathFromServer(arrays, { peak_time_s: 0.98, release_height_m: 0.3, wrist_height_m: 0.8 }, "t");
    expect(groundZ_m(own)).toBeCloseTo(0.9 - 0.8, 9);
  });
  it("takes the first sample as the start position without a release height (as the capture page does)", () => {
    expect(pathFromServer(arrays, { peak_time_s: 1.5, release_height_m: null }, "t").start_z_m).toBe(0);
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
