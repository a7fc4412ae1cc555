// The capture page through Chromium's own Web Bluetooth stack (issue 19). Every scenario clicks
// the page's real Connect button; the chooser, GATT connect, discovery, subscriptions, reads and
// writes all go through Chromium to the emulated wristband (wristband.ts), which answers them.
// What the page must do (web/README.md, "The connection"): one connection state shown on the
// device panel as data-connection = connecting | ready | transferring | reconnecting | lost.
import type { Page } from "playwright-core";
import { readFileSync } from "node:fs";
import { devsim, type DevsimCapture } from "../lib/devsim";
import { expect, expectEqual, waitFor } from "../lib/harness";
import type { World } from "../specs";
import { login } from "../lib/browser";
import { launch, withBench, type Bench } from "./bench";
import { BLE_LINK_PATH, gattDifferences, gattTableFromFirmware, gattTableFromSpec, type GattService } from "./gatt-table";
import type { Behaviour } from "./wristband";

type Spec = [string, () => Promise<void>];
const PANEL = "[data-role=device-panel]";
const SERVICE = "4d4f4c41-0001-4a8e-9c1b-2f5d3e7a6b10";

async function connectionState(page: Page): Promise<string | null> {
  return page.getAttribute(PANEL, "data-connection");
}

async function waitState(page: Page, state: string, timeout_ms = 15_000): Promise<void> {
  await waitFor(`the connection ${state}`, async () => {
    const shown = await connectionState(page);
    // The page before issue 19 had no state, only data-connected once set up: accepted as
    // "ready" so a run against it reaches the assertions about each defect.
    if (shown === null && state === "ready") return (await page.getAttribute(PANEL, "data-connected")) === "moladis" && (await page.textContent("[data-role=held]")) !== null;
    return shown === state;
  }, timeout_ms, 20);
}

/** The link as Chromium sees it (the page's own BluetoothDevice, through getDevices()). */
async function linkUp(page: Page): Promise<boolean> {
  return page.evaluate(async () => {
    const [device] = await navigator.bluetooth.getDevices();
    return device?.gatt?.connected ?? false;
  });
}

async function visible(page: Page, role: string): Promise<boolean> {
  return page.isVisible(`[data-role=${role}]`);
}

/** The coach's words and the folded technical detail of the error shown. */
async function shownError(page: Page): Promise<{ words: string; detail: string; folded: boolean }> {
  return page.evaluate(() => {
    const box = document.querySelector<HTMLElement>("[data-role=error]");
    const details = box?.querySelector<HTMLDetailsElement>("details");
    return {
      words: box && !box.hidden ? (box.querySelector("[data-role=error-words]")?.textContent ?? box.textContent ?? "") : "",
      detail: details?.textContent ?? "",
      folded: details ? !details.open : false,
    };
  });
}

async function connect(b: Bench, base: string): Promise<void> {
  if (!b.page.url().startsWith(`${base}/capture`)) await b.page.goto(`${base}/capture`);
  await b.page.click("[data-role=connect]");
}

async function captureAndWait(b: Bench): Promise<void> {
  await b.page.click("[data-role=start-capture]");
  await waitFor("the transfer done", async () => (await b.page.textContent("[data-role=phase]")) === "done", 30_000);
}

function checkCommands(b: Bench, capture: DevsimCapture): void {
  const log = b.band.log;
  expect(log.writeTypes.every((w) => w === "control:write-with-response"), `every write is a write with response to control: ${JSON.stringify(log.writeTypes)}`);
  expect(!log.commands.some((c) => c.op === "invalid"), `commands of the lengths SPEC §6 gives: ${JSON.stringify(log.commands.filter((c) => c.op === "invalid"))}`);
  const acks = log.commands.filter((c) => c.op === "ack");
  expectEqual(acks.map((a) => [a.capture_id, a.crc32]), [[capture.summary.capture_id, capture.summary.crc32]], "one ACK with devsim's capture id and CRC-32");
  expectEqual(new Set(log.sent).size, capture.summary.notifications, "distinct notifications delivered before the ACK");
}

async function expectCoachWords(page: Page, what: string): Promise<{ words: string; detail: string }> {
  const error = await waitFor(`an error in a coach's words (${what})`, async () => {
    const e = await shownError(page);
    return e.words ? e : null;
  });
  expect(!/GATT|UUID|characteristic|NotFoundError|NetworkError|set_time/i.test(error.words), `${what}: the coach's words carry no protocol words: "${error.words}"`);
  expect(/press|move|try|check|choose|turn/i.test(error.words), `${what}: the words say the next step: "${error.words}"`);
  expect(error.folded && error.detail.length > 0, `${what}: the technical detail is there, folded: ${JSON.stringify(error)}`);
  const line = (await page.textContent("[data-role=device-line]")) ?? "";
  expect(!line.includes("Choose the device"), `${what}: no stale chooser line beside the error: "${line}"`);
  return error;
}

/** After a failed set-up: the link closed, the page offers Connect, no half-connected panel. */
async function expectCleanFailure(b: Bench, what: string): Promise<void> {
  await waitFor(`${what}: the link closed by the page`, async () => !(await linkUp(b.page)), 5_000);
  expect(await visible(b.page, "connect"), `${what}: Connect is offered again`);
  expect(!(await visible(b.page, "start-capture")), `${what}: no Start capture on a failed set-up`);
  expect((await b.page.getAttribute(PANEL, "data-connected")) === null, `${what}: the panel is not marked connected`);
}

export function emulatedSpecs(w: World, measurements: Record<string, number | string>): Spec[] {
  const table: GattService[] = gattTableFromSpec();
  const base = w.server.base;
  const bench = (name: string, behaviour: Behaviour, fn: (b: Bench, capture: DevsimCapture) => Promise<void>, seed = 3): Spec => [
    `bt-emulated ${name}`,
    () => {
      const capture = devsim(seed);
      return withBench(name.replace(/\W+/g, "-"), table, capture, behaviour, (b) => fn(b, capture));
    },
  ];
  return [
    ["bt-emulated the GATT table from SPEC §2 is the one ble_link.cpp declares", async () => {
      const firmware = gattTableFromFirmware();
      expectEqual(gattDifferences(table, firmware), [], "differences between SPEC §2 and firmware/moladis/ble_link.cpp");
      expectEqual(table.map((s) => s.characteristics.map((c) => c.name)), [["data", "control", "status", "throws"], ["manufacturer_name", "model_number", "firmware_revision"], ["battery_level"]], "characteristics per service (MOLADIS, Device Information, Battery)");
      // The comparison can fail: the status characteristic without notify is caught.
      const changed = readFileSync(BLE_LINK_PATH, "utf8").replace("BLERead | BLENotify,\n", "BLERead,\n");
      const diff = gattDifferences(table, gattTableFromFirmware(changed));
      expect(diff.some((d) => d.includes("status") && d.includes("firmware says read")), `a changed property is reported: ${JSON.stringify(diff)}`);
    }],

    bench("happy path: chooser, connect, capture, transfer, status after the ACK, saved throw", { quietAfterAck: true }, async (b, capture) => {
      await login(b.page, base, w.coach.email, w.coach.password);
      await connect(b, base);
      await waitState(b.page, "ready");
      expectEqual(b.prompts.length, 1, "choosers opened");
      await waitFor("the status MTU shown", async () => (await b.page.textContent("[data-role=mtu]")) === String(capture.summary.mtu));
      expectEqual(b.band.log.subscribes.map((s) => s.name).sort(), ["data", "status", "throws"], "notifications subscribed");
      expect(b.band.log.commands.some((c) => c.op === "set_time" && Math.abs((c.unix_ms ?? 0) - Date.now()) < 60_000), "set_time carries the wall clock");
      await captureAndWait(b);
      checkCommands(b, capture);
      // The wristband sent no status after the ACK: the page read it (defect 7).
      await waitFor("captures held 0 after the ACK", async () => (await b.page.textContent("[data-role=held]")) === "0", 5_000);
      expect(await b.page.isDisabled("[data-role=download]"), "Download disabled once the device holds nothing");
      await b.page.selectOption("select[name=athlete]", { label: w.ana.name });
      await b.page.click("[data-role=save-button]");
      const id = await waitFor("the saved throw uploaded", () =>
        b.page.evaluate(() => document.querySelector<HTMLElement>("[data-role=local] li[data-status=uploaded]")?.dataset.id ?? null), 30_000);
      const detail = await w.coachApi.get<{ crc32: number; capture_id: number }>(`/api/throws/${id}`);
      expectEqual(detail.crc32, capture.summary.crc32, "the server's CRC-32 of the saved throw (devsim's)");
      measurements["bt-emulated happy path: notifications"] = capture.summary.notifications;
    }),

    bench("a drop during the transfer: reconnects by itself and resumes from the first missing seq", { dropAfterSeq: 100 }, async (b, capture) => {
      await connect(b, base);
      await waitState(b.page, "ready");
      await captureAndWait(b);
      const log = b.band.log;
      expectEqual(log.drops.length, 1, "link drops");
      expectEqual(b.prompts.length, 1, "choosers opened (the reconnection needs none)");
      expectEqual(log.commands.filter((c) => c.op === "start_transfer").length, 1, "START_TRANSFER commands (a restart would send two)");
      const resends = log.commands.filter((c) => c.op === "resend");
      expectEqual(resends.map((c) => [c.from_seq, c.to_seq]), [[101, 0xffff]], "RESEND after reconnecting");
      checkCommands(b, capture);
      const reconnect = log.connectionAttempts.find((a) => a.at_ms > log.drops[0]! && !a.refused)!;
      const resubscribed = log.subscribes.find((s) => s.at_ms > log.drops[0]! && s.name === "status")!;
      measurements["bt-emulated transfer drop: reconnect after (ms)"] = reconnect.at_ms - log.drops[0]!;
      measurements["bt-emulated transfer drop: set up again after (ms)"] = resubscribed.at_ms - log.drops[0]!;
      measurements["bt-emulated transfer drop: resumed from seq"] = resends[0]!.from_seq!;
      measurements["bt-emulated transfer drop: resumed after (ms)"] = resends[0]!.at_ms - log.drops[0]!;
    }),

    bench("an idle drop: the page reconnects by itself, no chooser, and the next capture works", {}, async (b) => {
      await connect(b, base);
      await waitState(b.page, "ready");
      await b.band.drop();
      const dropped = Date.now();
      await waitFor("the page notices the drop", async () => ["reconnecting", "ready"].includes((await connectionState(b.page)) ?? ""), 5_000, 10);
      if ((await connectionState(b.page)) === "reconnecting") {
        expect(!(await visible(b.page, "start-capture")), "no Start capture while reconnecting (defect 1)");
      }
      await waitState(b.page, "ready", 20_000);
      measurements["bt-emulated idle drop: ready again after (ms)"] = Date.now() - dropped;
      expectEqual(b.prompts.length, 1, "choosers opened (the reconnection needs none)");
      expect(await visible(b.page, "start-capture"), "Start capture offered again");
      await captureAndWait(b);
    }),

    bench("reconnect refused: back-off, the coach told what to do, Reconnect brings it back", {}, async (b) => {
      await connect(b, base);
      await waitState(b.page, "ready");
      b.band.setBehaviour({ refuseConnections: () => true });
      await b.band.drop();
      const dropped = b.band.log.drops.at(-1)!; // when the drop began: the page may retry before drop() returns
      await waitState(b.page, "lost", 30_000);
      const attempts = b.band.log.connectionAttempts.filter((a) => a.at_ms > dropped);
      expect(attempts.length >= 3 && attempts.every((a) => a.refused), `several refused attempts before "lost": ${JSON.stringify(attempts)}`);
      const gaps = attempts.slice(1).map((a, i) => a.at_ms - attempts[i]!.at_ms);
      expect(gaps.at(-1)! > gaps[0]! * 1.5, `the waits between attempts grow (back-off): ${JSON.stringify(gaps)} ms`);
      measurements["bt-emulated reconnect refused: attempts before lost"] = attempts.length;
      measurements["bt-emulated reconnect refused: waits (ms)"] = gaps.join(" ");
      const error = await expectCoachWords(b.page, "reconnect refused");
      expect(/throws? stay on the wristband/i.test(error.words), `the coach is told the throws are safe: "${error.words}"`);
      expect(await visible(b.page, "reconnect"), "a Reconnect button");
      expect(!(await visible(b.page, "start-capture")), "no Start capture while lost");
      b.band.setBehaviour({ refuseConnections: () => false });
      await b.page.click("[data-role=reconnect]");
      await waitState(b.page, "ready", 15_000);
      expectEqual(b.prompts.length, 1, "choosers opened (Reconnect needs none)");
    }),

    bench("connection failure: the coach's words with the next step, Connect offered again", { refuseConnections: (n) => n === 0 }, async (b) => {
      await connect(b, base);
      await expectCoachWords(b.page, "connection failure");
      await expectCleanFailure(b, "connection failure");
    }),

    bench("missing characteristic: the link closed, no half-connected panel", { omit: ["status"] }, async (b) => {
      await connect(b, base);
      const error = await expectCoachWords(b.page, "missing status characteristic");
      expect(error.detail.includes("4d4f4c41-0004"), `the detail names the missing characteristic: ${error.detail}`);
      await expectCleanFailure(b, "missing characteristic");
    }),

    bench("a refused status read: the link closed, no Start capture", { refuseReads: ["status"] }, async (b) => {
      await connect(b, base);
      await expectCoachWords(b.page, "refused status read");
      await expectCleanFailure(b, "refused status read");
    }),

    bench("a refused set_time: reported, the connection kept, the capture works", { refuseCommands: ["set_time"] }, async (b) => {
      await connect(b, base);
      await waitState(b.page, "ready");
      const warning = await waitFor("a warning about the clock", async () => ((await visible(b.page, "warning")) ? b.page.textContent("[data-role=warning]") : null), 5_000);
      expect(/date|time|clock/i.test(warning ?? ""), `the warning says what depends on it: "${warning}"`);
      expect(await linkUp(b.page), "the link stays up");
      await captureAndWait(b);
    }),

    bench("a discovery that never answers: the step times out, the link is closed", { silentDiscovery: true }, async (b) => {
      await connect(b, base);
      const started = Date.now();
      await expectCoachWords(b.page, "discovery timeout");
      measurements["bt-emulated silent discovery: error shown after (ms)"] = Date.now() - started;
      await expectCleanFailure(b, "discovery timeout");
    }),

    bench("the chooser cancelled: no error, Connect offered again", {}, async (b) => {
      b.chooser = "cancel";
      await connect(b, base);
      await waitFor("the chooser answered", async () => b.prompts.length === 1);
      await waitFor("the page says no device was chosen", async () => ((await b.page.textContent("[data-role=device-line]")) ?? "").includes("No device chosen"), 5_000);
      expect(!(await visible(b.page, "error")), "no error for a cancelled chooser");
      expect(await visible(b.page, "connect"), "Connect offered again");
      expectEqual(b.band.log.connectionAttempts.length, 0, "connection attempts");
    }),

    bench("a slow first notification: no resend before a real gap", { firstNotificationDelay_ms: 1500 }, async (b, capture) => {
      await connect(b, base);
      await waitState(b.page, "ready");
      await captureAndWait(b);
      expectEqual(b.band.log.commands.filter((c) => c.op === "resend").length, 0, "RESEND commands (the whole capture would have come twice)");
      checkCommands(b, capture);
    }),

    ["bt-emulated Linux without the flag: the page names the flag, not \"Use Chrome\"", async () => {
      const browser = await launch([]);
      try {
        const page = await browser.newPage();
        await page.goto(`${base}/capture`);
        const text = (await page.textContent("[data-role=bt-missing]")) ?? "";
        expect(await page.isVisible("[data-role=bt-missing]"), "the notice is shown");
        expect(text.includes("chrome://flags/#enable-experimental-web-platform-features"), `the notice names the flag to enable: "${text}"`);
        expect(!/Use Chrome/.test(text), `a Chromium user on Linux is not told to "Use Chrome": "${text}"`);
      } finally {
        await browser.close();
      }
    }],
  ];
}

export { SERVICE };
