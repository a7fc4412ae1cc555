import { describe, expect, it } from "vitest";
import { implementBestsHtml } from "./implement-bests";

const point = (id: string, mps: number, reconstructed: boolean | null, low: number | null = null, high: number | null = null) => ({
  throw_id: id, captured_at: "2026-09-03T17:03:00Z", implement_kg: 1, peak_speed_mps: mps,
  peak_speed_low_mps: low, peak_speed_high_mps: high, peak_speed_reconstructed: reconstructed, accel_source: "imu",
});

describe("implementBestsHtml", () => {
  it("gives each implement its best and its best measured throw, each a link to the throw", () => {
    const html = implementBestsHtml({
      by_implement: [
        { implement_kg: 0.75, count: 3, best_peak_speed_mps: 21.09, mean_peak_speed_mps: 20, measured_count: 2, reconstructed_count: 1,
          best: point("aaa", 21.09, true, 20.6, 21.45), best_measured: point("bbb", 20.4, false, 20.39, 20.41) },
        { implement_kg: 1, count: 1, best_peak_speed_mps: 18.2, mean_peak_speed_mps: 18.2, measured_count: 0, reconstructed_count: 1,
          best: point("ccc", 18.2, true, 17.5, 19.0), best_measured: null },
      ],
    });
    expect(html).toContain(`href="/throws/aaa"`);
    expect(html).toContain(`href="/throws/bbb"`);
    expect(html).toContain(`href="/throws/ccc"`);
    // the reconstructed best keeps its mark and its range; the measured one is plain
    expect(html).toMatch(/data-reconstructed="true">≈21\.09 m\/s \(likely 20\.60–21\.45\)/);
    expect(html).toContain("20.40 m/s</a>");
    expect(html).toContain("none measured");
    expect(html).toContain("(2 measured, 1 reconstructed)");
    expect(html.indexOf("0.75 kg")).toBeLessThan(html.indexOf("1 kg"));
  });
  it("says so when there is nothing yet", () => {
    expect(implementBestsHtml({ by_implement: [] })).toContain("No throws yet.");
  });
});
