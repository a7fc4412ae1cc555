import { describe, expect, it } from "vitest";
import { captureStartPerf, FrameClock } from "./clock-tie";

describe("captureStartPerf", () => {
  it("places the first sample by the SET_TIME midpoint", () => {
    const start = captureStartPerf(1_000_500, { unix_ms: 1_000_000, before_perf_ms: 100, after_perf_ms: 140 }, 9999);
    expect(start).toEqual({ perf_ms: 620, method: "set_time", bound_ms: 20 });
  });
  it("falls back to the capturing notification when the device clock was never set", () => {
    expect(captureStartPerf(0, { unix_ms: 1, before_perf_ms: 0, after_perf_ms: 1 }, 4321)).toEqual({ perf_ms: 4321, method: "status_arrival", bound_ms: 50 });
    expect(captureStartPerf(0, null, null)).toBeNull();
  });
});

describe("FrameClock", () => {
  it("uses stamps that are already on the page clock as they are", () => {
    const clock = new FrameClock();
    clock.observe(1_000_000, 1004); // 4 ms after its stamp
    clock.observe(1_033_333, 1040);
    expect(clock.onPageClock).toBe(true);
    expect(clock.perf_ms(1_033_333)).toBeCloseTo(1033.333, 6);
  });
  it("moves stamps on another base by the smallest arrival difference", () => {
    const clock = new FrameClock();
    clock.observe(5_000_000_000, 200); // stamps count from boot, say
    clock.observe(5_000_033_333, 236);
    clock.observe(5_000_066_667, 267);
    expect(clock.onPageClock).toBe(false);
    // the smallest (arrival - stamp) is frame 1's (200 - 5,000,000): the others came later than it
    expect(clock.perf_ms(5_000_000_000)).toBeCloseTo(200, 6);
    expect(clock.perf_ms(5_000_066_667)).toBeCloseTo(266.667, 3);
  });
  it("refuses to convert before any frame", () => {
    expect(() => new FrameClock().perf_ms(1)).toThrow("FrameClock: no frame observed yet");
  });
});
