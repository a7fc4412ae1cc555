// Squad dashboard (coach): leaderboard with best, mean and median (sortable by any column),
// each athlete's distribution and trend, filters by implement and date kept in the URL,
// CSV downloads per athlete and for the whole squad.
import { api, call, downloadCsv, type SquadPublic } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml, fmt } from "../app/dom";
import type { Page } from "../app/router";
import { formatSpeed, formatSpeedNumber, isReconstructed, RECONSTRUCTED_MARK, RECONSTRUCTED_TITLE, shownInterval, speedFactor, unitLabel } from "../app/speed-format";
import { BASE_CONFIG, BASE_LAYOUT, drawFigure, loadPlotly, purgeChart } from "../charts/plotly-loader";
import { apiFilters, apiQueryString, bestCell, boardRows, nextSort, queryFromState, sortRows, stateFromQuery, type BoardRow, type BoardState, type SortKey } from "./squad-board";
import "./squad-page.css";
import { renderSquadSpeedDistance, SQUAD_SPEED_DISTANCE_HTML } from "../views/squad-speed-distance";

const IMPLEMENTS_KG = [0.75, 1, 1.5, 1.6, 1.75, 2];

/** Column headers: label, sort key (none for rank and CSV), numeric alignment. */
// Speeds in the coach's unit (app/speed-format.ts), read when the board is drawn.
const COLUMNS: { label: string; key: SortKey | null; num: boolean }[] = [
  { label: "#", key: null, num: false },
  { label: "Athlete", key: "name", num: false },
  { label: "Best release speed", key: "best", num: true },
  { label: "Mean", key: "mean", num: true },
  { label: "Median", key: "median", num: true },
  { label: "Throws", key: "count", num: true },
  { label: "Trend per week", key: "trend", num: true },
  { label: "CSV", key: null, num: false },
];
const withUnit = (label: string, key: SortKey | null) => (key === "best" || key === "mean" || key === "median" || key === "trend" ? `${label} (${unitLabel()})` : label);

export function page(ctx: AppContext): Page {
  return {
    async mount(root) {
      if (!ctx.user) {
        root.innerHTML = `<section class="card narrow"><h1>Squad</h1><p>The squad dashboard needs a login. <a href="/login" data-link>Log in</a>.</p></section>`;
        return () => {};
      }
      // An athlete sees the leaderboard of a squad whose coach shared it (the squad setting
      // "athletes see the leaderboard", enforced by the API), and none of the coach's tools.
      const athleteView = ctx.user.role === "athlete";
      let squads: SquadPublic[];
      try {
        squads = await call(api.GET("/api/squads"));
      } catch (error) {
        root.innerHTML = `<section class="card"><h1>Squad</h1><p class="error">${escapeHtml((error as Error).message)}</p></section>`;
        return () => {};
      }
      if (athleteView) squads = squads.filter((s) => s.athletes_see_leaderboard);
      if (athleteView && squads.length === 0) {
        root.innerHTML = `<section class="card narrow"><h1>Squad</h1><p data-role="not-shared">Your coach has not shared the squad leaderboard with athletes.</p></section>`;
        return () => {};
      }
      if (squads.length === 0) {
        root.innerHTML = `<section class="card"><h1>Squad</h1><p>No squads yet.</p></section>`;
        return () => {};
      }
      const state: BoardState = stateFromQuery(location.search);
      if (state.squad === null || !squads.some((s) => s.id === state.squad)) state.squad = squads[0]!.id;
      root.innerHTML = `
        <section class="card">
          <h1>Squad</h1>
          <form class="filters" data-role="filters">
            <label>Squad <select name="squad">${squads.map((s) => `<option value="${s.id}">${escapeHtml(s.name)}</option>`).join("")}</select></label>
            <label>Implement <select name="implement"><option value="">all</option>${IMPLEMENTS_KG.map((kg) => `<option value="${kg}">${kg} kg</option>`).join("")}</select></label>
            <label>From <input type="date" name="from" /></label>
            <label>To <input type="date" name="to" /></label>
            <label class="inline"><input type="checkbox" name="measured" style="width:auto" /> Measured peaks only</label>
            ${athleteView ? "" : `<button type="button" class="secondary" data-role="squad-csv">Squad CSV (all throws)</button>`}
          </form>
        </section>
        <section class="card">
          <h2 id="board-title">Leaderboard</h2>
          <table class="board-table" aria-labelledby="board-title">
            <thead><tr data-role="board-head"></tr></thead>
            <tbody data-role="board"></tbody>
          </table>
        </section>
        <div class="two-col">
          <section class="card"><h2>Distributions</h2><div class="chart" data-role="dist"></div></section>
          ${athleteView ? "" : `<section class="card"><h2>Trends (best of the last 10)</h2><div class="chart" data-role="trends"></div></section>`}
        </div>
        ${athleteView ? "" : SQUAD_SPEED_DISTANCE_HTML}`;
      const form = el<HTMLFormElement>(root, "filters");
      const field = <T extends HTMLElement>(name: string) => form.elements.namedItem(name) as unknown as T;
      field<HTMLSelectElement>("squad").value = String(state.squad);
      field<HTMLSelectElement>("implement").value = state.implement_kg === null ? "" : String(state.implement_kg);
      field<HTMLInputElement>("from").value = state.date_from ?? "";
      field<HTMLInputElement>("to").value = state.date_to ?? "";
      field<HTMLInputElement>("measured").checked = state.measured_only;
      if (!athleteView) void import("./squad-leaderboard-toggle").then((m) => m.mountLeaderboardToggle(form, squads, field<HTMLSelectElement>("squad")));
      const dist = el(root, "dist");
      const trends = athleteView ? null : el(root, "trends");
      let rows: BoardRow[] = [];

      const readForm = () => {
        const data = new FormData(form);
        state.squad = Number(data.get("squad"));
        state.implement_kg = data.get("implement") ? Number(data.get("implement")) : null;
        state.date_from = (data.get("from") as string) || null;
        state.date_to = (data.get("to") as string) || null;
        state.measured_only = data.get("measured") === "on";
      };
      // replaceState: changing a filter is not a new page for the back button, but a reload or
      // a shared link shows the same board.
      const keepInUrl = () => history.replaceState(history.state, "", `${location.pathname}${queryFromState(state)}`);
      const drawBoard = () => {
        renderHead(root, state, (key) => {
          Object.assign(state, nextSort(state, key));
          keepInUrl();
          drawBoard();
          root.querySelector<HTMLButtonElement>(`[data-sort="${key}"]`)?.focus();
        });
        renderBoard(root, sortRows(rows, state.sort, state.dir), apiQueryString(state), athleteView);
      };

      let generation = 0;
      const refresh = async () => {
        const g = ++generation;
        const squadId = state.squad!;
        const query = apiFilters(state);
        const [comparison, figure] = await Promise.all([
          call(api.GET("/api/squads/{squad_id}/comparison", { params: { path: { squad_id: squadId }, query } })),
          call(api.GET("/api/squads/{squad_id}/figures/comparison", { params: { path: { squad_id: squadId }, query } })),
        ]);
        if (g !== generation) return;
        rows = boardRows(comparison);
        drawBoard();
        await drawFigure(dist, figure as { data?: unknown; layout?: unknown });
        if (trends === null) {
          root.dataset.loaded = "true";
          return; // teammates' own trends stay theirs (and their coach's)
        }
        // issue 23: speed against distance per athlete and implement, the board's filters applied
        const speedDistance = call(api.GET("/api/throws", { params: { query: { squad_id: squadId, simulated: false, limit: 1000, implement_kg: query.implement_kg, date_from: query.date_from, date_to: query.date_to } } }))
          .then((throws) => (g === generation ? renderSquadSpeedDistance(root, throws, comparison.athletes) : undefined));
        const perAthlete = await Promise.all(
          comparison.athletes.map(async (a) => ({
            name: a.name,
            trends: await call(api.GET("/api/athletes/{athlete_id}/trends", { params: { path: { athlete_id: a.athlete_id }, query: { ...query, rolling_n: 10 } } })),
          })),
        );
        if (g !== generation) return;
        const Plotly = await loadPlotly();
        await Plotly.react(
          trends,
          perAthlete.map(({ name, trends: t }) => ({
            type: "scatter",
            mode: "lines+markers",
            name,
            x: t.per_throw.map((p) => p.captured_at), // rolling_best_mps is aligned with per_throw
            y: t.rolling_best_mps.map((v) => v * speedFactor()),
            marker: { size: 4 },
          })),
          { ...BASE_LAYOUT, yaxis: { title: { text: `release speed, best of the last 10 (${unitLabel()})` } }, xaxis: { type: "date" } },
          BASE_CONFIG,
        );
        await speedDistance;
        root.dataset.loaded = "true";
      };
      const showError = (error: unknown) => {
        el(root, "board").innerHTML = `<tr><td colspan="${COLUMNS.length}" class="error">${escapeHtml((error as Error).message)}</td></tr>`;
      };
      form.addEventListener("change", () => {
        readForm();
        keepInUrl();
        void refresh().catch(showError);
      });
      root.querySelector("[data-role=squad-csv]")?.addEventListener("click", () => {
        const squad = squads.find((s) => s.id === state.squad);
        const query = apiQueryString(state);
        void downloadCsv(`/api/squads/${state.squad}/throws.csv${query ? `?${query}` : ""}`, `${squad?.name ?? "squad"}-throws.csv`).catch(showError);
      });
      keepInUrl();
      await refresh().catch(showError);
      return () => {
        generation++;
        void purgeChart(dist);
        if (trends) void purgeChart(trends);
        const sd = root.querySelector<HTMLElement>("[data-role=squad-speed-distance]");
        if (sd) void purgeChart(sd);
      };
    },
  };
}

function renderHead(root: HTMLElement, state: BoardState, onSort: (key: SortKey) => void): void {
  const head = el(root, "board-head");
  head.innerHTML = COLUMNS.map(({ label: bare, key, num }) => {
    const label = withUnit(bare, key);
    const cls = [num ? "num" : "", key ? "" : "unsortable"].filter(Boolean).join(" ");
    if (!key) return `<th scope="col" class="${cls}">${escapeHtml(label)}</th>`;
    const sorted = state.sort === key;
    const aria = sorted ? ` aria-sort="${state.dir === "asc" ? "ascending" : "descending"}"` : "";
    const arrow = sorted ? (state.dir === "asc" ? " ▲" : " ▼") : "";
    return `<th scope="col" class="${cls}"${aria}><button type="button" class="sort" data-sort="${key}">${escapeHtml(label)}<span aria-hidden="true">${arrow}</span></button></th>`;
  }).join("");
  head.querySelectorAll<HTMLButtonElement>("[data-sort]").forEach((b) => b.addEventListener("click", () => onSort(b.dataset.sort as SortKey)));
}

/** The best cell: "≈" before a reconstructed best (the accelerometer clipped), and its range in
 * the cell, not only in a tooltip, so the board says which numbers were measured and how well
 * the others are known. */
function bestCellHtml(row: BoardRow): string {
  const cell = bestCell(row);
  const mark = cell.reconstructed
    ? `<span class="reconstructed" data-reconstructed="true" title="${escapeHtml(RECONSTRUCTED_TITLE)}">${RECONSTRUCTED_MARK}</span>`
    : "";
  const range = cell.range ? ` <span class="range muted" data-role="best-range" aria-label="likely between ${cell.range.replace("–", " and ")} m/s">(${cell.range})</span>` : "";
  return `${mark}${cell.value}${range}`;
}

function renderBoard(root: HTMLElement, rows: readonly BoardRow[], apiQuery: string, athleteView = false): void {
  const board = el(root, "board");
  const label = (i: number) => escapeHtml(withUnit(COLUMNS[i]!.label, COLUMNS[i]!.key)); // the column name, shown per cell on a phone
  board.innerHTML =
    rows
      .map((row) => {
        const trend = row.trend_mps_per_week;
        return `<tr data-athlete-id="${row.athlete_id}">
          <td class="rank" data-label="${label(0)}">${row.rank}</td>
          <td class="athlete" data-label="${label(1)}" data-rank="${row.rank}"><a href="/history/${row.athlete_id}" data-link>${escapeHtml(row.name)}</a></td>
          <td class="num" data-col="best" data-label="${label(2)}"><a href="/throws/${row.best_throw_id}" data-link>${bestCellHtml(row)}</a></td>
          <td class="num" data-col="mean" data-label="${label(3)}">${formatSpeedNumber(row.mean_mps)}</td>
          <td class="num" data-col="median" data-label="${label(4)}">${formatSpeedNumber(row.median_mps)}</td>
          <td class="num" data-col="count" data-label="${label(5)}">${row.count}</td>
          <td class="num" data-col="trend" data-label="${label(6)}">${trend === null ? "–" : `${trend >= 0 ? "+" : "−"}${formatSpeedNumber(Math.abs(trend))}`}</td>
          <td class="csv">${athleteView ? "" : `<button type="button" class="secondary" data-csv="${row.athlete_id}" data-name="${escapeHtml(row.name)}" aria-label="CSV of ${escapeHtml(row.name)}'s throws">CSV</button>`}</td>
        </tr>`;
      })
      .join("") || `<tr><td colspan="${COLUMNS.length}" class="muted">No throws match these filters.</td></tr>`;
  board.querySelectorAll<HTMLButtonElement>("[data-csv]").forEach((b) =>
    b.addEventListener("click", () => void downloadCsv(`/api/athletes/${b.dataset.csv}/throws.csv${apiQuery ? `?${apiQuery}` : ""}`, `${b.dataset.name}-throws.csv`)),
  );
}
