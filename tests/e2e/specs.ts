// The browser tests. Each opens a fresh Chromium profile against the real server and checks
// what a coach or athlete would see, and what the server really stored.
import { randomUUID } from "node:crypto";
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import type { Page } from "playwright-core";
import { generate } from "../../web/scripts/api-types";
import { decodeCaptureLog } from "../../web/src/frame-spec/index";
import { colourfulPixels, installFakeBluetooth, login, openBrowser, screenshot, serviceWorkerControls, type FakeOptions, type Session } from "./lib/browser";
import { base64, devsim, type DevsimCapture } from "./lib/devsim";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { Api, ROOT, type MoladisServer } from "./lib/server";

/** What the capture page records for the timing measurement (web/src/pages/capture-page.ts). */
declare global {
  interface Window {
    moladisMetrics?: {
      lastNotification_ms: number;
      verified_ms: number;
      viewReady_ms: number;
      pathDrawn_ms: number;
      transfer: { duplicatesDropped: number } | null;
    };
  }
}

export interface World {
  server: MoladisServer;
  coachApi: Api;
  squadId: number;
  ana: { id: number; name: string; email: string; password: string };
  ben: { id: number; name: string; email: string; password: string };
  benThrowId: string;
  anaThrowId: string;
  anaThrowId2: string;
  coach: { email: string; password: string };
  measurements: Record<string, number>;
  tag: string;
}

export interface ThrowDetail {
  id: string;
  athlete_id: number;
  peak_speed_mps: number;
  device_peak_speed_mps: number | null;
  crc32: number;
  capture_id: number;
}

export const MIN_PATH_PIXELS = 400;
const PHONE = { width: 390, height: 844 }; // athletes look at their history on a phone

export async function seed(server: MoladisServer): Promise<World> {
  return seedWorld(server, (...user) => server.createUser(...user), (email, password) => Api.login(server.base, email, password));
}

type CreateUser = (email: string, password: string, role: string, name: string) => number;

/** The users, squad and throws every journey starts from; `login` makes the coach's API client
 * (plain HTTP here, HTTPS with a round's CA in tls-journeys.ts). */
export async function seedWorld(
  server: MoladisServer,
  createUser: CreateUser,
  login: (email: string, password: string) => Promise<Api>,
  measurements: Record<string, number> = {},
  tag = "",
): Promise<World> {
  // devsim first: execFileSync blocks Node's event loop, and a keep-alive socket the server
  // closed meanwhile would be reused for the next request ("other side closed") on a busy machine.
  const logs = new Map([11, 12, 13].map((seed) => [seed, base64(devsim(seed).log)] as const));
  const coach = { email: "coach@e2e.test", password: "coach-pass-1" };
  createUser(coach.email, coach.password, "coach", "Coach E2E");
  const anaUser = createUser("ana@e2e.test", "ana-pass-123", "athlete", "Ana Atleta");
  const benUser = createUser("ben@e2e.test", "ben-pass-123", "athlete", "Ben Lanzador");
  const coachApi = await login(coach.email, coach.password);
  const squad = await coachApi.post<{ id: number }>("/api/squads", { name: "E2E squad" });
  const ana = await coachApi.post<{ id: number }>("/api/athletes", { squad_id: squad.id, name: "Ana Atleta", user_id: anaUser });
  const ben = await coachApi.post<{ id: number }>("/api/athletes", { squad_id: squad.id, name: "Ben Lanzador", user_id: benUser });
  const upload = async (athlete_id: number, seed: number) => {
    const id = randomUUID();
    await coachApi.post("/api/throws", { id, athlete_id, implement_kg: 2, capture_log_b64: logs.get(seed)! });
    return id;
  };
  return {
    server,
    coachApi,
    squadId: squad.id,
    ana: { id: ana.id, name: "Ana Atleta", email: "ana@e2e.test", password: "ana-pass-123" },
    ben: { id: ben.id, name: "Ben Lanzador", email: "ben@e2e.test", password: "ben-pass-123" },
    benThrowId: await upload(ben.id, 11),
    anaThrowId: await upload(ana.id, 12),
    anaThrowId2: await upload(ana.id, 13),
    coach,
    measurements,
    tag,
  };
}

function assertNoErrors(session: Session): void {
  expect(session.errors.length === 0, `console or page errors:\n${session.errors.join("\n")}`);
}

export async function withBrowser(
  name: string,
  fn: (s: Session) => Promise<void>,
  options: { allowErrors?: (e: string) => boolean; viewport?: { width: number; height: number } } = {},
): Promise<void> {
  const session = await openBrowser(name, { viewport: options.viewport });
  try {
    await fn(session);
    const errors = options.allowErrors ? session.errors.filter((e) => !options.allowErrors!(e)) : session.errors;
    expect(errors.length === 0, `console or page errors:\n${errors.join("\n")}`);
  } catch (error) {
    await screenshot(session.page, `FAILED-${name}`).catch(() => {});
    throw error;
  } finally {
    await session.close();
  }
}

/** Capture page: connect to the fake device, start a capture, wait until the throw is drawn. */
export async function captureWithDevice(page: Page, w: World, capture: DevsimCapture, fake: FakeOptions = {}): Promise<void> {
  await installFakeBluetooth(page.context(), capture, fake);
  await page.goto(`${w.server.base}/capture`);
  await page.click("[data-role=connect]");
  await page.waitForSelector("[data-role=device-panel][data-connected=moladis]");
  await waitFor("status MTU shown", async () => (await page.textContent("[data-role=mtu]")) === String(capture.summary.mtu));
  await page.click("[data-role=start-capture]");
  await transferDone(page);
  await waitFor("the path drawn", () => page.evaluate(() => (window.moladisMetrics?.pathDrawn_ms ?? 0) > 0));
}

/** The page draws the throw first, then stores it, then ACKs: wait for the last step. */
export async function transferDone(page: Page): Promise<void> {
  await waitFor("the transfer done (stored and acknowledged)", async () => (await page.textContent("[data-role=phase]")) === "done", 30_000);
}

export async function saveThrow(page: Page, athleteName: string, distance: string, notes: string): Promise<string> {
  await page.selectOption("select[name=athlete]", { label: athleteName });
  await page.fill("input[name=implement]", "2");
  await page.fill("input[name=distance]", distance);
  if (notes) {
    await page.click("[data-role=save-form] details:has(textarea[name=notes]) > summary"); // notes fold away on the field screen
    await page.fill("textarea[name=notes]", notes);
  }
  await page.click("[data-role=save-button]");
  const id = await waitFor("the saved throw in the local list", () =>
    page.evaluate(() => document.querySelector<HTMLElement>("[data-role=local] li:not([data-status=draft])")?.dataset.id ?? null),
  );
  return id;
}

export async function fakeLog(page: Page): Promise<{ commands: Record<string, number | string>[]; sent: number[]; failedConnects: number; connects: number; disconnects: number; requestDeviceOptions: { filters: { services?: string[]; name?: string }[] } }> {
  return page.evaluate(() => (window as unknown as { __fakeBle: never }).__fakeBle);
}

export function checkAck(log: Awaited<ReturnType<typeof fakeLog>>, capture: DevsimCapture): void {
  const acks = log.commands.filter((c) => c.op === "ack");
  expectEqual(acks.length, 1, "ACK commands");
  const ack = acks[0]!;
  expectEqual(ack.crc32, capture.summary.crc32, "ACK CRC-32 (devsim's)");
  expectEqual(ack.capture_id, capture.summary.capture_id, "ACK capture id");
  expect(log.commands.at(-1)?.op === "ack", `ACK must be the last command, got ${JSON.stringify(log.commands.map((c) => c.op))}`);
  const distinct = new Set(log.sent).size;
  expectEqual(distinct, capture.summary.notifications, "distinct notifications sent before the ACK");
}

export async function uploadedOnce(w: World, id: string, athleteId: number): Promise<ThrowDetail> {
  const detail = await w.coachApi.get<ThrowDetail>(`/api/throws/${id}`);
  const list = await w.coachApi.get<{ id: string }[]>(`/api/throws?athlete_id=${athleteId}&limit=1000`);
  expectEqual(list.filter((t) => t.id === id).length, 1, `copies of throw ${id} on the server`);
  return detail;
}

export function specs(w: World): [string, () => Promise<void>][] {
  const t = (name: string) => `${w.tag} ${name}`;
  return [
    [t("connect, capture, path drawn, upload, history, trend"), () => withBrowser(`${w.tag}-capture`, async ({ page }) => {
      const capture = devsim(3);
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await captureWithDevice(page, w, capture);
      const log = await fakeLog(page);
      expect(log.requestDeviceOptions.filters.some((f) => f.services?.includes("4d4f4c41-0001-4a8e-9c1b-2f5d3e7a6b10")), "requestDevice filters by the MOLADIS service");
      expect(log.requestDeviceOptions.filters.some((f) => f.name === "Arduino"), "requestDevice offers the legacy 'Arduino' device");
      checkAck(log, capture);
      expectEqual(log.commands.filter((c) => c.op === "start_transfer").length, 1, "START_TRANSFER commands");
      const pixels = await colourfulPixels(page);
      expect(pixels > MIN_PATH_PIXELS, `the 3D view shows a coloured path: ${pixels} coloured pixels, expected > ${MIN_PATH_PIXELS}`);
      const metrics = await page.evaluate(() => window.moladisMetrics!);
      w.measurements[`${w.tag}_last_notification_to_path_ms`] = Math.round(metrics.pathDrawn_ms - metrics.lastNotification_ms);
      w.measurements[`${w.tag}_of_which_decode_ms`] = Math.round(metrics.verified_ms - metrics.lastNotification_ms);
      w.measurements[`${w.tag}_of_which_scene_build_ms`] = Math.round(metrics.viewReady_ms - metrics.verified_ms);
      w.measurements[`${w.tag}_of_which_first_render_ms`] = Math.round(metrics.pathDrawn_ms - metrics.viewReady_ms);
      expect((await page.textContent("[data-role=progress-text]"))?.includes(`${capture.summary.samples} / ${capture.summary.samples} samples`), "progress shows every sample received");
      await page.waitForSelector("[data-role=chart] .main-svg", { timeout: 20_000 });
      expectEqual(await page.getAttribute("[data-testid=peak-speed]", "data-source"), "device", "the peak shown before the upload is the device's");
      const devicePeak = Number(await page.getAttribute("[data-testid=peak-speed]", "data-value"));
      await screenshot(page, `${w.tag}-capture`);

      const id = await saveThrow(page, w.ana.name, "45.5", "e2e capture");
      await page.waitForSelector(`[data-role=local] li[data-id="${id}"][data-status=uploaded]`, { timeout: 20_000 });
      const serverShown = await waitFor("the server's peak speed on the capture page", () => page.getAttribute("[data-testid=peak-speed][data-source=server]", "data-value"));
      const detail = await uploadedOnce(w, id, w.ana.id);
      expectEqual(Number(serverShown), detail.peak_speed_mps, "peak speed shown vs the server's");
      // "≈" marks a reconstructed peak on the capture screen too (issue 23)
      const peakText = (await page.textContent("[data-testid=peak-speed]"))?.trim().replace(/^≈/, "") ?? "";
      expect(peakText.startsWith(`${detail.peak_speed_mps.toFixed(2)} m/s`), `one peak number, the server's once uploaded: "${peakText}"`);
      expectEqual(Number(await page.getAttribute("[data-testid=peak-speed]", "data-device-value")), devicePeak, "the device's peak is still known (not shown twice)");
      expect(detail.device_peak_speed_mps !== null && Math.abs(devicePeak - detail.device_peak_speed_mps) < 0.0015, `device peak shown ${devicePeak} vs the server's device peak ${detail.device_peak_speed_mps}`);
      expectEqual(detail.crc32, capture.summary.crc32, "stored capture CRC-32 (devsim's)");
      const badge = await page.getAttribute("#queue-badge", "data-pending");
      expectEqual(badge, "0", "throws waiting after the upload");

      await page.click("#nav a[href='/history']");
      await page.waitForSelector("[data-role=athlete]");
      await page.selectOption("[data-role=athlete]", String(w.ana.id));
      await page.waitForSelector(`[data-throw-id="${id}"]`, { timeout: 15_000 });
      const rowPeak = (await page.textContent(`[data-throw-id="${id}"] [data-role=peak]`))?.replace(" PB", "").replace("≈", "").trim() ?? "";
      expect(rowPeak.startsWith(`${detail.peak_speed_mps.toFixed(2)} m/s`), `history row peak speed "${rowPeak}" vs the server's ${detail.peak_speed_mps}`);
      await page.waitForSelector("[data-role=trend][data-drawn=true] .main-svg", { timeout: 20_000 });
      const trends = await w.coachApi.get<{ personal_best: { peak_speed_mps: number } }>(`/api/athletes/${w.ana.id}/trends`);
      expectEqual(Number(await page.getAttribute("[data-role=pb]", "data-value")), trends.personal_best.peak_speed_mps, "personal best shown vs the server's");
      // Issue 23 point 3: bests per implement, the best and the best measured, each a link to its throw.
      const bests = await w.coachApi.get<{ by_implement: { implement_kg: number; best: { throw_id: string }; best_measured: { throw_id: string } | null }[] }>(`/api/athletes/${w.ana.id}/trends`);
      const links = await page.$$eval("[data-role=implement-bests] tr[data-implement-kg]", (trs) => trs.map((tr) => [
        Number((tr as HTMLElement).dataset.implementKg), tr.querySelector("a[data-role=best]")?.getAttribute("href") ?? null,
        tr.querySelector("a[data-role=best-measured]")?.getAttribute("href") ?? null]));
      expectEqual(links, bests.by_implement.map((s) => [s.implement_kg, `/throws/${s.best.throw_id}`, s.best_measured ? `/throws/${s.best_measured.throw_id}` : null]), "bests per implement, each a link to its throw");
      expect(links.length > 0, "the athlete has bests per implement");
      await screenshot(page, `${w.tag}-history`);

      await page.click(`[data-throw-id="${id}"] a`);
      await page.waitForSelector("canvas.path-canvas");
      await waitFor("throw page path drawn", async () => (await colourfulPixels(page)) > MIN_PATH_PIXELS);
      expectEqual(Number(await page.getAttribute("[data-role=peak]", "data-value")), detail.peak_speed_mps, "throw page peak speed");
      await page.waitForSelector("[data-role=chart] .main-svg", { timeout: 20_000 });
      await screenshot(page, `${w.tag}-throw`);

      // back on the capture page: still connected, the throw still there, no second connection
      await page.click("#nav a[href='/capture']");
      await page.waitForSelector("[data-role=device-panel][data-connected=moladis]");
      expectEqual((await fakeLog(page)).connects, log.connects, "GATT connections after visiting other pages (none new)");
      expectEqual(Number(await page.getAttribute("[data-testid=peak-speed][data-source=server]", "data-value")), detail.peak_speed_mps, "the throw still shown on the capture page");
      expect((await colourfulPixels(page)) > MIN_PATH_PIXELS, "the capture page's path is drawn again");
    })],

    [t("a dropped notification is asked for again (RESEND) and the capture is whole"), () => withBrowser(`${w.tag}-resend`, async ({ page }) => {
      const capture = devsim(4, { drop: [5, 17], dup: [30] });
      expectEqual(capture.summary.dropped, [5, 17], "devsim dropped");
      expectEqual(capture.summary.duplicated, [30], "devsim duplicated");
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await captureWithDevice(page, w, capture);
      const log = await fakeLog(page);
      const resends = log.commands.filter((c) => c.op === "resend").map((c) => [c.from_seq, c.to_seq]);
      expectEqual(resends, [[5, 5], [17, 17]], "RESEND ranges");
      checkAck(log, capture);
      const notes = (await page.textContent("[data-role=notes]")) ?? "";
      expect(notes.includes("notifications 5, 17 missing"), `the page says which notifications went missing: ${notes}`);
      const metrics = await page.evaluate(() => window.moladisMetrics!);
      expectEqual(metrics.transfer?.duplicatesDropped, 1, "duplicate notifications dropped by the reassembler");
      const id = await saveThrow(page, w.ana.name, "", "after resend");
      await page.waitForSelector(`[data-role=local] li[data-id="${id}"][data-status=uploaded]`, { timeout: 20_000 });
      const detail = await uploadedOnce(w, id, w.ana.id);
      expectEqual(detail.crc32, capture.summary.crc32, "stored CRC-32 after resend");
    })],

    [t("a disconnect mid-transfer reconnects with backoff and resumes, not restarts"), () => withBrowser(`${w.tag}-disconnect`, async ({ page }) => {
      const capture = devsim(5);
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await captureWithDevice(page, w, capture, { disconnectAfterSeq: 100, failReconnects: 1 });
      const log = await fakeLog(page);
      expectEqual(log.disconnects, 1, "link drops");
      expectEqual(log.failedConnects, 1, "failed reconnection attempts (then backoff)");
      expectEqual(log.commands.filter((c) => c.op === "start_transfer").length, 1, "START_TRANSFER commands (a restart would send two)");
      const resends = log.commands.filter((c) => c.op === "resend").map((c) => [c.from_seq, c.to_seq]);
      expectEqual(resends, [[101, 0xffff]], "RESEND after reconnecting: from the first missing seq to the end");
      checkAck(log, capture);
      expect((await page.textContent("[data-role=progress-text]"))?.includes("1 reconnection"), "progress shows the reconnection");
      const id = await saveThrow(page, w.ana.name, "", "after disconnect");
      await page.waitForSelector(`[data-role=local] li[data-id="${id}"][data-status=uploaded]`, { timeout: 20_000 });
      expectEqual((await uploadedOnce(w, id, w.ana.id)).crc32, capture.summary.crc32, "stored CRC-32 after resume");
      await screenshot(page, `${w.tag}-resumed`);
    })],

    [t("a corrupted notification fails the integrity check: the transfer restarts, ACK only for the whole capture"), () => withBrowser(`${w.tag}-corrupt`, async ({ page }) => {
      const capture = devsim(8);
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await captureWithDevice(page, w, capture, { corruptOnce: { seq: 40, byte: 100 } });
      const log = await fakeLog(page);
      expectEqual((log as unknown as { corrupted: number }).corrupted, 40, "the fake corrupted notification");
      expectEqual(log.commands.filter((c) => c.op === "start_transfer").length, 2, "START_TRANSFER commands (the corrupt capture is fetched again)");
      checkAck(log, capture);
      const notes = (await page.textContent("[data-role=notes]")) ?? "";
      expect(notes.includes("failed its integrity check (crc_mismatch"), `the page says why it fetched again: ${notes}`);
    })],

    [t("a capture held on the device comes over as soon as the page connects"), () => withBrowser(`${w.tag}-held`, async ({ page }) => {
      const capture = devsim(7);
      await installFakeBluetooth(page.context(), capture, { heldAtStart: 1 });
      await page.goto(`${w.server.base}/capture`);
      await page.click("[data-role=connect]");
      await transferDone(page);
      const log = await fakeLog(page);
      expect(!log.commands.some((c) => c.op === "start_capture"), "no START_CAPTURE: the athlete had already thrown");
      checkAck(log, capture);
      expect(await page.isVisible("[data-role=login-hint]"), "without a login the page says the throw is kept and how to upload it");
      const kept = await page.$$eval("[data-role=local] li[data-status=draft]", (lis) => lis.length);
      expectEqual(kept, 1, "captures kept on this phone as drafts");
    })],

    [t("server down: throw queued, survives a reload, stored exactly once when it is back"), () => withBrowser(`${w.tag}-offline`, async ({ page }) => {
      const capture = devsim(6);
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await captureWithDevice(page, w, capture);
      // the app shell must be cached by the service worker before the server goes away
      // 30 s: the install precaches every chunk (since issue 21 the video panel's 0.6 MB one too), slow on a loaded CI machine.
      await serviceWorkerControls(page, 30_000);
      const before = (await w.coachApi.get<unknown[]>(`/api/throws?athlete_id=${w.ana.id}&limit=1000`)).length;
      await w.server.stop();
      try {
        const id = await saveThrow(page, w.ana.name, "51.2", "queued while offline");
        await waitFor("the waiting-to-upload badge", async () => (await page.textContent("#queue-badge"))?.includes("1 throw waiting to upload"));
        await screenshot(page, `${w.tag}-queued`);
        await page.reload();
        await page.waitForSelector("[data-role=device-panel]");
        await waitFor("the badge after the reload", async () => (await page.textContent("#queue-badge"))?.includes("1 throw waiting to upload"));
        expect(await page.isVisible(`[data-role=local] li[data-id="${id}"][data-status=pending]`), "the throw is still on the phone after the reload");
        await w.server.start();
        await page.waitForSelector(`[data-role=local] li[data-id="${id}"][data-status=uploaded]`, { timeout: 45_000 });
        await uploadedOnce(w, id, w.ana.id);
        const after = (await w.coachApi.get<unknown[]>(`/api/throws?athlete_id=${w.ana.id}&limit=1000`)).length;
        expectEqual(after - before, 1, "throws added to the server");
        await waitFor("the badge gone", async () => (await page.getAttribute("#queue-badge", "data-pending")) === "0");
      } finally {
        await w.server.start().catch(() => {});
      }
    }, { allowErrors: (e) => e.includes("ERR_CONNECTION_REFUSED") || e.includes("Failed to load resource") })],

    [t("an athlete sees only their own throws"), () => withBrowser(`${w.tag}-athlete`, async ({ page }) => {
      await login(page, w.server.base, w.ana.email, w.ana.password);
      await page.waitForSelector("[data-role=throws] li[data-throw-id]", { timeout: 30_000 });
      const shown = await page.$$eval("[data-role=throws] li[data-throw-id]", (lis) => lis.map((li) => (li as HTMLElement).dataset.throwId!));
      const own = (await w.coachApi.get<{ id: string }[]>(`/api/throws?athlete_id=${w.ana.id}&limit=1000`)).map((x) => x.id);
      expectEqual([...shown].sort(), [...own].sort(), "throws listed for the athlete");
      expect(!shown.includes(w.benThrowId), "another athlete's throw is not listed");
      expect(await page.$("[data-role=athlete]") === null, "no athlete picker for an athlete login");
      await page.waitForSelector("[data-role=trend][data-drawn=true] .main-svg", { timeout: 20_000 });
      // The squad leaderboard is the coach's to share (off by default): the athlete is told so,
      // then sees the board, without the coach's tools, once it is shared.
      // issue 23: no "Squad" link while nothing is shared (it led to "not shared"); the address still says so
      expect(await page.$("#nav a[href='/squad']") === null, "no Squad link for an athlete while the board is not shared");
      await page.goto(`${w.server.base}/squad`);
      await page.waitForSelector("[data-role=not-shared]");
      const shared = await w.coachApi.request("PATCH", `/api/squads/${w.squadId}`, { athletes_see_leaderboard: true });
      expectEqual(shared.status, 200, "the coach shares the leaderboard");
      try {
        await page.reload();
        await page.waitForSelector("#nav a[href='/squad']"); // shared: the link is back
        await page.waitForSelector("[data-loaded=true] [data-role=board] tr[data-athlete-id]", { timeout: 30_000 });
        const board = await page.$$eval("[data-role=board] tr[data-athlete-id]", (trs) => trs.map((tr) => Number((tr as HTMLElement).dataset.athleteId)));
        const comparison = await w.coachApi.get<{ leaderboard: { athlete_id: number }[] }>(`/api/squads/${w.squadId}/comparison`);
        expectEqual(board, comparison.leaderboard.map((e) => e.athlete_id), "the athlete sees the shared leaderboard");
        expect(await page.$("[data-csv], [data-role=squad-csv], [data-role=trends], [data-role=athletes-see-leaderboard]") === null, "no CSV, per-athlete trends or sharing toggle for an athlete");
      } finally {
        await w.coachApi.request("PATCH", `/api/squads/${w.squadId}`, { athletes_see_leaderboard: false });
      }
      await page.goto(`${w.server.base}/history`);
      await page.waitForSelector("[data-role=throws] li[data-throw-id]", { timeout: 15_000 });
      // "Measured peaks only": the trend leaves reconstructed throws out, and the URL keeps it.
      await page.waitForSelector("[data-role=trend][data-drawn=true] .main-svg", { timeout: 20_000 });
      await page.check("[data-role=measured-only]");
      await page.waitForURL((url) => url.searchParams.get("measured") === "1");
      await page.waitForSelector("[data-role=trend][data-drawn=true] .main-svg", { timeout: 20_000 });
      const trendTraces = await page.$eval("[data-role=trend]", (div) => ((div as unknown as { data?: { name?: string; y?: number[] }[] }).data ?? []).map((t) => [t.name ?? "", t.y?.length ?? 0] as const));
      const all = await w.coachApi.get<{ per_throw: { peak_speed_reconstructed: boolean | null }[] }>(`/api/athletes/${w.ana.id}/trends`);
      const measuredCount = all.per_throw.filter((p) => !p.peak_speed_reconstructed).length;
      const plotted = trendTraces.filter(([name]) => name.startsWith("throw")).map(([name, n]) => `${name}:${n}`);
      expectEqual(plotted, measuredCount ? [`throw:${measuredCount}`] : [], `throws plotted with measured only (of ${all.per_throw.length})`);
      expect(await page.isChecked("[data-role=measured-only]"), "the box stays ticked after the reload of the page state");
      await page.goto(`${w.server.base}/history`);
      await page.waitForSelector("[data-role=throws] li[data-throw-id]", { timeout: 15_000 });
      await screenshot(page, `${w.tag}-athlete-history`);
      await page.check(`li[data-throw-id="${w.anaThrowId}"] input[type=checkbox]`);
      await page.check(`li[data-throw-id="${w.anaThrowId2}"] input[type=checkbox]`);
      await page.click("[data-role=compare]");
      await page.waitForURL((url) => url.searchParams.has("compare"));
      await page.waitForSelector("canvas.path-canvas");
      await waitFor("two paths drawn", async () => (await colourfulPixels(page)) > MIN_PATH_PIXELS);
      await page.waitForSelector("[data-role=chart] .main-svg", { timeout: 20_000 });
      const traces = await page.$$eval("[data-role=chart] .scatterlayer .trace", (els) => els.length);
      expect(traces >= 4, `the chart overlays both throws (line + peak marker each): ${traces} traces`);
      await screenshot(page, `${w.tag}-athlete-compare`);
      await page.goto(`${w.server.base}/throws/${w.benThrowId}`);
      expectEqual((await page.textContent("[data-role=error]"))?.trim(), "Throw not found", "another athlete's throw page");
      const anaApi = await Api.login(w.server.base, w.ana.email, w.ana.password);
      expectEqual((await anaApi.request("GET", `/api/throws/${w.benThrowId}`)).status, 404, "API status for another athlete's throw");
    }, { allowErrors: (e) => e.includes("404"), viewport: PHONE })],

    [t("squad dashboard: leaderboard, distributions, trends, filters"), () => withBrowser(`${w.tag}-squad`, async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/squad`);
      await page.waitForSelector("main [data-loaded=true], [data-loaded=true]", { timeout: 30_000 });
      type Entry = { athlete_id: number; best_peak_speed_mps: number; peak_speed_reconstructed: boolean | null; peak_speed_low_mps: number | null; peak_speed_high_mps: number | null };
      const comparison = await w.coachApi.get<{ leaderboard: Entry[] }>(`/api/squads/${w.squadId}/comparison`);
      const rows = await page.$$eval("[data-role=board] tr[data-athlete-id]", (trs) => trs.map((tr) => {
        const cell = tr.querySelectorAll("td")[2]!;
        const range = cell.querySelector("[data-role=best-range]")?.textContent?.trim() ?? null;
        const best = cell.textContent!.trim().replace(/^≈/, "").replace(/\s*\(.*\)$/, "");
        return [Number((tr as HTMLElement).dataset.athleteId), best, cell.querySelector("[data-reconstructed]") !== null, range];
      }));
      // The board says which best speeds were reconstructed (clipped accelerometer), as the server
      // does, and shows their range in the cell itself (issue 22), wider than the noise (1 %).
      const shownRange = (e: Entry): string | null =>
        e.peak_speed_low_mps !== null && e.peak_speed_high_mps !== null && e.peak_speed_high_mps - e.peak_speed_low_mps > 0.01 * e.best_peak_speed_mps
          ? `(${e.peak_speed_low_mps.toFixed(2)}–${e.peak_speed_high_mps.toFixed(2)})` : null;
      expectEqual(rows, comparison.leaderboard.map((e) => [e.athlete_id, e.best_peak_speed_mps.toFixed(2), e.peak_speed_reconstructed === true, shownRange(e)]), "leaderboard rows vs the server's");
      expect(rows.some((r) => r[3] !== null) || comparison.leaderboard.every((e) => shownRange(e) === null), "a range the server gives is in its cell");
      await page.waitForSelector("[data-role=dist] .main-svg");
      await page.waitForSelector("[data-role=trends] .main-svg");
      await screenshot(page, `${w.tag}-squad`);
      const [download] = await Promise.all([page.waitForEvent("download"), page.click(`[data-csv="${w.ana.id}"]`)]);
      const csv = readFileSync((await download.path())!, "utf8");
      const apiCsv = (await w.coachApi.request<string>("GET", `/api/athletes/${w.ana.id}/throws.csv`)).body;
      expectEqual(csv, apiCsv, "downloaded CSV vs the server's export");
      expect(csv.split("\n")[0]!.includes("peak_speed_mps"), `CSV header names its units: ${csv.split("\n")[0]}`);
      await page.fill("input[name=from]", "2001-01-01");
      await page.fill("input[name=to]", "2001-01-02");
      await page.dispatchEvent("form[data-role=filters]", "change");
      await waitFor("date-filtered leaderboard", async () => (await page.textContent("[data-role=board]"))?.includes("No throws match these filters"));
      await page.fill("input[name=from]", "");
      await page.fill("input[name=to]", "");
      await page.selectOption("select[name=implement]", "1.75");
      await waitFor("filtered leaderboard", async () => (await page.textContent("[data-role=board]"))?.includes("No throws match these filters"));
    })],
  ];
}

/** Tests that do not depend on the database: run once. */
export function onceSpecs(w: World): [string, () => Promise<void>][] {
  return [
    ["no Web Bluetooth: a clear message, and the simulated device works (phone size)", () => withBrowser("no-bluetooth", async ({ page }) => {
      await page.goto(`${w.server.base}/capture`);
      const message = (await page.textContent("[data-role=bt-missing]")) ?? "";
      expect(await page.isVisible("[data-role=bt-missing]"), "the missing-Bluetooth message is visible");
      expect(message.includes("Web Bluetooth") && message.includes("HTTPS or on localhost"), `message explains Web Bluetooth: ${message}`);
      expect(await page.isDisabled("[data-role=connect]"), "Connect is disabled without Web Bluetooth");
      await page.click("[data-role=simulate]");
      await page.click("[data-role=start-capture]");
      await transferDone(page);
      await waitFor("simulated path drawn", async () => (await colourfulPixels(page)) > MIN_PATH_PIXELS);
      const peak = Number(await page.getAttribute("[data-testid=peak-speed]", "data-value"));
      expect(peak > 10 && peak < 40, `simulated throw peak speed is plausible: ${peak}`);
      expect((await page.textContent("[data-role=flags]"))?.includes("accelerometer clipped for"), "quality flags in plain words");
      await page.waitForSelector("[data-role=chart] .main-svg", { timeout: 20_000 });
      await screenshot(page, "simulated-device-phone");
    }, { viewport: PHONE })],

    ["installable PWA: manifest, service worker, capture page offline", () => withBrowser("pwa", async ({ page }) => {
      await page.goto(`${w.server.base}/capture`);
      const manifest = await page.evaluate(async () => (await fetch(document.querySelector<HTMLLinkElement>("link[rel=manifest]")!.href)).json());
      expectEqual(manifest.start_url, "/capture", "manifest start_url");
      expectEqual(manifest.display, "standalone", "manifest display");
      expectEqual((manifest.icons as { sizes: string }[]).map((i) => i.sizes).sort(), ["192x192", "512x512"], "manifest icon sizes");
      await waitFor("the service worker controls the page", () => page.evaluate(() => navigator.serviceWorker.controller?.scriptURL.endsWith("/sw.js") ?? false), 15_000);
      // Chrome's own verdict on "installable" (manifest, icons, service worker with fetch handler)
      const cdp = await page.context().newCDPSession(page);
      const { installabilityErrors } = (await cdp.send("Page.getInstallabilityErrors")) as { installabilityErrors: { errorId: string }[] };
      expectEqual(installabilityErrors.map((e) => e.errorId), [], "Chrome's installability errors");
      await cdp.detach();
      await page.context().setOffline(true);
      await page.reload();
      await page.waitForSelector("[data-role=simulate]");
      await page.click("[data-role=simulate]");
      await page.waitForSelector("[data-role=device-panel][data-connected=moladis]", { timeout: 10_000 });
      await page.context().setOffline(false);
    }, { allowErrors: (e) => e.includes("ERR_INTERNET_DISCONNECTED") || e.includes("Failed to load resource") })],

    ["the typed API client matches the live server's OpenAPI", async () => {
      const live = await (await fetch(`${w.server.base}/api/openapi.json`)).json();
      const generated = await generate(live as Record<string, unknown>);
      const committed = readFileSync(join(ROOT, "web/src/api/schema.d.ts"), "utf8");
      expect(committed === generated, "web/src/api/schema.d.ts differs from the types generated from the live server: run cd web && npx tsx scripts/api-types.ts");
    }],

    ["the bundled simulated-device captures are the device simulator's output", async () => {
      // The same seeded throws through today's devsim: the raw samples must be identical (the
      // device's own trajectory may change with its pipeline; regenerate the files then).
      const out = mkdtempSync(join(tmpdir(), "moladis-e2e-demo-"));
      execFileSync(join(ROOT, "web/scripts/make-demo-capture.sh"), [out], { stdio: "ignore" });
      for (const name of ["demo-capture", "demo-capture-2", "demo-capture-3", "demo-capture-4"]) {
        const fresh = decodeCaptureLog(new Uint8Array(readFileSync(join(out, `${name}.log`))));
        const bundled = decodeCaptureLog(new Uint8Array(readFileSync(join(ROOT, `web/public/sim/${name}.log`))));
        expectEqual(bundled.raw.length, fresh.raw.length, `raw samples in the bundled ${name}.log`);
        expect(JSON.stringify(bundled.raw) === JSON.stringify(fresh.raw), `web/public/sim/${name}.log has other raw samples than devsim writes now: run web/scripts/make-demo-capture.sh`);
        expect(bundled.trajectory.length > 0, `the bundled ${name}.log carries the device's trajectory`);
        expectEqual(bundled.header.device_id, "ffffffffffff", `${name}.log carries the simulated device's reserved id`);
      }
    }],

    ["orbit frame rate with a full-capture path (measured, not asserted)", () => withBrowser("orbit", async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/throws/${w.anaThrowId}?compare=${w.benThrowId}`);
      await page.waitForSelector("canvas.path-canvas");
      await waitFor("path drawn", async () => (await colourfulPixels(page)) > MIN_PATH_PIXELS);
      for (const [label, url] of [["orbit_fps_one_path", `/throws/${w.anaThrowId}`], ["orbit_fps_two_paths", `/throws/${w.anaThrowId}?compare=${w.benThrowId}`]] as const) {
        await page.goto(`${w.server.base}${url}`);
        await page.waitForSelector("canvas.path-canvas");
        await waitFor("path drawn", async () => (await colourfulPixels(page)) > MIN_PATH_PIXELS);
        await page.waitForSelector("[data-role=chart] .main-svg", { timeout: 30_000 }); // plotly parsed and drawn: the main thread is free
        await page.locator("canvas.path-canvas").scrollIntoViewIfNeeded(); // below the throw's facts and edit form
        const box = (await page.locator("canvas.path-canvas").boundingBox())!;
        const cx = box.x + box.width / 2;
        const cy = box.y + box.height / 2;
        await page.mouse.move(cx, cy);
        await page.mouse.down();
        for (let i = 0; i < 20; i++) await page.mouse.move(cx + 5 * i, cy); // warm-up: shaders compiled
        const r0 = Number(await page.getAttribute("canvas.path-canvas", "data-renders"));
        const ms0 = Number(await page.getAttribute("canvas.path-canvas", "data-render-ms"));
        const t0 = Date.now();
        for (let i = 0; Date.now() - t0 < 3000; i++) await page.mouse.move(cx + 200 * Math.sin(i / 15), cy + 60 * Math.cos(i / 20));
        const r1 = Number(await page.getAttribute("canvas.path-canvas", "data-renders"));
        const ms1 = Number(await page.getAttribute("canvas.path-canvas", "data-render-ms"));
        const seconds = (Date.now() - t0) / 1000;
        await page.mouse.up();
        w.measurements[label] = Math.round(((r1 - r0) / seconds) * 10) / 10;
        w.measurements[`${label.replace("fps", "render_js_ms")}`] = Math.round(((ms1 - ms0) / Math.max(1, r1 - r0)) * 100) / 100;
      }
      w.measurements.orbit_path_points = (await w.coachApi.get<{ server_trajectory: { time_s: number[] } }>(`/api/throws/${w.anaThrowId}?max_points=3000`)).server_trajectory.time_s.length;
    })],
  ];
}
