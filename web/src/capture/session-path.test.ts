import { describe, expect, it } from "vitest";
import { decodeCaptureLog, decodeLegacyLog, encodeCaptureLog, encodeLegacyLog } from "../frame-spec";
import { makeHeader } from "../frame-spec/test-support";
import { groundZ_m, indexAtTime, TYPICAL_STANDING_WRIST_HEIGHT_M } from "../scene/path-data";
import { releaseFromPath } from "./release";
import { LEGACY_SAMPLE_RATE_HZ, pathFromLegacy, pathFromServer, pathFromSession, peakSpeed_mps } from "./session-path";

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

describe("pathFromSession on an end-anchored capture (SPEC §4.7)", () => {
  // A detected window with no still before the wind-up, as the device sends it: samples and
  // trajectory forward in time, positions relative to the closing still (the path ends at 0),
  // the speed peaking at the release, 70 % of the way in, after the wind-up.
  const n = 40;
  const stride = 2;
  const m = n / stride;
  const release = 14;
  const header = { ...makeHeader({ sampleCount: n, trajStride: stride, hasMag: false }), end_anchored: true as const };
  const raw = Array.from({ length: n }, (_, i) => [i === 0 ? 0 : 2100, 0, 0, 2000, 0, 0, 0]);
  const trajectory = Array.from({ length: m }, (_, k) => {
    const speed = Math.round(20000 * Math.exp(-(((k - release) / 4) ** 2)));
    const x = -2000 + Math.round((2000 * k) / (m - 1));
    const z = k <= release ? -600 + 80 * k : 520 - 40 * (k - release);
    return [x, 0, k === m - 1 ? 0 : z, speed, 0, 0, speed];
  });

  it("draws it forward, with the release after the wind-up and heights measured from the closing still", () => {
    const session = decodeCaptureLog(encodeCaptureLog({ header, raw, trajectory }, 242));
    expect(session.header.end_anchored).toBe(true);
    const path = pathFromSession(session)!;
    for (let i = 1; i < path.time_s.length; i++) expect(path.time_s[i]!).toBeGreaterThan(path.time_s[i - 1]!);
    expect(path.release_index).toBe(release);
    expect(path.time_s[path.release_index]!).toBeGreaterThan(path.time_s[m - 1]! / 2);
    expect(path.start_z_m).toBe(0); // the closing still, not sample 0 (-0.6 m, before the wind-up)
    expect(releaseFromPath(path).height_above_start_m).toBeCloseTo(-0.6 + 0.08 * release, 9);
  });

  it("measures a forward capture's heights from its first sample, as before", () => {
    const { end_anchored: _, ...forward } = header;
    const path = pathFromSession(decodeCaptureLog(encodeCaptureLog({ header: forward, raw, trajectory }, 242)))!;
    expect(path.start_z_m).toBeCloseTo(-0.6, 9);
  });
});
