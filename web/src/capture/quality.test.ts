import { describe, expect, it } from "vitest";
import type { Session } from "../frame-spec";
import { makeHeader } from "../frame-spec/test-support";
import { qualityNotes } from "./quality";

function session(raw: number[][], trajectory: number[][] = [[0, 0, 0, 0, 0, 0, 0]]): Session {
  return {
    header: { ...makeHeader({ sampleCount: raw.length, hasMag: false }), odr_mhz: 476000 },
    raw,
    trajectory,
    end: { crc32: 0, raw_count: raw.length, traj_count: trajectory.length },
    transport: { chunk_bytes: 242, notifications: 1 },
  };
}

const STEP_US = 2101; // 476 Hz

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

  it("reports timing gaps, a short capture and a missing device trajectory", () => {
    const raw = Array.from({ length: 100 }, (_, i) => [i === 0 ? 0 : i === 50 ? 12000 : STEP_US, 0, 0, 0, 0, 0, 0]);
    expect(qualityNotes(session(raw, [])).map((n) => n.code)).toEqual(["timing_gaps", "capture_too_short", "no_device_trajectory"]);
    expect(qualityNotes(session(raw, []))[0]?.message).toContain("longest 12.0 ms");
  });
});
