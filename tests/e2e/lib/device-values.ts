// Status and throw-summary values for the tests' wristbands, written by the firmware's own codec
// (build/e2e/device-values, tests/e2e/device-values/device_values.cpp: statusEncode and
// throwSummaryEncode, as device.cpp calls them), never by hand. A wristband model keeps its
// state as the canonical JSON (SPEC §9) and asks for the bytes each time it answers a read or
// notifies. The fixed part of a status (IMU, add-on, free heap, mode, vault capacity) is
// devsim's own: the status the device core wrote after its capture, read back by testee-cpp.
import { execFileSync, spawn, type ChildProcessWithoutNullStreams } from "node:child_process";
import { existsSync } from "node:fs";
import { join } from "node:path";
import type { DevsimCapture } from "./devsim";
import { ROOT } from "./server";

export const DEVICE_VALUES = join(ROOT, "build/e2e/device-values");
export const TESTEE_CPP = join(ROOT, "build/firmware/testee-cpp");

/** The status as canonical JSON (SPEC §9: what testee-cpp prints; version 3 has all of it). */
export interface CanonicalStatus {
  status_version: number;
  state: string;
  battery_pct: number;
  firmware: string;
  mtu: number;
  captures_held: number;
  oldest_capture_id: number;
  last_result: string;
  last_peak_speed_cmps: number;
  imu?: string;
  highg?: string;
  free_heap_bytes?: number;
  mode?: "button" | "continuous";
  vault_capacity?: number;
  vault_full?: boolean;
  vault_storage_error?: boolean;
}

/** A throw summary's values (SPEC §7.1; has_interval follows from the bounds). */
export interface SummaryValues {
  throw_id: number;
  detected: boolean;
  release_unix_ms: number;
  peak_speed_cmps: number;
  peak_speed_low_cmps: number;
  peak_speed_high_cmps: number;
  sample_count: number;
}

export const NO_SPEED = 0xffff;

/** device.cpp toCmps(): rounded, saturating at 65534 (65535 means none). */
function toCmps(mps: number): number {
  const cmps = Math.floor(mps * 100 + 0.5);
  return cmps < 0 ? 0 : Math.min(cmps, 65534);
}

/** The summary the device writes for a held capture (device.cpp sendThrow()), from devsim's
 * capture values: the release is the capture's start plus the pipeline's peak time. */
export function summaryOfCapture(c: DevsimCapture, options: { detected: boolean; start_unix_ms?: number }): SummaryValues {
  const s = c.summary;
  const start = options.start_unix_ms ?? 0;
  const interval = s.peak_speed_high_mps > 0;
  return {
    throw_id: s.capture_id,
    detected: options.detected,
    release_unix_ms: start === 0 ? 0 : start + Math.floor(s.peak_time_s * 1000),
    peak_speed_cmps: toCmps(s.peak_speed_mps),
    peak_speed_low_cmps: interval ? toCmps(s.peak_speed_low_mps) : NO_SPEED,
    peak_speed_high_cmps: interval ? toCmps(s.peak_speed_high_mps) : NO_SPEED,
    sample_count: Math.min(s.samples, 0xffff),
  };
}

/** devsim's status (the device core's own value after the capture), read by testee-cpp. */
export function devsimStatus(c: DevsimCapture): CanonicalStatus {
  const hex = c.summary.status_hex;
  if (!hex) throw new Error("devsim printed no status_hex: expected the status the device wrote after its capture");
  if (!existsSync(TESTEE_CPP)) throw new Error(`testee-cpp missing: expected ${TESTEE_CPP} (tests/e2e/device-values/build.sh builds it)`);
  const line = execFileSync(TESTEE_CPP, [], { input: `status:${hex}\n`, encoding: "utf8" }).trim();
  const answer = JSON.parse(line) as { ok: boolean; status?: CanonicalStatus };
  if (!answer.ok || !answer.status) throw new Error(`testee-cpp did not read devsim's status ${hex}: ${line}`);
  if (answer.status.status_version !== 3) throw new Error(`devsim's status is version ${answer.status.status_version}: expected 3 (20 bytes)`);
  return answer.status;
}

/** One device-values process; answers come back in the order asked. */
export class DeviceValues {
  private readonly child: ChildProcessWithoutNullStreams;
  private readonly waiting: { resolve: (hex: string) => void; reject: (e: Error) => void; request: string }[] = [];
  private buffer = "";
  private closed = false;

  constructor() {
    if (!existsSync(DEVICE_VALUES)) throw new Error(`device-values missing: expected ${DEVICE_VALUES} (tests/e2e/device-values/build.sh builds it)`);
    this.child = spawn(DEVICE_VALUES, [], { stdio: ["pipe", "pipe", "pipe"] });
    this.child.stdout.setEncoding("utf8");
    this.child.stdout.on("data", (chunk: string) => {
      this.buffer += chunk;
      for (let nl = this.buffer.indexOf("\n"); nl >= 0; nl = this.buffer.indexOf("\n")) {
        const line = this.buffer.slice(0, nl);
        this.buffer = this.buffer.slice(nl + 1);
        const next = this.waiting.shift();
        if (!next) continue;
        if (/^[0-9a-f]+$/.test(line)) next.resolve(line);
        else next.reject(new Error(`device-values could not encode ${next.request}: ${line}`));
      }
    });
    this.child.on("exit", (code) => {
      for (const w of this.waiting.splice(0)) w.reject(new Error(`device-values exited (${code}) before answering ${w.request}`));
    });
  }

  /** The value's hex for `status` (canonical JSON) or `throw_summary` (SummaryValues). */
  hex(kind: "status" | "throw_summary", value: CanonicalStatus | SummaryValues): Promise<string> {
    return this.hexOfJson(kind, JSON.stringify(value));
  }

  /** The same from JSON text (a u64 beyond 2^53 keeps its digits). */
  hexOfJson(kind: "status" | "throw_summary", json: string): Promise<string> {
    if (this.closed) return Promise.reject(new Error("device-values is closed"));
    const request = `${kind}:${json}`;
    return new Promise((resolve, reject) => {
      this.waiting.push({ resolve, reject, request });
      this.child.stdin.write(`${request}\n`);
    });
  }

  async bytes(kind: "status" | "throw_summary", value: CanonicalStatus | SummaryValues): Promise<Uint8Array> {
    return Uint8Array.from(Buffer.from(await this.hex(kind, value), "hex"));
  }

  close(): void {
    this.closed = true;
    this.child.stdin.end();
  }
}
