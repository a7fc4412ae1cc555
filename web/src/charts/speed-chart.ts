// Speed over time, peak marked; a second throw can be drawn over it for comparison.
import type { PathData } from "../scene/path-data";
import { formatSpeed, speedFactor, unitLabel } from "../app/speed-format";
import { BASE_CONFIG, BASE_LAYOUT, loadPlotly } from "./plotly-loader";

// The compared throw in a darker orange than the 3D overlay (#f08a24 is 2.5:1 on white; a
// line needs 3:1, WCAG 1.4.11): #c05f00 is 4.3:1.
const COLORS = ["#1f6f8b", "#c05f00"];

export async function drawSpeedChart(root: HTMLElement, paths: readonly PathData[], cursor_s: number | null = null): Promise<void> {
  const Plotly = await loadPlotly();
  const traces: unknown[] = [];
  const annotations: unknown[] = [];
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
    annotations.push({ x: peak_t, y: peak_v * factor, text: `peak ${formatSpeed(peak_v)}`, showarrow: true, arrowhead: 2, ax: -40, ay: -24 - k * 22 });
  });
  const shapes = cursor_s === null ? [] : [{ type: "line", x0: cursor_s, x1: cursor_s, yref: "paper", y0: 0, y1: 1, line: { color: "#ff4d6d", width: 1 } }];
  await Plotly.react(
    root,
    traces,
    {
      ...BASE_LAYOUT,
      xaxis: { title: { text: "time (s)" }, zeroline: false },
      yaxis: { title: { text: `hand speed (${unit})` }, rangemode: "tozero" },
      annotations,
      shapes,
      showlegend: paths.length > 1,
    },
    BASE_CONFIG,
  );
}
