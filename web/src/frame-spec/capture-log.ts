/**
 * Capture logs (SPEC §5): each notification value prefixed by its u16 LE length, in arrival
 * order. `decodeCaptureLog` applies the normative checks of SPEC §5.1 in order and stops at
 * the first; error offsets are byte offsets in the log.
 */

import { ByteWriter, checkInt } from "./bytes.js";
import { FrameError } from "./errors.js";
import { decodeSessionStream, encodeSessionStream } from "./frame-codec.js";
import { TRANSPORT } from "./gatt.js";
import type { Signature } from "./signature.js";
import type { HighGData, RawSample, Session, SessionHeader, TrajectorySample } from "./types.js";

export interface LogRecord {
  /** Offset of the record's u16 length in the log. */
  offset: number;
  /** The notification value (seq + chunk, or a legacy 20-byte frame). */
  value: Uint8Array;
}

/**
 * Splits a log into records (SPEC §5.1 step 2 framing). `lengthOk` decides which lengths are
 * acceptable; a refused length raises `badLength` at the record. `check` runs on each record
 * before the next one is framed (the duplicate check is part of the same single pass).
 */
export function splitRecords(
  log: Uint8Array,
  lengthOk: (length: number) => boolean,
  badLength: (length: number, offset: number) => FrameError,
  check?: (record: LogRecord) => void,
): LogRecord[] {
  if (log.length === 0) throw new FrameError("empty_log", 0, "capture log is empty");
  const records: LogRecord[] = [];
  let o = 0;
  while (o < log.length) {
    if (log.length - o < 2) {
      throw new FrameError("truncated", o, `record length needs 2 bytes, ${log.length - o} left`);
    }
    const length = log[o]! | (log[o + 1]! << 8);
    if (!lengthOk(length)) throw badLength(length, o);
    if (o + 2 + length > log.length) {
      throw new FrameError("truncated", o, `record of ${length} bytes, only ${log.length - o - 2} left`);
    }
    const record = { offset: o, value: log.subarray(o + 2, o + 2 + length) };
    check?.(record);
    records.push(record);
    o += 2 + length;
  }
  return records;
}

function seqOf(r: LogRecord): number {
  return r.value[0]! | (r.value[1]! << 8);
}

function describeMissing(from: number, to: number): string {
  return from === to ? `notification ${from} missing` : `notifications ${from}-${to} missing`;
}

/** Decodes a MOLADIS capture log into a session, or throws the first FrameError (SPEC §5.1). */
export function decodeCaptureLog(log: Uint8Array): Session {
  const { recordLengthMin: minLen, recordLengthMax: maxLen } = TRANSPORT;
  const seen = new Map<number, LogRecord>();
  const records = splitRecords(
    log,
    (L) => L >= minLen && L <= maxLen,
    (L, o) => new FrameError("bad_length", o, `record length must be ${minLen}..${maxLen}, got ${L}`),
    (r) => {
      const seq = seqOf(r);
      const first = seen.get(seq);
      if (first !== undefined) {
        throw new FrameError("duplicate_sequence", r.offset, `seq ${seq} already arrived at byte ${first.offset}`);
      }
      seen.set(seq, r);
    },
  );

  const bySeq = [...records].sort((a, b) => seqOf(a) - seqOf(b));
  for (let k = 0; k < bySeq.length; k++) {
    const r = bySeq[k]!;
    const seq = seqOf(r);
    if (seq !== k) {
      // bySeq[k] is the record with the smallest seq above the first missing one (k).
      throw new FrameError("sequence_gap", r.offset, `capture log has a gap: ${describeMissing(k, seq - 1)}`);
    }
  }

  const chunkBytes = bySeq[0]!.value.length - 2;
  const last = bySeq.length - 1;
  for (let k = 1; k <= last; k++) {
    const r = bySeq[k]!;
    const chunk = r.value.length - 2;
    if (k < last ? chunk !== chunkBytes : chunk > chunkBytes) {
      throw new FrameError(
        "bad_length",
        r.offset,
        `seq ${k} carries ${chunk} chunk bytes, expected ${k < last ? "" : "at most "}${chunkBytes} (the chunk length of seq 0)`,
      );
    }
  }

  let streamLength = 0;
  for (const r of bySeq) streamLength += r.value.length - 2;
  const stream = new Uint8Array(streamLength);
  for (let k = 0; k < bySeq.length; k++) stream.set(bySeq[k]!.value.subarray(2), k * chunkBytes);
  const at = (p: number): number => {
    const k = Math.floor(p / chunkBytes);
    return bySeq[k]!.offset + 4 + (p - k * chunkBytes);
  };

  const decoded = decodeSessionStream(stream, at, log.length);
  return { ...decoded, transport: { chunk_bytes: chunkBytes, notifications: records.length } };
}

/**
 * Cuts a stream into notifications of `chunkBytes` (the last holds the rest), seq 0, 1, ...,
 * and writes them as a capture log.
 */
export function streamToCaptureLog(stream: Uint8Array, chunkBytes: number): Uint8Array {
  const maxChunk = TRANSPORT.recordLengthMax - TRANSPORT.notificationHeaderBytes;
  if (checkInt("chunk_bytes", "u16", chunkBytes) < 1 || chunkBytes > maxChunk) {
    throw new FrameError("value_out_of_range", 0, `chunk_bytes: expected 1..${maxChunk}, got ${chunkBytes}`);
  }
  const notifications = Math.ceil(stream.length / chunkBytes);
  if (notifications > 0x10000) {
    throw new FrameError("value_out_of_range", 0, `${notifications} notifications exceed the u16 seq (65536 at most); use a larger chunk_bytes`);
  }
  const w = new ByteWriter();
  for (let seq = 0; seq < notifications; seq++) {
    const chunk = stream.subarray(seq * chunkBytes, Math.min(stream.length, (seq + 1) * chunkBytes));
    w.put("u16", "record length", chunk.length + 2);
    w.put("u16", "seq", seq);
    w.putBytes(chunk);
  }
  return w.bytes();
}

/**
 * The canonical capture log of a session (SPEC §9). `chunkBytes` defaults to the session's
 * own `transport.chunk_bytes`, else 18 (MTU 23). SessionEnd counts and CRC are computed.
 */
export function encodeCaptureLog(
  session: { header: SessionHeader; raw: RawSample[]; trajectory: TrajectorySample[]; highg?: HighGData; signature?: Signature; transport?: { chunk_bytes: number } },
  chunkBytes?: number,
): Uint8Array {
  const chunk = chunkBytes ?? session.transport?.chunk_bytes ?? 18;
  return streamToCaptureLog(encodeSessionStream(session), chunk);
}
