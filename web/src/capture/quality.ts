// What the phone can say about a capture before the server has processed it, in plain words.
// (After the upload the server's flags, with its own messages, replace these.)
import type { Session } from "../frame-spec";

export interface QualityNote {
  code: "accel_clipped" | "gyro_over_range" | "timing_gaps" | "capture_too_short" | "no_device_trajectory";
  message: string;
}

const I16_LIMIT = 32767; // a count at ±full scale means the sensor saturated
const MIN_CAPTURE_S = 1;

/** A sensor clips at its real limit, which can sit below the int16 range (the LSM9DS1 at ±16 g
 * stops near 20 g, 27322 counts): an axis is clipped where it holds its largest magnitude for
 * several samples, or reaches the int16 end. */
const MIN_RAIL_SAMPLES = 3;
const MIN_RAIL_FRACTION = 0.5;

function railOf(session: Session, column: number): number | null {
  let max = 0;
  for (const s of session.raw) max = Math.max(max, Math.abs(s[column]!));
  if (max >= I16_LIMIT) return max;
  if (max < MIN_RAIL_FRACTION * I16_LIMIT) return null;
  let atMax = 0;
  for (const s of session.raw) if (Math.abs(s[column]!) === max) atMax++;
  return atMax >= MIN_RAIL_SAMPLES ? max : null;
}

/** Duration in ms of the samples where any of the three axes `from..from+2` is clipped. */
function saturatedMs(session: Session, from: number): number {
  const rails = [from, from + 1, from + 2].map((c) => [c, railOf(session, c)] as const).filter(([, r]) => r !== null);
  if (rails.length === 0) return 0;
  const nominal_us = 1e9 / session.header.odr_mhz;
  let us = 0;
  for (const s of session.raw) {
    if (rails.some(([c, rail]) => Math.abs(s[c]!) >= rail!)) us += s[0]! > 0 ? s[0]! : nominal_us;
  }
  return us / 1000;
}

export function qualityNotes(session: Session): QualityNote[] {
  const notes: QualityNote[] = [];
  const accel_ms = saturatedMs(session, 1);
  if (accel_ms > 0) {
    notes.push({ code: "accel_clipped", message: `accelerometer clipped for ${Math.round(accel_ms)} ms — the device's speed there is too low; the server reconstructs it` });
  }
  const gyro_ms = saturatedMs(session, 4);
  if (gyro_ms > 0) {
    notes.push({ code: "gyro_over_range", message: `gyroscope went over range for ${Math.round(gyro_ms)} ms — orientation and speed are unreliable` });
  }
  const nominal_us = 1e9 / session.header.odr_mhz;
  let gaps = 0;
  let longest_us = 0;
  let total_us = 0;
  for (const s of session.raw.slice(1)) {
    total_us += s[0]!;
    if (s[0]! > 2 * nominal_us) {
      gaps++;
      longest_us = Math.max(longest_us, s[0]!);
    }
  }
  if (gaps > 0) {
    notes.push({ code: "timing_gaps", message: `${gaps} ${gaps === 1 ? "gap" : "gaps"} in the sensor timing (longest ${(longest_us / 1000).toFixed(1)} ms) — samples were missed on the device` });
  }
  if (total_us / 1e6 < MIN_CAPTURE_S) {
    notes.push({ code: "capture_too_short", message: `capture is only ${(total_us / 1e6).toFixed(2)} s long — too short to analyse` });
  }
  if (session.trajectory.length === 0) {
    notes.push({ code: "no_device_trajectory", message: "the device sent no trajectory — the path appears once the server has processed the throw" });
  }
  return notes;
}
