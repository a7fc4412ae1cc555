// History (athlete-first, phone layout): personal best, trend, the throw list; pick two throws
// to overlay them. A coach opens any athlete of their squads from here too.
import { api, call, downloadCsv, type AthletePublic, type AthleteTrends, type ThrowPublic } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml, fmt, fmtDate } from "../app/dom";
import type { Page } from "../app/router";
import { compareLabelAttr } from "../views/compare-label";
import { highgBadge } from "../views/highg-badge";
import { simulatedBadge } from "../views/simulated-badge";
import { verificationBadge } from "../views/verification-badge"; // issue 24 row 11 hook
import { CLEANUP_HTML, mountCleanup } from "../views/throw-cleanup";
import { renderSpeedDistance, SPEED_DISTANCE_HTML } from "../views/speed-distance-view";
import { drawFigure, purgeChart } from "../charts/plotly-loader";
import { openAthleteReport } from "../app/athlete-report";
import { formatSpeed, speedHtml, type SpeedInterval } from "../app/speed-format";
import { groupBySession, lastChoice, loadSessions, throwNumbers, type SessionPublic } from "../app/training-sessions";
import { implementBestsHtml } from "./implement-bests";
import { trendTableHtml } from "../views/trend-table";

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
      // Today: a coach lands on the athlete last captured on this phone (issue 23), an athlete on themself.
      const lastAthlete = lastChoice().athleteId;
      const wanted = params.athlete_id
        ? Number(params.athlete_id)
        : (ctx.user.athlete_id ?? (athletes.some((a) => a.id === lastAthlete) ? lastAthlete : athletes[0]?.id));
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
  // Trends and PB of measured throws only (nothing clipped, or the high-g add-on measured through
  // the clip), kept in the URL so a reload or a shared link shows the same.
  const measuredOnly = new URLSearchParams(location.search).get("measured") === "1";
  const picker =
    athletes.length > 1
      ? `<label>Athlete <select data-role="athlete">${athletes.map((a) => `<option value="${a.id}" ${a.id === athlete.id ? "selected" : ""}>${escapeHtml(a.name)}</option>`).join("")}</select></label>`
      : "";
  root.innerHTML = `
    <section class="card">
      <h1 data-role="athlete-name">${escapeHtml(athlete.name)}</h1>
      ${picker}
      <div class="peaks">
        <div>Best release speed <strong class="pb" data-role="pb">–</strong></div>
        <div>Throws <strong data-role="count">–</strong></div>
        <div>Best of the last 10 <strong data-role="rolling">–</strong></div>
      </div>
      ${wristHeightHtml(athlete, ctx.user?.role !== "athlete")}
      <div class="row">
        <button type="button" class="secondary" data-role="csv">Download CSV</button>
        <button type="button" class="secondary" data-role="report">Athlete report</button>
      </div>
    </section>
    <section class="card">
      <h2>Bests by implement</h2>
      <div data-role="bests"></div>
    </section>
    <section class="card">
      <h2>Release speed over time</h2>
      <label class="inline"><input type="checkbox" data-role="measured-only" style="width:auto" ${measuredOnly ? "checked" : ""} /> Measured peaks only (leave out reconstructed ones)</label>
      <div class="chart" data-role="trend" role="figure" aria-label="Release speed over time; the same numbers are in the table below"></div>
      <details data-role="trend-table-box"><summary>The trend as a table</summary><div data-role="trend-table-host"></div></details>
    </section>
    ${SPEED_DISTANCE_HTML}
    <section class="card">
      <h2>Throws</h2>
      <p class="muted">By training session, newest first. Tick two throws to see them overlaid, aligned at release.</p>
      <button type="button" data-role="compare" disabled>Compare the two ticked throws</button>
      ${ctx.user?.role !== "athlete" ? CLEANUP_HTML : ""}
      <ul class="throw-list" data-role="throws"></ul>
      <button type="button" class="secondary" data-role="more" hidden>Show all throws</button>
    </section>`;
  const trendChart = el(root, "trend");
  root.querySelector<HTMLSelectElement>("[data-role=athlete]")?.addEventListener("change", (e) => ctx.go(`/history/${(e.target as HTMLSelectElement).value}`));
  el(root, "csv").addEventListener("click", () => void downloadCsv(`/api/athletes/${athlete.id}/throws.csv`, `${athlete.name}-throws.csv`));
  root.querySelector<HTMLFormElement>("[data-role=wrist-form]")?.addEventListener("submit", (event) => {
    event.preventDefault();
    const input = (event.target as HTMLFormElement).querySelector<HTMLInputElement>("input[name=wrist]")!;
    const value = input.value.trim() === "" ? null : Number(input.value);
    const status = el(root, "wrist-result");
    call(api.PATCH("/api/athletes/{athlete_id}", { params: { path: { athlete_id: athlete.id } }, body: { standing_wrist_height_m: value } }))
      .then((saved) => {
        athlete.standing_wrist_height_m = saved.standing_wrist_height_m;
        status.textContent = "Saved: release heights of this athlete now read from the ground.";
        if (saved.standing_wrist_height_m === null) status.textContent = "Cleared: release heights read from the start position.";
      })
      .catch((error: unknown) => (status.textContent = `Not saved: ${(error as Error).message}`));
  });
  root.querySelector<HTMLInputElement>("[data-role=measured-only]")?.addEventListener("change", (e) =>
    ctx.go(`/history/${athlete.id}${(e.target as HTMLInputElement).checked ? "?measured=1" : ""}`));
  el(root, "report").addEventListener("click", () => void openAthleteReport(athlete.id).catch((e: unknown) => alert((e as Error).message)));

  // The chart's figure is asked for with the numbers, not after them (time to first chart).
  const figureRequest = call(api.GET("/api/athletes/{athlete_id}/figures/trend", { params: { path: { athlete_id: athlete.id }, query: { rolling_n: 10, measured_only: measuredOnly } } }));
  figureRequest.catch(() => {}); // its error is reported where it is awaited, below
  const [trends, throws, { sessions }]: [AthleteTrends, ThrowPublic[], { sessions: SessionPublic[] }] = await Promise.all([
    call(api.GET("/api/athletes/{athlete_id}/trends", { params: { path: { athlete_id: athlete.id }, query: { rolling_n: 10, measured_only: measuredOnly } } })),
    call(api.GET("/api/throws", { params: { query: { athlete_id: athlete.id, limit: 200 } } })),
    loadSessions(ctx.db),
  ]);
  const pb = trends.personal_best;
  // The headline best is a link to its throw; per implement, measured apart: the table below.
  el(root, "pb").innerHTML = pb ? `<a href="/throws/${pb.throw_id}" data-link>${speedHtml(pb.peak_speed_mps, pb as SpeedInterval)}</a> <span class="muted">${pb.implement_kg} kg</span>` : "–";
  el(root, "bests").innerHTML = implementBestsHtml(trends);
  el(root, "trend-table-host").innerHTML = trendTableHtml(trends.per_day);
  if (pb) el(root, "pb").dataset.value = String(pb.peak_speed_mps);
  el(root, "count").textContent = String(trends.count);
  el(root, "rolling").textContent = formatSpeed(trends.rolling_best_mps.at(-1));

  const list = el(root, "throws");
  const numbers = throwNumbers(throws);
  list.replaceChildren(...groupBySession(throws, sessions).flatMap(({ session_id, title, rows }) => [groupHead(session_id, title, rows.length), ...rows.map((t) => throwRow(t, pb?.throw_id === t.id, numbers.get(t.id)))]));
  // Today: the session last captured on this phone is the one opened and scrolled to.
  const last = lastChoice();
  const lastHead = last.sessionId !== null ? list.querySelector<HTMLElement>(`li.group-head[data-session-id="${last.sessionId}"]`) : null;
  if (lastHead) {
    lastHead.dataset.last = "true";
    lastHead.scrollIntoView({ block: "start" });
  }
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
  const cleanup = root.querySelector<HTMLElement>("[data-role=cleanup]");
  if (cleanup) mountCleanup(cleanup.parentElement!, list, () => ctx.go(location.pathname + location.search));
  const compare = el<HTMLButtonElement>(root, "compare");
  list.addEventListener("change", () => {
    compare.disabled = list.querySelectorAll("input:checked").length !== 2;
  });
  compare.addEventListener("click", () => {
    const [a, b] = [...list.querySelectorAll<HTMLInputElement>("input:checked")].map((i) => i.value);
    if (a && b) ctx.go(`/throws/${a}?compare=${b}`);
  });

  void renderSpeedDistance(root, throws);
  const figure = await figureRequest;
  await drawFigure(trendChart, figure as { data?: unknown; layout?: unknown });
  trendChart.dataset.drawn = "true";
  return () => {
    void purgeChart(trendChart);
    const sd = root.querySelector<HTMLElement>("[data-role=speed-distance]");
    if (sd) void purgeChart(sd);
  };
}

/** Date and time to the second: two throws of one minute are told apart. */
function fmtTime(iso: string): string {
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString(undefined, { dateStyle: "medium", timeStyle: "medium" });
}

function groupHead(sessionId: number | null, title: string, count: number): HTMLLIElement {
  const li = document.createElement("li");
  li.className = "group-head";
  li.dataset.sessionId = sessionId === null ? "" : String(sessionId);
  li.innerHTML = `<strong>${escapeHtml(title)}</strong> <span class="muted">${count} ${count === 1 ? "throw" : "throws"}</span>${sessionId === null ? "" : ` <a href="/sessions/${sessionId}" data-link>session page and distances</a>`}`;
  return li;
}

function throwRow(t: ThrowPublic, isPb: boolean, number: number | undefined): HTMLLIElement {
  const li = document.createElement("li");
  li.dataset.throwId = t.id;
  li.dataset.simulated = String(t.simulated === true);
  const when = `${number === undefined ? "" : `#${number} · `}${fmtTime(t.captured_at)}`;
  const tags = (t as { tags?: string[] }).tags ?? [];
  li.innerHTML = `
    <label class="row" style="display:flex;flex-direction:row;align-items:center;gap:.6rem">
      <input type="checkbox" value="${t.id}" style="width:auto" aria-label="${compareLabelAttr(t)}" />
      <a href="/throws/${t.id}" data-link style="flex:1">
        <span>${when} · ${t.implement_kg} kg${t.measured_distance_m !== null ? ` · ${fmt(t.measured_distance_m, 2, "m")}` : ""}${tags.length ? ` · ${tags.map((x) => `<span class="badge">${escapeHtml(x)}</span>`).join(" ")}` : ""}</span>
        <strong class="${isPb ? "pb" : ""}" data-role="peak">${speedHtml(t.peak_speed_mps, t as SpeedInterval)}${isPb ? " PB" : ""}</strong>${highgBadge(t)}${simulatedBadge(t)}${verificationBadge(t)}
      </a>
    </label>`;
  return li;
}

/** The athlete's standing wrist height: what turns a release height above the start position
 * into one above the ground. A coach can set it; an athlete sees it. */
function wristHeightHtml(athlete: AthletePublic, canEdit: boolean): string {
  const value = athlete.standing_wrist_height_m;
  if (!canEdit) return value === null ? "" : `<p class="muted">Standing wrist height ${fmt(value, 2, "m")}</p>`;
  return `
    <details data-role="profile"><summary>Standing wrist height: ${value === null ? "not set" : fmt(value, 2, "m")}</summary>
      <form class="row" data-role="wrist-form">
        <label>Wrist height standing, arm hanging (m) <input name="wrist" type="number" min="0.3" max="2.5" step="0.01" value="${value ?? ""}" placeholder="e.g. 0.85" /></label>
        <button type="submit">Save</button>
      </form>
      <p class="muted" data-role="wrist-result" role="status">Release heights are measured from the start position; with this they are given above the ground, and the 3D ground is drawn at it.</p>
    </details>`;
}
