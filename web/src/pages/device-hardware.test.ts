import { describe, expect, it } from "vitest";
import { decodeStatus } from "../frame-spec";
import { freeHeapWords, hardwareRows } from "./device-hardware";

/** A status value laid out byte by byte as SPEC §7 writes it, not through our encoder. */
function statusBytes(version: 1 | 2, imu = 0, highg = 0, freeHeap = 0): Uint8Array {
  const bytes = new Uint8Array(version === 1 ? 14 : 18);
  const dv = new DataView(bytes.buffer);
  dv.setUint8(0, version);
  dv.setUint8(1, 4); // ready
  dv.setUint8(2, 80); // battery %
  [2, 1, 0].forEach((v, i) => dv.setUint8(3 + i, v)); // firmware 2.1.0
  dv.setUint16(6, 247, true); // mtu
  dv.setUint8(8, 1); // captures held
  dv.setUint16(9, 12, true); // oldest capture id
  dv.setUint8(11, 0); // last result ok
  dv.setUint16(12, 2412, true); // peak cm/s
  if (version === 2) {
    dv.setUint8(14, imu);
    dv.setUint8(15, highg);
    dv.setUint16(16, freeHeap, true);
  }
  return bytes;
}

describe("device hardware rows", () => {
  it("a Rev2 board with an ADXL375 says so, with its free heap in small print", () => {
    const html = hardwareRows(decodeStatus(statusBytes(2, 2, 1, 28431)));
    expect(html).toContain(`<dd data-role="imu">BMI270 + BMM150</dd>`);
    expect(html).toContain(`<dd data-role="highg">high-g: ADXL375</dd>`);
    expect(html).toContain(`<small>free heap 28431 B at boot</small>`);
  });
  it("no add-on: no high-g row; H3LIS331DL named; saturated and unmeasured heap in words", () => {
    const lsm = hardwareRows(decodeStatus(statusBytes(2, 1, 0, 0)));
    expect(lsm).toContain(`<dd data-role="imu">LSM9DS1</dd>`);
    expect(lsm).not.toContain("high-g");
    expect(lsm).toContain("free heap not measured");
    expect(hardwareRows(decodeStatus(statusBytes(2, 0, 2, 0xffff)))).toContain("high-g: H3LIS331DL");
    expect(freeHeapWords(0xffff)).toBe("free heap ≥ 65535 B at boot");
    expect(hardwareRows(decodeStatus(statusBytes(2, 0, 0, 1)))).toContain(`<dd data-role="imu">not identified</dd>`);
  });
  it("a version-1 status (older firmware) adds no rows", () => {
    const v1 = decodeStatus(statusBytes(1));
    expect(v1.imu).toBeUndefined();
    expect(hardwareRows(v1)).toBe("");
  });
});
