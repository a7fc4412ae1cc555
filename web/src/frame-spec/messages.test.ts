/** Legacy frames, status and commands beyond what the shared vectors cover. */

import { describe, expect, it } from "vitest";

import { decodeCommand, encodeCommand } from "./commands.js";
import { decodeLegacyFrame, decodeLegacyLog, encodeLegacyLog } from "./legacy.js";
import { decodeStatus, encodeStatus } from "./status.js";
import { COMMAND_BODY_BYTES, COMMAND_OPS } from "./gatt.js";
import type { Command, Status } from "./types.js";

const ascii = (s: string) => Uint8Array.from(s, (c) => c.charCodeAt(0));

describe("legacy", () => {
  it("decodes dtostrf fields to hundredths, -0.00 to 0", () => {
    expect(decodeLegacyFrame(ascii(" 1.23-0.05-0.0099.99"))).toEqual([123, -5, 0, 9999]);
    expect(Object.is(decodeLegacyFrame(ascii("-0.00-0.00-0.00-0.00"))[0], 0)).toBe(true);
  });
  it("a 6-character negative shifts the fields: malformed at the first field it breaks", () => {
    // "-12.34" takes 6 bytes: field 0 reads "-12.3" (one decimal).
    expect(() => decodeLegacyFrame(ascii("-12.34 0.00 0.00 0.0"), 100)).toThrowError(
      expect.objectContaining({ code: "legacy_malformed", offset: 100 }),
    );
    // In a later field the same: field 1 reads "-12.3".
    expect(() => decodeLegacyFrame(ascii(" 0.00-12.34 0.00 0.0"), 100)).toThrowError(
      expect.objectContaining({ code: "legacy_malformed", offset: 105 }),
    );
  });
  it("a trailing newline is not the end of a field", () => {
    expect(() => decodeLegacyFrame(ascii("1.23\n 0.00 0.00 0.00"))).toThrowError(
      expect.objectContaining({ code: "legacy_malformed", offset: 0 }),
    );
  });
  it("frames every record before reading fields", () => {
    const log = Uint8Array.from([20, 0, ...ascii("xxxxx 0.00 0.00 0.00"), 20, 0, 1]);
    expect(() => decodeLegacyLog(log)).toThrowError(expect.objectContaining({ code: "truncated", offset: 22 }));
  });
  it("encoder writes dtostrf form and refuses what needs more than 5 characters", () => {
    const log = encodeLegacyLog([[-50, 123, 0, 9999]]);
    expect(String.fromCharCode(...log.subarray(2))).toBe("-0.50 1.23 0.0099.99");
    expect(decodeLegacyLog(log).legacy).toEqual([[-50, 123, 0, 9999]]);
    expect(() => encodeLegacyLog([[-1000, 0, 0, 0]])).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
    expect(() => encodeLegacyLog([[10000, 0, 0, 0]])).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
    expect(() => encodeLegacyLog([[1.5, 0, 0, 0]])).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
});

describe("status", () => {
  const status: Status = {
    status_version: 1,
    state: "transferring",
    battery_pct: 255,
    firmware: "255.0.9",
    mtu: 247,
    captures_held: 2,
    oldest_capture_id: 0xffff,
    last_result: "mtu_changed",
    last_peak_speed_cmps: 0xffff,
  };
  it("round trip", () => expect(decodeStatus(encodeStatus(status))).toEqual(status));
  it("errors in SPEC order", () => {
    const bytes = encodeStatus(status);
    expect(() => decodeStatus(bytes.subarray(0, 13))).toThrowError(expect.objectContaining({ code: "bad_length", offset: 0 }));
    const v2 = bytes.slice();
    v2[0] = 4;
    v2[1] = 9;
    expect(() => decodeStatus(v2)).toThrowError(expect.objectContaining({ code: "unknown_version", offset: 0 }));
    v2[0] = 2; // a version-2 value must be 18 bytes
    expect(() => decodeStatus(v2)).toThrowError(expect.objectContaining({ code: "bad_length", offset: 0 }));
    const st = bytes.slice();
    st[1] = 8;
    st[11] = 8;
    expect(() => decodeStatus(st)).toThrowError(expect.objectContaining({ code: "bad_field", offset: 1 }));
    st[1] = 7;
    expect(() => decodeStatus(st)).toThrowError(expect.objectContaining({ code: "bad_field", offset: 11 }));
  });
  it("encoder refuses out-of-range values", () => {
    expect(() => encodeStatus({ ...status, mtu: 65536 })).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
    expect(() => encodeStatus({ ...status, firmware: "1.2" })).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
});

describe("status version 2", () => {
  const status: Status = {
    status_version: 2,
    state: "ready",
    battery_pct: 60,
    firmware: "2.1.0",
    mtu: 185,
    captures_held: 1,
    oldest_capture_id: 7,
    last_result: "ok",
    last_peak_speed_cmps: 2410,
    imu: "BMI270_BMM150",
    highg: "ADXL375",
    free_heap_bytes: 28672,
  };
  it("is 18 bytes with imu, highg, free_heap_bytes at 14, 15, 16", () => {
    const bytes = encodeStatus(status);
    expect(bytes.length).toBe(18);
    expect([bytes[14], bytes[15], bytes[16]! | (bytes[17]! << 8)]).toEqual([2, 1, 28672]);
    expect(decodeStatus(bytes)).toEqual(status);
  });
  it("errors in SPEC order", () => {
    const bytes = encodeStatus(status);
    expect(() => decodeStatus(bytes.subarray(0, 17))).toThrowError(expect.objectContaining({ code: "bad_length", offset: 0 }));
    const st = bytes.slice();
    st[1] = 8;
    st[14] = 3;
    expect(() => decodeStatus(st)).toThrowError(expect.objectContaining({ code: "bad_field", offset: 1 }));
    st[1] = 4;
    st[15] = 3;
    expect(() => decodeStatus(st)).toThrowError(expect.objectContaining({ code: "bad_field", offset: 14 }));
    st[14] = 1;
    expect(() => decodeStatus(st)).toThrowError(expect.objectContaining({ code: "bad_field", offset: 15 }));
  });
  it("encoder refuses an unknown imu, a free heap above u16, and a missing field", () => {
    expect(() => encodeStatus({ ...status, imu: "MPU6050" as never })).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
    expect(() => encodeStatus({ ...status, free_heap_bytes: 65536 })).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
    expect(() => encodeStatus({ ...status, highg: undefined })).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
});

describe("commands", () => {
  const all: Command[] = [
    { op: "start_capture" },
    { op: "start_transfer", capture_id: 0xffff },
    { op: "resend", capture_id: 3, from_seq: 41, to_seq: 0xffff },
    { op: "ack", capture_id: 3, crc32: 0xcbf43926 },
    { op: "set_time", unix_ms: 18446744073709551615n },
    { op: "abort" },
  ];
  for (const cmd of all) {
    it(`${cmd.op} round trip, wrong lengths refused`, () => {
      const bytes = encodeCommand(cmd);
      expect(bytes.length).toBe(1 + COMMAND_BODY_BYTES[cmd.op]);
      expect(bytes[0]).toBe(COMMAND_OPS[cmd.op]);
      expect(decodeCommand(bytes)).toEqual(cmd);
      expect(() => decodeCommand(Uint8Array.from([...bytes, 0]))).toThrowError(expect.objectContaining({ code: "bad_length", offset: 0 }));
      if (bytes.length > 1) {
        expect(() => decodeCommand(bytes.subarray(0, bytes.length - 1))).toThrowError(expect.objectContaining({ code: "bad_length" }));
      }
    });
  }
  it("empty is bad_length, unknown op is unknown_command whatever its length", () => {
    expect(() => decodeCommand(new Uint8Array(0))).toThrowError(expect.objectContaining({ code: "bad_length", offset: 0 }));
    expect(() => decodeCommand(Uint8Array.from([0]))).toThrowError(expect.objectContaining({ code: "unknown_command", offset: 0 }));
    expect(() => decodeCommand(Uint8Array.from([7, 1, 2, 3]))).toThrow(/op must be one of 0x01, .*0x06, 0x10, 0x11, 0x12, 0x13, got 0x07/);
  });
  it("encoder refuses out-of-range fields", () => {
    expect(() => encodeCommand({ op: "resend", capture_id: 1, from_seq: -1, to_seq: 2 })).toThrowError(
      expect.objectContaining({ code: "value_out_of_range" }),
    );
    expect(() => encodeCommand({ op: "set_time", unix_ms: -1n })).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
});
