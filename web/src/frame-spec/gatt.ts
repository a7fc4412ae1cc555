/**
 * Every UUID and protocol constant of frame spec v1 in one table (SPEC §2, §3, §8).
 * gatt.test.ts checks each value against shared/frame_spec/spec.json so they cannot drift.
 */

export const GATT = {
  /** MOLADIS primary service; the browser filters requestDevice by it. */
  service: "4d4f4c41-0001-4a8e-9c1b-2f5d3e7a6b10",
  /** notify: notifications of the session stream (SPEC §3). */
  data: "4d4f4c41-0002-4a8e-9c1b-2f5d3e7a6b10",
  /** write with response: control commands (SPEC §6). */
  control: "4d4f4c41-0003-4a8e-9c1b-2f5d3e7a6b10",
  /** read, notify: 14-byte device status (SPEC §7). */
  status: "4d4f4c41-0004-4a8e-9c1b-2f5d3e7a6b10",
  /** Standard Device Information service and its characteristics. */
  deviceInformation: 0x180a,
  manufacturerName: 0x2a29,
  modelNumber: 0x2a24,
  firmwareRevision: 0x2a26,
  /** Standard Battery service; Battery Level is a u8 percent. */
  battery: 0x180f,
  batteryLevel: 0x2a19,
  /** Advertised local name prefix; followed by the last two device-id bytes in hex. */
  namePrefix: "MOLADIS-",
} as const;

/** The thesis device (SPEC §8). */
export const LEGACY_GATT = {
  service: "1a3ac132-31ed-758c-bc52-54a61958ef82",
  characteristic: "1a3ac132-31ed-758c-bc52-54a61958ef83",
  name: "Arduino",
} as const;

export const SPEC_VERSION = 1;
/** A header with the high-g add-on's block (SPEC 4.5); written only when the add-on is present. */
export const SPEC_VERSION_HIGHG = 2;
/** What encoders write (SPEC §7); decoders also accept version 1 (14 bytes). */
export const STATUS_VERSION = 2;

export const TRANSPORT = {
  minMtu: 23,
  maxMtu: 247,
  /** ATT notification overhead: a value is at most MTU - 3 bytes. */
  attOverheadBytes: 3,
  /** The u16 seq in front of every chunk. */
  notificationHeaderBytes: 2,
  /** Capture-log record (notification value) length limits. */
  recordLengthMin: 3,
  recordLengthMax: 244,
} as const;

/** chunk_bytes for a negotiated MTU (SPEC §3): 18 at MTU 23, 242 at MTU 247 and above. */
export function chunkBytesForMtu(mtu: number): number {
  const effective = Math.min(Math.max(mtu, TRANSPORT.minMtu), TRANSPORT.maxMtu);
  return effective - TRANSPORT.attOverheadBytes - TRANSPORT.notificationHeaderBytes;
}

export const FRAME_HEADER_BYTES = 3;

export const FRAME_TYPE = {
  sessionHeader: 0x01,
  rawSamples: 0x02,
  trajectory: 0x03,
  sessionEnd: 0x04,
  /** Only in a spec_version 2 session. */
  highGSamples: 0x05,
} as const;

export const SESSION_HEADER_BODY_BYTES = 138;
export const SESSION_HEADER_V2_BODY_BYTES = 190;
export const HIGHG_PREFIX_BYTES = 9;
export const HIGHG_SAMPLE_BYTES = 6;
export const HIGHG_PARTS = { ADXL375: 1, H3LIS331DL: 2 } as const;
export type HighGPartName = keyof typeof HIGHG_PARTS;
export const SESSION_END_BODY_BYTES = 12;
export const SAMPLES_PREFIX_BYTES = 5;
export const RAW_SAMPLE_BYTES = 14;
export const RAW_SAMPLE_BYTES_WITH_MAG = 20;
export const TRAJECTORY_SAMPLE_BYTES = 14;
export const FLAG_HAS_MAG = 0x01;

/** sensor_model byte values (SPEC §4.1); the canonical JSON carries the name. */
export const SENSOR_MODELS = {
  LSM9DS1: 1,
  BMI270_BMM150: 2,
  LSM6DSO32: 3,
  HIGH_G: 4,
} as const;
export type SensorModelName = keyof typeof SENSOR_MODELS;

export interface SensorScales {
  /** configured range in g -> nano-g per LSB */
  accel_scale_ng: Readonly<Record<number, number>>;
  /** configured range in °/s -> micro-°/s per LSB */
  gyro_scale_udps: Readonly<Record<number, number>>;
  /** 0 without a magnetometer */
  mag_range_uT: number;
  /** pico-tesla per LSB, 0 without a magnetometer */
  mag_scale_pT: number;
}

/**
 * Scale factors an encoder writes for each model (SPEC §4.1 table). Decoders never use these:
 * they take whatever the header says.
 */
export const SENSOR_SCALES: Readonly<Record<SensorModelName, SensorScales>> = {
  LSM9DS1: {
    accel_scale_ng: { 2: 61000, 4: 122000, 8: 244000, 16: 732000 },
    gyro_scale_udps: { 245: 8750, 500: 17500, 2000: 70000 },
    mag_range_uT: 400,
    mag_scale_pT: 14000,
  },
  BMI270_BMM150: {
    accel_scale_ng: { 2: 61035, 4: 122070, 8: 244141, 16: 488281 },
    gyro_scale_udps: { 125: 3815, 250: 7622, 500: 15244, 1000: 30488, 2000: 60976 },
    mag_range_uT: 1300,
    mag_scale_pT: 312500,
  },
  LSM6DSO32: {
    accel_scale_ng: { 4: 122000, 8: 244000, 16: 488000, 32: 976000 },
    gyro_scale_udps: { 125: 4375, 250: 8750, 500: 17500, 1000: 35000, 2000: 70000 },
    mag_range_uT: 0,
    mag_scale_pT: 0,
  },
  HIGH_G: {
    accel_scale_ng: { 200: 49000000 },
    gyro_scale_udps: { 2000: 70000 },
    mag_range_uT: 0,
    mag_scale_pT: 0,
  },
};

export const COMMAND_OPS = {
  start_capture: 0x01,
  start_transfer: 0x02,
  resend: 0x03,
  ack: 0x04,
  set_time: 0x05,
  abort: 0x06,
  // --- signed captures (SPEC §13; spec.json "signed_captures") ---
  set_secret: 0x10,
  // --- end signed captures ---
} as const;
export type CommandName = keyof typeof COMMAND_OPS;

/** Bytes after the op byte, per command (SPEC §6). */
export const COMMAND_BODY_BYTES: Record<CommandName, number> = {
  start_capture: 0,
  start_transfer: 2,
  resend: 6,
  ack: 6,
  set_time: 8,
  abort: 0,
  set_secret: 36, // signed captures: u32 key_id + 32-byte secret
};

/** capture_id 0xFFFF in start_transfer: the oldest capture held. */
export const OLDEST_CAPTURE = 0xffff;
/** to_seq 0xFFFF in resend: up to the last notification. */
export const LAST_SEQ = 0xffff;

export const STATUS_BYTES = 18;
/** Value length of each status_version (SPEC §7). */
export const STATUS_BYTES_BY_VERSION: Readonly<Record<number, number>> = { 1: 14, 2: 18 };
/** status.imu names by value (version 2): the IMU found at boot. */
export const STATUS_IMUS = ["unknown", "LSM9DS1", "BMI270_BMM150"] as const;
export type StatusImu = (typeof STATUS_IMUS)[number];
/** status.highg names by value (version 2): the high-g add-on found at boot. */
export const STATUS_HIGHG = ["none", "ADXL375", "H3LIS331DL"] as const;
export type StatusHighG = (typeof STATUS_HIGHG)[number];
/** free_heap_bytes 0: not measured; 65535 means 65535 bytes or more. */
export const FREE_HEAP_UNKNOWN = 0;
/** status.state names by value (SPEC §7). */
export const DEVICE_STATES = [
  "idle",
  "stabilising",
  "capturing",
  "processing",
  "ready",
  "transferring",
  "acknowledged",
  "error",
] as const;
export type DeviceState = (typeof DEVICE_STATES)[number];

/** status.last_result names by value (SPEC §7). */
export const COMMAND_RESULTS = [
  "ok",
  "unknown_command",
  "bad_length",
  "no_such_capture",
  "busy",
  "mtu_changed",
  "crc_mismatch",
  "bad_range",
] as const;
export type CommandResult = (typeof COMMAND_RESULTS)[number];

export const LEGACY_FRAME_BYTES = 20;
export const LEGACY_FIELD_CHARS = 5;
