// The live page (issue 20, point 6) through Chromium's own Web Bluetooth stack: TWO emulated
// wristbands in the emulated chooser, each chosen with the page's real Add wristband button,
// bound to its own athlete, and each one's status (battery, throws held of capacity, mode) read
// through Chromium (the status bytes are the firmware codec's, lib/device-values.ts). The mode
// switch is a real set_mode write and a real status read; the held throw comes over by real
// writes (list_held, start_transfer, ack) and page-side reads of the page's own characteristics,
// the only way the emulation lets a peripheral "notify" (wristband.ts). The second one walks out
// of range (simulateGATTDisconnection, connections refused), its throw is made there, and when it
// is back the page's own reconnection (Chromium's gatt.connect) finds it and syncs the throw.
// Where the line falls: this suite carries the chooser, connect, discovery, subscriptions, every
// read and write; tests/e2e/live-specs.ts (the fake) carries what needs a peripheral to push on
// its own time: throws found while the page watches, a wristband walking out of range and back.
import { readdirSync, readFileSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "playwright-core";
import { login } from "../lib/browser";
import { DeviceValues, devsimStatus, type CanonicalStatus, type SummaryValues } from "../lib/device-values";
import { ROOT } from "../lib/server";
import { devsim, type DevsimCapture } from "../lib/devsim";
import { expect, expectEqual, waitFor } from "../lib/harness";
import type { World } from "../specs";
import { withBench } from "./bench";
import type { GattService } from "./gatt-table";
import { ADDRESS, NAME } from "./wristband";

type Spec = [string, () => Promise<void>];
const SECOND = { address: "F6:A7:4D:4F:4C:42", name: "MOLADIS-f6a7" };

interface Row {
  id: string;
  name: string;
  state: string;
  battery: string;
  held: string;
  mode: string | null;
  bound: string | null;
}

async function rows(page: Page): Promise<Row[]> {
  // No named helpers inside: tsx would wrap them in __name(), which the page does not have.
  return page.$$eval("[data-role=wristband]", (lis) =>
    lis.map((li) => {
      const select = li.querySelector<HTMLSelectElement>("select[data-role=bind]");
      return {
        id: (li as HTMLElement).dataset.id!,
        name: li.querySelector("[data-role=wristband-name]")?.textContent ?? "",
        state: (li as HTMLElement).dataset.state ?? "",
        battery: li.querySelector("[data-role=battery]")?.textContent ?? "",
        held: li.querySelector("[data-role=held]")?.textContent ?? "",
        mode: li.querySelector<HTMLElement>("[data-role=mode]")?.dataset.mode ?? null,
        bound: select?.selectedOptions[0]?.value ? (select.selectedOptions[0].textContent ?? null) : null,
      };
    }));
}

async function rowOf(page: Page, name: string): Promise<Row> {
  return waitFor(`the wristband ${name} listed`, async () => (await rows(page)).find((r) => r.name === name) ?? null, 20_000);
}

/** The coach adds the one wristband of a bench with the page's Add button and binds it to an
 * athlete; resolves with its Bluetooth id once the page asked it what it holds (list_held answered:
 * a write in flight at simulateGATTDisconnection leaves the emulated link half up). */
async function addAndBind(b: { page: Page; band: { log: { commands: { op: string }[] } } }, athlete: string): Promise<string> {
  await b.page.click("[data-role=add-wristband]");
  await waitFor("the wristband ready", async () => (await rowOf(b.page, NAME)).state === "ready", 20_000);
  const id = (await rowOf(b.page, NAME)).id;
  await b.page.selectOption(`select[data-role=bind][data-id="${id}"]`, { label: athlete });
  await waitFor("list_held answered", async () => b.band.log.commands.some((x) => x.op === "list_held"), 10_000);
  return id;
}

export function emulatedLiveSpecs(w: World, measurements: Record<string, number | string>, table: GattService[]): Spec[] {
  const base = w.server.base;
  return [
    ["bt-emulated device-values writes every valid status and throw_summary vector's bytes from its canonical JSON", async () => {
      // The wristband models' status and summary bytes come from device-values: it must be the codec.
      const dir = join(ROOT, "shared/frame_spec/vectors");
      const vectors = readdirSync(dir).filter((f) => f.endsWith(".json")).map((f) => JSON.parse(readFileSync(join(dir, f), "utf8")) as { name: string; kind?: string; roundtrip?: boolean; hex: string; expect_line: string; expect: { ok: boolean; status?: CanonicalStatus; throw_summary?: SummaryValues } })
        .filter((v) => (v.kind === "status" || v.kind === "throw_summary") && v.expect.ok && v.roundtrip !== false);
      expect(vectors.some((v) => v.kind === "status" && v.expect.status?.status_version === 3) && vectors.some((v) => v.kind === "throw_summary"), `status v3 and summary vectors found in ${dir}: ${vectors.length}`);
      const values = new DeviceValues();
      try {
        for (const v of vectors) {
          // The canonical JSON as the vector writes it (a u64 release time beyond 2^53 keeps its digits).
          const json = v.expect_line.slice(v.expect_line.indexOf(`"${v.kind}":`) + v.kind!.length + 3, -1);
          const hex = await values.hexOfJson(v.kind as "status", json);
          expectEqual(hex, v.hex, `device-values for vector ${v.name}`);
        }
      } finally {
        values.close();
      }
      measurements["bt-emulated device-values: vectors written byte for byte"] = vectors.length;
    }],
    ["bt-emulated live: two wristbands in the emulated chooser, each bound to its athlete, each one's battery, held and mode read through Chromium; one out of range and back syncs the throw it made there, no tap", () => {
      const first: DevsimCapture = devsim(71, { captureId: 501, deviceId: "e5f64d4f4c41" });
      const second: DevsimCapture = devsim(72, { captureId: 601, deviceId: "f6a74d4f4c42" });
      const capacity = devsimStatus(first).vault_capacity!;
      return withBench("live-two-wristbands", table, first, { heldAtStart: 1, battery_pct: 81, mode: "continuous" }, async (b) => {
        const [bandA, bandB] = b.bands as [typeof b.band, typeof b.band];
        await login(b.page, base, w.coach.email, w.coach.password);
        await b.page.goto(`${base}/live`);
        b.choose.push(ADDRESS);
        await b.page.click("[data-role=add-wristband]");
        await waitFor("the first wristband ready", async () => (await rowOf(b.page, NAME)).state === "ready", 20_000);
        b.choose.push(SECOND.address);
        await b.page.click("[data-role=add-wristband]");
        await waitFor("the second wristband ready", async () => (await rowOf(b.page, SECOND.name)).state === "ready", 20_000);
        expectEqual(b.prompts.map((p) => p.answer), ["select", "select"], "choosers opened and answered");
        const listed = b.prompts.map((p) => p.devices.map((d) => d.toUpperCase()));
        expect(listed[0]!.includes(ADDRESS) && listed[1]!.includes(SECOND.address), `each chooser listed the wristband chosen in it: ${JSON.stringify(listed)}`);
        measurements["bt-emulated live: wristbands listed in the second chooser"] = listed[1]!.length;

        // Each one's own status, read through Chromium: nothing crossed between the two.
        const a = await rowOf(b.page, NAME);
        const c = await rowOf(b.page, SECOND.name);
        expect(a.id !== c.id, `two Bluetooth device ids: ${a.id} ${c.id}`);
        expectEqual([a.battery, a.held, a.mode], ["81 %", `1 of ${capacity}`, "continuous"], `${NAME}: battery, held of capacity, mode`);
        expectEqual([c.battery, c.held, c.mode], ["57 %", `0 of ${capacity}`, "button"], `${SECOND.name}: battery, held of capacity, mode`);
        for (const band of [bandA, bandB]) {
          expect(band.log.reads.includes("status") && band.log.reads.includes("battery_level"), `${band.peripheral.name}: status and battery read through Chromium: ${JSON.stringify(band.log.reads)}`);
          expectEqual(band.log.subscribes.map((s) => s.name).sort(), ["data", "status", "throws"], `${band.peripheral.name}: notifications subscribed`);
        }
        expectEqual(bandA.log.commands.filter((x) => x.op === "start_transfer").length, 0, "transfers from the unbound wristband");

        // Bound once each: the first one's held throw comes over, under its athlete, uploaded.
        await b.page.selectOption(`select[data-role=bind][data-id="${a.id}"]`, { label: w.ana.name });
        await b.page.selectOption(`select[data-role=bind][data-id="${c.id}"]`, { label: w.ben.name });
        expectEqual([(await rowOf(b.page, NAME)).bound, (await rowOf(b.page, SECOND.name)).bound], [w.ana.name, w.ben.name], "the athletes bound");
        const throwId = await waitFor("the held throw uploaded under Ana", () =>
          b.page.evaluate((athlete) => document.querySelector<HTMLElement>(`[data-role=athlete-group][data-athlete-id="${athlete}"] [data-role=live-throw][data-upload=uploaded]`)?.dataset.id ?? null, w.ana.id), 45_000);
        const detail = await w.coachApi.get<{ crc32: number; capture_id: number; athlete_id: number }>(`/api/throws/${throwId}`);
        expectEqual([detail.capture_id, detail.crc32, detail.athlete_id], [501, first.summary.crc32, w.ana.id], "the server's throw: devsim's capture id and CRC-32, under Ana");
        expect(bandA.log.commands.some((x) => x.op === "list_held"), `the bound wristband was asked what it holds: ${JSON.stringify(bandA.log.commands.map((x) => x.op))}`);
        expectEqual(bandA.log.commands.filter((x) => x.op === "ack").map((x) => [x.capture_id, x.crc32]), [[501, first.summary.crc32]], "ACKs of the first wristband");
        await waitFor("the first wristband holds none", async () => (await rowOf(b.page, NAME)).held === `0 of ${capacity}`, 10_000);
        expectEqual(bandB.log.commands.filter((x) => ["start_transfer", "ack"].includes(x.op)).length, 0, "transfers from the wristband that held nothing");

        // The coach switches the second one to worn mode: a set_mode write, the status read back.
        await b.page.click(`[data-role=set-mode][data-id="${c.id}"]`);
        await waitFor("the second wristband in worn mode", async () => (await rowOf(b.page, SECOND.name)).mode === "continuous", 10_000);
        expectEqual(bandB.log.commands.filter((x) => x.op === "set_mode").map((x) => x.mode), [1], "set_mode writes to the second wristband");
        expectEqual(bandA.log.commands.filter((x) => x.op === "set_mode").length, 0, "set_mode writes to the first");
        expectEqual((await rowOf(b.page, NAME)).mode, "continuous", "the first wristband's mode");
        expect(bandB.log.writeTypes.every((t) => t === "control:write-with-response"), `writes with response: ${JSON.stringify(bandB.log.writeTypes)}`);
        measurements["bt-emulated live: choosers for two wristbands"] = b.prompts.length;

        // Ben's wristband walks out of range, its throw is made there (nobody hears it), and it
        // comes back: the page reconnects by itself through Chromium and syncs it, with no tap.
        bandB.setBehaviour({ refuseConnections: () => true });
        await bandB.drop();
        const away = bandB.log.drops.at(-1)!;
        await waitFor("Ben's wristband out of range on the page", async () => ["reconnecting", "lost"].includes((await rowOf(b.page, SECOND.name)).state), 20_000);
        bandB.findThrow();
        await waitFor("a refused reconnection while away", async () => bandB.log.connectionAttempts.some((x) => x.at_ms > away && x.refused), 20_000);
        expectEqual(bandB.log.commands.filter((x) => x.op === "start_transfer").length, 0, "transfers from Ben's wristband while it was away");
        bandB.setBehaviour({ refuseConnections: () => false });
        const back = bandB.ms();
        const benThrow = await waitFor("Ben's kept throw synced and uploaded under him after coming back", () =>
          b.page.evaluate((athlete) => document.querySelector<HTMLElement>(`[data-role=athlete-group][data-athlete-id="${athlete}"] [data-role=live-throw][data-upload=uploaded]`)?.dataset.id ?? null, w.ben.id), 60_000);
        const benDetail = await w.coachApi.get<{ crc32: number; capture_id: number; athlete_id: number }>(`/api/throws/${benThrow}`);
        expectEqual([benDetail.capture_id, benDetail.crc32, benDetail.athlete_id], [601, second.summary.crc32, w.ben.id], "the server's throw from the wristband that came back: devsim's capture id and CRC-32, under Ben");
        const reconnected = bandB.log.connectionAttempts.find((x) => x.at_ms >= back && !x.refused);
        expect(reconnected !== undefined, `the page reconnected by itself after the wristband came back: ${JSON.stringify(bandB.log.connectionAttempts)}`);
        expectEqual(b.prompts.length, 2, "choosers opened (coming back needs none)");
        expect(bandB.log.commands.some((x) => x.op === "list_held" && x.at_ms >= back), `asked what it held when back: ${JSON.stringify(bandB.log.commands.map((x) => x.op))}`);
        expectEqual(bandB.log.commands.filter((x) => x.op === "ack").map((x) => [x.capture_id, x.crc32]), [[601, second.summary.crc32]], "ACKs of the wristband that came back");
        expectEqual(bandA.log.commands.filter((x) => x.op === "ack").length, 1, "ACKs of the first wristband (none new)");
        measurements["bt-emulated live: back in range to the throw uploaded (ms)"] = bandB.ms() - back;
      }, [{ capture: second, behaviour: { battery_pct: 57, mode: "button" }, peripheral: SECOND }]);
    }],
    ["bt-emulated live: a worn wristband's number shows while it stores the throw, then the held throw's row replaces it and uploads, no tap", () => {
      const capture: DevsimCapture = devsim(74, { captureId: 521, deviceId: "e5f64d4f4c41" });
      const cmps = Math.floor(capture.summary.peak_speed_mps * 100 + 0.5); // as the firmware rounds it
      return withBench("live-storing-number", table, capture, { battery_pct: 70, mode: "continuous" }, async (b) => {
        await login(b.page, base, w.coach.email, w.coach.password);
        await b.page.goto(`${base}/live`);
        await addAndBind(b, w.ana.name);
        await b.page.waitForTimeout(300);
        const storingRow = () => b.page.evaluate((athlete) => {
          const li = document.querySelector<HTMLElement>(`[data-role=athlete-group][data-athlete-id="${athlete}"] [data-role=live-storing]`);
          return li ? { value: li.querySelector<HTMLElement>("[data-role=live-speed]")?.dataset.value ?? "", rows: document.querySelectorAll("[data-role=live-throw]").length } : null;
        }, w.ana.id);
        const cut = b.band.ms();
        const storing = b.band.findThrowStoring(2500);
        const shown = await waitFor("the number shown under Ana while the wristband stores the throw", storingRow, 2400);
        const shown_ms = b.band.ms() - cut;
        expectEqual([Number(shown.value), shown.rows], [cmps / 100, 0], "the storing number (devsim's peak, in cm/s) and the rows before the throw is held");
        await storing;
        const throwId = await waitFor("the held throw uploaded under Ana", () =>
          b.page.evaluate((athlete) => document.querySelector<HTMLElement>(`[data-role=athlete-group][data-athlete-id="${athlete}"] [data-role=live-throw][data-upload=uploaded]`)?.dataset.id ?? null, w.ana.id), 45_000);
        expectEqual(await storingRow(), null, "the storing number once the held throw's row is there");
        const detail = await w.coachApi.get<{ crc32: number; capture_id: number; athlete_id: number }>(`/api/throws/${throwId}`);
        expectEqual([detail.capture_id, detail.crc32, detail.athlete_id], [521, capture.summary.crc32, w.ana.id], "the server's throw: devsim's capture id and CRC-32, under Ana");
        measurements["bt-emulated live: window cut (processing status) to the storing number on the page (ms)"] = shown_ms;
      });
    }],
    // The live page mounted again in the same page life (the coach went to History and back): a
    // reload cannot be shown here, since Chromium's emulation forgets its grants on a reload
    // (getDevices() answers [] afterwards) and the emulated adapter with them.
    ["bt-emulated live: a remembered wristband out of range when the live page mounts is watched for (watchAdvertisements) and syncs its throw when heard, no tap", () => {
      const capture: DevsimCapture = devsim(73, { captureId: 511, deviceId: "e5f64d4f4c41" });
      return withBench("live-watch-advertisements", table, capture, { battery_pct: 66, mode: "continuous" }, async (b) => {
        await login(b.page, base, w.coach.email, w.coach.password);
        await b.page.goto(`${base}/live`);
        // Bound: it is asked what it holds (nothing); the drop below waits for that answer.
        const id = await addAndBind(b, w.ana.name);
        await b.page.waitForTimeout(500);
        // It goes out of range; the coach disconnects it (the binding stays remembered); its throw
        // is found out there; the coach looks at History and comes back to the live page.
        b.band.setBehaviour({ refuseConnections: () => true });
        await b.band.drop();
        await waitFor("out of range on the page", async () => ["reconnecting", "lost"].includes((await rowOf(b.page, NAME)).state), 20_000);
        await b.page.click(`[data-role=remove-wristband][data-id="${id}"]`);
        await waitFor("the wristband off the page", async () => (await rows(b.page)).length === 0, 10_000);
        b.band.findThrow();
        await b.page.click("#nav a[href='/history']");
        await b.page.waitForSelector("[data-role=athlete]");
        const reopened = b.band.ms();
        await b.page.click("#nav a[href='/live']");
        const line = await waitFor("the page says it waits for the remembered wristband", async () => {
          const words = (await b.page.textContent("[data-role=live-line]")) ?? "";
          return words.includes("connects by itself when it is back") ? words : null;
        }, 30_000);
        expect(line.startsWith(NAME), `the line names the wristband: "${line}"`);
        expect(b.band.log.connectionAttempts.some((x) => x.at_ms >= reopened && x.refused), `the live page tried it when mounted and was refused: ${JSON.stringify(b.band.log.connectionAttempts)}`);
        const attemptsWhileAway = b.band.log.connectionAttempts.length;
        await b.page.waitForTimeout(3000);
        expectEqual(b.band.log.connectionAttempts.length, attemptsWhileAway, "connection attempts while nothing is heard (the page only listens)");
        // Back in range: it advertises; the page connects and the throw comes over under Ana.
        b.band.setBehaviour({ refuseConnections: () => false });
        const back = b.band.ms();
        await b.band.advertise();
        const throwId = await waitFor("the throw uploaded under Ana after the wristband was heard", () =>
          b.page.evaluate((athlete) => document.querySelector<HTMLElement>(`[data-role=athlete-group][data-athlete-id="${athlete}"] [data-role=live-throw][data-upload=uploaded]`)?.dataset.id ?? null, w.ana.id), 45_000);
        const detail = await w.coachApi.get<{ crc32: number; capture_id: number; athlete_id: number }>(`/api/throws/${throwId}`);
        expectEqual([detail.capture_id, detail.crc32, detail.athlete_id], [511, capture.summary.crc32, w.ana.id], "the server's throw: devsim's capture id and CRC-32, under Ana");
        expectEqual(b.prompts.length, 1, "choosers opened (coming back needs none)");
        measurements["bt-emulated live: advertisement heard to the throw uploaded (ms)"] = b.band.ms() - back;
      });
    }],
  ];
}
