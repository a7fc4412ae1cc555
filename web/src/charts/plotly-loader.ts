// plotly.js is about 1.4 MB: it is fetched only when a page with a chart opens (a dynamic
// import makes its own chunk), so the capture page's first load stays small.
type PlotlyApi = typeof import("plotly.js-cartesian-dist-min");
type PlotlyModule = Pick<PlotlyApi, "react" | "purge" | "Plots">;

let loading: Promise<PlotlyModule> | null = null;

export function loadPlotly(): Promise<PlotlyModule> {
  // The UMD bundle arrives as a default export; a plain ESM build would not have one.
  loading ??= import("plotly.js-cartesian-dist-min").then((m) => (m as unknown as { default?: PlotlyModule }).default ?? m);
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

export const BASE_CONFIG: Record<string, unknown> = { responsive: true, displaylogo: false };

/** Draws a figure the server built (plotly figure JSON). */
export async function drawFigure(root: HTMLElement, figure: { data?: unknown; layout?: unknown }): Promise<void> {
  const Plotly = await loadPlotly();
  const data = Array.isArray(figure.data) ? figure.data : [];
  const layout: Record<string, unknown> = { ...BASE_LAYOUT, ...((figure.layout as Record<string, unknown> | undefined) ?? {}) };
  delete layout.template; // the server's template would override our colours and fonts
  // The legend goes below the plot, clear of the x-axis title, so narrow phone screens stay readable.
  layout.legend = { ...((layout.legend as Record<string, unknown> | undefined) ?? {}), orientation: "h", y: -0.3, yanchor: "top" };
  layout.margin = { ...((layout.margin as Record<string, unknown> | undefined) ?? {}), b: 90 };
  delete layout.width;
  delete layout.height;
  await Plotly.react(root, data, layout, BASE_CONFIG);
}

export async function purgeChart(root: HTMLElement): Promise<void> {
  if (!loading) return;
  (await loading).purge(root);
}
