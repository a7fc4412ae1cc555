import { describe, expect, it } from "vitest";
import { clipWindow, selectChunks } from "./clip-window";

const f = (xs: number[]) => Float64Array.from(xs);

describe("clipWindow", () => {
  it("spans 2 s before the motion to 1 s after it", () => {
    const path = { time_s: f([0, 1, 2, 3, 4, 5]), speed_mps: f([0, 0.2, 5, 20, 0.5, 0]) };
    expect(clipWindow(path, 5)).toEqual({ from_s: 0, to_s: 4 });
  });
  it("keeps the whole capture when nothing moved, or with no path", () => {
    expect(clipWindow({ time_s: f([0, 1]), speed_mps: f([0, 0]) }, 6)).toEqual({ from_s: -2, to_s: 7 });
    expect(clipWindow(null, 6)).toEqual({ from_s: -2, to_s: 7 });
  });
});

describe("selectChunks", () => {
  // 30 fps, a keyframe every 30 frames
  const chunks = Array.from({ length: 120 }, (_, i) => ({ perf_ms: 1000 + (i * 1000) / 30, key: i % 30 === 0 }));
  it("starts on the keyframe at or before the window and ends at its last frame", () => {
    expect(selectChunks(chunks, 2500, 3100)).toEqual([30, 63]);
    expect(selectChunks(chunks, 2000, 2000)).toEqual([30, 30]);
  });
  it("starts at the first keyframe when the recording began inside the window", () => {
    expect(selectChunks(chunks, 0, 1500)).toEqual([0, 15]);
  });
  it("finds nothing outside the recording", () => {
    expect(selectChunks(chunks, 0, 500)).toBeNull();
    expect(selectChunks([], 0, 500)).toBeNull();
  });
});
