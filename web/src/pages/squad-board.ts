// The squad leaderboard's data: one row per athlete with throws under the filters, sortable by
// any column, and the page state (squad, filters, sort) kept in the URL so a link or a reload
// shows the same board. No DOM here, so it is unit-tested in node.
import type { SquadComparison } from "../api/client";
import { isReconstructed, shownInterval, type SpeedInterval } from "../app/speed-format";

export interface BoardRow {
  rank: number;
  athlete_id: number;
  name: string;
  best_mps: number;
  best_throw_id: string;
  best_interval: SpeedInterval; // of the best throw: reconstructed or measured, and its range
  mean_mps: number | null;
  median_mps: number | null;
  count: number;
  trend_mps_per_week: number | null;
}

export const SORT_KEYS = ["name", "best", "mean", "median", "count", "trend"] as const;
export type SortKey = (typeof SORT_KEYS)[number];
export type SortDir = "asc" | "desc";

export interface BoardState {
  squad: number | null;
  implement_kg: number | null;
  date_from: string | null; // YYYY-MM-DD
  date_to: string | null;
  measured_only: boolean; // leave out reconstructed peaks (URL: measured=1)
  sort: SortKey;
  dir: SortDir;
}

const DAYS_PER_WEEK = 7;
const DATE = /^\d{4}-\d{2}-\d{2}$/;

export function boardRows(comparison: SquadComparison): BoardRow[] {
  const byId = new Map(comparison.athletes.map((a) => [a.athlete_id, a]));
  return comparison.leaderboard.map((entry) => {
    const a = byId.get(entry.athlete_id);
    const slope = a?.trend_slope_mps_per_day;
    return {
      rank: entry.rank,
      athlete_id: entry.athlete_id,
      name: entry.name,
      best_mps: entry.best_peak_speed_mps,
      best_throw_id: entry.best_throw_id,
      best_interval: {
        peak_speed_low_mps: entry.peak_speed_low_mps,
        peak_speed_high_mps: entry.peak_speed_high_mps,
        peak_speed_reconstructed: entry.peak_speed_reconstructed,
      },
      mean_mps: a?.mean_peak_speed_mps ?? null,
      median_mps: a?.median_peak_speed_mps ?? null,
      count: a?.count ?? 0,
      trend_mps_per_week: slope === null || slope === undefined ? null : slope * DAYS_PER_WEEK,
    };
  });
}

/** What the best cell says, in the cell itself (a phone has no hover): the number, "≈" when it
 * was reconstructed from a clipped accelerometer, and its range when that is wider than the
 * sensor noise, e.g. ≈ "21.09" "21.03–21.45" (issue 22: the interval wherever a reconstructed
 * speed appears). Numbers in m/s, as the column header says. */
export interface BestCell {
  reconstructed: boolean;
  value: string;
  range: string | null;
}

export function bestCell(row: Pick<BoardRow, "best_mps" | "best_interval">): BestCell {
  const range = shownInterval(row.best_mps, row.best_interval);
  return {
    reconstructed: isReconstructed(row.best_interval),
    value: row.best_mps.toFixed(2),
    range: range ? `${range[0].toFixed(2)}–${range[1].toFixed(2)}` : null,
  };
}

function sortValue(row: BoardRow, key: SortKey): number | string | null {
  switch (key) {
    case "name":
      return row.name;
    case "best":
      return row.best_mps;
    case "mean":
      return row.mean_mps;
    case "median":
      return row.median_mps;
    case "count":
      return row.count;
    case "trend":
      return row.trend_mps_per_week;
  }
}

/** Sorted copy; rows with no value (no trend yet) go last either way, ties keep the rank order. */
export function sortRows(rows: readonly BoardRow[], key: SortKey, dir: SortDir): BoardRow[] {
  const sign = dir === "asc" ? 1 : -1;
  return [...rows].sort((a, b) => {
    const va = sortValue(a, key);
    const vb = sortValue(b, key);
    if (va === null || vb === null) return va === vb ? a.rank - b.rank : va === null ? 1 : -1;
    const order = typeof va === "string" ? va.localeCompare(vb as string) : va - (vb as number);
    return order !== 0 ? sign * order : a.rank - b.rank;
  });
}

/** The direction a click on a column header gives: the other one on the sorted column, else
 * the natural one (names A→Z, numbers highest first). */
export function nextSort(state: Pick<BoardState, "sort" | "dir">, key: SortKey): { sort: SortKey; dir: SortDir } {
  if (state.sort === key) return { sort: key, dir: state.dir === "asc" ? "desc" : "asc" };
  return { sort: key, dir: key === "name" ? "asc" : "desc" };
}

export const DEFAULT_STATE: BoardState = { squad: null, implement_kg: null, date_from: null, date_to: null, measured_only: false, sort: "best", dir: "desc" };

/** The page state from `location.search`; anything malformed falls back to the default. */
export function stateFromQuery(search: string): BoardState {
  const q = new URLSearchParams(search);
  const num = (name: string): number | null => {
    const raw = q.get(name);
    const value = raw === null || raw === "" ? NaN : Number(raw);
    return Number.isFinite(value) ? value : null;
  };
  const date = (name: string): string | null => {
    const raw = q.get(name);
    return raw && DATE.test(raw) ? raw : null;
  };
  const sort = q.get("sort");
  const dir = q.get("dir");
  return {
    squad: num("squad"),
    implement_kg: num("implement"),
    date_from: date("from"),
    date_to: date("to"),
    measured_only: q.get("measured") === "1",
    sort: (SORT_KEYS as readonly string[]).includes(sort ?? "") ? (sort as SortKey) : DEFAULT_STATE.sort,
    dir: dir === "asc" || dir === "desc" ? dir : DEFAULT_STATE.dir,
  };
}

/** `?squad=…&implement=…&from=…&to=…&sort=…&dir=…`, leaving out what is at its default. */
export function queryFromState(state: BoardState): string {
  const q = new URLSearchParams();
  if (state.squad !== null) q.set("squad", String(state.squad));
  if (state.implement_kg !== null) q.set("implement", String(state.implement_kg));
  if (state.date_from) q.set("from", state.date_from);
  if (state.date_to) q.set("to", state.date_to);
  if (state.measured_only) q.set("measured", "1");
  if (state.sort !== DEFAULT_STATE.sort || state.dir !== DEFAULT_STATE.dir) {
    q.set("sort", state.sort);
    q.set("dir", state.dir);
  }
  const text = q.toString();
  return text ? `?${text}` : "";
}

/** The filters as the API's query parameters (comparison, figures, CSV exports). */
export function apiFilters(state: BoardState): { implement_kg: number | null; date_from: string | null; date_to: string | null; measured_only: boolean } {
  return { implement_kg: state.implement_kg, date_from: state.date_from, date_to: state.date_to, measured_only: state.measured_only };
}

export function apiQueryString(state: BoardState): string {
  const q = new URLSearchParams();
  if (state.implement_kg !== null) q.set("implement_kg", String(state.implement_kg));
  if (state.date_from) q.set("date_from", state.date_from);
  if (state.date_to) q.set("date_to", state.date_to);
  return q.toString();
}
