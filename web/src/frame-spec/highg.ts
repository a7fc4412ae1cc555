/**
 * The high-g add-on (SPEC 4.5): the 52-byte block a spec_version 2 header adds after the
 * calibration, and the HighGSamples frame (type 0x05) body. frame-codec.ts calls these.
 */

import { ByteWriter, describe, view } from "./bytes.js";
import { FrameError } from "./errors.js";
import { HIGHG_PARTS, HIGHG_PREFIX_BYTES, HIGHG_SAMPLE_BYTES, SESSION_HEADER_BODY_BYTES, type HighGPartName } from "./gatt.js";
import type { HighGHeader } from "./types.js";

const PART_NAMES = new Map<number, HighGPartName>(
  Object.entries(HIGHG_PARTS).map(([name, value]) => [value, name as HighGPartName]),
);

/** Reads the block at offset 138 of a 190-byte body; returns the header or the first bad field. */
export function readHighGBlock(body: Uint8Array): HighGHeader | string {
  const dv = view(body);
  const o = SESSION_HEADER_BODY_BYTES;
  const part = PART_NAMES.get(dv.getUint8(o));
  if (part === undefined) return `highg.part: expected 1..2, got ${dv.getUint8(o)}`;
  const perFrame = dv.getUint8(o + 1);
  if (perFrame === 0) return "highg.per_frame: expected >= 1, got 0";
  const odr = dv.getUint32(o + 8, true);
  if (odr === 0) return "highg.odr_mhz: expected > 0, got 0";
  const count = dv.getUint32(o + 12, true);
  if (count === 0) return "highg.sample_count: expected >= 1, got 0";
  const rotation: number[] = [];
  for (let k = 0; k < 9; k++) rotation.push(dv.getInt32(o + 16 + 4 * k, true));
  return {
    part,
    per_frame: perFrame,
    range_g: dv.getUint16(o + 2, true),
    scale_ng: dv.getUint32(o + 4, true),
    odr_mhz: odr,
    sample_count: count,
    rotation_ppm: rotation,
  };
}

export function writeHighGBlock(w: ByteWriter, g: HighGHeader): void {
  if (typeof g !== "object" || g === null || !Object.hasOwn(HIGHG_PARTS, g.part)) {
    throw new FrameError("value_out_of_range", 0, `highg.part: expected one of ${Object.keys(HIGHG_PARTS).join(", ")}, got ${describe(g?.part)}`);
  }
  for (const [name, v] of [["highg.per_frame", g.per_frame], ["highg.odr_mhz", g.odr_mhz], ["highg.sample_count", g.sample_count]] as const) {
    if (v === 0) throw new FrameError("value_out_of_range", 0, `${name}: expected >= 1, got 0`);
  }
  if (!Array.isArray(g.rotation_ppm) || g.rotation_ppm.length !== 9) {
    throw new FrameError("value_out_of_range", 0, `highg.rotation_ppm: expected an array of 9, got ${describe(g.rotation_ppm)}`);
  }
  w.put("u8", "highg.part", HIGHG_PARTS[g.part]);
  w.put("u8", "highg.per_frame", g.per_frame);
  w.put("u16", "highg.range_g", g.range_g);
  w.put("u32", "highg.scale_ng", g.scale_ng);
  w.put("u32", "highg.odr_mhz", g.odr_mhz);
  w.put("u32", "highg.sample_count", g.sample_count);
  for (const v of g.rotation_ppm) w.put("i32", "highg.rotation_ppm", v);
}

/** One HighGSamples body (after the prefix checks of SPEC 5.1 step 5.6) read into `out`; returns t_first_us. */
export function readHighGSamples(dv: DataView, body: number, count: number, out: number[][]): number {
  const t = dv.getInt32(body + 5, true);
  for (let k = 0, q = body + HIGHG_PREFIX_BYTES; k < count; k++, q += HIGHG_SAMPLE_BYTES) {
    out.push([dv.getInt16(q, true), dv.getInt16(q + 2, true), dv.getInt16(q + 4, true)]);
  }
  return t;
}
