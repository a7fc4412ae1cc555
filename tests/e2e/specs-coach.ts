// Browser tests of issue 23, "what the coach reads is right": simulated throws kept apart, one
// throw at a time on the capture screen, release speed in a coach's words, distances typed after
// the throw, today's session, the front door, and accessible charts. Each journey runs on a
// phone and on a desktop viewport where the issue asks for both.
import type { Page } from "playwright-core";
import { login, screenshot } from "./lib/browser";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { randomUUID } from "node:crypto";
import { base64, devsim } from "./lib/devsim";
import { transferDone, withBrowser, type World } from "./specs";

export const PHONE = { width: 390, height: 844 };
export const DESKTOP = { width: 1280, height: 900 };

interface ServerThrow {
  id: string;
  athlete_id: number;
  simulated: boolean;
  peak_speed_mps: number;
  session_id: number | null;
  measured_distance_m: number | null;
}

interface Comparison {
  leaderboard: { athlete_id: number; best_throw_id: string; best_peak_speed_mps: number }[];
}

async function uploaded(page: Page, id: string): Promise<void> {
  await page.waitForSelector(`[data-role=local] li[data-id="${id}"][data-status=uploaded]`, { timeout: 30_000 });
}

/** Connect the page's simulated device and capture one throw. */
export async function simulatedCapture(page: Page): Promise<void> {
  if (!(await page.isVisible("[data-role=device-panel][data-connected=moladis]"))) {
    await page.click("[data-role=simulate]");
    await page.waitForSelector("[data-role=device-panel][data-connected=moladis]");
  }
  await page.waitForSelector("[data-role=start-capture]:not([disabled])");
  await page.click("[data-role=start-capture]");
  await transferDone(page);
}

/** Save the throw on screen to an athlete; returns its id (the local list's new saved row). */
export async function saveShown(page: Page, athleteName: string, distance = ""): Promise<string> {
  const before = await page.$$eval("[data-role=local] li:not([data-status=draft])", (lis) => lis.map((li) => (li as HTMLElement).dataset.id));
  await page.selectOption("select[name=athlete]", { label: athleteName });
  await page.fill("input[name=implement]", "2");
  await page.fill("input[name=distance]", distance);
  await page.click("[data-role=save-button]");
  return waitFor("the saved throw in the local list", () =>
    page.evaluate((known) => [...document.querySelectorAll<HTMLElement>("[data-role=local] li:not([data-status=draft])")].map((li) => li.dataset.id).find((id) => id && !known.includes(id)) ?? null, before),
  );
}

export function coachSpecs(w: World): [string, () => Promise<void>][] {
  return [
    ["simulated throws: badge, kept out of the board, varied, found and bulk-deleted (phone)", () => withBrowser("i23-simulated", async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      await simulatedCapture(page);
      const first = await saveShown(page, w.ben.name);
      await uploaded(page, first);
      await simulatedCapture(page);
      const second = await saveShown(page, w.ben.name);
      await uploaded(page, second);
      const a = await w.coachApi.get<ServerThrow>(`/api/throws/${first}`);
      const b = await w.coachApi.get<ServerThrow>(`/api/throws/${second}`);
      expect(a.simulated && b.simulated, `the server stored both as simulated: ${a.simulated}, ${b.simulated}`);
      expect(Math.abs(a.peak_speed_mps - b.peak_speed_mps) > 0.5, `two simulated throws differ: ${a.peak_speed_mps} vs ${b.peak_speed_mps} m/s`);

      const board = await w.coachApi.get<Comparison>(`/api/squads/${w.squadId}/comparison`);
      const ben = board.leaderboard.find((e) => e.athlete_id === w.ben.id);
      expectEqual(ben?.best_throw_id, w.benThrowId, "Ben's best on the board is his real throw, not a simulated one");
      await page.goto(`${w.server.base}/squad`);
      await page.waitForSelector("[data-role=board] tr[data-athlete-id]");
      const hrefs = await page.$$eval("[data-role=board] a[href^='/throws/']", (as) => as.map((x) => x.getAttribute("href")));
      expect(!hrefs.includes(`/throws/${first}`) && !hrefs.includes(`/throws/${second}`), `the squad board links no simulated throw: ${hrefs.join(", ")}`);

      await page.goto(`${w.server.base}/history/${w.ben.id}`);
      await page.waitForSelector(`li[data-throw-id="${first}"] [data-role=simulated]`);
      expectEqual(await page.textContent("[data-role=pb]").then((t) => t?.includes("PB") ?? false), false, "PB cell holds a speed");
      await page.selectOption("[data-role=show]", "simulated");
      const shown = await page.$$eval("li[data-throw-id]:not([hidden])", (lis) => lis.map((li) => (li as HTMLElement).dataset.throwId));
      expectEqual(shown.sort(), [first, second].sort(), "the simulated-only filter shows exactly the simulated throws");
      await screenshot(page, "i23-simulated-filter-phone");
      await page.click("[data-role=tick-all]");
      page.once("dialog", (d) => void d.accept());
      await page.click("[data-role=delete-ticked]");
      await waitFor("the two simulated throws deleted", async () => {
        const left = await w.coachApi.get<ServerThrow[]>(`/api/throws?athlete_id=${w.ben.id}&simulated=true`);
        return left.length === 0;
      });
      const real = await w.coachApi.get<ServerThrow[]>(`/api/throws?athlete_id=${w.ben.id}`);
      expect(real.some((t) => t.id === w.benThrowId), "Ben's real throw is still there");
    }, { viewport: PHONE })],

    ["one throw at a time: Start refused during a capture, the previous result cleared and saved, not stranded (desktop)", () => withBrowser("i23-one-throw", async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      await simulatedCapture(page);
      await page.selectOption("select[name=athlete]", { label: w.ana.name });
      const firstPeak = await page.getAttribute("[data-testid=peak-speed]", "data-value");
      const localBefore = await page.$$eval("[data-role=local] li", (lis) => lis.length);
      // a double tap: one capture
      await page.dblclick("[data-role=start-capture]");
      expect(await page.isDisabled("[data-role=start-capture]"), "Start is disabled while the capture runs");
      // Read in the same tick as the waiting mark: on a quiet machine the next throw can be drawn
      // between two separate reads, and its own number is not the previous one.
      const whileWaiting = await (await page.waitForFunction(() => {
        const waiting = document.querySelector<HTMLElement>("[data-role=throw]")?.dataset.waiting === "true";
        return waiting ? (document.querySelector("[data-testid=peak-speed]")?.textContent ?? "") : null;
      }, undefined, { timeout: 20_000, polling: "raf" })).jsonValue();
      expectEqual(whileWaiting, "–", "the previous speed left the screen when the next throw started arriving");
      // The line follows the previous throw's save, which may answer after the next throw is drawn.
      await waitFor(`the coach is told where the previous throw went (saved to ${w.ana.name})`, async () => ((await page.textContent("[data-role=previous-note]")) ?? "").includes(`saved to ${w.ana.name}`), 15_000);
      await page.waitForSelector("[data-role=throw]:not([data-waiting])", { timeout: 30_000 });
      await transferDone(page);
      const secondPeak = await page.getAttribute("[data-testid=peak-speed]", "data-value");
      expect(secondPeak !== firstPeak, `the new throw's number, not the old one: ${firstPeak} then ${secondPeak}`);
      await page.waitForTimeout(3000); // a second capture from the double tap would have started by now
      const local = await page.$$eval("[data-role=local] li", (lis) => lis.map((li) => (li as HTMLElement).dataset.status));
      expectEqual(local.length, localBefore + 1, `one new capture on this phone (statuses ${local.join(", ")})`);
      expectEqual(local.filter((x) => x === "draft").length, 1, "only the throw on screen is unsaved");
      await screenshot(page, "i23-one-throw-desktop");
    }, { viewport: DESKTOP })],

    ["release speed in a coach's words: headline named, range labelled on the capture screen, km/h honoured, height said plainly (phone)", () => withBrowser("i23-range", async ({ page }) => {
      // an athlete of their own: earlier journeys give Ana a wrist height
      const cleo = await w.coachApi.post<{ id: number; name: string }>("/api/athletes", { squad_id: w.squadId, name: "Cleo Range" });
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      await page.evaluate(() => localStorage.setItem("moladis.speed_unit", "mps"));
      await simulatedCapture(page); // the first simulated throw: reconstructed, 21.03-21.45 m/s on the server
      expect(((await page.textContent(".peak-label")) ?? "").startsWith("Release speed"), "the headline is named release speed");
      const id = await saveShown(page, cleo.name);
      await uploaded(page, id);
      await waitFor("the server's number on the capture screen", async () => (await page.getAttribute("[data-testid=peak-speed]", "data-source")) === "server", 20_000);
      const server = await w.coachApi.get<ServerThrow & { peak_speed_low_mps: number; peak_speed_high_mps: number }>(`/api/throws/${id}`);
      const range = (await page.textContent("[data-role=peak-range]")) ?? "";
      expectEqual(range, `likely between ${server.peak_speed_low_mps.toFixed(2)} and ${server.peak_speed_high_mps.toFixed(2)} m/s`, "the range in words on the capture screen");
      expect(((await page.textContent("[data-testid=peak-speed]")) ?? "").startsWith("≈"), "a reconstructed peak is marked on the capture screen");
      expect(((await page.textContent("[data-role=range-reason]")) ?? "").length > 10, "the mark is explained in words, not only on hover");
      const announced = (await page.textContent("[data-role=announce]")) ?? "";
      expect(announced.startsWith("Throw received: release speed") && (await page.getAttribute("[data-role=announce]", "aria-live")) === "polite", `a live region announces the throw: "${announced}"`);
      const height = (await page.textContent("[data-role=release-height]")) ?? "";
      expect(height.includes("above the start position (height above the ground unknown)"), `release height said plainly without a wrist height: ${height}`);
      await page.click("[data-role=unit-toggle]");
      const kmh = (await page.textContent("[data-role=peak-range]")) ?? "";
      expectEqual(kmh, `likely between ${(server.peak_speed_low_mps * 3.6).toFixed(1)} and ${(server.peak_speed_high_mps * 3.6).toFixed(1)} km/h`, "the range follows the km/h setting");
      await page.goto(`${w.server.base}/squad`);
      await page.waitForSelector("[data-role=board-head] th", { state: "attached" });
      const head = (await page.textContent("[data-role=board-head]")) ?? "";
      expect(head.includes("(km/h)") && !head.includes("m/s"), `the squad board follows the unit setting: ${head}`);
      await page.evaluate(() => localStorage.setItem("moladis.speed_unit", "mps"));
      await screenshot(page, "i23-range-phone");
    }, { viewport: PHONE })],

    ["distance after the throw: quick entry on the capture screen (phone)", () => withBrowser("i23-quick-distance", async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      await simulatedCapture(page);
      const id = await saveShown(page, w.ben.name); // no distance yet: the discus is in the air
      await uploaded(page, id);
      const input = page.locator(`[data-role=quick-distance] li[data-id="${id}"] input`);
      await input.waitFor();
      await input.fill("51,25"); // a phone's decimal comma
      await input.press("Enter");
      await waitFor("the quick distance stored", async () => (await w.coachApi.get<ServerThrow>(`/api/throws/${id}`)).measured_distance_m === 51.25);
      await screenshot(page, "i23-quick-distance-phone");
    }, { viewport: PHONE })],

    ["today: sessions named apart, numbered throws, a session page across athletes with distances typed in a row, speed against distance drawn (desktop)", () => withBrowser("i23-session", async ({ page }) => {
      const logs = [21, 22, 23].map((seed) => base64(devsim(seed).log)); // before any API call (keep-alive, see specs.ts)
      await new Promise((resolve) => setTimeout(resolve, 200)); // let Node see the sockets the server closed meanwhile
      const today = new Date().toISOString().slice(0, 10);
      const early = await w.coachApi.post<{ id: number }>("/api/sessions", { squad_id: w.squadId, date: today, place: "" });
      const session = await w.coachApi.post<{ id: number }>("/api/sessions", { squad_id: w.squadId, date: today, place: "" });
      // athletes of their own: earlier journeys give Ana and Ben throws with distances
      const dora = await w.coachApi.post<{ id: number; name: string }>("/api/athletes", { squad_id: w.squadId, name: "Dora Session" });
      const eli = await w.coachApi.post<{ id: number; name: string }>("/api/athletes", { squad_id: w.squadId, name: "Eli Session" });
      const order: [number, string][] = [[dora.id, dora.name], [eli.id, eli.name], [dora.id, dora.name]];
      const ids: string[] = [];
      for (const [k, [athlete_id]] of order.entries()) {
        const id = randomUUID();
        await w.coachApi.post("/api/throws", { id, athlete_id, implement_kg: 1.5, session_id: session.id, capture_log_b64: logs[k] });
        ids.push(id);
      }
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.evaluate((sid) => {
        localStorage.setItem("moladis.last_athlete_id", String(sid.athlete));
        localStorage.setItem("moladis.last_session_id", String(sid.session));
      }, { athlete: dora.id, session: session.id });
      await page.goto(`${w.server.base}/history`);
      await page.waitForSelector("[data-role=athlete-name]");
      expectEqual(await page.textContent("[data-role=athlete-name]"), dora.name, "history opens on the athlete last captured");
      await page.waitForSelector(`li.group-head[data-session-id="${session.id}"][data-last=true]`);
      const heads = await page.$$eval("li.group-head strong", (els) => els.map((e) => e.textContent));
      expectEqual(new Set(heads).size, heads.length, `session names differ: ${heads.join(" | ")}`);
      const rowText = (await page.textContent(`li[data-throw-id="${ids[2]}"]`)) ?? "";
      expect(rowText.includes("#2 ·"), `Dora's second throw of the session is numbered: ${rowText}`);
      void early;

      await page.goto(`${w.server.base}/sessions/${session.id}`);
      await page.waitForSelector("[data-role=session-table] tbody tr[data-throw-id]");
      const rows = await page.$$eval("[data-role=session-table] tbody tr", (trs) => trs.map((tr) => [(tr as HTMLElement).dataset.throwId, tr.children[0]!.textContent, tr.children[2]!.textContent]));
      expectEqual(rows, ids.map((id, i) => [id, String(i + 1), order[i]![1]]), "the session page lists who threw what, in order, numbered");
      const distances = ["48.1", "44.6", "50.3"];
      await page.focus("[data-role=session-table] input[name=distance]");
      for (const d of distances) {
        await page.keyboard.type(d);
        await page.keyboard.press("Enter"); // next row
      }
      await waitFor("the three distances stored", async () => {
        const got = await Promise.all(ids.map((id) => w.coachApi.get<ServerThrow>(`/api/throws/${id}`)));
        return got.map((t) => t.measured_distance_m).join(",") === distances.map(Number).join(",");
      });
      await page.goto(`${w.server.base}/history/${dora.id}`);
      await page.waitForSelector("[data-role=speed-distance][data-drawn=true]", { timeout: 30_000 });
      expectEqual(await page.getAttribute("[data-role=speed-distance]", "data-points"), "2", "Dora's two throws with a distance are drawn against speed");
      expectEqual(await page.textContent("[data-role=fit-table] tr[data-kg='1.5'] td"), "2", "the fit table counts them for 1.5 kg");
      const tabbable = await page.$$eval("[data-role=speed-distance] .modebar-btn", (bs) => bs.filter((b) => b.getAttribute("tabindex") !== "-1").length);
      expectEqual(tabbable, 0, "chart toolbar buttons in the tab order");
      await screenshot(page, "i23-session-desktop");
    }, { viewport: DESKTOP })],

    ["a front door: the landing page says what MOLADIS is; an athlete lands on history with no Squad link (phone)", () => withBrowser("i23-landing", async ({ page }) => {
      await page.goto(`${w.server.base}/`);
      await page.waitForSelector("[data-role=landing]");
      const text = (await page.textContent("[data-role=landing]")) ?? "";
      expect(text.includes("wristband for discus throwers") && text.includes("Log in"), `the landing page says what MOLADIS is and how to start: ${text.slice(0, 120)}`);
      expect(!(await page.isVisible("[data-role=bt-missing]")), "a first visit does not land on the Web Bluetooth warning");
      expect(await page.isHidden("[data-role=demo-logins]"), "no demo logins on an install without the demo");
      await screenshot(page, "i23-landing-phone");
      await login(page, w.server.base, w.ana.email, w.ana.password);
      await page.goto(`${w.server.base}/`);
      await page.waitForURL("**/history", { timeout: 15_000 });
      await page.waitForSelector("[data-role=athlete-name]");
      const nav = await page.$$eval("#nav a", (as) => as.map((a) => a.textContent));
      expect(!nav.includes("Squad"), `an athlete whose coach shares nothing has no Squad link: ${nav.join(", ")}`);
    }, { viewport: PHONE })],

    ["a front door: a coach is sent from the landing page to capture (desktop)", () => withBrowser("i23-landing-coach", async ({ page }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/`);
      await page.waitForURL("**/capture", { timeout: 15_000 });
      const nav = await page.$$eval("#nav a", (as) => as.map((a) => a.textContent));
      expect(nav.includes("Squad"), `a coach keeps the Squad link: ${nav.join(", ")}`);
    }, { viewport: DESKTOP })],
  ];
}
