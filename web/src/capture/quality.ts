// What the phone can say about a capture before the server has processed it, in plain words.
// (After the upload the server's flags, with its own messages, replace these.)
import { calibrate, type Session } from "../frame-spec";
import { clippedSamples, gyroOverRange } from "./saturation";

export interface QualityNote {
  code: "accel_clipped" | "gyro_over_range" | "timing_gaps" | "capture_too_short" | "no_device_trajectory";
  message: string;
}

const MIN_CAPTURE_S = 1;

/** Duration in ms of the samples where any axis is flagged (SPEC 4.6: each sample's own dt,
 * the first one a nominal period). */
function flaggedMs(session: Session, axes: boolean[][]): number {
  const nominal_us = 1e9 / session.header.odr_mhz;
  let us = 0;
  session.raw.forEach((s, k) => {
    if (axes.some((mask) => mask[k])) us += s[0]! > 0 ? s[0]! : nominal_us;
  });
  return us / 1000;
}

export function qualityNotes(session: Session): QualityNote[] {
  const notes: QualityNote[] = [];
  const samples = calibrate(session);
  const accel_ms = flaggedMs(session, samples.accel_g.map((a) => clippedSamples(a, session.header.accel_range_g)));
  if (accel_ms > 0) {
    notes.push({ code: "accel_clipped", message: `accelerometer clipped for ${Math.round(accel_ms)} ms — the device's speed there is too low; the server reconstructs it` });
  }
  const gyro_ms = flaggedMs(session, samples.gyro_dps.map((w) => gyroOverRange(w, session.header.gyro_range_dps)));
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
