// The squad page's release speed against distance (issue 23): each athlete's throws per
// implement with the fit and its spread (the history page's definition, charts/speed-distance.ts),
// drawn in one chart and given as a table, athlete by athlete.
import { escapeHtml } from "../app/dom";
import { speedFactor, unitLabel } from "../app/speed-format";
import { BASE_CONFIG, BASE_LAYOUT, loadPlotly, untabToolbar } from "../charts/plotly-loader";
import { fitByImplement, pairsOf, speedDistanceTraces, type SpeedDistanceFit, type SpeedDistancePair } from "../charts/speed-distance";
import type { ThrowPublic } from "../api/client";

export const SQUAD_SPEED_DISTANCE_HTML = `
  <section class="card" data-role="squad-speed-distance-card">
    <h2>Release speed against distance</h2>
    <p class="muted" data-role="squad-speed-distance-empty" hidden>No throws with a distance match these filters: type distances on the capture screen or in a session's table.</p>
    <div class="chart" data-role="squad-speed-distance"></div>
    <table class="fit-table" data-role="squad-fit-table"><caption>Fit per athlete and implement: distance = intercept + slope × release speed; spread is how far single throws stray from the line</caption>
      <thead><tr><th scope="col">Athlete</th><th scope="col">Implement</th><th scope="col" class="num">Throws</th><th scope="col" class="num" data-role="slope-head">Slope</th><th scope="col" class="num">Spread (m)</th></tr></thead>
      <tbody></tbody></table>
  </section>`;

export interface AthleteFits {
  athlete_id: number;
  name: string;
  pairs: SpeedDistancePair[];
  fits: SpeedDistanceFit[];
}

/** Athletes in `names` order (the board's), each with their pairs and fits; none without pairs. */
export function squadFits(throws: readonly ThrowPublic[], names: readonly { athlete_id: number; name: string }[]): AthleteFits[] {
  return names
    .map(({ athlete_id, name }) => {
      const pairs = pairsOf(throws.filter((t) => t.athlete_id === athlete_id));
      return { athlete_id, name, pairs, fits: fitByImplement(pairs) };
    })
    .filter((a) => a.pairs.length > 0);
}

export function squadFitRowsHtml(athletes: readonly AthleteFits[], factor: number): string {
  return athletes
    .flatMap((a) => a.fits.map((fit) => `<tr data-athlete-id="${a.athlete_id}" data-kg="${fit.implement_kg}"><th scope="row">${escapeHtml(a.name)}</th><td>${fit.implement_kg} kg</td>
      <td class="num" data-role="n">${fit.n}</td>
      <td class="num" data-role="slope">${fit.slope_m_per_mps === null ? "–" : (fit.slope_m_per_mps / factor).toFixed(2)}</td>
      <td class="num" data-role="spread">${fit.spread_m === null ? "–" : `± ${fit.spread_m.toFixed(2)}`}</td></tr>`))
    .join("");
}

export async function renderSquadSpeedDistance(root: HTMLElement, throws: readonly ThrowPublic[], names: readonly { athlete_id: number; name: string }[]): Promise<void> {
  const card = root.querySelector<HTMLElement>("[data-role=squad-speed-distance-card]");
  if (!card) return;
  const athletes = squadFits(throws, names);
  const f = speedFactor();
  card.querySelector<HTMLElement>("[data-role=squad-speed-distance-empty]")!.hidden = athletes.length > 0;
  const table = card.querySelector<HTMLTableElement>("[data-role=squad-fit-table]")!;
  table.hidden = athletes.length === 0;
  card.querySelector<HTMLElement>("[data-role=slope-head]")!.textContent = `Slope (m per ${unitLabel()})`;
  table.tBodies[0]!.innerHTML = squadFitRowsHtml(athletes, f);
  const chart = card.querySelector<HTMLElement>("[data-role=squad-speed-distance]")!;
  chart.hidden = athletes.length === 0;
  if (athletes.length === 0) return;
  const traces = athletes.flatMap((a) => speedDistanceTraces(a.pairs, a.fits, f).map((t) => ({ ...t, name: `${a.name} · ${String(t.name)}`, legendgroup: String(a.athlete_id) })));
  const Plotly = await loadPlotly();
  await Plotly.react(chart, traces as never, {
    ...BASE_LAYOUT,
    xaxis: { title: { text: `release speed (${unitLabel()})` } },
    yaxis: { title: { text: "distance (m)" } },
  } as never, BASE_CONFIG as never);
  untabToolbar(chart);
  chart.dataset.drawn = "true";
  chart.dataset.points = String(athletes.reduce((n, a) => n + a.pairs.length, 0));
}
