import { describe, expect, it } from "vitest";

import { encodeCaptureLog } from "./capture-log.js";
import { Reassembler } from "./reassembler.js";
import { makeSession, recordsOf, rng } from "./test-support.js";

const session = makeSession({ sampleCount: 40, hasMag: true, rawPerFrame: 8, trajStride: 4 });
const log = encodeCaptureLog(session, 18);
const notes = recordsOf(log);

function feed(r: Reassembler, seqs: number[]): void {
  for (const s of seqs) r.push(notes[s]!);
}

describe("Reassembler", () => {
  it("in-order transfer: complete, log byte-identical, progress counts samples", () => {
    const r = new Reassembler();
    expect(r.isComplete()).toBe(false);
    expect(r.sampleCount).toBeNull();
    feed(r, notes.map((_, k) => k).slice(0, 20));
    expect(r.sampleCount).toBe(40);
    expect(r.samplesDecoded).toBeGreaterThan(0);
    expect(r.samplesDecoded).toBeLessThan(40);
    feed(r, notes.map((_, k) => k).slice(20));
    expect(r.isComplete()).toBe(true);
    expect(r.samplesDecoded).toBe(40);
    expect(r.bytesReceived).toBe(log.length - 2 * notes.length);
    expect(r.progress().expectedNotifications).toBe(notes.length);
    expect(r.toCaptureLog()).toEqual(log);
    expect(r.decode().raw).toEqual(session.raw);
    expect(r.missingRanges()).toEqual([]);
  });

  it("loss: reports the gap and the tail, completes after the resend", () => {
    const r = new Reassembler();
    const all = notes.map((_, k) => k);
    feed(r, all.filter((k) => k !== 3 && k !== 4 && k !== 9 && k < notes.length - 2));
    expect(r.missingSeqs()).toEqual([3, 4, 9]);
    expect(r.missingRanges()).toEqual([[3, 4], [9, 9], [notes.length - 2, 0xffff]]);
    expect(r.isComplete()).toBe(false);
    expect(r.samplesDecoded).toBeLessThan(40); // nothing after the gap at 3 is counted yet
    feed(r, [notes.length - 2, notes.length - 1]);
    expect(r.isComplete()).toBe(false);
    feed(r, [3, 4, 9]);
    expect(r.isComplete()).toBe(true);
    expect(r.samplesDecoded).toBe(40);
    // Resends appear where they arrived; the log still decodes to the same session.
    expect(recordsOf(r.toCaptureLog()).map((v) => v[0]! | (v[1]! << 8)).slice(-3)).toEqual([3, 4, 9]);
    expect(r.decode().raw).toEqual(session.raw);
  });

  it("exact duplicates are dropped, conflicting ones reported and not written", () => {
    const r = new Reassembler();
    expect(r.push(notes[0]!)).toEqual({ kind: "new", seq: 0 });
    expect(r.push(notes[0]!.slice())).toEqual({ kind: "duplicate", seq: 0 });
    const forged = notes[1]!.slice();
    forged[5]! ^= 0xff;
    expect(r.push(notes[1]!)).toEqual({ kind: "new", seq: 1 });
    expect(r.push(forged)).toEqual({ kind: "conflict", seq: 1 });
    expect(r.duplicates).toBe(1);
    expect(r.conflicts).toEqual([1]);
    feed(r, notes.map((_, k) => k).slice(2));
    expect(r.isComplete()).toBe(true);
    expect(r.toCaptureLog()).toEqual(log);
  });

  it("reorder: any arrival order completes and decodes to the same session", () => {
    const next = rng(42);
    const order = notes.map((_, k) => k).sort(() => next() - 0.5);
    const r = new Reassembler();
    feed(r, order);
    expect(r.isComplete()).toBe(true);
    const decoded = r.decode();
    expect(decoded.raw).toEqual(session.raw);
    expect(decoded.trajectory).toEqual(session.trajectory);
  });

  it("resume after reconnection: state kept, RESEND from the first missing seq completes it", () => {
    const r = new Reassembler();
    const half = Math.floor(notes.length / 2);
    feed(r, notes.map((_, k) => k).slice(0, half));
    // Link drops. After reconnecting the browser asks RESEND from the first missing seq;
    // the device resends a little overlap, which arrives as exact duplicates.
    const [from] = r.missingRanges()[0]!;
    expect(from).toBe(half);
    const resent = notes.map((_, k) => k).slice(half - 2);
    const kinds = resent.map((k) => r.push(notes[k]!).kind);
    expect(kinds.slice(0, 2)).toEqual(["duplicate", "duplicate"]);
    expect(kinds.slice(2).every((k) => k === "new")).toBe(true);
    expect(r.isComplete()).toBe(true);
    expect(r.toCaptureLog()).toEqual(log);
  });

  it("accepts the DataView Web Bluetooth delivers, copying it", () => {
    const r = new Reassembler();
    const buffer = new Uint8Array(64);
    buffer.set(notes[0]!, 10);
    const dv = new DataView(buffer.buffer, 10, notes[0]!.length);
    expect(r.push(dv)).toEqual({ kind: "new", seq: 0 });
    buffer.fill(0); // the browser may reuse the buffer
    expect(r.push(notes[0]!)).toEqual({ kind: "duplicate", seq: 0 });
  });

  it("refuses a value that cannot be a notification, without throwing", () => {
    const r = new Reassembler();
    const result = r.push(new Uint8Array(2));
    expect(result.kind).toBe("invalid");
    expect(result.kind === "invalid" && result.error.code).toBe("bad_length");
    expect(r.bytesReceived).toBe(0);
  });

  it("a corrupted stream never counts as decoded: decode() raises the log's error", () => {
    const r = new Reassembler();
    const bad = notes.map((v) => v.slice());
    bad[2]![7]! ^= 0x01;
    for (const v of bad) r.push(v);
    expect(() => r.decode()).toThrowError(expect.objectContaining({ code: "crc_mismatch" }));
  });

  it("reset() starts over for a restarted transfer", () => {
    const r = new Reassembler();
    feed(r, [0, 1, 2]);
    r.reset();
    expect(r.bytesReceived).toBe(0);
    expect(r.sampleCount).toBeNull();
    expect(r.push(notes[0]!)).toEqual({ kind: "new", seq: 0 });
  });
});
