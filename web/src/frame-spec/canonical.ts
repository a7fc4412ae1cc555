/**
 * Decoded values <-> canonical JSON values (SPEC §9). `toCanonical` picks exactly the keys
 * the spec lists; the `*FromCanonical` functions check shape and types and return typed
 * values (ranges are checked by the encoders, which raise `value_out_of_range`).
 */

import { canonicalJson, parseJson, type JsonValue } from "./canonical-json.js";
import { describe } from "./bytes.js";
import { FrameError } from "./errors.js";
import { COMMAND_OPS, COMMAND_RESULTS, DEVICE_MODES, DEVICE_STATES, HIGHG_PARTS, SENSOR_MODELS, STATUS_HIGHG, STATUS_IMUS, type HighGPartName, type SensorModelName } from "./gatt.js";
import type { Calibration, Command, HighGHeader, LegacySession, Session, SessionHeader, Status } from "./types.js";

export function toCanonical(session: Session): JsonValue {
  const h = session.header;
  const c = h.calibration;
  return {
    end: { crc32: session.end.crc32, raw_count: session.end.raw_count, traj_count: session.end.traj_count },
    header: {
      accel_range_g: h.accel_range_g,
      accel_scale_ng: h.accel_scale_ng,
      calibration: {
        accel_bias: [...c.accel_bias],
        accel_gain_ppm: [...c.accel_gain_ppm],
        gyro_bias: [...c.gyro_bias],
        gyro_gain_ppm: [...c.gyro_gain_ppm],
        id: c.id,
        mag_hard_iron: [...c.mag_hard_iron],
        mag_soft_iron_ppm: [...c.mag_soft_iron_ppm],
      },
      capture_id: h.capture_id,
      device_id: h.device_id,
      firmware: h.firmware,
      gyro_range_dps: h.gyro_range_dps,
      gyro_scale_udps: h.gyro_scale_udps,
      has_mag: h.has_mag,
      mag_range_uT: h.mag_range_uT,
      mag_scale_pT: h.mag_scale_pT,
      odr_mhz: h.odr_mhz,
      raw_per_frame: h.raw_per_frame,
      sample_count: h.sample_count,
      sensor_model: h.sensor_model,
      spec_version: h.spec_version,
      start_unix_ms: h.start_unix_ms,
      start_uptime_ms: h.start_uptime_ms,
      traj_per_frame: h.traj_per_frame,
      traj_stride: h.traj_stride,
      ...(h.highg === undefined ? {} : { highg: { ...h.highg, rotation_ppm: [...h.highg.rotation_ppm] } }),
      ...(h.end_anchored === true ? { end_anchored: true } : {}),
    },
    raw: session.raw.map((s) => [...s]),
    trajectory: session.trajectory.map((s) => [...s]),
    transport: { chunk_bytes: session.transport.chunk_bytes, notifications: session.transport.notifications },
    ...(h.highg === undefined ? {} : {
      highg: {
        frame_t_us: [...(session.highg?.frame_t_us ?? [])],
        samples: (session.highg?.samples ?? []).map((s) => [...s]),
      },
    }),
    ...(session.signature === undefined ? {} : { signature: { hmac: session.signature.hmac, key_id: session.signature.key_id } }),
  };
}

export function legacyToCanonical(session: LegacySession): JsonValue {
  return { legacy: session.legacy.map((s) => [...s]), transport: { notifications: session.transport.notifications } };
}

export function statusToCanonical(status: Status): JsonValue {
  return { ...status };
}

export function commandToCanonical(cmd: Command): JsonValue {
  return { ...cmd };
}

/** The canonical JSON text of a session (what the conformance testees print). */
export function sessionToCanonicalJson(session: Session): string {
  return canonicalJson(toCanonical(session));
}

// ---------------------------------------------------------------------------------------------

type Obj = { [key: string]: JsonValue };

function bad(path: string, expected: string, got: unknown): never {
  throw new FrameError("bad_field", 0, `${path}: expected ${expected}, got ${describe(got)}`);
}

function obj(v: JsonValue | undefined, path: string): Obj {
  if (typeof v !== "object" || v === null || Array.isArray(v)) return bad(path, "an object", v);
  return v;
}

function int(v: JsonValue | undefined, path: string): number {
  if (typeof v !== "number" || !Number.isInteger(v)) return bad(path, "an integer", v);
  return v;
}

function big(v: JsonValue | undefined, path: string): bigint {
  if (typeof v === "bigint") return v;
  if (typeof v === "number" && Number.isInteger(v)) return BigInt(v);
  return bad(path, "an integer", v);
}

function str(v: JsonValue | undefined, path: string): string {
  if (typeof v !== "string") return bad(path, "a string", v);
  return v;
}

function bool(v: JsonValue | undefined, path: string): boolean {
  if (typeof v !== "boolean") return bad(path, "true or false", v);
  return v;
}

function intList(v: JsonValue | undefined, path: string, length?: number): number[] {
  if (!Array.isArray(v) || (length !== undefined && v.length !== length)) {
    return bad(path, length === undefined ? "an array" : `an array of ${length} integers`, v);
  }
  return v.map((x, k) => int(x, `${path}[${k}]`));
}

function oneOf<T extends string>(v: JsonValue | undefined, path: string, names: readonly T[]): T {
  const s = str(v, path);
  if (!(names as readonly string[]).includes(s)) return bad(path, `one of ${names.join(", ")}`, s);
  return s as T;
}

function input(json: string | JsonValue): JsonValue {
  return typeof json === "string" ? parseJson(json) : json;
}

/** A session from its canonical JSON (text or parsed); large integers may be bigint. */
export function sessionFromCanonical(json: string | JsonValue): Session {
  const root = obj(input(json), "session");
  const h = obj(root.header, "header");
  const c = obj(h.calibration, "header.calibration");
  const calibration: Calibration = {
    id: int(c.id, "calibration.id"),
    accel_bias: intList(c.accel_bias, "calibration.accel_bias", 3),
    accel_gain_ppm: intList(c.accel_gain_ppm, "calibration.accel_gain_ppm", 3),
    gyro_bias: intList(c.gyro_bias, "calibration.gyro_bias", 3),
    gyro_gain_ppm: intList(c.gyro_gain_ppm, "calibration.gyro_gain_ppm", 3),
    mag_hard_iron: intList(c.mag_hard_iron, "calibration.mag_hard_iron", 3),
    mag_soft_iron_ppm: intList(c.mag_soft_iron_ppm, "calibration.mag_soft_iron_ppm", 9),
  };
  const header: SessionHeader = {
    spec_version: int(h.spec_version, "header.spec_version"),
    sensor_model: oneOf(h.sensor_model, "header.sensor_model", Object.keys(SENSOR_MODELS) as SensorModelName[]),
    device_id: str(h.device_id, "header.device_id"),
    firmware: str(h.firmware, "header.firmware"),
    has_mag: bool(h.has_mag, "header.has_mag"),
    capture_id: int(h.capture_id, "header.capture_id"),
    sample_count: int(h.sample_count, "header.sample_count"),
    odr_mhz: int(h.odr_mhz, "header.odr_mhz"),
    accel_range_g: int(h.accel_range_g, "header.accel_range_g"),
    gyro_range_dps: int(h.gyro_range_dps, "header.gyro_range_dps"),
    mag_range_uT: int(h.mag_range_uT, "header.mag_range_uT"),
    accel_scale_ng: int(h.accel_scale_ng, "header.accel_scale_ng"),
    gyro_scale_udps: int(h.gyro_scale_udps, "header.gyro_scale_udps"),
    mag_scale_pT: int(h.mag_scale_pT, "header.mag_scale_pT"),
    start_unix_ms: big(h.start_unix_ms, "header.start_unix_ms"),
    start_uptime_ms: int(h.start_uptime_ms, "header.start_uptime_ms"),
    raw_per_frame: int(h.raw_per_frame, "header.raw_per_frame"),
    traj_per_frame: int(h.traj_per_frame, "header.traj_per_frame"),
    traj_stride: int(h.traj_stride, "header.traj_stride"),
    calibration,
  };
  if (h.highg !== undefined) header.highg = highgHeaderFromCanonical(obj(h.highg, "header.highg"));
  if (h.end_anchored !== undefined && bool(h.end_anchored, "header.end_anchored")) header.end_anchored = true;
  const list = (v: JsonValue | undefined, path: string) => {
    if (!Array.isArray(v)) return bad(path, "an array", v);
    return v.map((s, k) => intList(s, `${path}[${k}]`));
  };
  const end = obj(root.end, "end");
  const transport = obj(root.transport, "transport");
  return {
    header,
    raw: list(root.raw, "raw"),
    trajectory: list(root.trajectory, "trajectory"),
    end: { crc32: int(end.crc32, "end.crc32"), raw_count: int(end.raw_count, "end.raw_count"), traj_count: int(end.traj_count, "end.traj_count") },
    transport: {
      chunk_bytes: int(transport.chunk_bytes, "transport.chunk_bytes"),
      notifications: int(transport.notifications, "transport.notifications"),
    },
    ...(root.highg === undefined ? {} : {
      highg: {
        frame_t_us: intList(obj(root.highg, "highg").frame_t_us, "highg.frame_t_us"),
        samples: list(obj(root.highg, "highg").samples, "highg.samples"),
      },
    }),
    ...(root.signature === undefined ? {} : {
      signature: {
        hmac: str(obj(root.signature, "signature").hmac, "signature.hmac"),
        key_id: int(obj(root.signature, "signature").key_id, "signature.key_id"),
      },
    }),
  };
}

function highgHeaderFromCanonical(g: Record<string, JsonValue>): HighGHeader {
  return {
    part: oneOf(g.part, "header.highg.part", Object.keys(HIGHG_PARTS) as HighGPartName[]),
    per_frame: int(g.per_frame, "header.highg.per_frame"),
    range_g: int(g.range_g, "header.highg.range_g"),
    scale_ng: int(g.scale_ng, "header.highg.scale_ng"),
    odr_mhz: int(g.odr_mhz, "header.highg.odr_mhz"),
    sample_count: int(g.sample_count, "header.highg.sample_count"),
    rotation_ppm: intList(g.rotation_ppm, "header.highg.rotation_ppm", 9),
  };
}

export function legacyFromCanonical(json: string | JsonValue): LegacySession {
  const root = obj(input(json), "legacy session");
  if (!Array.isArray(root.legacy)) return bad("legacy", "an array", root.legacy);
  const transport = obj(root.transport, "transport");
  return {
    legacy: root.legacy.map((s, k) => intList(s, `legacy[${k}]`, 4)),
    transport: { notifications: int(transport.notifications, "transport.notifications") },
  };
}

export function statusFromCanonical(json: string | JsonValue): Status {
  const s = obj(input(json), "status");
  const status: Status = {
    status_version: int(s.status_version, "status_version"),
    state: oneOf(s.state, "state", DEVICE_STATES),
    battery_pct: int(s.battery_pct, "battery_pct"),
    firmware: str(s.firmware, "firmware"),
    mtu: int(s.mtu, "mtu"),
    captures_held: int(s.captures_held, "captures_held"),
    oldest_capture_id: int(s.oldest_capture_id, "oldest_capture_id"),
    last_result: oneOf(s.last_result, "last_result", COMMAND_RESULTS),
    last_peak_speed_cmps: int(s.last_peak_speed_cmps, "last_peak_speed_cmps"),
  };
  if (status.status_version === 1) return status;
  const v2: Status = {
    ...status,
    imu: oneOf(s.imu, "imu", STATUS_IMUS),
    highg: oneOf(s.highg, "highg", STATUS_HIGHG),
    free_heap_bytes: int(s.free_heap_bytes, "free_heap_bytes"),
  };
  if (status.status_version === 2) return v2;
  return {
    ...v2,
    mode: oneOf(s.mode, "mode", DEVICE_MODES),
    vault_capacity: int(s.vault_capacity, "vault_capacity"),
    vault_full: s.vault_full === true,
    vault_storage_error: s.vault_storage_error === true,
  };
}

export function commandFromCanonical(json: string | JsonValue): Command {
  const c = obj(input(json), "command");
  const op = oneOf(c.op, "op", Object.keys(COMMAND_OPS) as (keyof typeof COMMAND_OPS)[]);
  switch (op) {
    case "start_capture":
    case "abort":
    case "list_held":
      return { op };
    case "set_mode":
      return { op, mode: int(c.mode, "mode") };
    case "delete_throw":
      return { op, throw_id: int(c.throw_id, "throw_id") };
    case "start_transfer":
      return { op, capture_id: int(c.capture_id, "capture_id") };
    case "resend":
      return { op, capture_id: int(c.capture_id, "capture_id"), from_seq: int(c.from_seq, "from_seq"), to_seq: int(c.to_seq, "to_seq") };
    case "ack":
      return { op, capture_id: int(c.capture_id, "capture_id"), crc32: int(c.crc32, "crc32") };
    case "set_time":
      return { op, unix_ms: big(c.unix_ms, "unix_ms") };
    case "set_secret":
      return { op, key_id: int(c.key_id, "key_id"), secret: str(c.secret, "secret") };
  }
}
