import { beforeEach, describe, expect, it } from "vitest";
import { formatSpeed, formatSpeedChange, formatSpeedNumber, formatSpeedWithInterval, isReconstructed, rangeReason, rangeWords, setSpeedUnit, shownInterval, speedHtml, speedUnit } from "./speed-format";

// A server row as the kinematics issue describes it (fixtures, until the backend sends them).
const CLIPPED = { peak_speed_mps: 21.2, peak_speed_low_mps: 20.6, peak_speed_high_mps: 21.9, peak_speed_reconstructed: true };
const CLEAN = { peak_speed_mps: 21.2, peak_speed_low_mps: 21.15, peak_speed_high_mps: 21.26, peak_speed_reconstructed: false };
const OLD_SERVER = { peak_speed_mps: 21.2 };

// The unit setting lives in localStorage; the unit tests run in node, which has none: a Map
// with the same four methods stands in for it.
function memoryStorage(): Pick<Storage, "getItem" | "setItem" | "removeItem" | "clear"> {
  const map = new Map<string, string>();
  return { getItem: (k) => map.get(k) ?? null, setItem: (k, v) => void map.set(k, String(v)), removeItem: (k) => void map.delete(k), clear: () => map.clear() };
}

describe("speed formatting", () => {
  beforeEach(() => {
    (globalThis as { localStorage?: unknown }).localStorage = memoryStorage();
  });

  it("writes m/s by default and km/h once chosen, kept across pages", () => {
    expect(speedUnit()).toBe("mps");
    expect(formatSpeed(21.2)).toBe("21.20 m/s");
    setSpeedUnit("kmh");
    expect(speedUnit()).toBe("kmh");
    expect(formatSpeed(21.2)).toBe("76.3 km/h");
    expect(formatSpeed(null)).toBe("–");
  });

  it("shows the interval only when it is wider than 1 % of the speed", () => {
    expect(formatSpeedWithInterval(CLIPPED.peak_speed_mps, CLIPPED, "mps")).toBe("21.20 m/s (likely 20.60–21.90)");
    expect(formatSpeedWithInterval(CLEAN.peak_speed_mps, CLEAN, "mps")).toBe("21.20 m/s"); // 0.11 m/s < 0.212
    expect(formatSpeedWithInterval(CLIPPED.peak_speed_mps, CLIPPED, "kmh")).toBe("76.3 km/h (likely 74.2–78.8)");
    expect(shownInterval(21.2, { peak_speed_low_mps: 21.0, peak_speed_high_mps: 21.212 })).toBeNull(); // exactly 1 %: noise
  });

  it("reads a server without the interval fields, and nonsense intervals, as no interval", () => {
    expect(formatSpeedWithInterval(OLD_SERVER.peak_speed_mps, OLD_SERVER, "mps")).toBe("21.20 m/s");
    expect(shownInterval(21.2, { peak_speed_low_mps: 22, peak_speed_high_mps: 20 })).toBeNull();
    expect(shownInterval(21.2, { peak_speed_low_mps: null, peak_speed_high_mps: 22 })).toBeNull();
    expect(isReconstructed(OLD_SERVER)).toBe(false);
  });

  it("marks a reconstructed peak, with the reason in its title", () => {
    const html = speedHtml(CLIPPED.peak_speed_mps, CLIPPED, "mps");
    expect(html).toContain('data-reconstructed="true"');
    expect(html).toContain("≈21.20 m/s (likely 20.60–21.90)");
    expect(html).toContain("accelerometer clipped");
    expect(speedHtml(CLEAN.peak_speed_mps, CLEAN, "mps")).toBe("21.20 m/s");
  });

  it("labels the range in words, and says why when it is wide", () => {
    expect(rangeWords(CLIPPED.peak_speed_mps, CLIPPED, "mps")).toBe("likely between 20.60 and 21.90 m/s");
    expect(rangeWords(CLIPPED.peak_speed_mps, CLIPPED, "kmh")).toBe("likely between 74.2 and 78.8 km/h");
    expect(rangeWords(CLEAN.peak_speed_mps, CLEAN, "mps")).toBeNull();
    expect(rangeReason(CLIPPED.peak_speed_mps, CLIPPED)).toContain("wrist sensor saturated"); // 1.3 m/s of 21.2: 6 %
    const narrow = { peak_speed_low_mps: 21.0, peak_speed_high_mps: 21.5, peak_speed_reconstructed: true }; // 2.4 %
    expect(rangeReason(21.2, narrow)).toBeNull();
    expect(rangeReason(21.2, { ...CLIPPED, peak_speed_reconstructed: false })).toContain("leave doubt");
  });

  it("writes bare numbers and changes in the chosen unit", () => {
    expect(formatSpeedNumber(21.2, "mps")).toBe("21.20");
    expect(formatSpeedNumber(21.2, "kmh")).toBe("76.3");
    expect(formatSpeedChange(-0.5, "mps")).toBe("−0.50 m/s");
    expect(formatSpeedChange(0.5, "kmh")).toBe("+1.8 km/h");
    expect(formatSpeedNumber(null)).toBe("–");
  });
});
