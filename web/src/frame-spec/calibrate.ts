/**
 * Physical units from a decoded session (SPEC §4.1): raw counts -> g, °/s, µT with the
 * header's scale factors and calibration; device trajectory -> m, m/s. Time starts at 0 at
 * the first sample and adds each later sample's dt_us.
 */

import type { Session } from "./types.js";

export type Axes = [Float64Array, Float64Array, Float64Array];

export interface CalibratedSamples {
  /** Seconds since the first sample. */
  time_s: Float64Array;
  accel_g: Axes;
  gyro_dps: Axes;
  /** null without a magnetometer. */
  mag_uT: Axes | null;
}

export interface TrajectorySI {
  /** Seconds since the first raw sample (trajectory sample i is raw sample i*traj_stride). */
  time_s: Float64Array;
  position_m: Axes;
  velocity_mps: Axes;
  speed_mps: Float64Array;
}

function axes(n: number): Axes {
  return [new Float64Array(n), new Float64Array(n), new Float64Array(n)];
}

/** Seconds since the first sample, per raw sample. */
export function sampleTimes(session: Session): Float64Array {
  const n = session.raw.length;
  const time_s = new Float64Array(n);
  let us = 0;
  for (let i = 1; i < n; i++) {
    us += session.raw[i]![0]!;
    time_s[i] = us * 1e-6;
  }
  return time_s;
}

export function calibrate(session: Session): CalibratedSamples {
  const h = session.header;
  const c = h.calibration;
  const n = session.raw.length;
  const accel_g = axes(n);
  const gyro_dps = axes(n);
  const mag_uT = h.has_mag ? axes(n) : null;
  const accelPerCount = [0, 1, 2].map((k) => h.accel_scale_ng * 1e-9 * (1 + c.accel_gain_ppm[k]! * 1e-6));
  const gyroPerCount = [0, 1, 2].map((k) => h.gyro_scale_udps * 1e-6 * (1 + c.gyro_gain_ppm[k]! * 1e-6));
  const magPerCount = h.mag_scale_pT * 1e-6;
  const soft = c.mag_soft_iron_ppm.map((v) => v * 1e-6);
  for (let i = 0; i < n; i++) {
    const s = session.raw[i]!;
    for (let k = 0; k < 3; k++) {
      accel_g[k]![i] = (s[1 + k]! - c.accel_bias[k]!) * accelPerCount[k]!;
      gyro_dps[k]![i] = (s[4 + k]! - c.gyro_bias[k]!) * gyroPerCount[k]!;
    }
    if (mag_uT !== null) {
      const m = [0, 1, 2].map((k) => (s[7 + k]! - c.mag_hard_iron[k]!) * magPerCount);
      for (let r = 0; r < 3; r++) {
        mag_uT[r]![i] = soft[r * 3]! * m[0]! + soft[r * 3 + 1]! * m[1]! + soft[r * 3 + 2]! * m[2]!;
      }
    }
  }
  return { time_s: sampleTimes(session), accel_g, gyro_dps, mag_uT };
}

/** The device's trajectory in SI units, with each sample's time from the raw timing. */
export function trajectorySI(session: Session): TrajectorySI {
  const n = session.trajectory.length;
  const raw_time_s = sampleTimes(session);
  const time_s = new Float64Array(n);
  const position_m = axes(n);
  const velocity_mps = axes(n);
  const speed_mps = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    const t = session.trajectory[i]!;
    time_s[i] = raw_time_s[i * session.header.traj_stride] ?? Number.NaN;
    for (let k = 0; k < 3; k++) {
      position_m[k]![i] = t[k]! * 1e-3;
      velocity_mps[k]![i] = t[3 + k]! * 1e-3;
    }
    speed_mps[i] = t[6]! * 1e-3;
  }
  return { time_s, position_m, velocity_mps, speed_mps };
}
