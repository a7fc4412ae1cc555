/** Little-endian byte helpers shared by the encoders and decoders (SPEC: all integers LE). */

import { FrameError } from "./errors.js";

export function view(bytes: Uint8Array): DataView {
  return new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
}

type IntKind = "u8" | "u16" | "u32" | "i16" | "i32";

const RANGES: Record<IntKind, readonly [number, number]> = {
  u8: [0, 0xff],
  u16: [0, 0xffff],
  u32: [0, 0xffffffff],
  i16: [-0x8000, 0x7fff],
  i32: [-0x80000000, 0x7fffffff],
};

const SIZES: Record<IntKind, number> = { u8: 1, u16: 2, u32: 4, i16: 2, i32: 4 };

/** Refuses anything that is not an integer of the field's type (`value_out_of_range`). */
export function checkInt(name: string, kind: IntKind, value: unknown): number {
  const [min, max] = RANGES[kind];
  if (typeof value !== "number" || !Number.isInteger(value) || value < min || value > max) {
    throw new FrameError(
      "value_out_of_range",
      0,
      `${name}: expected an integer ${kind} in ${min}..${max}, got ${describe(value)}`,
    );
  }
  return value;
}

export function checkU64(name: string, value: unknown): bigint {
  let v: bigint | undefined;
  if (typeof value === "bigint") v = value;
  else if (typeof value === "number" && Number.isSafeInteger(value)) v = BigInt(value);
  if (v === undefined || v < 0n || v > 0xffffffffffffffffn) {
    throw new FrameError(
      "value_out_of_range",
      0,
      `${name}: expected an integer u64 (number or bigint), got ${describe(value)}`,
    );
  }
  return v;
}

export function describe(value: unknown): string {
  if (typeof value === "bigint") return `${value}n`;
  if (typeof value === "string") return JSON.stringify(value);
  if (Array.isArray(value)) return `an array of ${value.length}`;
  if (value === null) return "null";
  if (typeof value === "object") return "an object";
  return String(value);
}

/** Growable little-endian writer; every put checks the value's range first. */
export class ByteWriter {
  private buf = new Uint8Array(256);
  private dv = view(this.buf);
  length = 0;

  private reserve(n: number): number {
    const at = this.length;
    if (at + n > this.buf.length) {
      let size = this.buf.length * 2;
      while (size < at + n) size *= 2;
      const next = new Uint8Array(size);
      next.set(this.buf.subarray(0, at));
      this.buf = next;
      this.dv = view(next);
    }
    this.length = at + n;
    return at;
  }

  put(kind: IntKind, name: string, value: unknown): void {
    const v = checkInt(name, kind, value);
    const at = this.reserve(SIZES[kind]);
    switch (kind) {
      case "u8":
        this.dv.setUint8(at, v);
        break;
      case "u16":
        this.dv.setUint16(at, v, true);
        break;
      case "u32":
        this.dv.setUint32(at, v, true);
        break;
      case "i16":
        this.dv.setInt16(at, v, true);
        break;
      case "i32":
        this.dv.setInt32(at, v, true);
        break;
    }
  }

  putU64(name: string, value: unknown): void {
    const v = checkU64(name, value);
    this.dv.setBigUint64(this.reserve(8), v, true);
  }

  putBytes(bytes: Uint8Array): void {
    const at = this.reserve(bytes.length); // may replace this.buf
    this.buf.set(bytes, at);
  }

  /** Overwrites an already written u16 (frame lengths are known only after the body). */
  patchU16(at: number, value: number): void {
    this.dv.setUint16(at, checkInt("frame len", "u16", value), true);
  }

  bytes(): Uint8Array {
    return this.buf.slice(0, this.length);
  }
}

export function toHex(bytes: Uint8Array): string {
  let s = "";
  for (const b of bytes) s += (b < 16 ? "0" : "") + b.toString(16);
  return s;
}

/** Strict hex: an even number of [0-9a-fA-F], nothing else. Returns null otherwise. */
export function fromHex(text: string): Uint8Array | null {
  if (text.length % 2 !== 0 || !/^[0-9a-fA-F]*$/.test(text)) return null;
  const out = new Uint8Array(text.length / 2);
  for (let i = 0; i < out.length; i++) out[i] = parseInt(text.substr(i * 2, 2), 16);
  return out;
}
