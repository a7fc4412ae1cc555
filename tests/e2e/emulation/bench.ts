// One test's browser: Debian's Chromium with Web Bluetooth on (Linux needs the experimental
// flag), a fresh profile (playwright's own temporary user-data-dir for every launch), the
// wristband on the emulated adapter, and the chooser answered through DeviceAccess.
import { chromium, type Browser, type CDPSession, type Page } from "playwright-core";
import type { DevsimCapture } from "../lib/devsim";
import { ARTIFACTS } from "../lib/browser";
import { mkdirSync } from "node:fs";
import { join } from "node:path";
import type { GattService } from "./gatt-table";
import { DeviceValues } from "../lib/device-values";
import { ADDRESS, Wristband, type Behaviour, type Peripheral } from "./wristband";

export const CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"];
export const WEB_BLUETOOTH_FLAG = "--enable-experimental-web-platform-features";

export interface Bench {
  browser: Browser;
  page: Page;
  band: Wristband;
  /** Every wristband on the emulated adapter: `band` first, then the extra ones. */
  bands: Wristband[];
  /** Addresses the next choosers select, in order (empty: `band`'s). */
  choose: string[];
  /** Choosers the page opened, and what the test did with each. */
  prompts: { at_ms: number; devices: string[]; answer: "select" | "cancel" }[];
  /** What the next chooser gets: our wristband, or Cancel. */
  chooser: "select" | "cancel";
  errors: string[];
}

export function launch(flags: string[] = [WEB_BLUETOOTH_FLAG]): Promise<Browser> {
  return chromium.launch({ executablePath: "/usr/bin/chromium", headless: true, args: [...CHROMIUM_ARGS, ...flags] });
}

/** Does this Chromium have the BluetoothEmulation domain? (null = yes, else why not) */
export async function emulationMissing(): Promise<string | null> {
  const browser = await launch();
  try {
    const cdp = await browser.newBrowserCDPSession();
    await cdp.send("BluetoothEmulation.enable", { state: "powered-on", leSupported: true });
    await cdp.send("BluetoothEmulation.disable");
    return null;
  } catch (error) {
    return `BluetoothEmulation.enable failed: ${(error as Error).message}`;
  } finally {
    await browser.close();
  }
}

/** A second (third...) wristband in the same emulated chooser. */
export interface ExtraBand {
  capture: DevsimCapture;
  behaviour: Behaviour;
  peripheral: Peripheral;
}

export async function withBench(name: string, table: GattService[], capture: DevsimCapture, behaviour: Behaviour, fn: (b: Bench) => Promise<void>, extra: ExtraBand[] = []): Promise<void> {
  const browser = await launch();
  const values = new DeviceValues();
  let bench: Bench | null = null;
  const bands: Wristband[] = [];
  try {
    const band = await Wristband.start(browser, table, capture, behaviour, values);
    bands.push(band);
    for (const x of extra) bands.push(await Wristband.start(browser, table, x.capture, x.behaviour, values, { cdp: band.session, peripheral: x.peripheral }));
    const page = await browser.newPage({ viewport: { width: 412, height: 915 } });
    for (const b of bands) b.attach(page);
    const errors: string[] = [];
    page.on("pageerror", (e) => errors.push(`page error: ${e.message}`));
    page.on("console", (m) => {
      if (m.type() === "error") errors.push(`console: ${m.text()}`);
    });
    const b: Bench = { browser, page, band, bands, choose: [], prompts: [], chooser: "select", errors };
    bench = b;
    const session: CDPSession = await page.context().newCDPSession(page);
    await session.send("DeviceAccess.enable");
    const answered = new Set<string>();
    session.on("DeviceAccess.deviceRequestPrompted", (e) => {
      const { id, devices } = e as { id: string; devices: { id: string; name: string }[] };
      if (answered.has(id)) return; // the emulation may prompt twice for one chooser; answering twice crashes it
      const wanted = b.choose[0] ?? ADDRESS;
      const ours = devices.find((d) => d.id.toUpperCase() === wanted);
      // With several wristbands the chooser fills as they are found: wait for the one wanted (a
      // later event of the same prompt lists it); a single wristband's list never changes.
      if (b.chooser !== "cancel" && !ours && bands.length > 1) return;
      answered.add(id);
      b.choose.shift();
      b.prompts.push({ at_ms: band.ms(), devices: devices.map((d) => d.id), answer: b.chooser });
      if (b.chooser === "cancel" || !ours) void session.send("DeviceAccess.cancelPrompt", { id }).catch((err) => errors.push(String(err)));
      else void session.send("DeviceAccess.selectPrompt", { id, deviceId: ours.id }).catch((err) => errors.push(String(err)));
    });
    await fn(b);
    const failed = bands.flatMap((x) => x.errors.map((e) => `${x.peripheral.name}: ${e}`));
    if (failed.length) throw new Error(`the wristband model failed:\n${failed.join("\n")}`);
  } catch (error) {
    if (bench) {
      // What the wristband saw, for the failure's story (commands with times, drops, its own errors).
      const log = bench.band.log;
      const detail = await bench.page.evaluate(() => document.querySelector("[data-role=error-code]")?.textContent ?? "").catch(() => "");
      (error as Error).message += `\n    page's technical detail: ${detail}\n    wristband: commands ${JSON.stringify(log.commands.map((c) => [c.op, c.at_ms, c.from_seq]))}, drops ${JSON.stringify(log.drops)}, connections ${JSON.stringify(log.connectionAttempts)}, sent ${log.sent.length}${bench.band.errors.length ? `, errors ${bench.band.errors.join(" | ").slice(0, 600)}` : ""}`;
      for (const x of bench.bands.slice(1)) (error as Error).message += `\n    ${x.peripheral.name}: commands ${JSON.stringify(x.log.commands.map((c) => [c.op, c.at_ms]))}, sent ${x.log.sent.length}`;
      mkdirSync(ARTIFACTS, { recursive: true });
      await bench.page.screenshot({ path: join(ARTIFACTS, `FAILED-bt-${name}.png`), fullPage: true }).catch(() => {});
    }
    throw error;
  } finally {
    for (const x of bands) x.close();
    values.close();
    await browser.close();
  }
}
