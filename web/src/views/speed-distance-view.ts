// The speed-against-distance section of the history page: the chart (a fit and its spread per
// implement) and the same numbers as a table, for a screen reader and for a coach's notebook.
import { escapeHtml } from "../app/dom";
import { speedFactor, unitLabel } from "../app/speed-format";
import { BASE_CONFIG, BASE_LAYOUT, loadPlotly, untabToolbar } from "../charts/plotly-loader";
import { fitByImplement, pairsOf, speedDistanceTraces } from "../charts/speed-distance";
import type { ThrowPublic } from "../api/client";

export const SPEED_DISTANCE_HTML = `
  <section class="card" data-role="speed-distance-card">
    <h2>Release speed against distance</h2>
    <p class="muted" data-role="speed-distance-empty" hidden>No throws with a distance yet: type distances on the capture screen or in a session's table.</p>
    <div class="chart" data-role="speed-distance"></div>
    <table class="fit-table" data-role="fit-table"><caption>Fit per implement: distance = intercept + slope × release speed</caption>
      <thead><tr><th scope="col">Implement</th><th scope="col" class="num">Throws</th><th scope="col" class="num">Slope (m per ${"UNIT"})</th><th scope="col" class="num">Spread (m)</th></tr></thead>
      <tbody></tbody></table>
  </section>`;

export async function renderSpeedDistance(root: HTMLElement, throws: readonly ThrowPublic[]): Promise<void> {
  const pairs = pairsOf(throws);
  const fits = fitByImplement(pairs);
  const card = root.querySelector<HTMLElement>("[data-role=speed-distance-card]")!;
  card.querySelector<HTMLElement>("[data-role=speed-distance-empty]")!.hidden = pairs.length > 0;
  const table = card.querySelector<HTMLTableElement>("[data-role=fit-table]")!;
  table.hidden = pairs.length === 0;
  table.tHead!.innerHTML = table.tHead!.innerHTML.replace("UNIT", escapeHtml(unitLabel()));
  const f = speedFactor();
  table.tBodies[0]!.innerHTML = fits
    .map((fit) => `<tr data-kg="${fit.implement_kg}"><th scope="row">${fit.implement_kg} kg</th><td class="num">${fit.n}</td>
      <td class="num" data-role="slope">${fit.slope_m_per_mps === null ? "–" : (fit.slope_m_per_mps / f).toFixed(2)}</td>
      <td class="num" data-role="spread">${fit.spread_m === null ? "–" : `± ${fit.spread_m.toFixed(2)}`}</td></tr>`)
    .join("");
  const chart = card.querySelector<HTMLElement>("[data-role=speed-distance]")!;
  chart.hidden = pairs.length === 0;
  if (pairs.length === 0) return;
  const Plotly = await loadPlotly();
  await Plotly.react(chart, speedDistanceTraces(pairs, fits, f) as never, {
    ...BASE_LAYOUT,
    xaxis: { title: { text: `release speed (${unitLabel()})` } },
    yaxis: { title: { text: "distance (m)" } },
  } as never, BASE_CONFIG as never);
  untabToolbar(chart);
  chart.dataset.drawn = "true";
  chart.dataset.points = String(pairs.length);
}
