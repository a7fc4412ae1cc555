// The coach's live view (issue 20, point 6) in Chromium: two fake wristbands, each replaying its
// own devsim captures (fake-bluetooth.js installSeveral), bound to two athletes; throws arrive,
// are listed and upload with no tap; one wristband walks out of range, keeps a throw, comes back
// and syncs it. The server is asked what it stored: each throw once, under the right athlete.
import type { Page } from "playwright-core";
import { A11Y_VIEWPORTS, axeAudit, describeAudit } from "./a11y-specs";
import { captureStart_ms, installFakeWristbands, login, screenshot } from "./lib/browser";
import { summaryOfCapture } from "./lib/device-values";
import { devsim, devsimHasHeldStreams, devsimHeldStreams, type DevsimCapture } from "./lib/devsim";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { withBrowser, type World } from "./specs";

interface FakeBandLog {
  commands: { op: string; capture_id?: number; crc32?: number }[];
  acked: number[];
  connects: number;
  failedConnects: number;
  disconnects: number;
}

const bandLog = (page: Page, id: string) => page.evaluate((band) => (window as unknown as { __fakeBle: { devices: Record<string, FakeBandLog> } }).__fakeBle.devices[band]!, id);
const control = (page: Page, what: "throwNow" | "outOfRange" | "backInRange" | "holdSamples" | "releaseSamples", id: string) =>
  page.evaluate(([w, band]) => (window as unknown as { __fakeBleControl: Record<string, (id: string) => void> }).__fakeBleControl[w!]!(band!), [what, id]);

interface LiveRow {
  id: string;
  capture: number;
  upload: string;
  waiting: boolean;
  speed: string;
  speedValue: number;
  source: string;
  /** The row's time: its ms, "wristband" (the summary's release) or "phone" (received), its words. */
  time: { ms: number; source: string; words: string };
  /** "found by the wristband" / "taken with the button" (data-detected), or null when not shown. */
  taken: { detected: string; words: string } | null;
}

/** The live rows under one athlete: throw id, capture id, upload state, waiting, speed, time, how taken. */
async function rowsOf(page: Page, athleteId: number): Promise<LiveRow[]> {
  return page.$$eval(`[data-role=athlete-group][data-athlete-id="${athleteId}"] [data-role=live-throw]:not([data-deleting])`, (lis) =>
    lis.map((li) => {
      const speed = li.querySelector<HTMLElement>("[data-role=live-speed]");
      const time = li.querySelector<HTMLElement>("[data-role=live-time]");
      const taken = li.querySelector<HTMLElement>("[data-role=live-taken]");
      return {
        id: (li as HTMLElement).dataset.id!, capture: Number((li as HTMLElement).dataset.captureId), upload: (li as HTMLElement).dataset.upload!,
        waiting: (li as HTMLElement).dataset.waiting === "true", speed: speed?.textContent ?? "", speedValue: Number(speed?.dataset.value), source: speed?.dataset.source ?? "",
        time: { ms: Number(time?.dataset.ms), source: time?.dataset.source ?? "", words: time?.textContent ?? "" },
        taken: taken ? { detected: taken.dataset.detected ?? "", words: taken.textContent ?? "" } : null,
      };
    }));
}

async function rowCount(page: Page, athleteId: number, n: number, what: string, timeout_ms = 30_000): Promise<void> {
  await waitFor(what, async () => (await rowsOf(page, athleteId)).length === n, timeout_ms);
}

/** What the server holds for an athlete among these capture ids: capture id -> throws. */
async function serverCaptures(w: World, athleteId: number, captureIds: readonly number[]): Promise<Map<number, string[]>> {
  const list = await w.coachApi.get<{ id: string; capture_id: number; athlete_id: number }[]>(`/api/throws?athlete_id=${athleteId}&limit=1000`);
  const out = new Map<number, string[]>();
  for (const t of list.filter((x) => captureIds.includes(x.capture_id))) out.set(t.capture_id, [...(out.get(t.capture_id) ?? []), t.id]);
  return out;
}

async function addAndBind(page: Page, bandId: string, athleteName: string | null): Promise<void> {
  await page.click("[data-role=add-wristband]");
  await page.waitForSelector(`[data-role=wristband][data-id="${bandId}"][data-state=ready]`, { timeout: 20_000 });
  if (athleteName) await page.selectOption(`select[data-role=bind][data-id="${bandId}"]`, { label: athleteName });
}

const ids = (captures: DevsimCapture[]) => captures.map((c) => c.summary.capture_id);

export function liveSpecs(w: World): [string, () => Promise<void>][] {
  const t = (name: string) => `${w.tag} ${name}`;
  return [
    [t("live: two wristbands bound to two athletes receive throws without a tap; one back in range syncs what it held"), () => withBrowser(`${w.tag}-live`, async ({ page }) => {
      // Each wristband's captures come from devsim with its own device id and capture ids.
      const anaBand = [101, 102].map((id, k) => devsim(31 + k, { captureId: id, deviceId: "a1a1a1a1a1a1" }));
      const benBand = [201, 202, 203].map((id, k) => devsim(41 + k, { captureId: id, deviceId: "b2b2b2b2b2b2" }));
      await installFakeWristbands(page.context(), [
        { id: "band-ana", name: "MOLADIS-a1a1", captures: anaBand, heldAtStart: 1, battery: 64 },
        { id: "band-ben", name: "MOLADIS-b2b2", captures: benBand, battery: 91 },
      ]);
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.click("nav a[href='/live']");
      await page.waitForSelector("[data-role=live] h1");

      // Ana's wristband held a throw before it was bound: nothing comes until it is.
      await addAndBind(page, "band-ana", null);
      await page.waitForSelector("[data-role=wristband][data-id=band-ana] [data-role=unbound-held]");
      expectEqual((await bandLog(page, "band-ana")).commands.filter((c) => c.op === "start_transfer").length, 0, "transfers from an unbound wristband");
      await page.selectOption("select[data-role=bind][data-id=band-ana]", { label: w.ana.name });
      await rowCount(page, w.ana.id, 1, "Ana's held throw listed under her");
      const held = await waitFor("Ana's held throw's summary shown", async () => (await rowsOf(page, w.ana.id))[0]?.taken ?? null);
      expectEqual(held, { detected: "false", words: "taken with the button" }, "a button-mode wristband's throw: how it was taken (the summary's detected flag)");
      await addAndBind(page, "band-ben", w.ben.name);
      expectEqual(await page.textContent("[data-role=wristband][data-id=band-ben] [data-role=battery]"), "91 %", "Ben's wristband battery");
      expectEqual(await page.textContent("[data-role=wristband][data-id=band-ana] [data-role=battery]"), "64 %", "Ana's wristband battery");

      // Both wristbands find a throw by themselves: no tap on the page.
      await control(page, "throwNow", "band-ben");
      await control(page, "throwNow", "band-ana");
      await rowCount(page, w.ben.id, 1, "Ben's first throw");
      await rowCount(page, w.ana.id, 2, "Ana's second throw");

      // Ben walks out of range, throws twice there, comes back: both arrive, oldest first.
      await control(page, "outOfRange", "band-ben");
      await page.waitForSelector("[data-role=wristband][data-id=band-ben]:is([data-state=reconnecting],[data-state=lost])");
      await control(page, "throwNow", "band-ben");
      await control(page, "throwNow", "band-ben");
      await page.waitForTimeout(1500);
      expectEqual((await rowsOf(page, w.ben.id)).length, 1, "Ben's throws listed while his wristband is out of range");
      await control(page, "backInRange", "band-ben");
      await rowCount(page, w.ben.id, 3, "Ben's two kept throws synced after coming back", 45_000);
      await waitFor("Ben's wristband shows none held", async () => (await page.getAttribute("[data-role=wristband][data-id=band-ben] [data-role=held]", "data-held")) === "0");
      const ben = await bandLog(page, "band-ben");
      expectEqual(ben.acked, ids(benBand), "Ben's wristband: captures acknowledged, oldest first, each once");
      expect(ben.disconnects >= 1 && ben.failedConnects >= 1, `the wristband really was out of reach (disconnects ${ben.disconnects}, failed connects ${ben.failedConnects})`);
      const ana = await bandLog(page, "band-ana");
      expectEqual(ana.acked, ids(anaBand), "Ana's wristband: captures acknowledged, oldest first, each once");
      for (const [name, band, captures] of [["Ana", ana, anaBand], ["Ben", ben, benBand]] as const) {
        for (const ack of band.commands.filter((c) => c.op === "ack")) {
          const c = captures.find((x) => x.summary.capture_id === ack.capture_id);
          expectEqual(ack.crc32, c?.summary.crc32, `${name}'s ACK of capture ${ack.capture_id} carries devsim's CRC-32`);
        }
      }

      // Uploaded with no tap, and the server has each throw once, under the right athlete.
      await waitFor("every live throw uploaded", async () => {
        const rows = [...(await rowsOf(page, w.ana.id)), ...(await rowsOf(page, w.ben.id))];
        return rows.length === 5 && rows.every((r) => r.upload === "uploaded");
      }, 45_000);
      const all = [...ids(anaBand), ...ids(benBand)];
      for (const [athlete, expected] of [[w.ana, ids(anaBand)], [w.ben, ids(benBand)]] as const) {
        const stored = await serverCaptures(w, athlete.id, all);
        expectEqual([...stored.keys()].sort(), [...expected].sort(), `capture ids the server stored under ${athlete.name}`);
        for (const [capture, throwIds] of stored) expectEqual(throwIds.length, 1, `${athlete.name}'s copies of capture ${capture} on the server`);
      }
      const anaRows = await rowsOf(page, w.ana.id);
      const speed = await page.textContent(`[data-role=live-throw][data-id="${anaRows[0]!.id}"] [data-role=live-speed]`);
      expect(/^\d+\.\d\d m\/s$/.test(speed ?? ""), `a live row shows the release speed in the app's format, got "${speed}"`);
      const ranges = await page.$$eval("[data-role=live-range]", (cells) => cells.map((c) => c.textContent ?? ""));
      expect(ranges.length > 0 && ranges.every((r) => /^likely between \d+\.\d\d and \d+\.\d\d m\/s$/.test(r)), `the server's interval in the app's words: ${JSON.stringify(ranges)}`);
      await screenshot(page, `${w.tag}-live`);

      // Reassign: one of Ana's throws was Ben's; the server moves it.
      const moved = anaRows.find((r) => r.capture === 102)!;
      await page.selectOption(`select[data-role=reassign][data-id="${moved.id}"]`, { label: w.ben.name });
      await rowCount(page, w.ben.id, 4, "the moved throw under Ben");
      await waitFor("the server moved the throw", async () => (await w.coachApi.get<{ athlete_id: number }>(`/api/throws/${moved.id}`)).athlete_id === w.ben.id);

      // Delete with undo: Undo keeps it on the server; a delete left to run removes it there.
      const kept = (await rowsOf(page, w.ana.id))[0]!;
      await page.click(`[data-role=delete][data-id="${kept.id}"]`);
      await page.click(`[data-role=undo][data-id="${kept.id}"]`);
      await rowCount(page, w.ana.id, 1, "the undone throw back under Ana");
      const gone = (await rowsOf(page, w.ben.id)).find((r) => r.capture === 201)!;
      await page.click(`[data-role=delete][data-id="${gone.id}"]`);
      await waitFor("the deleted throw gone from the server", async () => (await w.coachApi.request("GET", `/api/throws/${gone.id}`)).status === 404, 30_000);
      expectEqual((await w.coachApi.request("GET", `/api/throws/${kept.id}`)).status, 200, "the throw whose delete was undone, on the server");
    })],

    [t("live: a bound wristband is remembered: after a reload it reconnects without the chooser and its throws go to the same athlete"), () => withBrowser(`${w.tag}-live-remembered`, async ({ page }) => {
      const band = [401].map((id, k) => devsim(61 + k, { captureId: id, deviceId: "d4d4d4d4d4d4" }));
      // A wristband from before status version 3 (no mode, no vault, no throw summaries) keeps working.
      await installFakeWristbands(page.context(), [{ id: "band-rem", name: "MOLADIS-d4d4", captures: band, statusVersion: 2 }]);
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/live`);
      await addAndBind(page, "band-rem", w.ana.name);
      await page.reload(); // a new page: the wristband state and the live list start afresh
      await page.waitForSelector("[data-role=wristband][data-id=band-rem][data-state=ready]", { timeout: 20_000 });
      expectEqual(await page.evaluate(() => (window as unknown as { __fakeBle: { chosen: string[] } }).__fakeBle.chosen.length), 0, "choosers opened after the reload");
      expectEqual(await page.$eval("select[data-role=bind][data-id=band-rem]", (s) => (s as HTMLSelectElement).selectedOptions[0]?.textContent), w.ana.name, "the remembered athlete");
      expectEqual(await page.$$eval("[data-role=wristband][data-id=band-rem] [data-role=mode]", (m) => m.length), 0, "a mode shown for a status version 2 wristband");
      await control(page, "throwNow", "band-rem");
      await rowCount(page, w.ana.id, 1, "the throw under the remembered athlete");
      const row = (await rowsOf(page, w.ana.id))[0]!;
      expect(row.taken === null && row.time.source === "phone" && row.time.words.startsWith("received "), `a status version 2 wristband sends no summary: no "how taken", the phone's time said so: ${JSON.stringify(row)}`);
      await waitFor("uploaded", async () => (await rowsOf(page, w.ana.id))[0]?.upload === "uploaded", 45_000);
      const stored = await serverCaptures(w, w.ana.id, ids(band));
      expectEqual(stored.get(401)?.length, 1, "copies of capture 401 under Ana on the server");
    })],

    [t("live: an athlete syncs their own wristband on their own phone, also when it goes out of range mid-transfer"), () => withBrowser(`${w.tag}-live-athlete`, async ({ page }) => {
      const own = [301, 302].map((id, k) => devsim(51 + k, { captureId: id, deviceId: "c3c3c3c3c3c3" }));
      await installFakeWristbands(page.context(), [{ id: "band-own", name: "MOLADIS-c3c3", captures: own, heldAtStart: 2 }]);
      await login(page, w.server.base, w.ben.email, w.ben.password);
      await page.goto(`${w.server.base}/live`);
      const LEAVE_AFTER_SEQ = 40;
      expect(own[0]!.summary.notifications > LEAVE_AFTER_SEQ + 10, `capture 301 is long enough to leave in its middle: ${own[0]!.summary.notifications} notifications`);
      await page.evaluate((seq) => (window as unknown as { __fakeBleControl: { outOfRangeAfterSeq(id: string, seq: number): void } }).__fakeBleControl.outOfRangeAfterSeq("band-own", seq), LEAVE_AFTER_SEQ);
      await page.click("[data-role=add-wristband]"); // it is ready only for a moment: the pull starts at once
      await page.waitForSelector("[data-role=wristband][data-id=band-own]:is([data-state=reconnecting],[data-state=lost])", { timeout: 30_000 });
      await control(page, "backInRange", "band-own");
      await page.waitForSelector("[data-role=wristband][data-id=band-own] [data-role=bound-to]");
      await rowCount(page, w.ben.id, 2, "both throws the athlete made alone, under himself");
      await waitFor("both uploaded", async () => (await rowsOf(page, w.ben.id)).every((r) => r.upload === "uploaded"), 45_000);
      const log = await bandLog(page, "band-own");
      expectEqual(log.acked, ids(own), "captures acknowledged, oldest first, each once");
      const resumed = log.commands.find((c) => c.op === "resend") as { from_seq?: number } | undefined;
      expect(resumed !== undefined && (resumed.from_seq ?? 0) > 0 && (resumed.from_seq ?? 0) <= LEAVE_AFTER_SEQ + 1, `the transfer resumed with a RESEND from where it stopped (<= ${LEAVE_AFTER_SEQ + 1}), got ${JSON.stringify(log.commands.filter((c) => c.op !== "set_time"))}`);
      const stored = await serverCaptures(w, w.ben.id, ids(own));
      expectEqual([...stored.keys()].sort(), ids(own), "capture ids the server stored under the athlete");
      for (const [capture, throwIds] of stored) expectEqual(throwIds.length, 1, `copies of capture ${capture}`);
    })],

    [t("live: two wristbands worn: each throw listed with the wristband's number before its samples, then completed and uploaded with no tap; a full wristband says so"), () => withBrowser(`${w.tag}-live-worn`, async ({ page }) => {
      // Ana's wristband had its clock set (devsim --unix-ms): its summaries carry the release time.
      const CLOCK_MS = Date.UTC(2026, 11, 24, 7, 0, 0);
      const anaBand = [701, 702].map((id, k) => devsim(81 + k, { captureId: id, deviceId: "e1e1e1e1e1e1", unixMs: CLOCK_MS + k * 60_000 }));
      const benBand = [801].map((id, k) => devsim(91 + k, { captureId: id, deviceId: "f2f2f2f2f2f2" }));
      const fullBand = [901, 902].map((id, k) => devsim(95 + k, { captureId: id, deviceId: "a3a3a3a3a3a3" }));
      await installFakeWristbands(page.context(), [
        { id: "band-wa", name: "MOLADIS-e1e1", captures: anaBand, mode: "continuous", battery: 70 },
        { id: "band-wb", name: "MOLADIS-f2f2", captures: benBand, mode: "continuous", battery: 55 },
        { id: "band-full", name: "MOLADIS-a3a3", captures: fullBand, heldAtStart: 2, capacity: 2, mode: "continuous" },
      ]);
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/live`);
      await addAndBind(page, "band-wa", w.ana.name);
      await addAndBind(page, "band-wb", w.ben.name);
      for (const id of ["band-wa", "band-wb"]) {
        expectEqual(await page.getAttribute(`[data-role=wristband][data-id=${id}] [data-role=mode]`, "data-mode"), "continuous", `${id}: the mode its status says`);
      }

      // Both find a throw; their samples are held back: the rows come from the summaries alone.
      await control(page, "holdSamples", "band-wa");
      await control(page, "holdSamples", "band-wb");
      await control(page, "throwNow", "band-wa");
      await control(page, "throwNow", "band-wb");
      const waitingRows = new Map<number, LiveRow>();
      for (const [athlete, capture] of [[w.ana, anaBand[0]!], [w.ben, benBand[0]!]] as const) {
        const told = summaryOfCapture(capture, { detected: true, start_unix_ms: captureStart_ms(capture) });
        const row = await waitFor(`${athlete.name}'s throw listed before its samples`, async () => (await rowsOf(page, athlete.id)).find((r) => r.capture === told.throw_id && r.waiting) ?? null, 10_000);
        expectEqual([row.speedValue, row.source], [told.peak_speed_cmps / 100, "device"], `${athlete.name}'s waiting row: the wristband's speed (its summary, cm/s / 100)`);
        expect(/^\d+\.\d\d m\/s$/.test(row.speed), `the speed in the app's format: "${row.speed}"`);
        expectEqual(row.upload, "waiting", `${athlete.name}'s waiting row's upload state`);
        expectEqual(row.taken, { detected: "true", words: "found by the wristband" }, `${athlete.name}'s row: how the throw was taken (the summary's detected flag)`);
        waitingRows.set(told.throw_id, row);
      }
      // Ana's wristband's clock was set: the row's time is the summary's release (start + peak time),
      // not when the phone heard of it; Ben's was never set (release 0): the phone's time, said so.
      const anaTold = summaryOfCapture(anaBand[0]!, { detected: true, start_unix_ms: captureStart_ms(anaBand[0]!) });
      expect(anaTold.release_unix_ms > CLOCK_MS, `devsim's capture carries the clock: release ${anaTold.release_unix_ms}`);
      const anaTime = waitingRows.get(701)!.time;
      expectEqual([anaTime.source, anaTime.ms], ["wristband", anaTold.release_unix_ms], "Ana's row: the release time from the summary");
      expect(anaTime.words.startsWith("released "), `the release time in words: "${anaTime.words}"`);
      const benTime = waitingRows.get(801)!.time;
      expect(benTime.source === "phone" && benTime.words.startsWith("received ") && Math.abs(benTime.ms - Date.now()) < 120_000, `Ben's row (clock never set): the phone's time, said so: ${JSON.stringify(benTime)}`);
      expectEqual((await serverCaptures(w, w.ana.id, [701])).size + (await serverCaptures(w, w.ben.id, [801])).size, 0, "throws on the server before their samples");

      // The samples come: the same rows complete and upload, with no tap.
      await control(page, "releaseSamples", "band-wa");
      await control(page, "releaseSamples", "band-wb");
      await waitFor("both rows completed and uploaded", async () => {
        const rows = [...(await rowsOf(page, w.ana.id)), ...(await rowsOf(page, w.ben.id))];
        return rows.length === 2 && rows.every((r) => !r.waiting && r.upload === "uploaded");
      }, 45_000);
      const anaDone = (await rowsOf(page, w.ana.id)).find((r) => r.capture === 701)!;
      expectEqual([anaDone.time.ms, anaDone.time.source, anaDone.taken?.detected], [anaTold.release_unix_ms, "wristband", "true"], "Ana's completed row keeps the summary's release time and detected flag");
      await control(page, "throwNow", "band-wa"); // Ana's next throw, samples not held
      await waitFor("Ana's second throw uploaded", async () => (await rowsOf(page, w.ana.id)).filter((r) => r.upload === "uploaded").length === 2, 45_000);
      for (const [name, id, captures] of [["Ana", "band-wa", anaBand], ["Ben", "band-wb", benBand]] as const) {
        const log = await bandLog(page, id);
        expectEqual(log.acked, ids(captures), `${name}'s wristband: captures acknowledged, oldest first, each once`);
        for (const ack of log.commands.filter((c) => c.op === "ack")) expectEqual(ack.crc32, captures.find((c) => c.summary.capture_id === ack.capture_id)?.summary.crc32, `${name}'s ACK of ${ack.capture_id}: devsim's CRC-32`);
      }
      for (const [athlete, expected] of [[w.ana, ids(anaBand)], [w.ben, ids(benBand)]] as const) {
        const stored = await serverCaptures(w, athlete.id, [...ids(anaBand), ...ids(benBand)]);
        expectEqual([...stored.keys()].sort(), [...expected].sort(), `capture ids the server stored under ${athlete.name}`);
        for (const [capture, throwIds] of stored) expectEqual(throwIds.length, 1, `${athlete.name}'s copies of capture ${capture} on the server`);
      }

      // A wristband whose vault is full says so in plain words (and holds its throws for the athlete).
      await addAndBind(page, "band-full", null);
      const full = "[data-role=wristband][data-id=band-full]";
      await page.waitForSelector(`${full} [data-role=vault-full]`, { timeout: 10_000 });
      expect(/keeps no new throws/.test((await page.textContent(`${full} [data-role=vault-full]`)) ?? ""), "the full vault in plain words");
      expectEqual(await page.textContent(`${full} [data-role=held]`), "2 of 2", "throws held of capacity");
      for (const [viewport, size] of Object.entries(A11Y_VIEWPORTS)) {
        await page.setViewportSize(size);
        const audit = await axeAudit(page, `live with three wristbands, one full (${viewport})`);
        console.log(describeAudit(audit));
        expectEqual(audit.violations.map((v) => v.id), [], `axe violations on the live page at ${size.width}x${size.height}`);
      }
      await screenshot(page, `${w.tag}-live-worn`);
      await page.selectOption("select[data-role=bind][data-id=band-full]", { label: w.ana.name });
      await waitFor("the full wristband's throws uploaded under Ana", async () => (await rowsOf(page, w.ana.id)).filter((r) => r.upload === "uploaded").length === 4, 45_000);
      await waitFor("no longer full", async () => !(await page.isVisible(`${full} [data-role=vault-full]`)), 10_000);
    })],

    [t("live: a worn wristband's session as the device core keeps it (devsim --continuous --held-streams) syncs once bound, each throw told first"), () => withBrowser(`${w.tag}-live-session`, async ({ page }) => {
      const real = devsimHasHeldStreams();
      const held: (DevsimCapture & { summaryHex?: string })[] = real
        ? devsimHeldStreams(7, { minutes: 2, throws: 2, unix_ms: Date.UTC(2026, 11, 24, 6) })
        : [97, 98].map((seed, k) => devsim(seed, { captureId: k + 1, deviceId: "5e555e555e55" }));
      if (!real) console.log("    (this devsim has no --held-streams: the held throws are its button captures, their summaries the firmware codec's from its values)");
      expect(held.length >= 2, `the session left at least two throws held: ${held.length}`);
      await installFakeWristbands(page.context(), [{ id: "band-sess", name: "MOLADIS-5e55", captures: held, heldAtStart: held.length, mode: "continuous" }]);
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/live`);
      await addAndBind(page, "band-sess", null);
      const band = "[data-role=wristband][data-id=band-sess]";
      expectEqual(await page.getAttribute(`${band} [data-role=held]`, "data-held"), String(held.length), "throws held, as the device's status says");
      await control(page, "holdSamples", "band-sess");
      await page.selectOption(`select[data-role=bind][data-id=band-sess]`, { label: w.ben.name });
      const told = await waitFor("every held throw listed before its samples", async () => {
        const rows = (await rowsOf(page, w.ben.id)).filter((r) => r.waiting && held.some((h) => h.summary.capture_id === r.capture));
        return rows.length === held.length ? rows : null;
      }, 10_000);
      for (const h of held) {
        const cmps = real ? Buffer.from(h.summaryHex!, "hex").readUInt16LE(12) : summaryOfCapture(h, { detected: true }).peak_speed_cmps;
        expectEqual(told.find((r) => r.capture === h.summary.capture_id)?.speedValue, cmps / 100, `throw ${h.summary.capture_id}: the wristband's speed before its samples`);
      }
      await control(page, "releaseSamples", "band-sess");
      const done = await waitFor("every held throw uploaded", async () => {
        const rows = (await rowsOf(page, w.ben.id)).filter((r) => held.some((h) => h.summary.capture_id === r.capture));
        return rows.length === held.length && rows.every((r) => !r.waiting && r.upload === "uploaded") ? rows : null;
      }, 60_000);
      const log = await bandLog(page, "band-sess");
      expectEqual(log.acked, ids(held), "captures acknowledged, oldest first, each once");
      for (const r of done) {
        const detail = await w.coachApi.get<{ capture_id: number; crc32: number; athlete_id: number }>(`/api/throws/${r.id}`);
        const h = held.find((x) => x.summary.capture_id === r.capture)!;
        expectEqual([detail.capture_id, detail.crc32, detail.athlete_id], [h.summary.capture_id, h.summary.crc32, w.ben.id], `the server's throw ${r.id}: the device's capture id and CRC-32, under Ben`);
      }
    })],
  ];
}
