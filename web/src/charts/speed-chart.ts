// Speed over time with the release marked (a line at its time, the number beside it) and, when
// the server has given one, the range the release speed likely lies in as a band; a second
// throw can be drawn over it for comparison.
import type { PathData } from "../scene/path-data";
import { formatSpeed, speedFactor, unitLabel } from "../app/speed-format";
import { BASE_CONFIG, BASE_LAYOUT, loadPlotly, untabToolbar } from "./plotly-loader";

// The compared throw in a darker orange than the 3D overlay (#f08a24 is 2.5:1 on white; a
// line needs 3:1, WCAG 1.4.11): #c05f00 is 4.3:1.
const COLORS = ["#1f6f8b", "#c05f00"];

export async function drawSpeedChart(root: HTMLElement, paths: readonly PathData[], cursor_s: number | null = null): Promise<void> {
  const Plotly = await loadPlotly();
  const traces: unknown[] = [];
  const annotations: unknown[] = [];
  const releases: unknown[] = [];
  let banded = false;
  const factor = speedFactor(); // the coach's unit setting
  const unit = unitLabel();
  paths.forEach((path, k) => {
    const color = COLORS[k % COLORS.length];
    traces.push({
      type: "scatter",
      mode: "lines",
      name: path.label,
      x: Array.from(path.time_s),
      y: Array.from(path.speed_mps, (v) => v * factor),
      line: { color, width: 2 },
      hovertemplate: `%{x:.3f} s<br>%{y:.2f} ${unit}<extra></extra>`,
    });
    const r = path.release_index;
    const peak_t = path.time_s[r] ?? 0;
    const peak_v = path.speed_mps[r] ?? 0;
    traces.push({
      type: "scatter",
      mode: "markers",
      name: `${path.label} peak`,
      showlegend: false,
      x: [peak_t],
      y: [peak_v * factor],
      marker: { color, size: 10, symbol: "diamond", line: { color: "#000", width: 1 } },
      hoverinfo: "skip",
    });
    annotations.push({ x: peak_t, y: peak_v * factor, text: `release ${formatSpeed(peak_v)}`, showarrow: true, arrowhead: 2, ax: -40, ay: -24 - k * 22 });
    releases.push({ type: "line", name: `release ${k}`, x0: peak_t, x1: peak_t, yref: "paper", y0: 0, y1: 1, line: { color, width: 1.5, dash: "dash" } });
    const range = path.release_range_mps;
    if (range && path.time_s.length > 1) {
      const t0 = path.time_s[0] ?? 0;
      const t1 = path.time_s[path.time_s.length - 1] ?? t0;
      // a filled trace, not a layout shape: it has a legend entry that says what it is
      traces.unshift({
        type: "scatter", mode: "lines", fill: "toself", name: bandName(path, paths.length),
        x: [t0, t1, t1, t0, t0], y: [range[0], range[0], range[1], range[1], range[0]].map((v) => v * factor),
        line: { width: 0 }, fillcolor: k === 0 ? "rgba(31,111,139,0.18)" : "rgba(192,95,0,0.18)", hoverinfo: "skip",
      });
      banded = true;
    }
  });
  const cursor = cursor_s === null ? [] : [{ type: "line", x0: cursor_s, x1: cursor_s, yref: "paper", y0: 0, y1: 1, line: { color: "#ff4d6d", width: 1 } }];
  const shapes = [...releases, ...cursor];
  await Plotly.react(
    root,
    traces,
    {
      ...BASE_LAYOUT,
      xaxis: { title: { text: "time (s)" }, zeroline: false },
      yaxis: { title: { text: `hand speed (${unit})` }, rangemode: "tozero" },
      annotations,
      shapes,
      showlegend: paths.length > 1 || banded,
      legend: { orientation: "h", x: 0, xanchor: "left", y: 1.02, yanchor: "bottom" },
    },
    BASE_CONFIG,
  );
  untabToolbar(root);
}

/** "likely release speed" (one throw) or "… of this throw" when two are drawn. */
export function bandName(path: Pick<PathData, "label">, shown: number): string {
  return shown > 1 ? `likely release speed, ${path.label}` : "likely release speed";
}
