/**
 * The thesis device (SPEC §8): 20 ASCII bytes per notification, four `dtostrf(v, 5, 2)`
 * fields (x, y, z in m, speed in m/s). Values are kept as integer hundredths, so nothing is
 * rounded, and anything dtostrf would not have written is refused.
 */

import { splitRecords } from "./capture-log.js";
import { FrameError } from "./errors.js";
import { LEGACY_FIELD_CHARS, LEGACY_FRAME_BYTES } from "./gatt.js";
import type { LegacySession } from "./types.js";

const FIELD = /^ *(-?)([0-9]+)\.([0-9]{2})$/;
const FIELD_NAMES = ["x_cm", "y_cm", "z_cm", "speed_cmps"] as const;

function printable(bytes: Uint8Array): string {
  return JSON.stringify(String.fromCharCode(...bytes));
}

/**
 * Decodes one 20-byte legacy notification to [x_cm, y_cm, z_cm, speed_cmps].
 * `logOffset` is where the value starts in a log, so errors point into the log.
 */
export function decodeLegacyFrame(value: Uint8Array, logOffset = 0): number[] {
  if (value.length !== LEGACY_FRAME_BYTES) {
    throw new FrameError("legacy_bad_length", logOffset, `legacy frame must be ${LEGACY_FRAME_BYTES} bytes, got ${value.length}`);
  }
  const out: number[] = [];
  for (let f = 0; f < 4; f++) {
    const bytes = value.subarray(f * LEGACY_FIELD_CHARS, (f + 1) * LEGACY_FIELD_CHARS);
    // latin1: one char per byte, so a non-ASCII byte can never look like a digit.
    const m = FIELD.exec(String.fromCharCode(...bytes));
    if (m === null) {
      throw new FrameError(
        "legacy_malformed",
        logOffset + f * LEGACY_FIELD_CHARS,
        `legacy field ${FIELD_NAMES[f]} must be 5 characters like " -1.23", got ${printable(bytes)}`,
      );
    }
    const hundredths = Number(m[2]) * 100 + Number(m[3]);
    out.push(m[1] === "-" && hundredths !== 0 ? -hundredths : hundredths);
  }
  return out;
}

/**
 * Decodes a legacy capture log (records as SPEC §5 with 20-byte values, no seq).
 * All records are framed first, then the fields are read, matching the order of SPEC §5.1.
 */
export function decodeLegacyLog(log: Uint8Array): LegacySession {
  const records = splitRecords(
    log,
    (L) => L === LEGACY_FRAME_BYTES,
    (L, o) => new FrameError("legacy_bad_length", o, `legacy record must be ${LEGACY_FRAME_BYTES} bytes, got ${L}`),
  );
  return {
    legacy: records.map((r) => decodeLegacyFrame(r.value, r.offset + 2)),
    transport: { notifications: records.length },
  };
}

/** Writes a legacy capture log; refuses a value dtostrf(v, 5, 2) could not fit in 5 characters. */
export function encodeLegacyLog(samples: number[][]): Uint8Array {
  const out = new Uint8Array(samples.length * (2 + LEGACY_FRAME_BYTES));
  samples.forEach((s, k) => {
    if (!Array.isArray(s) || s.length !== 4) {
      throw new FrameError("value_out_of_range", 0, `legacy[${k}]: expected [x_cm, y_cm, z_cm, speed_cmps]`);
    }
    const base = k * (2 + LEGACY_FRAME_BYTES);
    out[base] = LEGACY_FRAME_BYTES;
    s.forEach((v, f) => {
      const text =
        Number.isInteger(v) && v > -1000 && v < 10000
          ? ((v < 0 ? "-" : "") + `${Math.floor(Math.abs(v) / 100)}.${String(Math.abs(v) % 100).padStart(2, "0")}`).padStart(
              LEGACY_FIELD_CHARS,
              " ",
            )
          : "";
      if (text.length !== LEGACY_FIELD_CHARS) {
        throw new FrameError("value_out_of_range", 0, `legacy[${k}].${FIELD_NAMES[f]}: ${v} does not fit 5 characters`);
      }
      for (let c = 0; c < LEGACY_FIELD_CHARS; c++) out[base + 2 + f * LEGACY_FIELD_CHARS + c] = text.charCodeAt(c);
    });
  });
  return out;
}
