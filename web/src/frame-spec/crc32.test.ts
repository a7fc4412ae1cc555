import { describe, expect, it } from "vitest";

import { crc32 } from "./crc32.js";

const ascii = (s: string) => new TextEncoder().encode(s);

describe("crc32 (zlib values)", () => {
  it("check value of '123456789'", () => expect(crc32(ascii("123456789"))).toBe(0xcbf43926));
  it("empty input", () => expect(crc32(new Uint8Array(0))).toBe(0));
  it("'a'", () => expect(crc32(ascii("a"))).toBe(0xe8b7be43));
  it("1024 bytes 0..255 repeated (value from Python's zlib.crc32)", () => {
    const bytes = Uint8Array.from({ length: 1024 }, (_, i) => i & 0xff);
    expect(crc32(bytes)).toBe(0xb70b4c26);
  });
  it("continues a running CRC across pieces", () => {
    const bytes = ascii("123456789");
    expect(crc32(bytes, crc32(bytes, 0, 0, 4), 4)).toBe(0xcbf43926);
  });
  it("is unsigned", () => expect(crc32(ascii("123456789"))).toBeGreaterThan(0x7fffffff));
});
