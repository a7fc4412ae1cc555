// History (athlete-first, phone layout): personal best, trend, the throw list; pick two throws
// to overlay them. A coach opens any athlete of their squads from here too.
import { api, call, downloadCsv, type AthletePublic, type AthleteTrends, type ThrowPublic } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml, fmt, fmtDate } from "../app/dom";
import type { Page } from "../app/router";
import { compareLabelAttr } from "../views/compare-label";
import { highgBadge } from "../views/highg-badge";
import { drawFigure, purgeChart } from "../charts/plotly-loader";

const RECENT_ROWS = 30;

export function page(ctx: AppContext): Page {
  return {
    async mount(root, params) {
      if (!ctx.user) {
        root.innerHTML = `<section class="card narrow"><h1>History</h1><p><a href="/login" data-link>Log in</a> to see your throws.</p></section>`;
        return () => {};
      }
      root.innerHTML = `<section class="card"><h1>History</h1><p class="muted">Loading…</p></section>`;
      let athletes: AthletePublic[];
      try {
        athletes = await call(api.GET("/api/athletes"));
      } catch (error) {
        root.innerHTML = `<section class="card"><h1>History</h1><p class="error">Could not load the athletes: ${escapeHtml((error as Error).message)}</p></section>`;
        return () => {};
      }
      const wanted = params.athlete_id ? Number(params.athlete_id) : (ctx.user.athlete_id ?? athletes[0]?.id);
      const athlete = athletes.find((a) => a.id === wanted);
      if (!athlete) {
        root.innerHTML = `<section class="card"><h1>History</h1><p>${athletes.length ? "Athlete not found." : "No athletes yet."}</p></section>`;
        return () => {};
      }
      return renderHistory(root, ctx, athlete, athletes);
    },
  };
}

async function renderHistory(root: HTMLElement, ctx: AppContext, athlete: AthletePublic, athletes: AthletePublic[]): Promise<() => void> {
  const picker =
    athletes.length > 1
      ? `<label>Athlete <select data-role="athlete">${athletes.map((a) => `<option value="${a.id}" ${a.id === athlete.id ? "selected" : ""}>${escapeHtml(a.name)}</option>`).join("")}</select></label>`
      : "";
  root.innerHTML = `
    <section class="card">
      <h1 data-role="athlete-name">${escapeHtml(athlete.name)}</h1>
      ${picker}
      <div class="peaks">
        <div>Personal best <strong class="pb" data-role="pb">–</strong></div>
        <div>Throws <strong data-role="count">–</strong></div>
        <div>Best of the last 10 <strong data-role="rolling">–</strong></div>
      </div>
      <button type="button" class="secondary" data-role="csv">Download CSV</button>
    </section>
    <section class="card">
      <h2>Peak hand speed over time</h2>
      <div class="chart" data-role="trend"></div>
    </section>
    <section class="card">
      <h2>Throws</h2>
      <p class="muted">Tick two throws to see them overlaid.</p>
      <button type="button" data-role="compare" disabled>Compare the two ticked throws</button>
      <ul class="throw-list" data-role="throws"></ul>
      <button type="button" class="secondary" data-role="more" hidden>Show all throws</button>
    </section>`;
  const trendChart = el(root, "trend");
  root.querySelector<HTMLSelectElement>("[data-role=athlete]")?.addEventListener("change", (e) => ctx.go(`/history/${(e.target as HTMLSelectElement).value}`));
  el(root, "csv").addEventListener("click", () => void downloadCsv(`/api/athletes/${athlete.id}/throws.csv`, `${athlete.name}-throws.csv`));

  // The chart's figure is asked for with the numbers, not after them (time to first chart).
  const figureRequest = call(api.GET("/api/athletes/{athlete_id}/figures/trend", { params: { path: { athlete_id: athlete.id }, query: { rolling_n: 10 } } }));
  figureRequest.catch(() => {}); // its error is reported where it is awaited, below
  const [trends, throws]: [AthleteTrends, ThrowPublic[]] = await Promise.all([
    call(api.GET("/api/athletes/{athlete_id}/trends", { params: { path: { athlete_id: athlete.id }, query: { rolling_n: 10 } } })),
    call(api.GET("/api/throws", { params: { query: { athlete_id: athlete.id, limit: 200 } } })),
  ]);
  const pb = trends.personal_best;
  el(root, "pb").textContent = pb ? fmt(pb.peak_speed_mps, 2, "m/s") : "–";
  if (pb) el(root, "pb").dataset.value = String(pb.peak_speed_mps);
  el(root, "count").textContent = String(trends.count);
  el(root, "rolling").textContent = fmt(trends.rolling_best_mps.at(-1), 2, "m/s");

  const list = el(root, "throws");
  list.replaceChildren(
    ...throws.map((t) => {
      const li = document.createElement("li");
      li.dataset.throwId = t.id;
      const isPb = pb?.throw_id === t.id;
      li.innerHTML = `
        <label class="row" style="display:flex;flex-direction:row;align-items:center;gap:.6rem">
          <input type="checkbox" value="${t.id}" style="width:auto" aria-label="${compareLabelAttr(t)}" />
          <a href="/throws/${t.id}" data-link style="flex:1">
            <span>${fmtDate(t.captured_at)} · ${t.implement_kg} kg${t.measured_distance_m !== null ? ` · ${fmt(t.measured_distance_m, 2, "m")}` : ""}</span>
            <strong class="${isPb ? "pb" : ""}" data-role="peak">${fmt(t.peak_speed_mps, 2, "m/s")}${isPb ? " PB" : ""}</strong>
            ${highgBadge(t)}
          </a>
        </label>`;
      return li;
    }),
  );
  if (throws.length === 0) list.innerHTML = `<li class="muted">No throws yet.</li>`;
  // A phone screen shows the recent ones; the rest are one tap away.
  const more = el<HTMLButtonElement>(root, "more");
  const rows = [...list.querySelectorAll<HTMLElement>("li[data-throw-id]")];
  if (rows.length > RECENT_ROWS) {
    rows.slice(RECENT_ROWS).forEach((li) => (li.hidden = true));
    more.hidden = false;
    more.textContent = `Show all ${rows.length} throws`;
    more.addEventListener("click", () => {
      rows.forEach((li) => (li.hidden = false));
      more.hidden = true;
    });
  }
  const compare = el<HTMLButtonElement>(root, "compare");
  list.addEventListener("change", () => {
    compare.disabled = list.querySelectorAll("input:checked").length !== 2;
  });
  compare.addEventListener("click", () => {
    const [a, b] = [...list.querySelectorAll<HTMLInputElement>("input:checked")].map((i) => i.value);
    if (a && b) ctx.go(`/throws/${a}?compare=${b}`);
  });

  const figure = await figureRequest;
  await drawFigure(trendChart, figure as { data?: unknown; layout?: unknown });
  trendChart.dataset.drawn = "true";
  return () => void purgeChart(trendChart);
}
