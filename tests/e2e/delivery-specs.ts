// Browser tests for how the app is delivered (issue 13): bytes on the wire for a cold load of
// each page through a byte-counting relay, brotli/gzip and cache headers on every file the
// service worker precaches, the capture page's speed chart drawn offline on a first visit, the
// squad page on a phone, and focus/titles on navigation. Times are measured and reported
// (bench/web.md), never asserted; bytes and encodings are deterministic and asserted.
import { request as httpRequest } from "node:http";
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "playwright-core";
import { ARTIFACTS, colourfulPixels, login, openBrowser, screenshot, type Session } from "./lib/browser";
import { ByteCounter } from "./lib/byte-counter";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { withBrowser, type World } from "./specs";

/** Issue 13's budget for a cold load of the history page, everything included: the service
 * worker precaches every page, so each new page adds to it. 700 kB until issue 20's live page and
 * issue 24's signature codec (+~10 kB brotli: 709,628 B measured); raised to 720 kB for them. */
const COLD_HISTORY_BUDGET_BYTES = 720_000;
const PHONE_412 = { width: 412, height: 915 };
const COMPRESSIBLE = /\.(js|css|html|webmanifest|log|json|svg)$|\/$/;

interface RawResponse {
  status: number;
  headers: Record<string, string | string[] | undefined>;
  bytes: number;
}

/** One GET with node's http module, which never decodes bodies: the bytes as sent. */
function rawGet(base: string, path: string, acceptEncoding: string): Promise<RawResponse> {
  return new Promise((res, rej) => {
    const req = httpRequest(`${base}${path}`, { headers: { "Accept-Encoding": acceptEncoding } }, (response) => {
      let bytes = 0;
      response.on("data", (chunk: Buffer) => (bytes += chunk.length));
      response.on("end", () => res({ status: response.statusCode ?? 0, headers: response.headers, bytes }));
      response.on("error", rej);
    });
    req.on("error", rej);
    req.end();
  });
}

async function precacheList(base: string): Promise<string[]> {
  const sw = await (await fetch(`${base}/sw.js`)).text();
  const match = /const PRECACHE = (\[[^\]]*\]);/.exec(sw);
  expect(match, "sw.js names its precache list");
  return JSON.parse(match![1]!) as string[];
}

/** Empties the HTTP cache, the service worker and its caches (the login token stays), then
 * loads `path` and waits until the page is ready, the new service worker controls it (its
 * install, which precaches every file, is over) and the network has gone quiet. */
async function coldLoad(page: Page, counter: ByteCounter, path: string, ready: string, chart: string | null): Promise<{ bytes: number; chart_ms: number | null; ready_ms: number; plotly_ms: number; api_ms: number }> {
  await page.goto("about:blank");
  const cdp = await page.context().newCDPSession(page);
  await cdp.send("Storage.clearDataForOrigin", { origin: counter.base, storageTypes: "service_workers,cache_storage" });
  await cdp.send("Network.clearBrowserCache");
  await cdp.detach();
  await counter.idle(300);
  counter.reset();
  await page.goto(`${counter.base}${path}`, { waitUntil: "commit" });
  let chart_ms: number | null = null;
  if (chart) {
    // performance.now() counts from the start of this navigation.
    const handle = await page.waitForFunction((sel) => (document.querySelector(sel) ? performance.now() : null), chart, { polling: "raf", timeout: 30_000 });
    chart_ms = Math.round((await handle.jsonValue()) as number);
  }
  const readyHandle = await page.waitForFunction((sel) => (document.querySelector(sel) ? performance.now() : null), ready, { polling: "raf", timeout: 30_000 });
  const ready_ms = Math.round((await readyHandle.jsonValue()) as number);
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 30_000 });
  await counter.idle();
  // Where the time went: when the page had plotly's script and its figure/API answers.
  // (No named functions inside evaluate: tsx would wrap them in a helper the page lacks.)
  const entries = await page.evaluate(() => performance.getEntriesByType("resource").map((e) => [e.name, Math.round((e as PerformanceResourceTiming).responseEnd)] as [string, number]));
  const lastEnd = (re: RegExp) => Math.max(0, ...entries.filter(([name]) => re.test(name)).map(([, end]) => end));
  const received = { plotly_ms: lastEnd(/\/assets\/plotly/), api_ms: lastEnd(/\/api\//) };
  return { bytes: counter.toBrowser, chart_ms, ready_ms, ...received };
}

function kb(bytes: number): string {
  return (bytes / 1000).toFixed(1);
}

export function deliverySpecs(w: World): [string, () => Promise<void>][] {
  return [
    ["every precached file is sent brotli-compressed, hashed assets cached for a year, the rest revalidated", async () => {
      const files = await precacheList(w.server.base);
      expect(files.some((f) => /\/assets\/plotly[^/]*\.js$/.test(f)), `plotly is precached: ${files.join(", ")}`);
      // The chunk holding three.js is named after whichever module the bundler groups it with
      // (throw-view before issue 21, the video panel's shared chunk since): found by its code.
      const scripts = files.filter((f) => /^\/assets\/[^/]*\.js$/.test(f));
      const withThree = [];
      for (const f of scripts) if ((await (await fetch(`${w.server.base}${f}`)).text()).includes("WebGLRenderer")) withThree.push(f);
      expect(withThree.length > 0, `the three.js chunk is precached: none of ${scripts.join(", ")} holds WebGLRenderer`);
      let brotli = 0;
      let gzip = 0;
      let identity = 0;
      for (const file of files) {
        const br = await rawGet(w.server.base, file, "gzip, deflate, br, zstd");
        expectEqual(br.status, 200, `status of ${file}`);
        const expectedCache = file.startsWith("/assets/") ? "public, max-age=31536000, immutable" : "no-cache";
        expectEqual(br.headers["cache-control"], expectedCache, `Cache-Control of ${file}`);
        if (COMPRESSIBLE.test(file)) {
          expectEqual(br.headers["content-encoding"], "br", `Content-Encoding of ${file} (browser accepts br)`);
          expectEqual(br.headers.vary, "Accept-Encoding", `Vary of ${file}`);
          const gz = await rawGet(w.server.base, file, "gzip");
          expectEqual(gz.headers["content-encoding"], "gzip", `Content-Encoding of ${file} (gzip only)`);
          const plain = await rawGet(w.server.base, file, "identity");
          expectEqual(plain.headers["content-encoding"], undefined, `Content-Encoding of ${file} (identity)`);
          expect(br.bytes < gz.bytes && gz.bytes < plain.bytes, `${file}: brotli ${br.bytes} < gzip ${gz.bytes} < raw ${plain.bytes} bytes`);
          brotli += br.bytes;
          gzip += gz.bytes;
          identity += plain.bytes;
        }
      }
      const sw = await rawGet(w.server.base, "/sw.js", "br");
      expectEqual(sw.headers["cache-control"], "no-cache", "Cache-Control of /sw.js");
      w.measurements.precache_text_files_brotli_bytes = brotli;
      w.measurements.precache_text_files_gzip_bytes = gzip;
      w.measurements.precache_text_files_raw_bytes = identity;
    }],

    ["cold load of each page: bytes on the wire (history ≤ 720 KB, asserted) and time to first chart (reported)", async () => {
      const port = Number(new URL(w.server.base).port);
      const counter = new ByteCounter(port);
      await counter.start();
      const rows: { page: string; bytes: number; ready_ms: number; chart_ms: number | null; plotly_ms: number; api_ms: number }[] = [];
      try {
        const anaThrow = w.anaThrowId;
        await withBrowser("cold-load", async ({ page }) => {
          await login(page, counter.base, w.coach.email, w.coach.password);
          const pages: [string, string, string, string | null][] = [
            ["capture", "/capture", "[data-role=simulate]", null],
            ["login", "/login", "h1", null],
            // Three cold loads of the page the budget is for: the time varies with the shared machine's load.
            ...[1, 2, 3].map((n) => [`history #${n}`, `/history/${w.ana.id}`, "[data-role=throws] li[data-throw-id]", "[data-role=trend] .main-svg g.trace"] as [string, string, string, string]),
            ["throw", `/throws/${anaThrow}`, "canvas.path-canvas", "[data-role=chart] .main-svg g.trace"],
            ["squad", "/squad", "[data-loaded=true]", "[data-role=dist] .main-svg g.trace"],
          ];
          for (const [name, path, ready, chart] of pages) {
            const result = await coldLoad(page, counter, path, ready, chart);
            rows.push({ page: name, ...result });
          }
        });
      } finally {
        await counter.stop();
      }
      const table = [
        "| page (cold: empty HTTP cache, no service worker) | bytes from the server, all responses incl. headers and the service worker's precache | ready after navigation | first chart drawn after navigation | plotly script in (page's own fetch) | last API answer in |",
        "|---|---|---|---|---|---|",
        ...rows.map((r) => `| ${r.page} | ${r.bytes.toLocaleString("en")} B (${kb(r.bytes)} kB) | ${r.ready_ms} ms | ${r.chart_ms === null ? "no chart" : `${r.chart_ms} ms`} | ${r.plotly_ms ? `${r.plotly_ms} ms` : "–"} | ${r.api_ms ? `${r.api_ms} ms` : "–"} |`),
      ].join("\n");
      console.log(`\n${table}\n`);
      mkdirSync(ARTIFACTS, { recursive: true });
      writeFileSync(join(ARTIFACTS, `cold-load-${w.tag}.md`), `${table}\n`);
      for (const r of rows) {
        const key = r.page.replace(/\W+/g, "_");
        w.measurements[`cold_${key}_bytes`] = r.bytes;
        if (r.chart_ms !== null) w.measurements[`cold_${key}_first_chart_ms`] = r.chart_ms;
        w.measurements[`cold_${key}_ready_ms`] = r.ready_ms;
      }
      w.measurements.load_average_1min_after = Number(readFileSync("/proc/loadavg", "utf8").split(" ")[0]);
      for (const history of rows.filter((r) => r.page.startsWith("history"))) {
        expect(history.bytes <= COLD_HISTORY_BUDGET_BYTES, `cold load of the history page sent ${history.bytes} bytes, budget ${COLD_HISTORY_BUDGET_BYTES}`);
      }
    }],

    ["offline on a first visit: the capture page's speed chart draws from the precache, the banner says what works", () => withBrowser("offline-first-visit", async ({ page, context }) => {
      await page.goto(`${w.server.base}/capture`);
      await waitFor("the service worker controls the page (install, with its precache, is over)", () => page.evaluate(() => navigator.serviceWorker.controller !== null), 20_000);
      const loadedScripts = await page.evaluate(() => performance.getEntriesByType("resource").map((e) => e.name).filter((n) => n.includes("plotly")));
      expectEqual(loadedScripts, [], "plotly fetched by the page before going offline (it must come from the precache)");
      expect(await page.isHidden("[data-role=offline-banner]"), "no offline banner while online");
      await context.setOffline(true);
      await page.waitForSelector("[data-role=offline-banner]", { state: "visible", timeout: 5_000 });
      const banner = (await page.textContent("[data-role=offline-banner]")) ?? "";
      expect(banner.includes("capturing") && banner.includes("speed chart") && banner.includes("upload"), `the banner says what works offline: ${banner}`);
      await page.click("[data-role=simulate]");
      await page.click("[data-role=start-capture]");
      await waitFor("the transfer done", async () => (await page.textContent("[data-role=phase]")) === "done", 30_000);
      await page.waitForSelector("[data-role=chart] .main-svg g.trace", { timeout: 20_000 });
      expect((await colourfulPixels(page)) > 400, "the 3D path drawn offline");
      const pageError = await page.$("[data-role=page-error]");
      expect(pageError === null, "no 'this page did not load' error");
      await screenshot(page, "offline-first-visit-capture");
      await context.setOffline(false);
      await page.waitForSelector("[data-role=offline-banner]", { state: "hidden", timeout: 5_000 });
    }, { allowErrors: (e) => e.includes("ERR_INTERNET_DISCONNECTED") || e.includes("Failed to load resource") || e.includes("Failed to fetch") })],

    ["squad page at 412×915: mean and median, sortable, filters in the URL, squad CSV, nothing cut off, toolbar clear of titles", () => withBrowser("squad-phone", async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/squad`);
      await page.waitForSelector("[data-loaded=true]", { timeout: 30_000 });
      await page.waitForSelector("[data-role=dist] .main-svg g.trace");
      const comparison = await w.coachApi.get<{ athletes: { athlete_id: number; mean_peak_speed_mps: number | null; median_peak_speed_mps: number | null }[] }>(`/api/squads/${w.squadId}/comparison`);
      for (const a of comparison.athletes.filter((x) => x.mean_peak_speed_mps !== null)) {
        expectEqual((await page.textContent(`tr[data-athlete-id="${a.athlete_id}"] [data-col=mean]`))?.replace(/^Mean \(m\/s\)/, "").trim(), a.mean_peak_speed_mps!.toFixed(2), `mean of athlete ${a.athlete_id}`);
        expectEqual((await page.textContent(`tr[data-athlete-id="${a.athlete_id}"] [data-col=median]`))?.replace(/^Median \(m\/s\)/, "").trim(), a.median_peak_speed_mps!.toFixed(2), `median of athlete ${a.athlete_id}`);
      }
      // Nothing wider than the screen, and every cell of the board inside it.
      const overflow = await page.evaluate(() => {
        const width = document.documentElement.clientWidth;
        const outside = [...document.querySelectorAll<HTMLElement>(".board-table td, .board-table th, .filters label, .filters button")]
          .filter((e) => e.offsetParent !== null)
          .map((e) => ({ text: (e.textContent ?? "").trim().slice(0, 30), left: e.getBoundingClientRect().left, right: e.getBoundingClientRect().right }))
          .filter((r) => r.left < -0.5 || r.right > width + 0.5);
        return { width, scrollWidth: document.documentElement.scrollWidth, outside };
      });
      expectEqual(overflow.outside, [], `board cells outside the ${overflow.width} px screen`);
      expect(overflow.scrollWidth <= overflow.width, `page scrolls sideways: ${overflow.scrollWidth} > ${overflow.width}`);
      // plotly's toolbar (shown on hover) never over a chart title.
      for (const chart of ["dist", "trends"]) {
        await page.hover(`[data-role=${chart}] .main-svg`);
        const clash = await page.evaluate((role) => {
          const root = document.querySelector(`[data-role=${role}]`)!;
          const bar = root.querySelector(".modebar")?.getBoundingClientRect();
          const titles = [...root.querySelectorAll(".gtitle, .g-xtitle, .g-ytitle")].map((t) => t.getBoundingClientRect()).filter((r) => r.width > 0);
          if (!bar) return "no toolbar";
          const hit = titles.find((t) => t.left < bar.right && t.right > bar.left && t.top < bar.bottom && t.bottom > bar.top);
          return hit ? `overlap: toolbar ${JSON.stringify(bar)} title ${JSON.stringify(hit)}` : "clear";
        }, chart);
        expectEqual(clash, "clear", `plotly toolbar vs the titles of the ${chart} chart`);
      }
      await screenshot(page, "squad-phone-412");
      // Sorting: by mean, lowest first, then back; the URL keeps it.
      await page.click("button[data-sort=mean]");
      await page.click("button[data-sort=mean]");
      expectEqual(await page.getAttribute("th:has(button[data-sort=mean])", "aria-sort"), "ascending", "aria-sort on the mean column");
      const means = await page.$$eval("[data-role=board] tr[data-athlete-id] [data-col=mean]", (tds) => tds.map((td) => Number(td.textContent!.replace(/[^\d.]/g, ""))));
      expectEqual(means, [...means].sort((a, b) => a - b), "rows by mean, ascending");
      expect(new URL(page.url()).searchParams.get("sort") === "mean" && new URL(page.url()).searchParams.get("dir") === "asc", `sort in the URL: ${page.url()}`);
      await page.selectOption("select[name=implement]", "2");
      await waitFor("implement in the URL", async () => new URL(page.url()).searchParams.get("implement") === "2");
      await page.reload();
      await page.waitForSelector("[data-loaded=true]", { timeout: 30_000 });
      expectEqual(await page.inputValue("select[name=implement]"), "2", "implement filter after a reload");
      expectEqual(await page.getAttribute("th:has(button[data-sort=mean])", "aria-sort"), "ascending", "sort after a reload");
      // The squad-wide CSV is the server's export with the same filter.
      const [download] = await Promise.all([page.waitForEvent("download"), page.click("[data-role=squad-csv]")]);
      const csv = readFileSync((await download.path())!, "utf8");
      const apiCsv = (await w.coachApi.request<string>("GET", `/api/squads/${w.squadId}/throws.csv?implement_kg=2`)).body;
      expectEqual(csv, apiCsv, "downloaded squad CSV vs the server's export");
      expect(csv.startsWith("athlete_id,athlete_name,throw_id"), `squad CSV header: ${csv.split("\n")[0]}`);
      expect(csv.split("\n").filter(Boolean).length >= 4, "the squad CSV has a row per seeded throw");
    }, { viewport: PHONE_412 })],

    ["navigation moves focus to the page heading and sets a title per page; compare checkboxes name their throw", () => withBrowser("focus-titles", async ({ page }) => {
      await page.goto(`${w.server.base}/capture`);
      await page.waitForSelector("[data-role=simulate]");
      expectEqual(await page.title(), "Capture · MOLADIS", "title of the capture page");
      await login(page, w.server.base, w.coach.email, w.coach.password);
      const seen: string[] = [];
      for (const [link, heading] of [["/squad", "Squad"], ["/history", null], ["/capture", "Capture"]] as const) {
        await page.click(`#nav a[href='${link}']`);
        const focused = await waitFor(`focus on the heading after opening ${link}`, () =>
          page.evaluate(() => (document.activeElement?.tagName === "H1" ? document.activeElement.textContent!.trim() : null)));
        if (heading) expectEqual(focused, heading, `focused heading on ${link}`);
        expectEqual(await page.title(), `${focused} · MOLADIS`, `title on ${link}`);
        seen.push(await page.title());
      }
      expectEqual(new Set(seen).size, seen.length, `a different title per page: ${seen.join(" | ")}`);
      await page.goto(`${w.server.base}/history/${w.ana.id}`);
      await page.waitForSelector("[data-role=throws] li[data-throw-id] input[type=checkbox]");
      const labels = await page.$$eval("[data-role=throws] input[type=checkbox]", (boxes) => boxes.map((b) => b.getAttribute("aria-label") ?? ""));
      expect(labels.length >= 2, `compare checkboxes: ${labels.length}`);
      expect(labels.every((l) => l.startsWith("Compare the throw of ") && l.includes("m/s")), `labels say which throw: ${JSON.stringify(labels)}`);
      expectEqual(new Set(labels).size, labels.length, `every compare label is different: ${JSON.stringify(labels)}`);
      await waitFor(`the title of Ana's history page (now "${await page.title()}")`, async () => (await page.title()) === "Ana Atleta · MOLADIS");
    })],
  ];
}
