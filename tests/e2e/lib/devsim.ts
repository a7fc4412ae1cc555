// Capture data for the tests, all from the project's own tools: `moladis simulate` makes a
// seeded throw (capture CSV), the firmware's device simulator turns it into the notifications
// the device sends (its capture log, plus every notification by seq for answering RESEND).
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, readFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { MOLADIS, ROOT } from "./server";

export const DEVSIM = process.env.MOLADIS_DEVSIM ?? join(ROOT, "build/firmware/moladis-devsim");

export interface DevsimCapture {
  /** The capture log devsim wrote (with its --drop/--dup applied). */
  log: Uint8Array;
  /** Every notification of the transfer, by seq, as hex. */
  notifications: string[];
  /** devsim's own summary line (peak_speed_mps, crc32, capture_id, ...). */
  summary: { capture_id: number; crc32: number; peak_speed_mps: number; peak_speed_low_mps: number; peak_speed_high_mps: number; peak_time_s: number; notifications: number; samples: number; mtu: number; dropped: number[]; duplicated: number[]; highg?: string; highg_samples?: number; spec_version?: number; status_hex?: string };
}

const work = mkdtempSync(join(tmpdir(), "moladis-e2e-devsim-"));
const csvCache = new Map<number, string>();

function captureCsv(seed: number): string {
  let path = csvCache.get(seed);
  if (path) return path;
  path = join(work, `capture-${seed}.csv`);
  execFileSync(MOLADIS, ["simulate", "--seed", String(seed), "--release-speed-mps", String(18 + (seed % 5)), "--out", path, "--truth", join(work, `truth-${seed}.csv`)], { stdio: "ignore" });
  csvCache.set(seed, path);
  return path;
}

export function devsim(seed: number, options: { drop?: number[]; dup?: number[]; captureId?: number; highg?: "adxl375" | "h3lis331dl"; deviceId?: string; unixMs?: number } = {}): DevsimCapture {
  if (!existsSync(DEVSIM)) throw new Error(`device simulator missing: expected ${DEVSIM} (build it: make firmware)`);
  const tag = `${seed}-${(options.drop ?? []).join("_")}-${(options.dup ?? []).join("_")}-${options.captureId ?? 1}-${options.highg ?? "imu"}${options.deviceId ? `-${options.deviceId}` : ""}${options.unixMs ? `-t${options.unixMs}` : ""}`;
  const log = join(work, `capture-${tag}.log`);
  const notes = join(work, `notifications-${tag}.json`);
  const args = [captureCsv(seed), "--mtu", "247", "--capture-id", String(options.captureId ?? 1), "--out", log, "--notifications-out", notes];
  if (options.drop?.length) args.push("--drop", options.drop.join(","));
  if (options.dup?.length) args.push("--dup", options.dup.join(","));
  if (options.highg) args.push("--highg", options.highg);
  if (options.deviceId) args.push("--device-id", options.deviceId); // several wristbands (live-specs.ts)
  if (options.unixMs) args.push("--unix-ms", String(options.unixMs)); // the wristband's clock was set (the header's start_unix_ms)
  const stdout = execFileSync(DEVSIM, args, { encoding: "utf8" });
  return {
    log: new Uint8Array(readFileSync(log)),
    notifications: (JSON.parse(readFileSync(notes, "utf8")) as { notifications: string[] }).notifications,
    summary: JSON.parse(stdout.trim().split("\n").at(-1)!) as DevsimCapture["summary"],
  };
}

/** The records (notification values) of a capture log, in order, as hex. */
export function logRecords(log: Uint8Array): string[] {
  const out: string[] = [];
  for (let o = 0; o < log.length; ) {
    const len = log[o]! | (log[o + 1]! << 8);
    out.push(Buffer.from(log.subarray(o + 2, o + 2 + len)).toString("hex"));
    o += 2 + len;
  }
  return out;
}

export function base64(bytes: Uint8Array): string {
  return Buffer.from(bytes).toString("base64");
}

/** Does this devsim write a continuous session's held throws (`--continuous ... --held-streams DIR`)? */
export function devsimHasHeldStreams(): boolean {
  return existsSync(DEVSIM) && readFileSync(DEVSIM).includes("--held-streams");
}

/** A held throw as the device core wrote it after a continuous session: its stream, summary
 * (the bytes it publishes on `throws`) and CRC; `summary` is shaped like devsim()'s. */
export interface HeldStream extends DevsimCapture {
  summaryHex: string;
}

/** A worn wristband's session: our own session generator (bench/moladis_bench/sessions/own),
 * then `moladis-devsim --continuous SESSION.csv --held-streams DIR`: the device core detects the
 * throws, keeps them in its session vault, and writes what it holds (held.json, SPEC 5 logs,
 * summaries, the status after the session). */
export function devsimHeldStreams(seed: number, options: { minutes: number; throws: number; unix_ms: number }): HeldStream[] {
  const out = join(work, `held-${seed}`);
  const csv = join(work, `own_seed${seed}.csv`);
  if (!existsSync(csv)) {
    execFileSync(join(ROOT, ".venv/bin/python"), ["-m", "moladis_bench.sessions.own", "--seed", String(seed), "--minutes", String(options.minutes), "--throws", String(options.throws), "--hand", "right", "--out", work],
      { stdio: "ignore", env: { ...process.env, PYTHONPATH: join(ROOT, "bench") } });
  }
  execFileSync("mkdir", ["-p", out]);
  execFileSync(DEVSIM, ["--continuous", csv, "--held-streams", out, "--mtu", "247", "--unix-ms", String(options.unix_ms)], { stdio: "ignore" });
  const held = JSON.parse(readFileSync(join(out, "held.json"), "utf8")) as { mtu: number; status_hex: string; held: { throw_id: number; log: string; summary_hex: string; notifications: number; crc32: number; samples: number }[] };
  return held.held.map((h) => {
    const log = new Uint8Array(readFileSync(join(out, h.log)));
    const peak = new DataView(Buffer.from(h.summary_hex, "hex").buffer.slice(0)).getUint16(12, true);
    return {
      log,
      notifications: logRecords(log),
      summaryHex: h.summary_hex,
      summary: {
        capture_id: h.throw_id, crc32: h.crc32, peak_speed_mps: peak / 100, peak_speed_low_mps: 0, peak_speed_high_mps: 0, peak_time_s: 0,
        notifications: h.notifications, samples: h.samples, mtu: held.mtu, dropped: [], duplicated: [], status_hex: held.status_hex,
      },
    };
  });
}
