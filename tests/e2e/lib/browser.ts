// Debian's Chromium through playwright-core: a fresh profile per test, every console error and
// page error collected, the fake Bluetooth injected when a test wants a device.
import { mkdirSync, mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { chromium, type BrowserContext, type Page } from "playwright-core";
import type { DevsimCapture } from "./devsim";
import { logRecords } from "./devsim";
import { devsimStatus, DeviceValues, summaryOfCapture } from "./device-values";
import { ROOT } from "./server";
import { decodeCaptureLog } from "../../../web/src/frame-spec/index";

export const ARTIFACTS = join(ROOT, "test-artifacts/e2e");
const FAKE_SOURCE = readFileSync(join(import.meta.dirname, "../fake-bluetooth.js"), "utf8");

export interface FakeOptions {
  disconnectAfterSeq?: number | null;
  failReconnects?: number;
  heldAtStart?: number;
  /** Flip one byte of one notification the first time it is sent (a corrupted link). */
  corruptOnce?: { seq: number; byte: number } | null;
}

export interface Session {
  context: BrowserContext;
  page: Page;
  errors: string[];
  close(): Promise<void>;
}

/** Set by a round for every browser it opens (tests/e2e/tls-journeys.ts: a host-resolver rule
 * and a HOME whose NSS database trusts the round's CA). */
export const browserExtras: { args: string[]; env: Record<string, string> } = { args: [], env: {} };

export async function openBrowser(name: string, options: { viewport?: { width: number; height: number } } = {}): Promise<Session> {
  const profile = mkdtempSync(join(tmpdir(), "moladis-e2e-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    viewport: options.viewport ?? { width: 1000, height: 860 },
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync", ...browserExtras.args],
    env: { ...(process.env as Record<string, string>), ...browserExtras.env },
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const errors: string[] = [];
  const watch = (p: Page) => {
    p.on("console", (m) => {
      if (m.type() === "error") errors.push(`[${name}] console: ${m.text()} @ ${p.url()}`);
    });
    p.on("pageerror", (e) => errors.push(`[${name}] page error: ${e.message} @ ${p.url()}`));
  };
  watch(page);
  context.on("page", watch);
  return {
    context,
    page,
    errors,
    close: async () => {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

/** navigator.bluetooth replaying `capture` (firstPass = devsim's log, resends from its list).
 * Its status (version 3, on devsim's own) and its throw summary are written by the firmware's
 * codec: the summary here, the status as the page reads it (window.__moladisDeviceValue). */
export async function installFakeBluetooth(context: BrowserContext, capture: DevsimCapture, options: FakeOptions = {}): Promise<void> {
  const values = await deviceValuesFor(context);
  const config = {
    name: "MOLADIS-e5f6",
    notifications: capture.notifications,
    firstPass: logRecords(capture.log),
    crc32: capture.summary.crc32,
    captureId: capture.summary.capture_id,
    peakCmps: Math.round(capture.summary.peak_speed_mps * 100),
    mtu: capture.summary.mtu,
    battery: 81,
    firmware: "1.0.0",
    // The device core's own status after the capture (IMU, add-on, free heap, mode, vault capacity).
    statusBase: devsimStatus(capture),
    // What list_held tells of the held capture: a button capture (device.cpp sendThrow).
    summaryHex: await values.hex("throw_summary", summaryOfCapture(capture, { detected: false, start_unix_ms: captureStart_ms(capture) })),
    perTick: 4,
    tick_ms: 5,
    phases_ms: [300, 600, 200],
    heldAtStart: options.heldAtStart ?? 0,
    disconnectAfterSeq: options.disconnectAfterSeq ?? null,
    failReconnects: options.failReconnects ?? 0,
    corruptOnce: options.corruptOnce ?? null,
  };
  await context.addInitScript({ content: `window.__FAKE_BLE_CONFIG__ = ${JSON.stringify(config)};\n${FAKE_SOURCE}` });
}

/** One of several fake wristbands (the live page): its own devsim captures, made in this order. */
export interface FakeWristband {
  id: string;
  name: string;
  captures: DevsimCapture[];
  /** Captures already held when the page first connects (thrown before the coach arrived). */
  heldAtStart?: number;
  battery?: number;
  /** 3 (default): the mode, the vault and throw summaries; 2: a wristband from before them. */
  statusVersion?: 2 | 3;
  /** The mode it starts in (default devsim's). */
  mode?: "button" | "continuous";
  /** Throws it can keep (default devsim's vault_capacity). */
  capacity?: number;
}

/** One device-values process per browser context, answering the page's fakes through the
 * `__moladisDeviceValue` binding (a binding can be exposed once per context). */
const valuesOf = new WeakMap<BrowserContext, Promise<DeviceValues>>();
function deviceValuesFor(context: BrowserContext): Promise<DeviceValues> {
  let values = valuesOf.get(context);
  if (!values) {
    const made = new DeviceValues();
    context.on("close", () => made.close());
    values = context.exposeBinding("__moladisDeviceValue", (_source, kind: "status" | "throw_summary", json: string) => made.hex(kind, JSON.parse(json))).then(() => made);
    valuesOf.set(context, values);
  }
  return values;
}

/** The capture's first-sample wall clock (its header's start_unix_ms; 0 = never set), which the
 * device's summary counts the release from. */
export function captureStart_ms(c: DevsimCapture): number {
  // From every notification once, in seq order (devsim's list): its log may carry --drop/--dup.
  const records = c.notifications.map((h) => Buffer.from(h, "hex"));
  const log = Buffer.concat(records.flatMap((r) => [Buffer.from([r.length & 0xff, r.length >> 8]), r]));
  return Number(decodeCaptureLog(new Uint8Array(log)).header.start_unix_ms);
}

/** navigator.bluetooth with several wristbands (fake-bluetooth.js's installSeveral). Their status
 * and summary bytes are written by the firmware's codec: summaries here, from devsim's capture
 * values; statuses as the page asks, through window.__moladisDeviceValue (a binding to
 * device-values in this process). */
export async function installFakeWristbands(context: BrowserContext, bands: FakeWristband[]): Promise<void> {
  const values = await deviceValuesFor(context);
  const devices = [];
  for (const b of bands) {
    const base = devsimStatus(b.captures[0]!);
    const captures = [];
    for (const c of b.captures) {
      captures.push({
        notifications: c.notifications,
        firstPass: logRecords(c.log),
        crc32: c.summary.crc32,
        captureId: c.summary.capture_id,
        peakCmps: Math.round(c.summary.peak_speed_mps * 100),
        // The device core's own summary when devsim wrote one (--held-streams), else the firmware codec's from devsim's values.
        summaryHex: "summaryHex" in c && typeof c.summaryHex === "string"
          ? { continuous: c.summaryHex, button: c.summaryHex }
          : {
              continuous: await values.hex("throw_summary", summaryOfCapture(c, { detected: true, start_unix_ms: captureStart_ms(c) })),
              button: await values.hex("throw_summary", summaryOfCapture(c, { detected: false, start_unix_ms: captureStart_ms(c) })),
            },
      });
    }
    devices.push({
      id: b.id,
      name: b.name,
      battery: b.battery ?? 80,
      firmware: base.firmware,
      mtu: b.captures[0]!.summary.mtu,
      statusBase: base,
      statusVersion: b.statusVersion ?? 3,
      mode: b.mode ?? base.mode ?? "button",
      capacity: b.capacity ?? base.vault_capacity ?? 0,
      heldAtStart: b.heldAtStart ?? 0,
      captures,
    });
  }
  const config = { perTick: 4, tick_ms: 5, devices };
  await context.addInitScript({ content: `window.__FAKE_BLE_CONFIG__ = ${JSON.stringify(config)};\n${FAKE_SOURCE}` });
}

export async function screenshot(page: Page, name: string): Promise<void> {
  mkdirSync(ARTIFACTS, { recursive: true });
  await page.screenshot({ path: join(ARTIFACTS, `${name}.png`), fullPage: true });
}

export async function login(page: Page, base: string, email: string, password: string): Promise<void> {
  await page.goto(`${base}/login`);
  await page.fill("input[name=email]", email);
  await page.fill("input[name=password]", password);
  await page.click("form [type=submit]");
  await page.waitForURL((url) => !url.pathname.startsWith("/login"), { timeout: 15_000 });
}

/** Pixels of the 3D view that carry colour (the speed-coloured path): the background, grid and
 * circle are all grey or near-black, so a blank or path-less scene has almost none. */
export async function colourfulPixels(page: Page, selector = "canvas.path-canvas"): Promise<number> {
  return page.evaluate((sel) => {
    const canvas = document.querySelector<HTMLCanvasElement>(sel);
    if (!canvas) return -1;
    const copy = document.createElement("canvas");
    copy.width = canvas.width;
    copy.height = canvas.height;
    const g = copy.getContext("2d")!;
    g.drawImage(canvas, 0, 0);
    const px = g.getImageData(0, 0, copy.width, copy.height).data;
    let n = 0;
    for (let i = 0; i < px.length; i += 4) {
      const r = px[i]!, gg = px[i + 1]!, b = px[i + 2]!;
      if (Math.max(r, gg, b) - Math.min(r, gg, b) > 60) n++;
    }
    return n;
  }, selector);
}

/** Waits until the service worker controls the page; on a timeout the error says where the
 * registration stood (installing / waiting / active, or none), not only that it was late. */
export async function serviceWorkerControls(page: Page, timeout_ms: number): Promise<void> {
  try {
    await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: timeout_ms, polling: 250 });
  } catch (error) {
    const state = await page.evaluate(async () => {
      const r = await navigator.serviceWorker.getRegistration();
      if (!r) return "no registration";
      return `installing=${r.installing?.state ?? "-"} waiting=${r.waiting?.state ?? "-"} active=${r.active?.state ?? "-"}`;
    }).catch((e: unknown) => `state unknown (${String(e)})`);
    throw new Error(`timed out after ${timeout_ms} ms waiting for the service worker to control the page; registration: ${state}; ${(error as Error).message.split("\n")[0]}`);
  }
}
