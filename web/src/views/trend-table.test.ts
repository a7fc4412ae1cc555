import { describe, expect, it } from "vitest";
import { trendTableHtml } from "./trend-table";

describe("the trend as a table", () => {
  const days = [
    { date: "2026-12-20", count: 3, best_peak_speed_mps: 20.5, mean_peak_speed_mps: 19.25 },
    { date: "2026-12-23", count: 1, best_peak_speed_mps: 21.09, mean_peak_speed_mps: 21.09 },
  ];
  it("has one row per day, newest first, in the unit asked for", () => {
    const html = trendTableHtml(days, "mps");
    expect(html.indexOf("2026-12-23")).toBeLessThan(html.indexOf("2026-12-20"));
    expect(html.match(/<tr data-date=/g)?.length).toBe(2);
    expect(html).toContain("20.50 m/s");
    expect(html).toContain("19.25 m/s");
    expect(trendTableHtml(days, "kmh")).toContain("75.9 km/h"); // 21.09 * 3.6
  });
  it("says so when there is nothing to tabulate", () => {
    expect(trendTableHtml([], "mps")).toContain("No throws yet");
  });
});
