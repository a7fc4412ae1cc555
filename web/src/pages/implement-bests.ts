// Bests per implement (issue 23, point 3): a best with a 0.75 kg discus is not a best with 1 kg,
// and a reconstructed peak ("≈", a range) is not a measured one, so each implement shows its
// best throw (marked when reconstructed, with its range) beside its best measured throw, and
// every best is a link to that throw. No DOM here: it returns HTML, unit-tested in node.
import type { AthleteTrends } from "../api/client";
import { speedHtml, type SpeedInterval } from "../app/speed-format";

type ImplementStats = AthleteTrends["by_implement"][number];
type BestPoint = ImplementStats["best"];

function bestLink(best: BestPoint | null | undefined, role: string): string {
  if (!best) return `<span class="muted" data-role="${role}">none measured</span>`;
  const day = best.captured_at.slice(0, 10);
  return `<a href="/throws/${best.throw_id}" data-link data-role="${role}">${speedHtml(best.peak_speed_mps, best as SpeedInterval)}</a> <span class="muted">${day}</span>`;
}

/** A table row per implement: best, best measured, throws (measured / reconstructed). */
export function implementBestsHtml(trends: Pick<AthleteTrends, "by_implement">): string {
  if (trends.by_implement.length === 0) return `<p class="muted">No throws yet.</p>`;
  const rows = trends.by_implement
    .map(
      (s) => `<tr data-implement-kg="${s.implement_kg}">
        <th scope="row">${s.implement_kg} kg</th>
        <td>${bestLink(s.best, "best")}</td>
        <td>${bestLink(s.best_measured, "best-measured")}</td>
        <td class="num">${s.count} <span class="muted">(${s.measured_count} measured, ${s.reconstructed_count} reconstructed)</span></td>
      </tr>`,
    )
    .join("");
  return `<table class="bests" data-role="implement-bests">
    <thead><tr><th scope="col">Implement</th><th scope="col">Best</th><th scope="col">Best measured</th><th scope="col">Throws</th></tr></thead>
    <tbody>${rows}</tbody></table>
    <p class="muted">≈ reconstructed: the wrist sensor saturated near the peak, so the number is an estimate; the range in brackets is where the true peak likely lies.</p>`;
}
