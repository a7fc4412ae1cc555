// Squad dashboard (coach): leaderboard, each athlete's distribution and trend, filters by
// implement and date, CSV downloads.
import { api, call, downloadCsv, type SquadComparison, type SquadPublic } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml, fmt } from "../app/dom";
import type { Page } from "../app/router";
import { BASE_CONFIG, BASE_LAYOUT, drawFigure, loadPlotly, purgeChart } from "../charts/plotly-loader";

interface Filters {
  implement_kg: number | null;
  date_from: string | null;
  date_to: string | null;
}

export function page(ctx: AppContext): Page {
  return {
    async mount(root) {
      if (!ctx.user || ctx.user.role === "athlete") {
        root.innerHTML = `<section class="card narrow"><h1>Squad</h1><p>The squad dashboard is for coaches. <a href="/login" data-link>Log in</a> as a coach.</p></section>`;
        return () => {};
      }
      let squads: SquadPublic[];
      try {
        squads = await call(api.GET("/api/squads"));
      } catch (error) {
        root.innerHTML = `<section class="card"><h1>Squad</h1><p class="error">${escapeHtml((error as Error).message)}</p></section>`;
        return () => {};
      }
      if (squads.length === 0) {
        root.innerHTML = `<section class="card"><h1>Squad</h1><p>No squads yet.</p></section>`;
        return () => {};
      }
      const params = new URLSearchParams(location.search);
      root.innerHTML = `
        <section class="card">
          <h1>Squad</h1>
          <form class="filters" data-role="filters">
            <label>Squad <select name="squad">${squads.map((s) => `<option value="${s.id}">${escapeHtml(s.name)}</option>`).join("")}</select></label>
            <label>Implement <select name="implement"><option value="">all</option>${[0.75, 1, 1.5, 1.6, 1.75, 2].map((kg) => `<option value="${kg}">${kg} kg</option>`).join("")}</select></label>
            <label>From <input type="date" name="from" /></label>
            <label>To <input type="date" name="to" /></label>
          </form>
        </section>
        <section class="card">
          <h2>Leaderboard</h2>
          <table><thead><tr><th>#</th><th>Athlete</th><th class="num">Best (m/s)</th><th class="num">Median</th><th class="num">Throws</th><th class="num">Trend (m/s per week)</th><th></th></tr></thead>
          <tbody data-role="board"></tbody></table>
        </section>
        <div class="two-col">
          <section class="card"><h2>Distributions</h2><div class="chart" data-role="dist"></div></section>
          <section class="card"><h2>Trends (best of the last 10)</h2><div class="chart" data-role="trends"></div></section>
        </div>`;
      const form = el<HTMLFormElement>(root, "filters");
      const squadSelect = form.elements.namedItem("squad") as HTMLSelectElement;
      if (params.get("squad")) squadSelect.value = params.get("squad")!;
      void import("./squad-leaderboard-toggle").then((m) => m.mountLeaderboardToggle(form, squads, squadSelect));
      const dist = el(root, "dist");
      const trends = el(root, "trends");
      let generation = 0;
      const refresh = async () => {
        const g = ++generation;
        const data = new FormData(form);
        const filters: Filters = {
          implement_kg: data.get("implement") ? Number(data.get("implement")) : null,
          date_from: (data.get("from") as string) || null,
          date_to: (data.get("to") as string) || null,
        };
        const squadId = Number(data.get("squad"));
        const query = { implement_kg: filters.implement_kg, date_from: filters.date_from, date_to: filters.date_to };
        const [comparison, figure] = await Promise.all([
          call(api.GET("/api/squads/{squad_id}/comparison", { params: { path: { squad_id: squadId }, query } })),
          call(api.GET("/api/squads/{squad_id}/figures/comparison", { params: { path: { squad_id: squadId }, query } })),
        ]);
        if (g !== generation) return;
        renderBoard(root, comparison, filters);
        await drawFigure(dist, figure as { data?: unknown; layout?: unknown });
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
            y: t.rolling_best_mps,
            marker: { size: 4 },
          })),
          { ...BASE_LAYOUT, yaxis: { title: { text: "peak hand speed (m/s)" } }, xaxis: { type: "date" } },
          BASE_CONFIG,
        );
        root.dataset.loaded = "true";
      };
      form.addEventListener("change", () => void refresh().catch(showError));
      const showError = (error: unknown) => {
        el(root, "board").innerHTML = `<tr><td colspan="7" class="error">${escapeHtml((error as Error).message)}</td></tr>`;
      };
      await refresh().catch(showError);
      return () => {
        generation++;
        void purgeChart(dist);
        void purgeChart(trends);
      };
    },
  };
}

function renderBoard(root: HTMLElement, comparison: SquadComparison, filters: Filters): void {
  const byId = new Map(comparison.athletes.map((a) => [a.athlete_id, a]));
  const query = new URLSearchParams();
  if (filters.implement_kg !== null) query.set("implement_kg", String(filters.implement_kg));
  if (filters.date_from) query.set("date_from", filters.date_from);
  if (filters.date_to) query.set("date_to", filters.date_to);
  const board = el(root, "board");
  board.innerHTML =
    comparison.leaderboard
      .map((entry) => {
        const a = byId.get(entry.athlete_id);
        const slope = a?.trend_slope_mps_per_day;
        return `<tr data-athlete-id="${entry.athlete_id}">
          <td>${entry.rank}</td>
          <td><a href="/history/${entry.athlete_id}" data-link>${escapeHtml(entry.name)}</a></td>
          <td class="num"><a href="/throws/${entry.best_throw_id}" data-link>${fmt(entry.best_peak_speed_mps, 2)}</a></td>
          <td class="num">${fmt(a?.median_peak_speed_mps, 2)}</td>
          <td class="num">${a?.count ?? 0}</td>
          <td class="num">${slope === null || slope === undefined ? "–" : `${slope >= 0 ? "+" : ""}${(slope * 7).toFixed(2)}`}</td>
          <td><button type="button" class="secondary" data-csv="${entry.athlete_id}" data-name="${escapeHtml(entry.name)}">CSV</button></td>
        </tr>`;
      })
      .join("") || `<tr><td colspan="7" class="muted">No throws match these filters.</td></tr>`;
  board.querySelectorAll<HTMLButtonElement>("[data-csv]").forEach((b) =>
    b.addEventListener("click", () => void downloadCsv(`/api/athletes/${b.dataset.csv}/throws.csv?${query}`, `${b.dataset.name}-throws.csv`)),
  );
}
