// plotly.js, the cartesian bundle (scatter, bar and box are all the app and the server's figures
// draw): 1.4 MB, 377 KB as brotli. A dynamic import makes its own chunk, so a page's first
// paint does not wait for it; the service worker still caches it at install for offline use.
import { chartSizeFor } from "./chart-size";

type PlotlyApi = typeof import("plotly.js-cartesian-dist-min");
type PlotlyModule = Pick<PlotlyApi, "react" | "purge" | "Plots">;

let loading: Promise<PlotlyModule> | null = null;

export function loadPlotly(): Promise<PlotlyModule> {
  // The UMD bundle arrives as a default export; a plain ESM build would not have one.
  // A failed load (offline before the service worker had cached it) is not kept: the next call retries.
  loading ??= import("plotly.js-cartesian-dist-min")
    .then((m) => (m as unknown as { default?: PlotlyModule }).default ?? m)
    .catch((error: unknown) => {
      loading = null;
      throw error;
    });
  return loading;
}

export const BASE_LAYOUT: Record<string, unknown> = {
  margin: { l: 50, r: 16, t: 28, b: 44 },
  autosize: true,
  paper_bgcolor: "rgba(0,0,0,0)",
  plot_bgcolor: "rgba(0,0,0,0)",
  font: { family: "system-ui, sans-serif", size: 12, color: "#1b2733" },
  legend: { orientation: "h", y: -0.25 },
};

// A short toolbar: the lasso/box select and the +/- zoom buttons do nothing useful on these
// charts, and a shorter bar leaves room for the title on a phone.
export const BASE_CONFIG: Record<string, unknown> = {
  responsive: true,
  displaylogo: false,
  modeBarButtonsToRemove: ["select2d", "lasso2d", "zoomIn2d", "zoomOut2d", "autoScale2d"],
};

/** Draws a figure the server built (plotly figure JSON). */
export async function drawFigure(root: HTMLElement, figure: { data?: unknown; layout?: unknown }): Promise<void> {
  const Plotly = await loadPlotly();
  const data = Array.isArray(figure.data) ? figure.data : [];
  const layout: Record<string, unknown> = { ...BASE_LAYOUT, ...((figure.layout as Record<string, unknown> | undefined) ?? {}) };
  delete layout.template; // the server's template would override our colours and fonts
  keepTitleBelowToolbar(layout);
  // The legend goes below the plot, clear of the x-axis title, with the height sized in pixels
  // from the width it is drawn at (chart-size.ts), so a phone's plot stays readable.
  const names = (data as { name?: unknown; showlegend?: unknown }[]).filter((t) => t.showlegend !== false && typeof t.name === "string").map((t) => t.name as string);
  const xaxis = layout.xaxis as { title?: unknown } | undefined;
  const size = chartSizeFor(root.clientWidth || 360, names, { title: Boolean(layout.title), xTitle: Boolean(xaxis?.title) });
  layout.legend = { ...((layout.legend as Record<string, unknown> | undefined) ?? {}), orientation: "h", x: 0, xanchor: "left", y: size.legend_y, yanchor: "top" };
  layout.margin = { ...((layout.margin as Record<string, unknown> | undefined) ?? {}), t: size.margin.t, b: size.margin.b };
  delete layout.width;
  layout.height = size.height_px;
  await Plotly.react(root, data, layout, BASE_CONFIG);
  untabToolbar(root);
}

/** plotly's toolbar adds five tab stops per chart before the page's own controls (issue 23): its
 * buttons leave the tab order (a mouse or touch still reaches them); the numbers are in tables. */
export function untabToolbar(root: HTMLElement): void {
  root.querySelectorAll<HTMLElement>(".modebar-btn, .modebar a").forEach((b) => b.setAttribute("tabindex", "-1"));
}

/** plotly draws its toolbar over the top right corner of the figure, where a centred title
 * runs on a phone. The title goes left-aligned just above the plot area instead, in a top
 * margin taller than the toolbar (about 40 px with its padding), so the two never overlap. */
const TITLE_TOP_MARGIN_PX = 84;

function keepTitleBelowToolbar(layout: Record<string, unknown>): void {
  const raw = layout.title;
  if (raw === undefined || raw === null || raw === "") return;
  const title: Record<string, unknown> = typeof raw === "string" ? { text: raw } : { ...(raw as Record<string, unknown>) };
  if (!title.text) return;
  layout.title = {
    ...title,
    x: 0, xref: "paper", xanchor: "left",
    y: 1, yref: "paper", yanchor: "bottom",
    pad: { b: 10 },
    font: { size: 14, ...((title.font as Record<string, unknown> | undefined) ?? {}) },
  };
  const margin = (layout.margin ?? {}) as Record<string, unknown>;
  margin.t = Math.max(Number(margin.t) || 0, TITLE_TOP_MARGIN_PX);
  layout.margin = margin;
}

export async function purgeChart(root: HTMLElement): Promise<void> {
  if (!loading) return;
  (await loading).purge(root);
}
