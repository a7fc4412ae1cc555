// Height, margins and legend place of a chart from the width it is drawn at (issue 23: on a
// phone the trend's plot area was 110 px high and its axis title sat on the legend, because
// plotly places a horizontal legend in fractions of the plot height while the title and tick
// labels take fixed pixels). Everything here is in pixels, so the legend clears the axis
// title at any width and the plot keeps a readable height.

/** Plot area (inside the axes) at least this high: a phone keeps a chart it can read. */
export const PLOT_HEIGHT_PHONE_PX = 240;
export const PLOT_HEIGHT_WIDE_PX = 300;
/** Below this width the phone height is used. */
export const PHONE_WIDTH_PX = 600;
const TICK_LABELS_PX = 36; // date ticks take two lines ("Dec 23 / 2026")
const AXIS_TITLE_PX = 22;
const LEGEND_ROW_PX = 22;
const LEGEND_ITEM_PX = 40; // symbol and padding of one legend entry, beside its text
const LEGEND_CHAR_PX = 6.8; // 12 px system-ui, a generous average
const TITLE_TOP_PX = 84; // a title above the plot, clear of plotly's toolbar (plotly-loader)
const NO_TITLE_TOP_PX = 28;

export interface ChartSize {
  height_px: number;
  plot_height_px: number;
  margin: { t: number; b: number };
  /** The legend's top, in plotly's paper units (fractions of the plot height, negative below). */
  legend_y: number;
  legend_rows: number;
}

/** Rows a horizontal legend of `names` takes at `width_px` (entries wrap as plotly wraps them). */
export function legendRows(names: readonly string[], width_px: number): number {
  if (names.length === 0) return 0;
  let rows = 1;
  let used = 0;
  for (const name of names) {
    const w = LEGEND_ITEM_PX + name.length * LEGEND_CHAR_PX;
    if (used > 0 && used + w > width_px) {
      rows += 1;
      used = 0;
    }
    used += w;
  }
  return rows;
}

export function chartSizeFor(width_px: number, legendNames: readonly string[], options: { title?: boolean; xTitle?: boolean; margin_lr_px?: number } = {}): ChartSize {
  const plot = width_px < PHONE_WIDTH_PX ? PLOT_HEIGHT_PHONE_PX : PLOT_HEIGHT_WIDE_PX;
  const rows = legendRows(legendNames, Math.max(120, width_px - (options.margin_lr_px ?? 70)));
  const belowAxis = TICK_LABELS_PX + (options.xTitle === false ? 0 : AXIS_TITLE_PX) + 6;
  const b = belowAxis + rows * LEGEND_ROW_PX + (rows ? 10 : 0);
  const t = options.title ? TITLE_TOP_PX : NO_TITLE_TOP_PX;
  return { height_px: t + plot + b, plot_height_px: plot, margin: { t, b }, legend_y: -belowAxis / plot, legend_rows: rows };
}
