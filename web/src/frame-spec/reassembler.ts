/**
 * Live reassembly of `data` notifications in the browser (SPEC §3, §5).
 *
 * Feed every notification value to `push`; it tells new ones from exact duplicates (dropped)
 * and conflicting duplicates (same seq, different bytes: the first copy is kept, the new one
 * dropped and counted). `missingRanges()` gives what to ask for with RESEND; the state
 * survives a reconnection, so resumed or resent notifications are simply pushed again.
 * `toCaptureLog()` writes the log (arrival order, each seq once), which `decodeCaptureLog`
 * then checks in full: the reassembler only tracks progress, it is not the integrity check.
 */

import { FrameError } from "./errors.js";
import { canonicalStreamBytes, readHeaderBody } from "./frame-codec.js";
import { decodeCaptureLog } from "./capture-log.js";
import {
  FRAME_HEADER_BYTES,
  FRAME_TYPE,
  SESSION_HEADER_BODY_BYTES,
  SESSION_HEADER_V2_BODY_BYTES,
  SPEC_VERSION,
  SPEC_VERSION_HIGHG,
  TRANSPORT,
} from "./gatt.js";
import type { Session, SessionHeader } from "./types.js";

export type PushResult =
  /** First copy of this seq; stored. */
  | { kind: "new"; seq: number }
  /** Byte-identical to the stored copy; dropped (resends after a reconnection look like this). */
  | { kind: "duplicate"; seq: number }
  /** Same seq, different bytes; the stored first copy is kept, this one dropped. */
  | { kind: "conflict"; seq: number }
  /** Not a notification of this spec (length outside 3..244); dropped. */
  | { kind: "invalid"; error: FrameError };

export interface ReassemblerProgress {
  /** Notification bytes stored (seq + chunk, each seq once). */
  bytesReceived: number;
  notificationsReceived: number;
  /** Raw samples in the contiguous prefix decoded so far. */
  samplesDecoded: number;
  /** The header's sample_count, once the header has arrived. */
  sampleCount: number | null;
  /** Notifications the device's canonical encoder sends for this header, once known. */
  expectedNotifications: number | null;
}

export class Reassembler {
  // Not readonly: reset() replaces every field with a fresh instance's.
  private bySeq = new Map<number, Uint8Array>();
  private arrival: Uint8Array[] = [];
  private highest = -1;
  /** Seqs 0 .. contiguous-1 are all present. */
  private contiguous = 0;
  private stream = new Uint8Array(4096);
  private streamLength = 0;
  private parsePos = 0;
  private parsing = true;
  private _header: SessionHeader | null = null;
  private _samplesDecoded = 0;
  private _endReached = false;
  private _bytesReceived = 0;
  private _duplicates = 0;
  private _conflicts: number[] = [];

  /** One `data` notification value (Web Bluetooth hands a DataView: pass it as is). */
  push(input: Uint8Array | DataView): PushResult {
    const notification =
      input instanceof Uint8Array ? input : new Uint8Array(input.buffer, input.byteOffset, input.byteLength);
    const length = notification.length;
    if (length < TRANSPORT.recordLengthMin || length > TRANSPORT.recordLengthMax) {
      return {
        kind: "invalid",
        error: new FrameError(
          "bad_length",
          0,
          `notification must be ${TRANSPORT.recordLengthMin}..${TRANSPORT.recordLengthMax} bytes, got ${length}`,
        ),
      };
    }
    const seq = notification[0]! | (notification[1]! << 8);
    const stored = this.bySeq.get(seq);
    if (stored !== undefined) {
      if (stored.length === length && stored.every((b, k) => b === notification[k])) {
        this._duplicates++;
        return { kind: "duplicate", seq };
      }
      this._conflicts.push(seq);
      return { kind: "conflict", seq };
    }
    // Copy: Web Bluetooth may reuse the DataView's buffer for the next notification.
    const value = notification.slice();
    this.bySeq.set(seq, value);
    this.arrival.push(value);
    this._bytesReceived += length;
    if (seq > this.highest) this.highest = seq;
    while (this.bySeq.has(this.contiguous)) {
      this.append(this.bySeq.get(this.contiguous)!.subarray(2));
      this.contiguous++;
    }
    this.parse();
    return { kind: "new", seq };
  }

  /** Seqs below the highest one seen that have not arrived, ascending. */
  missingSeqs(): number[] {
    const out: number[] = [];
    for (let s = this.contiguous; s < this.highest; s++) if (!this.bySeq.has(s)) out.push(s);
    return out;
  }

  /**
   * Missing seqs as inclusive [from, to] ranges for RESEND, including the tail after the
   * highest seq seen while SessionEnd has not arrived (to = 0xFFFF, "up to the last").
   */
  missingRanges(): Array<[number, number]> {
    const ranges: Array<[number, number]> = [];
    for (const s of this.missingSeqs()) {
      const last = ranges[ranges.length - 1];
      if (last !== undefined && last[1] === s - 1) last[1] = s;
      else ranges.push([s, s]);
    }
    if (!this._endReached) ranges.push([this.highest + 1, 0xffff]);
    return ranges;
  }

  /** SessionEnd has arrived and every seq up to the highest seen is present. */
  isComplete(): boolean {
    return this._endReached && this.contiguous === this.highest + 1;
  }

  get header(): SessionHeader | null {
    return this._header;
  }
  get bytesReceived(): number {
    return this._bytesReceived;
  }
  get samplesDecoded(): number {
    return this._samplesDecoded;
  }
  get sampleCount(): number | null {
    return this._header?.sample_count ?? null;
  }
  /** Exact duplicates dropped so far. */
  get duplicates(): number {
    return this._duplicates;
  }
  /** Seqs of conflicting duplicates seen (dropped), in arrival order. */
  get conflicts(): readonly number[] {
    return this._conflicts;
  }

  progress(): ReassemblerProgress {
    const first = this.bySeq.get(0);
    const h = this._header;
    return {
      bytesReceived: this._bytesReceived,
      notificationsReceived: this.bySeq.size,
      samplesDecoded: this._samplesDecoded,
      sampleCount: h?.sample_count ?? null,
      expectedNotifications:
        h !== null && first !== undefined ? Math.ceil(canonicalStreamBytes(h) / (first.length - 2)) : null,
    };
  }

  /** The capture log: u16 LE length + value per notification, arrival order, each seq once. */
  toCaptureLog(): Uint8Array {
    let size = 0;
    for (const v of this.arrival) size += 2 + v.length;
    const out = new Uint8Array(size);
    let o = 0;
    for (const v of this.arrival) {
      out[o] = v.length & 0xff;
      out[o + 1] = v.length >> 8;
      out.set(v, o + 2);
      o += 2 + v.length;
    }
    return out;
  }

  /** decodeCaptureLog(toCaptureLog()): the full check; throws FrameError. */
  decode(): Session {
    return decodeCaptureLog(this.toCaptureLog());
  }

  /** Forget everything (a restarted transfer, e.g. after RESEND answered mtu_changed). */
  reset(): void {
    Object.assign(this, new Reassembler());
  }

  private append(chunk: Uint8Array): void {
    if (this.streamLength + chunk.length > this.stream.length) {
      const next = new Uint8Array(Math.max(this.stream.length * 2, this.streamLength + chunk.length));
      next.set(this.stream.subarray(0, this.streamLength));
      this.stream = next;
    }
    this.stream.set(chunk, this.streamLength);
    this.streamLength += chunk.length;
  }

  /** Walks complete frames of the contiguous prefix for progress; stops at anything odd. */
  private parse(): void {
    const s = this.stream;
    while (this.parsing && this.streamLength - this.parsePos >= FRAME_HEADER_BYTES) {
      const p = this.parsePos;
      const type = s[p]!;
      const len = s[p + 1]! | (s[p + 2]! << 8);
      const body = p + FRAME_HEADER_BYTES;
      if (body + len > this.streamLength) return;
      if (type === FRAME_TYPE.sessionHeader && p === 0) {
        const h =
          (len === SESSION_HEADER_BODY_BYTES && s[body] === SPEC_VERSION) ||
          (len === SESSION_HEADER_V2_BODY_BYTES && s[body] === SPEC_VERSION_HIGHG)
            ? readHeaderBody(s.subarray(body, body + len))
            : "bad header";
        if (typeof h === "string") this.parsing = false;
        else this._header = h;
      } else if (type === FRAME_TYPE.rawSamples && this._header !== null && len >= 5) {
        this._samplesDecoded += s[body + 4]!;
      } else if ((type === FRAME_TYPE.trajectory || type === FRAME_TYPE.highGSamples) && this._header !== null) {
        // High-g and trajectory frames follow the raw samples; progress counts raw samples only.
      } else if (type === FRAME_TYPE.sessionEnd && this._header !== null) {
        this._endReached = true;
        this.parsing = false;
      } else {
        this.parsing = false;
      }
      this.parsePos = body + len;
    }
  }
}
