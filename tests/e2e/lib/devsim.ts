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

export function devsim(seed: number, options: { drop?: number[]; dup?: number[]; captureId?: number; highg?: "adxl375" | "h3lis331dl"; deviceId?: string } = {}): DevsimCapture {
  if (!existsSync(DEVSIM)) throw new Error(`device simulator missing: expected ${DEVSIM} (build it: make firmware)`);
  const tag = `${seed}-${(options.drop ?? []).join("_")}-${(options.dup ?? []).join("_")}-${options.captureId ?? 1}-${options.highg ?? "imu"}${options.deviceId ? `-${options.deviceId}` : ""}`;
  const log = join(work, `capture-${tag}.log`);
  const notes = join(work, `notifications-${tag}.json`);
  const args = [captureCsv(seed), "--mtu", "247", "--capture-id", String(options.captureId ?? 1), "--out", log, "--notifications-out", notes];
  if (options.drop?.length) args.push("--drop", options.drop.join(","));
  if (options.dup?.length) args.push("--dup", options.dup.join(","));
  if (options.highg) args.push("--highg", options.highg);
  if (options.deviceId) args.push("--device-id", options.deviceId); // several wristbands (live-specs.ts)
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
