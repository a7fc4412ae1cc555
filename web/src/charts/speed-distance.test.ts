import { describe, expect, it } from "vitest";
import { fitByImplement, fitLine, pairsOf } from "./speed-distance";

const pair = (speed_mps: number, distance_m: number, implement_kg = 1) => ({ throw_id: `${speed_mps}`, implement_kg, speed_mps, distance_m });

describe("release speed against distance", () => {
  it("fits a line and its spread, checked against hand-worked numbers", () => {
    // four throws: sxx = 5, sxy = 12 (speeds 20-23 around 21.5, distances around 49)
    const fit = fitLine([pair(20, 45.5), pair(21, 47.5), pair(22, 50.5), pair(23, 52.5)]);
    expect(fit.slope_m_per_mps).toBeCloseTo(2.4, 10); // sxy/sxx = 12/5
    expect(fit.intercept_m).toBeCloseTo(49 - 2.4 * 21.5, 10);
    // residuals of that line: 0.1, -0.3, 0.3, -0.1 -> sse 0.2, spread sqrt(0.2 / 2)
    expect(fit.spread_m).toBeCloseTo(Math.sqrt(0.1), 10);
  });

  it("needs two distinct speeds for a line and three throws for a spread", () => {
    expect(fitLine([pair(20, 45)]).slope_m_per_mps).toBeNull();
    expect(fitLine([pair(20, 45), pair(20, 46)]).slope_m_per_mps).toBeNull();
    const two = fitLine([pair(20, 45), pair(22, 49)]);
    expect([two.slope_m_per_mps, two.spread_m]).toEqual([2, null]);
  });

  it("keeps implements apart and leaves out throws without a distance and simulated ones", () => {
    const pairs = pairsOf([
      { id: "a", implement_kg: 1, peak_speed_mps: 20, measured_distance_m: 45, simulated: false },
      { id: "b", implement_kg: 1, peak_speed_mps: 22, measured_distance_m: 49 },
      { id: "c", implement_kg: 0.75, peak_speed_mps: 21, measured_distance_m: 52 },
      { id: "d", implement_kg: 1, peak_speed_mps: 25, measured_distance_m: null },
      { id: "e", implement_kg: 1, peak_speed_mps: 30, measured_distance_m: 70, simulated: true },
    ]);
    expect(pairs.map((p) => p.throw_id)).toEqual(["a", "b", "c"]);
    expect(fitByImplement(pairs).map((f) => [f.implement_kg, f.n, f.slope_m_per_mps])).toEqual([[0.75, 1, null], [1, 2, 2]]);
  });
});
