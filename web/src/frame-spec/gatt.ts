/**
 * Every UUID and protocol constant of frame spec v1 in one table (SPEC §2, §3, §8).
 * gatt.test.ts checks each value against shared/frame_spec/spec.json so they cannot drift.
 * The spec's values come from spec-constants.ts, generated from spec.json.
 */

import * as S from "./spec-constants.js";

export const GATT = {
  /** MOLADIS primary service; the browser filters requestDevice by it. */
  service: S.GATT_UUIDS.service,
  /** notify: notifications of the session stream (SPEC §3). */
  data: S.GATT_UUIDS.data,
  /** write with response: control commands (SPEC §6). */
  control: S.GATT_UUIDS.control,
  /** read, notify: device status (SPEC §7). */
  status: S.GATT_UUIDS.status,
  /** read, notify: one 20-byte throw summary per notification (SPEC §7.1). */
  throws: S.GATT_UUIDS.throws,
  /** Standard Device Information service and its characteristics. */
  deviceInformation: S.GATT_SHORT.device_information,
  manufacturerName: 0x2a29,
  modelNumber: 0x2a24,
  firmwareRevision: 0x2a26,
  /** Standard Battery service; Battery Level is a u8 percent. */
  battery: S.GATT_SHORT.battery,
  batteryLevel: 0x2a19,
  /** Advertised local name prefix; followed by the last two device-id bytes in hex. */
  namePrefix: S.NAME_PREFIX,
} as const;

/** The thesis device (SPEC §8). */
export const LEGACY_GATT = {
  service: "1a3ac132-31ed-758c-bc52-54a61958ef82",
  characteristic: "1a3ac132-31ed-758c-bc52-54a61958ef83",
  name: "Arduino",
} as const;

export const SPEC_VERSION = S.SPEC_VERSION;
/** A header with the high-g add-on's block (SPEC 4.5); written only when the add-on is present. */
export const SPEC_VERSION_HIGHG = S.SPEC_VERSION_HIGHG;
/** What encoders write (SPEC §7); decoders also accept version 1 (14 bytes). */
export const STATUS_VERSION = S.STATUS_VERSION;

export const TRANSPORT = {
  minMtu: S.TRANSPORT.min_mtu,
  maxMtu: S.TRANSPORT.max_mtu,
  /** ATT notification overhead: a value is at most MTU - 3 bytes. */
  attOverheadBytes: S.TRANSPORT.att_overhead_bytes,
  /** The u16 seq in front of every chunk. */
  notificationHeaderBytes: S.TRANSPORT.notification_header_bytes,
  /** Capture-log record (notification value) length limits. */
  recordLengthMin: S.TRANSPORT.record_length_min,
  recordLengthMax: S.TRANSPORT.record_length_max,
} as const;

/** chunk_bytes for a negotiated MTU (SPEC §3): 18 at MTU 23, 242 at MTU 247 and above. */
export function chunkBytesForMtu(mtu: number): number {
  const effective = Math.min(Math.max(mtu, TRANSPORT.minMtu), TRANSPORT.maxMtu);
  return effective - TRANSPORT.attOverheadBytes - TRANSPORT.notificationHeaderBytes;
}

export const FRAME_HEADER_BYTES = S.FRAME_HEADER_BYTES;

export const FRAME_TYPE = {
  sessionHeader: S.FRAME_TYPES.session_header,
  rawSamples: S.FRAME_TYPES.raw_samples,
  trajectory: S.FRAME_TYPES.trajectory,
  sessionEnd: S.FRAME_TYPES.session_end,
  /** Only in a spec_version 2 session. */
  highGSamples: S.FRAME_TYPES.highg_samples,
} as const;

export const SESSION_HEADER_BODY_BYTES = S.HEADER_BODY_BYTES;
export const SESSION_HEADER_V2_BODY_BYTES = S.HEADER_V2_BODY_BYTES;
export const HIGHG_PREFIX_BYTES = S.HIGHG_PREFIX_BYTES;
export const HIGHG_SAMPLE_BYTES = S.HIGHG_SAMPLE_BYTES;
export const HIGHG_PARTS = S.HIGHG_PARTS;
export type HighGPartName = keyof typeof HIGHG_PARTS;
export const SESSION_END_BODY_BYTES = S.END_BODY_BYTES;
export const SAMPLES_PREFIX_BYTES = S.RAW_PREFIX_BYTES;
export const RAW_SAMPLE_BYTES = S.RAW_SAMPLE_BYTES;
export const RAW_SAMPLE_BYTES_WITH_MAG = S.RAW_SAMPLE_BYTES_WITH_MAG;
export const TRAJECTORY_SAMPLE_BYTES = S.TRAJECTORY_SAMPLE_BYTES;
export const FLAG_HAS_MAG = S.FLAG_HAS_MAG;
export const FLAG_END_ANCHORED = S.FLAG_END_ANCHORED; // SessionHeader flags bit 2 (SPEC §4.1)

/** sensor_model byte values (SPEC §4.1); the canonical JSON carries the name. */
export const SENSOR_MODELS = S.SENSOR_MODELS;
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
export const SENSOR_SCALES: Readonly<Record<SensorModelName, SensorScales>> = Object.fromEntries(
  (Object.keys(S.SENSOR_MODELS) as SensorModelName[]).map((name) => [
    name,
    {
      accel_scale_ng: S.SENSOR_SCALES_BY_RANGE[name].accel_scale_ng,
      gyro_scale_udps: S.SENSOR_SCALES_BY_RANGE[name].gyro_scale_udps,
      mag_range_uT: S.SENSOR_MAG[name][0],
      mag_scale_pT: S.SENSOR_MAG[name][1],
    },
  ]),
) as unknown as Record<SensorModelName, SensorScales>;

export type CommandName = keyof typeof S.COMMANDS;
export const COMMAND_OPS = Object.fromEntries(
  Object.entries(S.COMMANDS).map(([name, c]) => [name, c.op]),
) as { readonly [K in CommandName]: (typeof S.COMMANDS)[K]["op"] };

const FIELD_BYTES: Record<string, number> = { u8: 1, u16: 2, u32: 4, u64: 8, bytes32: 32 };
/** Bytes after the op byte, per command (SPEC §6). */
export const COMMAND_BODY_BYTES: Record<CommandName, number> = Object.fromEntries(
  Object.entries(S.COMMANDS).map(([name, c]) => [name, c.fields.reduce((n, [, t]) => n + FIELD_BYTES[t]!, 0)]),
) as Record<CommandName, number>;

/** capture_id 0xFFFF in start_transfer: the oldest capture held. */
export const OLDEST_CAPTURE = 0xffff;
/** to_seq 0xFFFF in resend: up to the last notification. */
export const LAST_SEQ = 0xffff;

/** Value length of each status_version (SPEC §7). */
export const STATUS_BYTES_BY_VERSION: Readonly<Record<number, number>> = S.STATUS_BYTES_BY_VERSION;
export const STATUS_BYTES = S.STATUS_BYTES_BY_VERSION[S.STATUS_VERSION];
/** status.imu names by value (version 2): the IMU found at boot. */
export const STATUS_IMUS = S.STATUS_IMUS;
export type StatusImu = (typeof STATUS_IMUS)[number];
/** status.highg names by value (version 2): the high-g add-on found at boot. */
export const STATUS_HIGHG = S.STATUS_HIGHG;
export type StatusHighG = (typeof STATUS_HIGHG)[number];
/** free_heap_bytes 0: not measured; 65535 means 65535 bytes or more. */
export const FREE_HEAP_UNKNOWN = S.FREE_HEAP_UNKNOWN;
/** status.mode names by value (version 3). */
export const DEVICE_MODES = S.MODES;
export type DeviceMode = (typeof DEVICE_MODES)[number];
/** status.state names by value (SPEC §7). */
export const DEVICE_STATES = S.STATES;
export type DeviceState = (typeof DEVICE_STATES)[number];

/** status.last_result names by value (SPEC §7). */
export const COMMAND_RESULTS = S.RESULTS;
export type CommandResult = (typeof COMMAND_RESULTS)[number];

export const LEGACY_FRAME_BYTES = 20;
export const LEGACY_FIELD_CHARS = 5;
