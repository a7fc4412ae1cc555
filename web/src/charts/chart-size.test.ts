import { describe, expect, it } from "vitest";
import { chartSizeFor, legendRows, PLOT_HEIGHT_PHONE_PX } from "./chart-size";

const TREND = ["throw", "throw (reconstructed)", "best of the day", "best of last 10", "personal best"];

describe("chart size from its width", () => {
  it("wraps a long legend into rows on a phone, one row on a laptop", () => {
    expect(legendRows(TREND, 1100)).toBe(1);
    expect(legendRows(TREND, 340)).toBeGreaterThanOrEqual(3);
    expect(legendRows([], 340)).toBe(0);
  });

  it("keeps the phone's plot area readable and puts the legend below the axis title in pixels", () => {
    const phone = chartSizeFor(380, TREND, { title: true });
    expect(phone.plot_height_px).toBe(PLOT_HEIGHT_PHONE_PX);
    expect(phone.height_px).toBe(phone.margin.t + phone.plot_height_px + phone.margin.b);
    // the legend's top sits 64 px (ticks 36 + title 22 + 6) below the plot: -64/240 of it
    expect(phone.legend_y).toBeCloseTo(-64 / 240, 6);
    // the bottom margin holds every legend row under that
    expect(phone.margin.b).toBe(64 + phone.legend_rows * 22 + 10);
    const wide = chartSizeFor(1100, TREND, { title: true });
    expect(wide.plot_height_px).toBe(300);
    expect(wide.legend_rows).toBe(1);
    expect(wide.margin.b).toBeLessThan(phone.margin.b);
  });
});
