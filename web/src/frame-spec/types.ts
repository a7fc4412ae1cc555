/**
 * The decoded forms. Field names are the canonical JSON keys of SPEC §9, so a decoded value
 * serialises with `canonicalJson` unchanged. Integers are `number` except u64 fields, which
 * are `bigint` because they can exceed 2^53.
 */

import type { CommandResult, DeviceMode, DeviceState, HighGPartName, SensorModelName, StatusHighG, StatusImu } from "./gatt.js";

/** The high-g add-on named by a spec_version 2 header (SPEC 4.5). */
export interface HighGHeader {
  part: HighGPartName;
  per_frame: number;
  range_g: number;
  /** nano-g per LSB. */
  scale_ng: number;
  odr_mhz: number;
  sample_count: number;
  /** Row-major 3x3, 1e-6 units: v_imu = R v_highg. */
  rotation_ppm: number[];
}

/** The add-on's samples: [hx, hy, hz] counts, and per HighGSamples frame its first sample's time (us after raw sample 0). */
export interface HighGData {
  frame_t_us: number[];
  samples: number[][];
}

export interface Calibration {
  /** Which calibration was in effect; 0 = none. */
  id: number;
  /** 3 × i16 counts, subtracted before scaling. */
  accel_bias: number[];
  /** 3 × i32; gain = 1 + ppm/1e6. */
  accel_gain_ppm: number[];
  gyro_bias: number[];
  gyro_gain_ppm: number[];
  /** 3 × i16 counts. */
  mag_hard_iron: number[];
  /** 9 × i32, row-major 3×3 soft-iron matrix in 1e-6 units (identity = 1000000 on the diagonal). */
  mag_soft_iron_ppm: number[];
}

export interface SessionHeader {
  spec_version: number;
  sensor_model: SensorModelName;
  /** BLE address in transmitted byte order, 12 lowercase hex digits. */
  device_id: string;
  /** "major.minor.patch". */
  firmware: string;
  /** flags bit 0: samples carry mx, my, mz. */
  has_mag: boolean;
  capture_id: number;
  sample_count: number;
  /** Output data rate in milli-hertz (476 Hz = 476000). */
  odr_mhz: number;
  accel_range_g: number;
  gyro_range_dps: number;
  mag_range_uT: number;
  /** nano-g per LSB. */
  accel_scale_ng: number;
  /** micro-degrees/s per LSB. */
  gyro_scale_udps: number;
  /** pico-tesla per LSB. */
  mag_scale_pT: number;
  /** Wall clock of the first sample, ms since 1970 (0n = unknown). u64, hence bigint. */
  start_unix_ms: bigint;
  start_uptime_ms: number;
  raw_per_frame: number;
  traj_per_frame: number;
  /** Trajectory sample i is raw sample i*traj_stride; 0 = no trajectory. */
  traj_stride: number;
  calibration: Calibration;
  /** Present exactly when spec_version is 2. */
  highg?: HighGHeader;
  /** Decoded headers only, not canonical: flags bit 1, a Signature frame follows (SPEC §13). */
  signed?: true;
  /** flags bit 2 (SPEC §4.1): the samples are in measured (forward) time order, but the
   * reconstruction anchors at the still that closes the window and runs backwards (a detected
   * window with no still before the wind-up). Canonical key `end_anchored`, present only when set. */
  end_anchored?: true;
}

export interface SessionEnd {
  crc32: number;
  raw_count: number;
  traj_count: number;
}

export interface Transport {
  chunk_bytes: number;
  notifications: number;
}

/**
 * [dt_us, ax, ay, az, gx, gy, gz] or, with the magnetometer, [..., mx, my, mz];
 * sensor counts in the sensor frame.
 */
export type RawSample = number[];
/** [x_mm, y_mm, z_mm, vx_mmps, vy_mmps, vz_mmps, speed_mmps]. */
export type TrajectorySample = number[];

import type { Signature } from "./signature.js";

export interface Session {
  header: SessionHeader;
  raw: RawSample[];
  trajectory: TrajectorySample[];
  end: SessionEnd;
  transport: Transport;
  /** Present exactly when the header has `highg`. */
  highg?: HighGData;
  /** Signed captures (SPEC §13): present exactly when the header's flags bit 1 is set. */
  signature?: Signature;
  /** Decoded sessions only, not canonical: the stream bytes the signature's HMAC covers. */
  signedMessage?: Uint8Array;
}

/** A decoded legacy (thesis device) capture log; values in hundredths, as sent. */
export interface LegacySession {
  /** [x_cm, y_cm, z_cm, speed_cmps] per notification. */
  legacy: number[][];
  transport: { notifications: number };
}

export interface Status {
  status_version: number;
  state: DeviceState;
  /** 255 = unknown. */
  battery_pct: number;
  firmware: string;
  /** Negotiated ATT MTU (23 when unknown). */
  mtu: number;
  captures_held: number;
  /** 0xFFFF = none. */
  oldest_capture_id: number;
  last_result: CommandResult;
  /** Peak speed of the newest capture, cm/s (0xFFFF = none). */
  last_peak_speed_cmps: number;
  /** Version 2 only (absent in version 1): the IMU found at boot. */
  imu?: StatusImu;
  /** Version 2 only: the high-g add-on found at boot ("none" when absent). */
  highg?: StatusHighG;
  /** Version 2 only: free heap after BLE.begin(), bytes; 0 = not measured, 65535 = that or more. */
  free_heap_bytes?: number;
  /** Version 3 only: "button" (captures on the button / start_capture) or "continuous" (throws detected). */
  mode?: DeviceMode;
  /** Version 3 only: how many throws the flash vault can hold (captures_held counts those held). */
  vault_capacity?: number;
  /** Version 3 only: the vault is full (new throws are not kept) / the flash failed. */
  vault_full?: boolean;
  vault_storage_error?: boolean;
}

/** One held throw, as the `throws` characteristic notifies it (SPEC §7.1). */
export interface ThrowSummary {
  summary_version: number;
  throw_id: number;
  /** false: taken with the button or start_capture. */
  detected: boolean;
  has_interval: boolean;
  /** 0 = the device's clock was never set. */
  release_unix_ms: bigint;
  /** cm/s, 0xFFFF = none. */
  peak_speed_cmps: number;
  peak_speed_low_cmps: number;
  peak_speed_high_cmps: number;
  sample_count: number;
}

export type Command =
  | { op: "start_capture" }
  | { op: "start_transfer"; capture_id: number }
  | { op: "resend"; capture_id: number; from_seq: number; to_seq: number }
  | { op: "ack"; capture_id: number; crc32: number }
  | { op: "set_time"; unix_ms: bigint }
  | { op: "abort" }
  | { op: "set_mode"; mode: number }
  | { op: "delete_throw"; throw_id: number }
  | { op: "list_held" }
  // signed captures (SPEC §13)
  | { op: "set_secret"; key_id: number; secret: string };
