// Browser checks of issue 23 point 8's charts: the trend readable on a phone (plot area high
// enough, the legend clear of the axis title, a table of the same numbers) and the speed chart
// with the release speed's range as a band and the release marked, on the capture screen once
// the server has answered and on the throw page. Each at a phone and a desktop viewport.
import type { Page } from "playwright-core";
import { login, screenshot } from "./lib/browser";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { A11Y_VIEWPORTS } from "./a11y-specs";
import { saveShown, simulatedCapture } from "./specs-coach";
import { withBrowser, type World } from "./specs";
import { randomUUID } from "node:crypto";
import { base64, devsim } from "./lib/devsim";

interface Box { top: number; bottom: number; left: number; right: number; height: number }

/** Boxes of the trend chart's parts as drawn (plotly's own SVG groups). */
async function trendBoxes(page: Page): Promise<{ plot: Box; xtitle: Box | null; legend: Box | null; svg: Box }> {
  // no named helper inside: tsx's __name() wrapper does not exist in the page
  const [plot, xtitle, legend, svg] = await page.evaluate(() =>
    [".nsewdrag", ".g-xtitle", ".legend .scrollbox", ".main-svg"].map((sel) => {
      const e = document.querySelector(`[data-role=trend] ${sel}`);
      if (!e) return null;
      const r = e.getBoundingClientRect();
      return { top: r.top, bottom: r.bottom, left: r.left, right: r.right, height: r.height };
    }),
  );
  return { plot: plot!, xtitle: xtitle ?? null, legend: legend ?? null, svg: svg! };
}

interface ChartTrace { name?: string; fill?: string; y?: number[] }
interface ChartShape { type: string; name?: string; x0: number }

/** The band trace and the release line of the speed chart at `selector` (its plotly data). */
async function speedChart(page: Page, selector: string): Promise<{ band: ChartTrace | null; release: ChartShape | null; filled: number; annotation: string }> {
  return page.evaluate((sel) => {
    const gd = document.querySelector(sel) as unknown as { data?: ChartTrace[]; layout?: { shapes?: ChartShape[]; annotations?: { text: string }[] } } | null;
    const band = gd?.data?.find((t) => t.fill === "toself") ?? null;
    const release = gd?.layout?.shapes?.find((s) => s.name === "release 0") ?? null;
    const filled = document.querySelectorAll(`${sel} .scatterlayer path.js-fill`).length;
    return { band: band ? { name: band.name, fill: band.fill, y: [...(band.y ?? [])] } : null, release, filled, annotation: gd?.layout?.annotations?.[0]?.text ?? "" };
  }, selector);
}

export function chartSpecs(w: World): [string, () => Promise<void>][] {
  const viewports = Object.entries(A11Y_VIEWPORTS) as [string, { width: number; height: number }][];
  return [
    ...viewports.map(([name, viewport]): [string, () => Promise<void>] => [`charts: the trend readable and tabled (${name})`, () => withBrowser(`i23-trend-${name}`, async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/history/${w.ana.id}`);
      await page.waitForSelector("[data-role=trend][data-drawn=true]", { timeout: 30_000 });
      const b = await trendBoxes(page);
      expect(b.plot.height >= 200, `the trend's plot area is at least 200 px high at ${viewport.width} px wide: ${b.plot.height.toFixed(0)} px`);
      expect(b.xtitle !== null && b.legend !== null, "the trend has an x-axis title and a legend");
      expect(b.legend!.top >= b.xtitle!.bottom - 1, `the legend (top ${b.legend!.top.toFixed(0)}) starts below the x-axis title (bottom ${b.xtitle!.bottom.toFixed(0)})`);
      expect(b.legend!.bottom <= b.svg.bottom + 1, `the legend (bottom ${b.legend!.bottom.toFixed(0)}) is inside the chart (bottom ${b.svg.bottom.toFixed(0)})`);
      const trends = await w.coachApi.get<{ per_day: { date: string; count: number; best_peak_speed_mps: number }[] }>(`/api/athletes/${w.ana.id}/trends?rolling_n=10`);
      await page.click("[data-role=trend-table-box] summary");
      const rows = await page.$$eval("[data-role=trend-table] tbody tr", (trs) => trs.map((tr) => [(tr as HTMLElement).dataset.date, tr.querySelector("[data-role=day-best]")?.textContent]));
      const unit = await page.evaluate(() => localStorage.getItem("moladis.speed_unit") ?? "mps");
      const want = [...trends.per_day].sort((x, y) => y.date.localeCompare(x.date)).map((d) => [d.date, unit === "kmh" ? `${(d.best_peak_speed_mps * 3.6).toFixed(1)} km/h` : `${d.best_peak_speed_mps.toFixed(2)} m/s`]);
      expectEqual(rows, want, "the trend table: one row per day, its best as the API gives it");
      // The bests-by-implement table stays inside its card (on a 412 px phone its last column ran past it).
      const overflow = await page.evaluate(() => {
        const table = document.querySelector<HTMLElement>("[data-role=implement-bests]");
        const card = table?.closest<HTMLElement>(".card") ?? table?.parentElement;
        return table && card ? Math.round(table.getBoundingClientRect().right - card.getBoundingClientRect().right) : null;
      });
      expect(overflow !== null && overflow <= 0, `the bests table inside its card: expected its right edge at or left of the card's, got ${overflow} px past it`);
      await screenshot(page, `i23-trend-${name}`);
    }, { viewport })]),

    ...viewports.map(([name, viewport]): [string, () => Promise<void>] => [`charts: the speed chart shows the release speed's range as a band and marks the release, on the capture screen and the throw page (${name})`, () => withBrowser(`i23-band-${name}`, async ({ page }) => {
      const athlete = await w.coachApi.post<{ id: number; name: string }>("/api/athletes", { squad_id: w.squadId, name: `Fay Band ${name}` });
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      await page.evaluate(() => localStorage.setItem("moladis.speed_unit", "mps"));
      await simulatedCapture(page); // the first simulated log: reconstructed, with a range
      const before = await speedChart(page, "[data-role=chart-host] [data-role=chart]");
      expectEqual(before.band, null, "no band before the server has given a range");
      const id = await saveShown(page, athlete.name);
      const server = await waitFor("the throw on the server", async () => {
        try { return await w.coachApi.get<{ peak_speed_low_mps: number | null; peak_speed_high_mps: number | null; peak_time_s: number }>(`/api/throws/${id}`); } catch { return null; }
      }, 30_000);
      expect(server.peak_speed_low_mps !== null && server.peak_speed_high_mps !== null && server.peak_speed_high_mps > server.peak_speed_low_mps, `the simulated throw has a range: ${server.peak_speed_low_mps}-${server.peak_speed_high_mps}`);
      const onCapture = await waitFor("the band on the capture screen's chart", async () => {
        const c = await speedChart(page, "[data-role=chart-host] [data-role=chart]");
        return c.band ? c : null;
      }, 30_000);
      const ys = onCapture.band!.y!;
      expectEqual([Math.min(...ys).toFixed(2), Math.max(...ys).toFixed(2)], [server.peak_speed_low_mps!.toFixed(2), server.peak_speed_high_mps!.toFixed(2)], "the band spans the server's range (m/s)");
      expect(onCapture.filled >= 1, "the band is drawn (a filled path in the chart)");
      expect(onCapture.release !== null && onCapture.annotation.startsWith("release"), `the release is marked: line ${JSON.stringify(onCapture.release)}, label "${onCapture.annotation}"`);

      await page.goto(`${w.server.base}/throws/${id}`);
      const onPage = await waitFor("the throw page's speed chart drawn", async () => {
        const c = await speedChart(page, "[data-role=view-card] [data-role=chart]");
        return c.band && c.filled ? c : null;
      }, 30_000);
      expectEqual(onPage.band!.name, "likely release speed", "the band's legend says what it is");
      const py = onPage.band!.y!;
      expectEqual([Math.min(...py).toFixed(2), Math.max(...py).toFixed(2)], [server.peak_speed_low_mps!.toFixed(2), server.peak_speed_high_mps!.toFixed(2)], "the throw page's band spans the server's range");
      expect(onPage.release !== null && Math.abs(onPage.release.x0 - server.peak_time_s) < 0.02, `the release line at the server's release time ${server.peak_time_s} s: ${JSON.stringify(onPage.release)}`);
      await screenshot(page, `i23-band-${name}`);
    }, { viewport })]),

    ...viewports.map(([name, viewport]): [string, () => Promise<void>] => [`squad: release speed against distance per athlete and implement, with the fit and its spread, and the CSV's fit columns (${name})`, () => withBrowser(`i23-squad-sd-${name}`, async ({ page }) => {
      const seeds = name === "phone" ? [31, 32, 33, 34, 35, 36] : [41, 42, 43, 44, 45, 46];
      const logs = seeds.map((seed) => base64(devsim(seed).log)); // before any API call (keep-alive, see specs.ts)
      await new Promise((resolve) => setTimeout(resolve, 200));
      const made: { id: number; name: string; throws: { v: number; d: number }[] }[] = [];
      for (const [k, who] of [`Gus SD ${name}`, `Hal SD ${name}`].entries()) {
        const athlete = await w.coachApi.post<{ id: number; name: string }>("/api/athletes", { squad_id: w.squadId, name: who });
        const throws: { v: number; d: number }[] = [];
        for (let i = 0; i < 3; i++) {
          const d = 40 + 3 * i + k * 5 + (i === 1 ? 1.5 : 0);
          const t = await w.coachApi.post<{ peak_speed_mps: number }>("/api/throws", { id: randomUUID(), athlete_id: athlete.id, implement_kg: 1.75, measured_distance_m: d, capture_log_b64: logs[k * 3 + i] });
          throws.push({ v: t.peak_speed_mps, d });
        }
        made.push({ ...athlete, throws });
      }
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.evaluate(() => localStorage.setItem("moladis.speed_unit", "mps"));
      await page.goto(`${w.server.base}/squad?squad=${w.squadId}`);
      await page.waitForSelector("[data-role=squad-speed-distance][data-drawn=true]", { timeout: 30_000 });
      const csv = (await w.coachApi.request<string>("GET", `/api/squads/${w.squadId}/throws.csv?implement_kg=1.75`)).body;
      const [head, ...lines] = csv.trim().split(/\r?\n/);
      const col = (h: string) => head!.split(",").indexOf(h);
      for (const a of made) {
        // the fit worked here, independently: least squares and the residual SD with n - 2
        const n = a.throws.length;
        const mx = a.throws.reduce((s, t) => s + t.v, 0) / n;
        const my = a.throws.reduce((s, t) => s + t.d, 0) / n;
        const slope = a.throws.reduce((s, t) => s + (t.v - mx) * (t.d - my), 0) / a.throws.reduce((s, t) => s + (t.v - mx) ** 2, 0);
        const spread = Math.sqrt(a.throws.reduce((s, t) => s + (t.d - (my + slope * (t.v - mx))) ** 2, 0) / (n - 2));
        const row = await page.$eval(`[data-role=squad-fit-table] tr[data-athlete-id="${a.id}"][data-kg="1.75"]`, (tr) => [tr.querySelector("th")?.textContent, tr.querySelector("[data-role=n]")?.textContent, tr.querySelector("[data-role=slope]")?.textContent, tr.querySelector("[data-role=spread]")?.textContent]);
        expectEqual(row, [a.name, "3", slope.toFixed(2), `± ${spread.toFixed(2)}`], `${a.name}'s fit on the squad page (athlete, throws, slope m per m/s, spread m)`);
        const mine = lines.filter((l) => l.startsWith(`${a.id},`));
        expectEqual(mine.length, 3, `${a.name}'s rows in the squad CSV`);
        for (const l of mine) {
          const cells = l.split(",");
          expectEqual([cells[col("fit_n")], Number(cells[col("fit_slope_m_per_mps")]).toFixed(2), Number(cells[col("fit_spread_m")]).toFixed(2)], ["3", slope.toFixed(2), spread.toFixed(2)], `${a.name}'s fit columns in the squad CSV`);
        }
      }
      const legend = await page.$$eval("[data-role=squad-speed-distance] .legendtext", (ts) => ts.map((t) => t.textContent ?? ""));
      expect(made.every((a) => legend.some((t) => t.startsWith(`${a.name} · 1.75 kg`))), `each athlete drawn by name and implement: ${legend.join(" | ")}`);
      await screenshot(page, `i23-squad-sd-${name}`);
    }, { viewport })]),
  ];
}
