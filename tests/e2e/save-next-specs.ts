// Issue 23 point 4 (the server's number after Save & next) and issue 24 row 2 (a throw saved
// under another login is held, and an in-page prompt asks where it goes), at a phone and a
// desktop viewport.
import type { Page } from "playwright-core";
import { login, screenshot } from "./lib/browser";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { A11Y_VIEWPORTS, axeAudit, describeAudit, failingViolations } from "./a11y-specs";
import { saveShown, simulatedCapture } from "./specs-coach";
import { withBrowser, type World } from "./specs";

interface ServerThrow { id: string; athlete_id: number; peak_speed_mps: number; peak_speed_low_mps: number | null; peak_speed_high_mps: number | null; peak_speed_reconstructed: boolean }

async function serverThrow(w: World, id: string): Promise<ServerThrow | null> {
  try {
    return await w.coachApi.get<ServerThrow>(`/api/throws/${id}`);
  } catch {
    return null;
  }
}

/** A throw captured and saved while its upload cannot get through, then the login changed. */
async function heldUnderCoach(w: World, page: Page, athleteName: string): Promise<string> {
  await login(page, w.server.base, w.coach.email, w.coach.password);
  await page.goto(`${w.server.base}/capture`);
  await simulatedCapture(page);
  await page.route("**/api/throws", (r) => (r.request().method() === "POST" ? r.abort() : r.continue()));
  const id = await saveShown(page, athleteName);
  await page.waitForSelector(`[data-role=local] li[data-id="${id}"][data-status=pending]`);
  await page.context().clearCookies(); // logged out
  await page.unroute("**/api/throws");
  return id;
}

// the upload blocked on purpose, and the who-am-I call after the cookie is cleared
const EXPECTED_ERRORS = (e: string) => /net::ERR_FAILED|status of 401 \(Unauthorized\)/.test(e);

export function saveNextSpecs(w: World): [string, () => Promise<void>][] {
  const viewports = Object.entries(A11Y_VIEWPORTS) as [string, { width: number; height: number }][];
  return [
    ...viewports.map(([name, viewport]): [string, () => Promise<void>] => [`Save & next: the server's release speed and range on the previous-throw line (${name})`, () => withBrowser(`i23-save-next-${name}`, async ({ page }) => {
      const athlete = await w.coachApi.post<{ id: number; name: string }>("/api/athletes", { squad_id: w.squadId, name: `Ivy Next ${name}` });
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      await page.evaluate(() => localStorage.setItem("moladis.speed_unit", "mps"));
      await simulatedCapture(page); // the first simulated log: reconstructed, 21.03-21.45 m/s on the server
      await page.selectOption("select[name=athlete]", { label: athlete.name });
      await page.fill("input[name=implement]", "2");
      await page.click("[data-role=save-next]");
      await waitFor("the result folded away", () => page.isHidden("[data-role=throw]"));
      const id = await (await page.waitForSelector("[data-role=previous-server][data-throw-id]", { timeout: 30_000 })).getAttribute("data-throw-id");
      const server = (await serverThrow(w, id!))!;
      expect(server.peak_speed_reconstructed && server.peak_speed_low_mps !== null && server.peak_speed_high_mps !== null, "the first simulated throw is reconstructed with a range");
      const line = (await page.textContent("[data-role=previous-server]")) ?? "";
      expectEqual(line, `Previous throw (${athlete.name}): release speed ≈${server.peak_speed_mps.toFixed(2)} m/s, likely between ${server.peak_speed_low_mps!.toFixed(2)} and ${server.peak_speed_high_mps!.toFixed(2)} m/s, from the server.`, "the previous-throw line after Save & next");
      expect(await page.isVisible("[data-role=previous-server]"), "the line is on screen with the result folded away");
      await screenshot(page, `i23-save-next-${name}`);
    }, { viewport })]),

    [`held throws: an in-page prompt asks where a throw saved under another login goes; Send (phone ${A11Y_VIEWPORTS.phone.width}x${A11Y_VIEWPORTS.phone.height})`, () => withBrowser("i24-held-send", async ({ page }) => {
      const id = await heldUnderCoach(w, page, w.ana.name);
      let dialogs = 0;
      page.on("dialog", (d) => {
        dialogs++;
        void d.dismiss();
      });
      await login(page, w.server.base, w.ana.email, w.ana.password);
      const prompt = await page.waitForSelector("[data-role=held-prompt]:not([hidden])", { timeout: 30_000 });
      expectEqual(await prompt.getAttribute("role"), "alertdialog", "the prompt is a dialog to assistive technology");
      expect(((await prompt.textContent()) ?? "").includes(`saved on this phone while logged in as ${w.coach.email}`), `the prompt names the login the throw was saved under: ${await prompt.textContent()}`);
      expectEqual(await page.textContent("[data-role=held-send]"), `Send to ${w.ana.email}`, "the send button names where it goes");
      expectEqual(await page.textContent("[data-role=held-keep]"), `Keep for ${w.coach.email}`, "the keep button names whose it stays");
      expect(((await page.textContent("#queue-badge")) ?? "").includes("choose where to send"), "the queue badge says a throw waits for an answer");
      await page.click("#queue-badge"); // the badge opens the prompt again, its first answer focused
      expectEqual(await page.evaluate(() => document.activeElement?.getAttribute("data-role")), "held-send", "focus on the prompt's first answer after the badge");
      expectEqual(await serverThrow(w, id), null, "nothing is sent before the question is answered");
      await screenshot(page, "i24-held-prompt-phone");
      const audit = await axeAudit(page, "history with the held-throws prompt (phone)");
      console.log(`\n${describeAudit(audit)}`);
      expectEqual(failingViolations(audit).map((v) => v.id), [], "serious or critical axe violations with the prompt open");
      await page.click("[data-role=held-send]");
      const stored = await waitFor("the held throw uploaded as Ana's", () => serverThrow(w, id), 30_000);
      expectEqual(stored.athlete_id, w.ana.id, "the throw went to Ana");
      expect(await page.isHidden("[data-role=held-prompt]"), "the prompt closes once answered");
      expectEqual(await page.textContent("[data-role=held-result]"), `1 throw sent to ${w.ana.email}.`, "what was done is said");
      expectEqual(dialogs, 0, "no browser confirm() was used");
    }, { viewport: A11Y_VIEWPORTS.phone, allowErrors: EXPECTED_ERRORS })],

    [`held throws: Keep leaves the throw for its own login, sent when that login is back (desktop ${A11Y_VIEWPORTS.desktop.width}x${A11Y_VIEWPORTS.desktop.height})`, () => withBrowser("i24-held-keep", async ({ page }) => {
      const id = await heldUnderCoach(w, page, w.ben.name);
      await login(page, w.server.base, w.ben.email, w.ben.password);
      await page.waitForSelector("[data-role=held-prompt]:not([hidden])", { timeout: 30_000 });
      await page.click("[data-role=held-keep]");
      expect(await page.isHidden("[data-role=held-prompt]"), "the prompt closes on Keep");
      expect(((await page.textContent("[data-role=held-result]")) ?? "").startsWith(`1 throw kept for ${w.coach.email}`), "what was done is said");
      await page.waitForTimeout(1500); // an upload pass would have sent it by now
      expectEqual(await serverThrow(w, id), null, "kept: not sent as Ben");
      await page.context().clearCookies();
      await login(page, w.server.base, w.coach.email, w.coach.password);
      const stored = await waitFor("the kept throw sent once the coach is back", () => serverThrow(w, id), 30_000);
      expectEqual(stored.athlete_id, w.ben.id, "the coach's throw for Ben");
    }, { viewport: A11Y_VIEWPORTS.desktop, allowErrors: EXPECTED_ERRORS })],
  ];
}
