import { describe, expect, it } from "vitest";
import { squadFitRowsHtml, squadFits } from "./squad-speed-distance";
import type { ThrowPublic } from "../api/client";

const t = (id: string, athlete_id: number, kg: number, v: number, d: number | null, simulated = false) =>
  ({ id, athlete_id, implement_kg: kg, peak_speed_mps: v, measured_distance_m: d, simulated }) as unknown as ThrowPublic;

describe("the squad's speed against distance", () => {
  const throws = [
    t("a1", 1, 1, 20, 40), t("a2", 1, 1, 21, 43), t("a3", 1, 1, 22, 45), // Ana 1 kg: slope 2.5, residuals -1/6,+1/3,-1/6
    t("a4", 1, 0.75, 23, 52),
    t("b1", 2, 1, 19, 38), t("b2", 2, 1, 19.5, null), t("b3", 2, 1, 30, 90, true), // Bo: one real pair
    t("c1", 3, 1, 18, null),
  ];
  const names = [{ athlete_id: 2, name: "Bo" }, { athlete_id: 1, name: "Ana" }, { athlete_id: 3, name: "Cy" }];

  it("fits each athlete and implement apart, in the board's order, leaving out athletes with no distance", () => {
    const fits = squadFits(throws, names);
    expect(fits.map((a) => a.name)).toEqual(["Bo", "Ana"]);
    const ana = fits[1]!;
    expect(ana.fits.map((f) => [f.implement_kg, f.n])).toEqual([[0.75, 1], [1, 3]]);
    const oneKg = ana.fits[1]!;
    expect(oneKg.slope_m_per_mps).toBeCloseTo(2.5, 9);
    // residuals -1/6, +1/3, -1/6: SSE = 1/6, spread = sqrt(SSE / (3 - 2))
    expect(oneKg.spread_m).toBeCloseTo(Math.sqrt(1 / 6), 9);
    expect(fits[0]!.fits[0]!.n).toBe(1); // the simulated throw and the one without a distance are out
  });

  it("tabulates the slope in the coach's unit", () => {
    const html = squadFitRowsHtml(squadFits(throws, names), 3.6);
    expect(html).toContain(`data-athlete-id="1" data-kg="1"`);
    expect(html).toContain((2.5 / 3.6).toFixed(2));
    expect(html).toContain(`± ${Math.sqrt(1 / 6).toFixed(2)}`);
  });
});
