/** Helpers for the tests in this folder: a seeded PRNG, sessions to encode, repo paths. */

import { readFileSync } from "node:fs";
import { dirname, resolve } from "node:path";
import { fileURLToPath } from "node:url";

import { crc32 } from "./crc32.js";
import type { Session, SessionHeader } from "./types.js";

export const REPO_ROOT = resolve(dirname(fileURLToPath(import.meta.url)), "../../..");
export const SPEC_DIR = resolve(REPO_ROOT, "shared/frame_spec");

export function readSpecJson(): Record<string, unknown> {
  return JSON.parse(readFileSync(resolve(SPEC_DIR, "spec.json"), "utf8")) as Record<string, unknown>;
}

/** mulberry32: small, seeded, the same sequence on every run. */
export function rng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

export function randInt(next: () => number, min: number, max: number): number {
  return min + Math.floor(next() * (max - min + 1));
}

export interface SessionOptions {
  sampleCount?: number;
  hasMag?: boolean;
  rawPerFrame?: number;
  trajPerFrame?: number;
  trajStride?: number;
  seed?: number;
}

export function makeHeader(o: SessionOptions = {}): SessionHeader {
  return {
    spec_version: 1,
    sensor_model: o.hasMag === false ? "BMI270_BMM150" : "LSM9DS1",
    device_id: "a1b2c3d4e5f6",
    firmware: "1.2.3",
    has_mag: o.hasMag ?? true,
    capture_id: 7,
    sample_count: o.sampleCount ?? 10,
    odr_mhz: 476000,
    accel_range_g: 16,
    gyro_range_dps: 2000,
    mag_range_uT: 400,
    accel_scale_ng: 732000,
    gyro_scale_udps: 70000,
    mag_scale_pT: 14000,
    start_unix_ms: 1765612800123n,
    start_uptime_ms: 4000000000,
    raw_per_frame: o.rawPerFrame ?? 4,
    traj_per_frame: o.trajPerFrame ?? 3,
    traj_stride: o.trajStride ?? 2,
    calibration: {
      id: 3000000000,
      accel_bias: [-12, 5, 32767],
      accel_gain_ppm: [-1500, 0, 2147483647],
      gyro_bias: [-32768, 1, 0],
      gyro_gain_ppm: [-2147483648, 10, -10],
      mag_hard_iron: [100, -200, 300],
      mag_soft_iron_ppm: [1000000, 0, 0, 0, 1000000, 0, 0, 0, 1000000],
    },
  };
}

/** A session with seeded random samples whose end fields are what the encoder computes. */
export function makeSession(o: SessionOptions = {}): Omit<Session, "end" | "transport"> {
  const header = makeHeader(o);
  const next = rng(o.seed ?? 1);
  const i16 = () => randInt(next, -32768, 32767);
  const raw = Array.from({ length: header.sample_count }, (_, i) => [
    i === 0 ? 0 : randInt(next, 0, 65535),
    ...Array.from({ length: header.has_mag ? 9 : 6 }, i16),
  ]);
  const t = header.traj_stride === 0 ? 0 : Math.ceil(header.sample_count / header.traj_stride);
  const trajectory = Array.from({ length: t }, () => [...Array.from({ length: 6 }, i16), randInt(next, 0, 65535)]);
  return { header, raw, trajectory };
}

/** Builds a capture log from explicit [value bytes] records. */
export function logOf(values: Uint8Array[]): Uint8Array {
  const out: number[] = [];
  for (const v of values) out.push(v.length & 0xff, v.length >> 8, ...v);
  return Uint8Array.from(out);
}

/** Splits a canonical log into its record values (seq + chunk). */
export function recordsOf(log: Uint8Array): Uint8Array[] {
  const out: Uint8Array[] = [];
  for (let o = 0; o < log.length; ) {
    const L = log[o]! | (log[o + 1]! << 8);
    out.push(log.slice(o + 2, o + 2 + L));
    o += 2 + L;
  }
  return out;
}

/** Cuts a raw stream into notifications (seq + chunk) without the encoder's checks. */
export function notificationsOf(stream: Uint8Array, chunkBytes: number): Uint8Array[] {
  const out: Uint8Array[] = [];
  for (let seq = 0; seq * chunkBytes < stream.length; seq++) {
    const chunk = stream.subarray(seq * chunkBytes, (seq + 1) * chunkBytes);
    out.push(Uint8Array.from([seq & 0xff, seq >> 8, ...chunk]));
  }
  return out;
}

/** Frame bytes: type, u16 len, body. */
export function frame(type: number, body: number[] | Uint8Array): number[] {
  return [type, body.length & 0xff, body.length >> 8, ...body];
}

/** A SessionEnd frame with the correct CRC over `before` (every stream byte before it). */
export function endFrame(before: number[], rawCount: number, trajCount: number): number[] {
  const body = new Uint8Array(12);
  const dv = new DataView(body.buffer);
  dv.setUint32(0, rawCount, true);
  dv.setUint32(4, trajCount, true);
  const head = Uint8Array.from([...before, 4, 12, 0, ...body.subarray(0, 8)]);
  dv.setUint32(8, crc32(head), true);
  return frame(4, body);
}
