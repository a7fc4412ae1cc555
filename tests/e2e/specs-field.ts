// Browser tests of the field screen and the throw editing (issue 13): a phone-size capture with
// the result on the first screen, sessions at save time, the simulated device's clock, edit /
// delete / undo, and the comparison aligned at release.
import { randomUUID } from "node:crypto";
import type { Page } from "playwright-core";
import { login, screenshot } from "./lib/browser";
import { base64, devsim } from "./lib/devsim";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { captureWithDevice, saveThrow, transferDone, uploadedOnce, withBrowser, type World } from "./specs";

const FIELD_PHONE = { width: 412, height: 915 }; // the Android-size Chrome of the issue

interface ServerThrow {
  id: string;
  athlete_id: number;
  session_id: number | null;
  captured_at: string;
  notes: string;
  tags: string[];
  implement_kg: number;
  measured_distance_m: number | null;
  peak_speed_mps: number;
  peak_time_s: number;
}

/** The element's box lies inside the viewport as it is (no scrolling). */
async function insideFirstScreen(page: Page, selector: string): Promise<void> {
  const box = await page.locator(selector).boundingBox();
  const view = page.viewportSize()!;
  expect(box !== null, `${selector} is on screen`);
  expect(box!.y >= 0 && box!.y + box!.height <= view.height && box!.x >= 0 && box!.x + box!.width <= view.width,
    `${selector} inside the ${view.width}×${view.height} screen without scrolling: box ${JSON.stringify(box)}`);
}

async function uploaded(page: Page, id: string): Promise<void> {
  await page.waitForSelector(`[data-role=local] li[data-id="${id}"][data-status=uploaded]`, { timeout: 20_000 });
}

export function fieldSpecs(w: World): [string, () => Promise<void>][] {
  const t = (name: string) => `${w.tag} ${name}`;
  return [
    [t("field screen 412×915: peak speed, 3D view and Save on the first screen; new session at save; Save & next; last athlete and session remembered"), () => withBrowser(`${w.tag}-field`, async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await captureWithDevice(page, w, devsim(21));
      await page.waitForSelector("[data-testid=peak-speed][data-source=device]");
      // the first capture of a fresh browser and page, cold: reported in web/README.md
      const m = await page.evaluate(() => window.moladisMetrics!);
      w.measurements[`${w.tag}_phone_first_capture_notification_to_path_ms`] = Math.round(m.pathDrawn_ms - m.lastNotification_ms);
      expectEqual(await page.evaluate(() => window.scrollY), 0, "page scrolled by the app");
      for (const selector of ["[data-testid=peak-speed]", "[data-role=release-height]", "[data-role=save-button]", "[data-role=save-next]", "select[name=session]"]) await insideFirstScreen(page, selector);
      const canvasBox = (await page.locator("canvas.path-canvas").boundingBox())!;
      expect(canvasBox.y + canvasBox.height / 2 < FIELD_PHONE.height, `the 3D view is on the first screen: ${JSON.stringify(canvasBox)}`);
      expectEqual(await page.$eval("canvas.path-canvas", (c) => getComputedStyle(c).touchAction), "pan-y", "the 3D view lets vertical swipes scroll the page");
      expect(((await page.textContent("[data-role=release-height]")) ?? "").includes("above the start position"), "release height says what it is measured from");
      await screenshot(page, `${w.tag}-field-phone`);

      // one tap on the unit: km/h, 3.6 × the m/s figure
      const mps = Number(await page.getAttribute("[data-testid=peak-speed]", "data-value"));
      await page.click("[data-role=unit-toggle]");
      expect(((await page.textContent("[data-testid=peak-speed]")) ?? "").startsWith(`${(mps * 3.6).toFixed(1)} km/h`), "peak in km/h after the toggle");
      await page.click("[data-role=unit-toggle]");

      // a new session, made at save time
      await page.selectOption("select[name=athlete]", { label: w.ben.name });
      await page.selectOption("select[name=session]", "new");
      const place = `E2E field ${w.tag}`;
      await page.fill("input[name=new_session_place]", place);
      await page.fill("input[name=implement]", "2");
      await page.click("[data-role=save-next]");
      // Save & next: the result folds away, Start capture has the focus
      await waitFor("the result folded away", () => page.isHidden("[data-role=throw]"));
      expectEqual(await page.evaluate(() => document.activeElement?.getAttribute("data-role")), "start-capture", "focus after Save & next");
      const firstId = await waitFor("the saved throw in the local list", () =>
        page.evaluate(() => document.querySelector<HTMLElement>("[data-role=local] li:not([data-status=draft])")?.dataset.id ?? null));
      await uploaded(page, firstId);
      const first = await w.coachApi.get<ServerThrow>(`/api/throws/${firstId}`);
      expectEqual(first.athlete_id, w.ben.id, "athlete of the first throw");
      expect(first.session_id !== null, "the first throw went into the new session");
      const session = await w.coachApi.get<{ place: string; squad_id: number; date: string }>(`/api/sessions/${first.session_id}`);
      expectEqual([session.place, session.squad_id], [place, w.squadId], "the session made at save time");

      // the next throw, after a reload: athlete and session are the last ones used
      await page.reload();
      await page.waitForSelector("[data-role=device-panel]");
      await page.click("[data-role=connect]");
      await page.waitForSelector("[data-role=device-panel][data-connected=moladis]");
      await page.click("[data-role=start-capture]");
      await transferDone(page);
      await page.waitForSelector("[data-testid=peak-speed][data-source=device]");
      await waitFor("the athlete list filled", async () => (await page.$$eval("select[name=athlete] option", (o) => o.length)) >= 2);
      expectEqual(await page.$eval("select[name=athlete]", (s) => (s as HTMLSelectElement).selectedOptions[0]?.textContent), w.ben.name, "athlete remembered");
      expectEqual(Number(await page.$eval("select[name=session]", (s) => (s as HTMLSelectElement).value)), first.session_id, "session remembered");
      const secondId = await saveThrow(page, w.ben.name, "", "");
      await uploaded(page, secondId);
      expectEqual((await w.coachApi.get<ServerThrow>(`/api/throws/${secondId}`)).session_id, first.session_id, "second throw in the same session");

      // history groups the two under their session
      await page.goto(`${w.server.base}/history/${w.ben.id}`);
      await page.waitForSelector(`li.group-head[data-session-id="${first.session_id}"]`, { timeout: 15_000 });
      const grouped = await page.$$eval("[data-role=throws] li", (lis) => lis.map((li) => (li as HTMLElement).dataset.sessionId ?? `throw:${(li as HTMLElement).dataset.throwId}`));
      const at = grouped.indexOf(String(first.session_id));
      expectEqual(new Set(grouped.slice(at + 1, at + 3)), new Set([`throw:${secondId}`, `throw:${firstId}`]), "the session's two throws listed under its heading");
    }, { viewport: FIELD_PHONE })],

    [t("edit a throw (athlete, session, implement, distance, notes, tags), delete it, undo, delete for good"), () => withBrowser(`${w.tag}-edit`, async ({ page }) => {
      const id = randomUUID();
      await w.coachApi.post("/api/throws", { id, athlete_id: w.ana.id, implement_kg: 2, capture_log_b64: base64(devsim(22).log) });
      const session = await w.coachApi.post<{ id: number }>("/api/sessions", { squad_id: w.squadId, date: "2026-12-01", place: `E2E edit ${w.tag}` });
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/throws/${id}`);
      await page.click("[data-role=edit] > summary");
      await page.selectOption("[data-role=edit-form] select[name=athlete_id]", String(w.ben.id));
      await page.selectOption("[data-role=edit-form] select[name=session_id]", String(session.id));
      await page.fill("[data-role=edit-form] input[name=implement_kg]", "1.75");
      await page.fill("[data-role=edit-form] input[name=measured_distance_m]", "38.4");
      await page.fill("[data-role=edit-form] textarea[name=notes]", "saved to the wrong athlete");
      await page.fill("[data-role=edit-form] input[name=tags]", "wind, new technique");
      await page.click("[data-role=edit-save]");
      await waitFor("the edited throw shown", async () => ((await page.textContent("[data-role=notes]")) ?? "").includes("saved to the wrong athlete"));
      const edited = await w.coachApi.get<ServerThrow>(`/api/throws/${id}`);
      expectEqual([edited.athlete_id, edited.session_id, edited.implement_kg, edited.measured_distance_m, edited.notes, edited.tags],
        [w.ben.id, session.id, 1.75, 38.4, "saved to the wrong athlete", ["wind", "new technique"]], "the throw as the server stored it");
      expectEqual(await page.$$eval("[data-role=tag]", (els) => els.map((e) => e.textContent)), ["wind", "new technique"], "tags on the page");

      // delete, then undo within the window: still on the server
      await page.click("[data-role=delete]");
      await page.waitForSelector("[data-role=undo-bar][data-state=pending]");
      expect(await page.isHidden("[data-role=throw-card]"), "the deleted throw is gone from the page");
      await page.click("[data-role=undo]");
      await page.waitForSelector("[data-role=undo-bar][data-state=undone]", { state: "attached" });
      expect(await page.isVisible("[data-role=throw-card]"), "the throw is back after Undo");
      await new Promise((r) => setTimeout(r, 9_000)); // past the 8 s window: an undone delete is never sent
      expectEqual((await w.coachApi.request("GET", `/api/throws/${id}`)).status, 200, "the throw after Undo (on the server)");

      // delete, and let the window pass
      await page.click("[data-role=delete]");
      await page.waitForSelector("[data-role=undo-bar][data-state=deleted]", { timeout: 15_000 });
      expectEqual((await w.coachApi.request("GET", `/api/throws/${id}`)).status, 404, "the throw after the delete went through");
      await screenshot(page, `${w.tag}-deleted`);
    })],

    [t("compare two throws aligned at release: both release points, the differences side by side"), () => withBrowser(`${w.tag}-compare`, async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/throws/${w.anaThrowId}?compare=${w.benThrowId}`);
      await page.waitForSelector("canvas.path-canvas[data-overlay-release]");
      const [main, other] = await page.$eval("canvas.path-canvas", (c) => [(c as HTMLElement).dataset.release!, (c as HTMLElement).dataset.overlayRelease!].map((s) => s.split(",").map(Number)));
      expect(Math.hypot(main![0]! - other![0]!, main![1]! - other![1]!) < 0.002, `release points at the same place on the ground: ${main} vs ${other}`);
      await page.waitForSelector("[data-role=chart] .main-svg", { timeout: 20_000 });
      // the chart's two peak markers (one per throw) at the same time
      const peakTimes = await page.$eval("[data-role=chart]", (gd) => ((gd as unknown as { data: { mode: string; x: number[] }[] }).data).filter((d) => d.mode === "markers").map((d) => d.x[0]!));
      expectEqual(peakTimes.length, 2, "peak markers on the chart");
      expect(Math.abs(peakTimes[0]! - peakTimes[1]!) < 1e-6, `both peaks at the same time on the chart: ${peakTimes}`);
      const [a, b] = await Promise.all([w.coachApi.get<ServerThrow>(`/api/throws/${w.anaThrowId}`), w.coachApi.get<ServerThrow>(`/api/throws/${w.benThrowId}`)]);
      const shownDiff = Number(await page.getAttribute("[data-role=differences] tr[data-row=peak] td[data-value]", "data-value"));
      expect(Math.abs(shownDiff - (a.peak_speed_mps - b.peak_speed_mps)) < 1e-9, `peak speed difference ${shownDiff} vs the server's ${a.peak_speed_mps - b.peak_speed_mps}`);
      for (const row of ["peak", "angle", "height"]) expect(await page.isVisible(`[data-role=differences] tr[data-row=${row}]`), `difference row ${row}`);
      await screenshot(page, `${w.tag}-compare-aligned`);

      // the athlete's standing wrist height turns the release height into one above the ground
      const before = await page.textContent("[data-role=release-height]");
      expect((before ?? "").includes("above the start position"), `release height without a wrist height: ${before}`);
      await page.goto(`${w.server.base}/history/${w.ana.id}`);
      await page.click("[data-role=profile] > summary");
      await page.fill("[data-role=wrist-form] input[name=wrist]", "0.85");
      await page.click("[data-role=wrist-form] button[type=submit]");
      await waitFor("wrist height saved", async () => ((await page.textContent("[data-role=wrist-result]")) ?? "").startsWith("Saved"));
      expectEqual((await w.coachApi.get<{ standing_wrist_height_m: number | null }>(`/api/athletes/${w.ana.id}`)).standing_wrist_height_m, 0.85, "wrist height stored");
      await page.goto(`${w.server.base}/throws/${w.anaThrowId}`);
      const words = (await page.textContent("[data-role=release-height]")) ?? "";
      const a2 = await w.coachApi.get<ServerThrow & { release_height_m: number }>(`/api/throws/${w.anaThrowId}`);
      expectEqual(words, `${(0.85 + a2.release_height_m).toFixed(2)} m above the ground`, "release height above the ground");
    })],
  ];
}

export function fieldOnceSpecs(w: World): [string, () => Promise<void>][] {
  return [
    ["the simulated device keeps time: a simulated throw is dated within a minute of the clock", () => withBrowser("sim-clock", async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      // the Bluetooth notice is open until read, then one line, also after a reload
      const open = () => page.$eval("[data-role=bt-missing]", (d) => (d as HTMLDetailsElement).open);
      await page.waitForSelector("[data-role=bt-missing]");
      expect(await open(), "the Bluetooth notice is open the first time");
      await page.click("[data-role=bt-read]");
      expect(!(await open()), "the notice folds away once read");
      await page.reload();
      await page.waitForSelector("[data-role=bt-missing]");
      expect(!(await open()) && (await page.isVisible("[data-role=bt-missing] > summary")), "after a reload it stays one line");
      await page.click("[data-role=simulate]");
      await page.waitForSelector("[data-role=device-panel][data-connected=moladis]");
      await page.click("[data-role=start-capture]");
      await transferDone(page);
      const id = await saveThrow(page, w.ana.name, "", "simulated, dated now");
      await uploaded(page, id);
      const stored = await uploadedOnce(w, id, w.ana.id);
      const captured = Date.parse((stored as unknown as ServerThrow).captured_at);
      const off_s = Math.abs(captured - Date.now()) / 1000;
      expect(off_s < 60, `simulated throw dated ${new Date(captured).toISOString()}, ${off_s.toFixed(1)} s from the clock`);
      w.measurements.simulated_throw_date_off_s = Math.round(off_s * 10) / 10;
    })],
  ];
}
