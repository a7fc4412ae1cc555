import { describe, expect, it } from "vitest";

import { decodeCaptureLog, encodeCaptureLog } from "./capture-log.js";
import { encodeSessionStream } from "./frame-codec.js";
import { FrameError, type FrameErrorCode } from "./errors.js";
import { endFrame, frame, logOf, makeSession, notificationsOf, recordsOf } from "./test-support.js";

function expectError(log: Uint8Array, code: FrameErrorCode, offset: number): FrameError {
  let caught: unknown;
  try {
    decodeCaptureLog(log);
  } catch (e) {
    caught = e;
  }
  expect(caught).toBeInstanceOf(FrameError);
  const err = caught as FrameError;
  expect({ code: err.code, offset: err.offset }).toEqual({ code, offset });
  return err;
}

const CHUNK = 18;
/** Log offset of stream position p when every record carries CHUNK bytes (SPEC §5.1). */
const at = (p: number) => Math.floor(p / CHUNK) * (4 + CHUNK) + 4 + (p % CHUNK);
const logOfStream = (stream: number[]) => logOf(notificationsOf(Uint8Array.from(stream), CHUNK));

// A valid header body taken from the encoder, so each case below changes one thing.
const base = makeSession({ sampleCount: 3, hasMag: false, rawPerFrame: 2, trajStride: 0 });
const baseStream = Array.from(encodeSessionStream(base));
const headerBody = baseStream.slice(3, 3 + 138);
const headerFrame = frame(1, headerBody);
const rawSample = [1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6, 0, 7, 0]; // 14 bytes, no magnetometer
const raw = (first: number, count: number, samples = count) =>
  frame(2, [first, 0, 0, 0, count, ...Array.from({ length: samples }, () => rawSample).flat()]);
const header = (patch: (body: number[]) => void) => {
  const body = [...headerBody];
  patch(body);
  return frame(1, body);
};

describe("round trip of generated sessions", () => {
  const cases = [
    { name: "magnetometer, trajectory", opts: { sampleCount: 25, hasMag: true }, chunk: 18 },
    { name: "no magnetometer, no trajectory", opts: { sampleCount: 9, hasMag: false, trajStride: 0 }, chunk: 18 },
    { name: "one sample", opts: { sampleCount: 1, rawPerFrame: 1, trajPerFrame: 1, trajStride: 1 }, chunk: 1 },
    { name: "255 per frame at MTU 247", opts: { sampleCount: 600, rawPerFrame: 255, trajPerFrame: 255, trajStride: 1 }, chunk: 242 },
    { name: "stride 255", opts: { sampleCount: 300, trajStride: 255 }, chunk: 100 },
  ];
  for (const c of cases) {
    it(c.name, () => {
      const s = makeSession(c.opts);
      const log = encodeCaptureLog(s, c.chunk);
      const decoded = decodeCaptureLog(log);
      expect(decoded.header).toEqual(s.header);
      expect(decoded.raw).toEqual(s.raw);
      expect(decoded.trajectory).toEqual(s.trajectory);
      expect(decoded.end.raw_count).toBe(s.raw.length);
      expect(decoded.end.traj_count).toBe(s.trajectory.length);
      expect(decoded.transport).toEqual({ chunk_bytes: c.chunk, notifications: Math.ceil(log.length / (c.chunk + 4)) });
      expect(encodeCaptureLog(decoded)).toEqual(log);
    });
  }

  it("decodes notifications in any arrival order to the same session", () => {
    const log = encodeCaptureLog(makeSession({ sampleCount: 30 }), 18);
    const shuffled = recordsOf(log).reverse();
    const decoded = decodeCaptureLog(logOf(shuffled));
    expect(decoded.raw).toEqual(decodeCaptureLog(log).raw);
  });
});

describe("record framing (SPEC §5.1 steps 1-4)", () => {
  const good = recordsOf(encodeCaptureLog(base, CHUNK));
  const len = (k: number) => good.slice(0, k).reduce((n, v) => n + 2 + v.length, 0);

  it("empty input", () => expectError(new Uint8Array(0), "empty_log", 0));
  it("one byte left for a record length", () => expectError(Uint8Array.from([...logOf(good.slice(0, 1)), 7]), "truncated", len(1)));
  it("record length 2 is below 3", () => expectError(Uint8Array.from([2, 0, 0, 0]), "bad_length", 0));
  it("record length 245 is above 244", () => expectError(Uint8Array.from([245, 0, ...new Uint8Array(245)]), "bad_length", 0));
  it("record runs past the end", () => expectError(Uint8Array.from([5, 0, 0, 0, 1]), "truncated", 0));
  it("duplicate seq", () => {
    const log = logOf([good[0]!, good[1]!, good[1]!]);
    expectError(log, "duplicate_sequence", len(2));
  });
  it("duplicate is reported before a later record's truncation (one pass)", () => {
    const log = Uint8Array.from([...logOf([good[0]!, good[0]!]), 9, 0, 1]);
    expectError(log, "duplicate_sequence", len(1));
  });
  it("gap reports the record of the smallest seq above the first missing one", () => {
    const log = logOf([good[0]!, good[3]!, good[2]!]);
    const err = expectError(log, "sequence_gap", len(1) + 2 + good[3]!.length);
    expect(err.message).toContain("notification 1 missing");
  });
  it("missing seq 0 is a gap at seq 1", () => expectError(logOf([good[2]!, good[1]!]), "sequence_gap", len(1)));
  it("a short chunk that is not the last", () => {
    const short = good[1]!.slice(0, 10);
    expectError(logOf([good[0]!, short, good[2]!]), "bad_length", len(1));
  });
  it("a last chunk longer than seq 0's", () => {
    const first = good[0]!.slice(0, 12);
    expectError(logOf([first, good[1]!.slice(0, 14)]), "bad_length", 14);
  });
  it("chunk offenders are checked in seq order", () => {
    const bad2 = good[2]!.slice(0, 5);
    const bad1 = good[1]!.slice(0, 6);
    // seq 2 comes first in the log, but seq 1 is reported.
    expectError(logOf([good[0]!, bad2, bad1, good[3]!]), "bad_length", 2 + good[0]!.length + 2 + bad2.length);
  });
});

describe("frames (SPEC §5.1 step 5)", () => {
  const rawA = raw(0, 2);
  const rawB = raw(2, 1);
  const valid = [...headerFrame, ...rawA, ...rawB];
  const complete = (frames: number[]) => [...frames, ...endFrame(frames, 3, 0)];

  it("the hand-built stream is valid", () => {
    expect(decodeCaptureLog(logOfStream(complete(valid))).raw).toHaveLength(3);
  });
  it("fewer than 3 bytes for a frame header", () => expectError(logOfStream([...valid, 2, 1]), "truncated", at(valid.length)));
  it("frame body past the end", () => expectError(logOfStream([...valid, 2, 200, 0, 1]), "truncated", at(valid.length)));
  it("first frame not a header (even an unknown type)", () => expectError(logOfStream([9, 0, 0, ...valid]), "missing_header", at(0)));
  it("unknown frame type", () => expectError(logOfStream([...valid, 5, 0, 0]), "unknown_frame_type", at(valid.length)));
  it("second header", () => expectError(logOfStream([...valid, ...headerFrame]), "unexpected_frame", at(valid.length)));
  it("trajectory when traj_stride is 0", () => expectError(logOfStream([...valid, 3, 0, 0]), "unexpected_frame", at(valid.length)));
  it("raw after trajectory", () => {
    const h = header((b) => (b[54] = 2)); // traj_stride 2: two trajectory samples expected
    const traj = frame(3, [0, 0, 0, 0, 1, ...new Array(14).fill(0)]);
    expectError(logOfStream([...h, ...rawA, ...traj, ...rawB]), "unexpected_frame", at(h.length + rawA.length + traj.length));
  });
  it("empty header body", () => expectError(logOfStream([1, 0, 0]), "bad_length", at(0)));
  it("unknown version before the length check", () => {
    expectError(logOfStream([1, 1, 0, 3]), "unknown_version", at(0));
    expectError(logOfStream(header((b) => (b[0] = 0))), "unknown_version", at(0));
  });
  it("header of 137 bytes", () => expectError(logOfStream(frame(1, headerBody.slice(0, 137))), "bad_length", at(0)));
  const fields: Array<[string, (b: number[]) => void]> = [
    ["sensor_model 0", (b) => (b[1] = 0)],
    ["sensor_model 5", (b) => (b[1] = 5)],
    ["flags bit 3", (b) => (b[11] = 8)], // bit 1 is "signed" (SPEC §13), bit 2 "end-anchored" (§4.7)
    ["sample_count 0", (b) => b.splice(14, 4, 0, 0, 0, 0)],
    ["odr_mhz 0", (b) => b.splice(18, 4, 0, 0, 0, 0)],
    ["raw_per_frame 0", (b) => (b[52] = 0)],
    ["traj_per_frame 0", (b) => (b[53] = 0)],
    ["reserved 1", (b) => (b[55] = 1)],
  ];
  for (const [name, patch] of fields) {
    it(`header ${name}`, () => expectError(logOfStream([...header(patch), ...rawA]), "bad_field", at(0)));
  }
  const p = headerFrame.length;
  it("samples body under 5 bytes", () => expectError(logOfStream([...headerFrame, ...frame(2, [0, 0, 0, 0])]), "bad_length", at(p)));
  it("count 0", () => expectError(logOfStream([...headerFrame, ...raw(0, 0)]), "bad_field", at(p)));
  it("count above raw_per_frame", () => expectError(logOfStream([...headerFrame, ...raw(0, 3)]), "bad_field", at(p)));
  it("length not 5 + count * 14", () => expectError(logOfStream([...headerFrame, ...raw(0, 2, 1)]), "bad_length", at(p)));
  it("first_index not samples so far", () => expectError(logOfStream([...headerFrame, ...rawA, ...raw(1, 1)]), "sample_index_mismatch", at(p + rawA.length)));
  it("more samples than sample_count", () => expectError(logOfStream([...headerFrame, ...rawA, ...raw(2, 2)]), "count_mismatch", at(p + rawA.length)));
  const q = valid.length;
  it("SessionEnd body of 11", () => expectError(logOfStream([...valid, ...frame(4, new Array(11).fill(0))]), "bad_length", at(q)));
  it("CRC mismatch", () => {
    const s = complete(valid);
    s[s.length - 1]! ^= 0x01;
    expectError(logOfStream(s), "crc_mismatch", at(q));
  });
  it("raw_count differs from received", () => expectError(logOfStream([...headerFrame, ...rawA, ...endFrame([...headerFrame, ...rawA], 3, 0)]), "count_mismatch", at(p + rawA.length)));
  it("traj_count differs", () => expectError(logOfStream([...valid, ...endFrame(valid, 3, 1)]), "count_mismatch", at(q)));
  it("bytes after SessionEnd", () => expectError(logOfStream([...complete(valid), 0]), "trailing_data", at(q + 15)));
  it("no SessionEnd", () => {
    const log = logOfStream(valid);
    expectError(log, "incomplete", log.length);
  });
  it("errors name what was expected and what arrived", () => {
    const err = expectError(logOfStream(header((b) => (b[1] = 9))), "bad_field", at(0));
    expect(err.message).toMatch(/sensor_model: expected 1..4, got 9/);
  });
});

describe("encoder refusals", () => {
  it("a dt_us step above 65535", () => {
    const s = makeSession({ sampleCount: 2 });
    s.raw[1]![0] = 65536;
    expect(() => encodeCaptureLog(s)).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
  it("an i16 count out of range", () => {
    const s = makeSession({ sampleCount: 2 });
    s.raw[1]![3] = -32769;
    expect(() => encodeCaptureLog(s)).toThrow(/raw\[1\]\[3\]: expected an integer i16 in -32768..32767, got -32769/);
  });
  it("samples that disagree with sample_count", () => {
    const s = makeSession({ sampleCount: 2 });
    s.raw.pop();
    expect(() => encodeCaptureLog(s)).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
  it("chunk_bytes outside 1..242", () => {
    expect(() => encodeCaptureLog(makeSession(), 243)).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
    expect(() => encodeCaptureLog(makeSession(), 0)).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
  it("start_unix_ms beyond u64", () => {
    const s = makeSession();
    s.header.start_unix_ms = 1n << 64n;
    expect(() => encodeCaptureLog(s)).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
});
