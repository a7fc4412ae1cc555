import { describe, expect, it } from "vitest";

import { calibrate, trajectorySI } from "./calibrate.js";
import type { Session } from "./types.js";
import { makeHeader } from "./test-support.js";

function session(): Session {
  const header = makeHeader({ sampleCount: 3, hasMag: true, trajStride: 2 });
  header.accel_scale_ng = 732000;
  header.gyro_scale_udps = 70000;
  header.mag_scale_pT = 14000;
  header.calibration = {
    id: 1,
    accel_bias: [10, 0, -10],
    accel_gain_ppm: [1000, 0, -1000],
    gyro_bias: [5, 0, 0],
    gyro_gain_ppm: [0, 0, 0],
    mag_hard_iron: [100, 0, 0],
    // Swap x and y, double z.
    mag_soft_iron_ppm: [0, 1000000, 0, 1000000, 0, 0, 0, 0, 2000000],
  };
  return {
    header,
    raw: [
      [0, 1010, 0, -10, 1005, 0, 0, 1100, 200, 300],
      [2100, 0, 0, 0, 0, 0, 0, 0, 0, 0],
      [65535, 0, 0, 0, 0, 0, 0, 0, 0, 0],
    ],
    trajectory: [
      [1000, -2000, 3, 26000, 0, -1, 26000],
      [0, 0, 0, 0, 0, 0, 0],
    ],
    end: { crc32: 0, raw_count: 3, traj_count: 2 },
    transport: { chunk_bytes: 18, notifications: 1 },
  };
}

describe("calibrate (SPEC §4.1)", () => {
  it("scales with bias, gain and soft iron", () => {
    const c = calibrate(session());
    // (1010 - 10) * 732000e-9 * (1 + 1000e-6)
    expect(c.accel_g[0][0]).toBeCloseTo(1000 * 0.000732 * 1.001, 12);
    expect(c.accel_g[2][0]).toBeCloseTo(0, 12);
    // (1005 - 5) * 70000e-6 = 70 °/s
    expect(c.gyro_dps[0][0]).toBeCloseTo(70, 9);
    // hard iron removed: [1000, 200, 300] counts * 0.014 µT = [14, 2.8, 4.2]; then swap x/y, z*2
    expect(c.mag_uT![0][0]).toBeCloseTo(2.8, 9);
    expect(c.mag_uT![1][0]).toBeCloseTo(14, 9);
    expect(c.mag_uT![2][0]).toBeCloseTo(8.4, 9);
  });
  it("time_s accumulates dt_us from the first sample", () => {
    expect(Array.from(calibrate(session()).time_s)).toEqual([0, 0.0021, (2100 + 65535) * 1e-6]);
  });
  it("no magnetometer gives null", () => {
    const s = session();
    s.header.has_mag = false;
    s.raw = s.raw.map((r) => r.slice(0, 7));
    expect(calibrate(s).mag_uT).toBeNull();
  });
  it("trajectory in m and m/s at the time of raw sample i*stride", () => {
    const t = trajectorySI(session());
    expect(Array.from(t.time_s)).toEqual([0, (2100 + 65535) * 1e-6]);
    expect(t.position_m[0][0]).toBeCloseTo(1, 12);
    expect(t.position_m[1][0]).toBeCloseTo(-2, 12);
    expect(t.velocity_mps[0][0]).toBeCloseTo(26, 12);
    expect(t.speed_mps[0]).toBeCloseTo(26, 12);
  });
});
