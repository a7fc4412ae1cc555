import { describe, expect, it } from "vitest";
import type { SquadComparison } from "../api/client";
import { apiFilters, bestCell, boardRows, nextSort, queryFromState, sortRows, stateFromQuery, DEFAULT_STATE, apiQueryString } from "./squad-board";

const athlete = (athlete_id: number, name: string, mean: number | null, median: number | null, count: number, slope: number | null) => ({
  athlete_id, name, count, best_peak_speed_mps: null, mean_peak_speed_mps: mean, min_peak_speed_mps: null, p25_peak_speed_mps: null,
  median_peak_speed_mps: median, p75_peak_speed_mps: null, max_peak_speed_mps: null, trend_slope_mps_per_day: slope,
});

const comparison: SquadComparison = {
  squad_id: 1,
  athletes: [athlete(1, "Ana", 20, 20.5, 3, 0.1), athlete(2, "Ben", 22, 21, 5, null), athlete(3, "Cy", 18, 18.2, 2, -0.02)],
  leaderboard: [
    { rank: 1, athlete_id: 2, name: "Ben", best_peak_speed_mps: 23.5, best_throw_id: "b", peak_speed_low_mps: 22.9, peak_speed_high_mps: 24.2, peak_speed_reconstructed: true },
    { rank: 2, athlete_id: 1, name: "Ana", best_peak_speed_mps: 22.1, best_throw_id: "a", peak_speed_low_mps: 22.05, peak_speed_high_mps: 22.15, peak_speed_reconstructed: false },
    { rank: 3, athlete_id: 3, name: "Cy", best_peak_speed_mps: 19.0, best_throw_id: "c", peak_speed_low_mps: null, peak_speed_high_mps: null, peak_speed_reconstructed: null },
  ],
};

describe("boardRows", () => {
  it("joins the leaderboard with each athlete's mean, median, count and weekly trend", () => {
    const rows = boardRows(comparison);
    expect(rows.map((r) => r.name)).toEqual(["Ben", "Ana", "Cy"]);
    expect(rows[1]).toMatchObject({ mean_mps: 20, median_mps: 20.5, count: 3, best_throw_id: "a" });
    expect(rows[1]!.trend_mps_per_week).toBeCloseTo(0.7, 10);
    expect(rows[0]!.trend_mps_per_week).toBeNull();
  });
  it("keeps the best throw's interval and whether it was reconstructed", () => {
    const rows = boardRows(comparison);
    expect(rows[0]!.best_interval).toEqual({ peak_speed_low_mps: 22.9, peak_speed_high_mps: 24.2, peak_speed_reconstructed: true });
    expect(rows[2]!.best_interval.peak_speed_reconstructed).toBeNull();
  });
});

describe("bestCell", () => {
  const rows = boardRows(comparison);
  it("shows a reconstructed best with its mark and its range in the cell", () => {
    expect(bestCell(rows[0]!)).toEqual({ reconstructed: true, value: "23.50", range: "22.90–24.20" });
  });
  it("leaves a measured best's noise-wide interval out, and a row with no interval plain", () => {
    expect(bestCell(rows[1]!)).toEqual({ reconstructed: false, value: "22.10", range: null });
    expect(bestCell(rows[2]!)).toEqual({ reconstructed: false, value: "19.00", range: null });
  });
});

describe("sortRows", () => {
  const rows = boardRows(comparison);
  it("sorts numbers either way and names alphabetically", () => {
    expect(sortRows(rows, "mean", "desc").map((r) => r.name)).toEqual(["Ben", "Ana", "Cy"]);
    expect(sortRows(rows, "mean", "asc").map((r) => r.name)).toEqual(["Cy", "Ana", "Ben"]);
    expect(sortRows(rows, "median", "asc").map((r) => r.name)).toEqual(["Cy", "Ana", "Ben"]);
    expect(sortRows(rows, "count", "desc").map((r) => r.name)).toEqual(["Ben", "Ana", "Cy"]);
    expect(sortRows(rows, "name", "desc").map((r) => r.name)).toEqual(["Cy", "Ben", "Ana"]);
  });
  it("puts rows with no value last in both directions", () => {
    expect(sortRows(rows, "trend", "desc").map((r) => r.name)).toEqual(["Ana", "Cy", "Ben"]);
    expect(sortRows(rows, "trend", "asc").map((r) => r.name)).toEqual(["Cy", "Ana", "Ben"]);
  });
  it("does not reorder its input", () => {
    sortRows(rows, "name", "asc");
    expect(rows.map((r) => r.name)).toEqual(["Ben", "Ana", "Cy"]);
  });
});

it("nextSort flips the sorted column and starts others at their natural direction", () => {
  expect(nextSort({ sort: "best", dir: "desc" }, "best")).toEqual({ sort: "best", dir: "asc" });
  expect(nextSort({ sort: "best", dir: "desc" }, "name")).toEqual({ sort: "name", dir: "asc" });
  expect(nextSort({ sort: "name", dir: "asc" }, "mean")).toEqual({ sort: "mean", dir: "desc" });
});

describe("URL state", () => {
  it("round-trips through the query string", () => {
    const state = { squad: 4, implement_kg: 1.75, date_from: "2026-01-01", date_to: "2026-02-01", measured_only: true, sort: "median" as const, dir: "asc" as const };
    const query = queryFromState(state);
    expect(query).toBe("?squad=4&implement=1.75&from=2026-01-01&to=2026-02-01&measured=1&sort=median&dir=asc");
    expect(stateFromQuery(query)).toEqual(state);
  });
  it("leaves defaults out and ignores malformed values", () => {
    expect(queryFromState(DEFAULT_STATE)).toBe("");
    expect(stateFromQuery("?squad=x&implement=&from=yesterday&sort=drop+table&dir=up")).toEqual(DEFAULT_STATE);
  });
  it("asks the API for measured throws only when the box is ticked", () => {
    expect(apiFilters({ ...DEFAULT_STATE, measured_only: true }).measured_only).toBe(true);
    expect(apiFilters(DEFAULT_STATE).measured_only).toBe(false);
    expect(stateFromQuery("?measured=yes").measured_only).toBe(false);
  });
  it("names the API's filter parameters", () => {
    expect(apiQueryString({ ...DEFAULT_STATE, implement_kg: 2, date_to: "2026-03-01" })).toBe("implement_kg=2&date_to=2026-03-01");
  });
});
