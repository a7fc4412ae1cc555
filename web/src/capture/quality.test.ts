import { describe, expect, it } from "vitest";
import type { Session } from "../frame-spec";
import { makeHeader } from "../frame-spec/test-support";
import { qualityNotes } from "./quality";

function session(raw: number[][], trajectory: number[][] = [[0, 0, 0, 0, 0, 0, 0]]): Session {
  return {
    header: { ...makeHeader({ sampleCount: raw.length, hasMag: false }), odr_mhz: 476000, calibration: IDENTITY },
    raw,
    trajectory,
    end: { crc32: 0, raw_count: raw.length, traj_count: trajectory.length },
    transport: { chunk_bytes: 242, notifications: 1 },
  };
}

const STEP_US = 2101; // 476 Hz
// No calibration: counts x accel_scale_ng (732000 ng, an LSM9DS1 at 16 g, whose rail is ~20 g).
const IDENTITY = {
  id: 0, accel_bias: [0, 0, 0], accel_gain_ppm: [0, 0, 0], gyro_bias: [0, 0, 0], gyro_gain_ppm: [0, 0, 0],
  mag_hard_iron: [0, 0, 0], mag_soft_iron_ppm: [1000000, 0, 0, 0, 1000000, 0, 0, 0, 1000000],
};

describe("qualityNotes", () => {
  it("says nothing about a clean 2 s capture", () => {
    const raw = Array.from({ length: 952 }, (_, i) => [i ? STEP_US : 0, 10, 20, 2048, 0, 0, 0]);
    expect(qualityNotes(session(raw))).toEqual([]);
  });

  it("reports how long the accelerometer clipped, in milliseconds", () => {
    const raw = Array.from({ length: 952 }, (_, i) => [i ? STEP_US : 0, i >= 100 && i < 167 ? 32767 : 10, 0, 2048, 0, 0, 0]);
    const [note] = qualityNotes(session(raw));
    expect(note?.code).toBe("accel_clipped");
    expect(note?.message).toBe("accelerometer clipped for 141 ms — the device's speed there is too low; the server reconstructs it");
  });

  it("finds clipping below the int16 end, where the sensor's own limit holds for several samples", () => {
    const raw = Array.from({ length: 952 }, (_, i) => [i ? STEP_US : 0, 10, i >= 200 && i < 300 ? -27322 : 100, 2048, 0, 0, 0]);
    expect(qualityNotes(session(raw))[0]?.message).toContain("accelerometer clipped for 210 ms");
    // a single large value is a peak, not a rail
    const peak = Array.from({ length: 952 }, (_, i) => [i ? STEP_US : 0, i === 300 ? 27322 : 10, 0, 2048, 0, 0, 0]);
    expect(qualityNotes(session(peak))).toEqual([]);
  });

  it("an unclipped peak at 13 g held for 100 samples is not a rail (SPEC 4.6: under 95 % of the range it takes 1000 LSB of flat top)", () => {
    // The rule before SPEC 4.6 (half the int16 range held 3 samples) called this clipped; the server did not.
    const raw = Array.from({ length: 952 }, (_, i) => [i ? STEP_US : 0, 10, i >= 200 && i < 300 ? -18000 : 100, 2048, 0, 0, 0]);
    expect(qualityNotes(session(raw))).toEqual([]);
  });

  it("the gyroscope is over range at 99.5 % of its range, as the server says", () => {
    const over = Math.ceil((0.995 * 2000) / 0.07); // counts at 70 mdps
    const raw = Array.from({ length: 952 }, (_, i) => [i ? STEP_US : 0, 10, 0, 1366, i >= 10 && i < 20 ? over : 0, 0, 0]);
    expect(qualityNotes(session(raw))[0]?.message).toContain("gyroscope went over range for 21 ms");
    const under = Array.from({ length: 952 }, (_, i) => [i ? STEP_US : 0, 10, 0, 1366, i >= 10 && i < 20 ? over - 2 : 0, 0, 0]);
    expect(qualityNotes(session(under))).toEqual([]);
  });

  it("reports timing gaps, a short capture and a missing device trajectory", () => {
    const raw = Array.from({ length: 100 }, (_, i) => [i === 0 ? 0 : i === 50 ? 12000 : STEP_US, 0, 0, 0, 0, 0, 0]);
    expect(qualityNotes(session(raw, [])).map((n) => n.code)).toEqual(["timing_gaps", "capture_too_short", "no_device_trajectory"]);
    expect(qualityNotes(session(raw, []))[0]?.message).toContain("longest 12.0 ms");
  });
});
