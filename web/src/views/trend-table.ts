// The trend chart's numbers as a table (issue 23: a chart needs a text alternative a screen
// reader can walk and a coach can copy): one row per training day, newest first.
import { escapeHtml } from "../app/dom";
import { formatSpeed, type SpeedUnit } from "../app/speed-format";
import type { AthleteTrends } from "../api/client";

type Day = AthleteTrends["per_day"][number];

export function trendTableHtml(days: readonly Day[], unit?: SpeedUnit): string {
  if (days.length === 0) return `<p class="muted" data-role="trend-table-empty">No throws yet.</p>`;
  const rows = [...days]
    .sort((a, b) => String(b.date).localeCompare(String(a.date)))
    .map((d) => `<tr data-date="${escapeHtml(String(d.date))}"><th scope="row">${escapeHtml(String(d.date))}</th><td class="num">${d.count}</td>
      <td class="num" data-role="day-best">${formatSpeed(d.best_peak_speed_mps, unit)}</td><td class="num">${formatSpeed(d.mean_peak_speed_mps, unit)}</td></tr>`)
    .join("");
  return `<table class="fit-table" data-role="trend-table"><caption>Release speed per training day, newest first</caption>
    <thead><tr><th scope="col">Day</th><th scope="col" class="num">Throws</th><th scope="col" class="num">Best</th><th scope="col" class="num">Mean</th></tr></thead>
    <tbody>${rows}</tbody></table>`;
}
