/**
 * The session stream (SPEC §4): SessionHeader, RawSamples, Trajectory, SessionEnd frames.
 * Decoding follows SPEC §5.1 step 5 check by check, in order; offsets are mapped back to the
 * capture log by the caller's `at(p)`. Encoding is canonical (SPEC §9).
 */

import { ByteWriter, checkInt, describe, view } from "./bytes.js";
import { crc32 } from "./crc32.js";
import { FrameError } from "./errors.js";
import { readHighGBlock, readHighGSamples, writeHighGBlock } from "./highg.js";
import { FLAG_SIGNED, SIGNATURE_BODY_BYTES, SIGNATURE_FRAME_TYPE, readSignature, writeSignatureFrame, type Signature } from "./signature.js";
import {
  HIGHG_PREFIX_BYTES,
  HIGHG_SAMPLE_BYTES,
  SESSION_HEADER_V2_BODY_BYTES,
  SPEC_VERSION_HIGHG,
  FLAG_END_ANCHORED,
  FLAG_HAS_MAG,
  FRAME_HEADER_BYTES,
  FRAME_TYPE,
  RAW_SAMPLE_BYTES,
  RAW_SAMPLE_BYTES_WITH_MAG,
  SAMPLES_PREFIX_BYTES,
  SENSOR_MODELS,
  SESSION_END_BODY_BYTES,
  SESSION_HEADER_BODY_BYTES,
  SPEC_VERSION,
  TRAJECTORY_SAMPLE_BYTES,
  type SensorModelName,
} from "./gatt.js";
import type { Calibration, HighGData, RawSample, SessionEnd, SessionHeader, TrajectorySample } from "./types.js";

const MODEL_NAMES = new Map<number, SensorModelName>(
  Object.entries(SENSOR_MODELS).map(([name, value]) => [value, name as SensorModelName]),
);

export interface DecodedStream {
  header: SessionHeader;
  raw: RawSample[];
  trajectory: TrajectorySample[];
  end: SessionEnd;
  highg?: HighGData;
  /** SPEC §13: the Signature, and the stream bytes its HMAC covers. */
  signature?: Signature;
  signedMessage?: Uint8Array;
}

/** Bytes per raw sample: 14, or 20 with the magnetometer. */
export function rawSampleBytes(hasMag: boolean): number {
  return hasMag ? RAW_SAMPLE_BYTES_WITH_MAG : RAW_SAMPLE_BYTES;
}

/** ceil(sample_count / traj_stride), 0 without trajectory (SPEC §4.3). */
export function expectedTrajectoryCount(header: Pick<SessionHeader, "sample_count" | "traj_stride">): number {
  return header.traj_stride === 0 ? 0 : Math.ceil(header.sample_count / header.traj_stride);
}

/** Stream length the canonical encoder produces for this header (progress bars, size tables). */
export function canonicalStreamBytes(header: SessionHeader): number {
  const n = header.sample_count;
  const t = expectedTrajectoryCount(header);
  const frame = FRAME_HEADER_BYTES + SAMPLES_PREFIX_BYTES;
  const g = header.highg;
  const highg = g === undefined ? 0
    : Math.ceil(g.sample_count / g.per_frame) * (FRAME_HEADER_BYTES + HIGHG_PREFIX_BYTES) + g.sample_count * HIGHG_SAMPLE_BYTES;
  return (
    FRAME_HEADER_BYTES +
    (g === undefined ? SESSION_HEADER_BODY_BYTES : SESSION_HEADER_V2_BODY_BYTES) +
    highg +
    Math.ceil(n / header.raw_per_frame) * frame +
    n * rawSampleBytes(header.has_mag) +
    (t === 0 ? 0 : Math.ceil(t / header.traj_per_frame) * frame + t * TRAJECTORY_SAMPLE_BYTES) +
    (header.signed === true ? FRAME_HEADER_BYTES + SIGNATURE_BODY_BYTES : 0) +
    FRAME_HEADER_BYTES +
    SESSION_END_BODY_BYTES
  );
}

function hex(bytes: Uint8Array): string {
  return Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");
}

function ints(dv: DataView, at: number, count: number, size: 2 | 4): number[] {
  const out: number[] = [];
  for (let k = 0; k < count; k++) {
    out.push(size === 2 ? dv.getInt16(at + k * 2, true) : dv.getInt32(at + k * 4, true));
  }
  return out;
}

/**
 * Decodes a SessionHeader body whose spec_version (1 or 2) and length are already checked.
 * Returns the header or the name of the first bad field (SPEC §5.1 step 5.5).
 */
export function readHeaderBody(body: Uint8Array): SessionHeader | string {
  const dv = view(body);
  const model = MODEL_NAMES.get(dv.getUint8(1));
  const flags = dv.getUint8(11);
  if (model === undefined) return `sensor_model: expected 1..4, got ${dv.getUint8(1)}`;
  if ((flags & ~(FLAG_HAS_MAG | FLAG_SIGNED | FLAG_END_ANCHORED)) !== 0) {
    return `flags: expected only bits 0, 1 and 2, got 0x${flags.toString(16)}`;
  }
  const sampleCount = dv.getUint32(14, true);
  const odr = dv.getUint32(18, true);
  if (sampleCount === 0) return "sample_count: expected >= 1, got 0";
  if (odr === 0) return "odr_mhz: expected > 0, got 0";
  if (dv.getUint8(52) === 0) return "raw_per_frame: expected >= 1, got 0";
  if (dv.getUint8(53) === 0) return "traj_per_frame: expected >= 1, got 0";
  if (dv.getUint8(55) !== 0) return `reserved byte 55: expected 0, got ${dv.getUint8(55)}`;
  let highg;
  if (dv.getUint8(0) === SPEC_VERSION_HIGHG) {
    highg = readHighGBlock(body);
    if (typeof highg === "string") return highg;
  }
  const calibration: Calibration = {
    id: dv.getUint32(56, true),
    accel_bias: ints(dv, 60, 3, 2),
    accel_gain_ppm: ints(dv, 66, 3, 4),
    gyro_bias: ints(dv, 78, 3, 2),
    gyro_gain_ppm: ints(dv, 84, 3, 4),
    mag_hard_iron: ints(dv, 96, 3, 2),
    mag_soft_iron_ppm: ints(dv, 102, 9, 4),
  };
  return {
    spec_version: dv.getUint8(0),
    sensor_model: model,
    device_id: hex(body.subarray(2, 8)),
    firmware: `${dv.getUint8(8)}.${dv.getUint8(9)}.${dv.getUint8(10)}`,
    has_mag: (flags & FLAG_HAS_MAG) !== 0,
    capture_id: dv.getUint16(12, true),
    sample_count: sampleCount,
    odr_mhz: odr,
    accel_range_g: dv.getUint16(22, true),
    gyro_range_dps: dv.getUint16(24, true),
    mag_range_uT: dv.getUint16(26, true),
    accel_scale_ng: dv.getUint32(28, true),
    gyro_scale_udps: dv.getUint32(32, true),
    mag_scale_pT: dv.getUint32(36, true),
    start_unix_ms: dv.getBigUint64(40, true),
    start_uptime_ms: dv.getUint32(48, true),
    raw_per_frame: dv.getUint8(52),
    traj_per_frame: dv.getUint8(53),
    traj_stride: dv.getUint8(54),
    calibration,
    ...(highg === undefined ? {} : { highg }),
    ...((flags & FLAG_SIGNED) !== 0 ? { signed: true as const } : {}),
    ...((flags & FLAG_END_ANCHORED) !== 0 ? { end_anchored: true as const } : {}),
  };
}

const TYPE_NAMES: Record<number, string> = {
  1: "SessionHeader",
  2: "RawSamples",
  3: "Trajectory",
  4: "SessionEnd",
  5: "HighGSamples",
  [SIGNATURE_FRAME_TYPE]: "Signature",
};

/**
 * Decodes a reassembled session stream. `at(p)` maps a stream position to a log offset;
 * `endOffset` is where `incomplete` is reported (the log's length).
 */
export function decodeSessionStream(
  stream: Uint8Array,
  at: (p: number) => number,
  endOffset: number,
): DecodedStream {
  const dv = view(stream);
  const n = stream.length;
  let header: SessionHeader | undefined;
  let sampleBytes = 0;
  let trajExpected = 0;
  let seenTrajectory = false;
  let seenHighG = false;
  const highg: HighGData = { frame_t_us: [], samples: [] };
  const raw: RawSample[] = [];
  const trajectory: TrajectorySample[] = [];
  let signature: Signature | undefined;
  let signedEnd = 0;
  let p = 0;

  while (p < n) {
    const err = (code: ConstructorParameters<typeof FrameError>[0], message: string): never => {
      throw new FrameError(code, at(p), message);
    };
    if (n - p < FRAME_HEADER_BYTES) {
      err("truncated", `frame header needs ${FRAME_HEADER_BYTES} bytes, ${n - p} left in the stream`);
    }
    const type = dv.getUint8(p);
    const len = dv.getUint16(p + 1, true);
    const body = p + FRAME_HEADER_BYTES;
    if (body + len > n) {
      err("truncated", `frame body of ${len} bytes, only ${n - body} left in the stream`);
    }
    if (header === undefined && type !== FRAME_TYPE.sessionHeader) {
      err("missing_header", `first frame must be a SessionHeader (type 0x01), got type 0x${type.toString(16)}`);
    }
    const lastType = header?.highg !== undefined ? FRAME_TYPE.highGSamples : FRAME_TYPE.sessionEnd;
    if ((type < FRAME_TYPE.sessionHeader || type > lastType) && type !== SIGNATURE_FRAME_TYPE) {
      err("unknown_frame_type", `frame type must be 0x01..0x0${lastType} (spec_version ${header?.spec_version ?? 1}), got 0x${type.toString(16)}`);
    }
    if (header !== undefined) {
      if (type === FRAME_TYPE.sessionHeader) err("unexpected_frame", "a second SessionHeader");
      if (signature !== undefined && type !== FRAME_TYPE.sessionEnd) {
        err("unexpected_frame", `a ${TYPE_NAMES[type]} frame after the Signature: only the SessionEnd may follow it`);
      }
      if (type === FRAME_TYPE.rawSamples && (seenTrajectory || seenHighG)) {
        err("unexpected_frame", "a RawSamples frame after a HighGSamples or Trajectory frame");
      }
      if (type === FRAME_TYPE.highGSamples && seenTrajectory) {
        err("unexpected_frame", "a HighGSamples frame after a Trajectory frame");
      }
      if (type === FRAME_TYPE.trajectory && header.traj_stride === 0) {
        err("unexpected_frame", "a Trajectory frame but the header's traj_stride is 0");
      }
      if (type === SIGNATURE_FRAME_TYPE && header.signed !== true) {
        err("unexpected_frame", "a Signature frame but the header's flags bit 1 (signed) is clear");
      }
      if (type === FRAME_TYPE.sessionEnd && header.signed === true && signature === undefined) {
        err("unexpected_frame", "a SessionEnd before the Signature the header's flags bit 1 promises");
      }
    }

    if (type === FRAME_TYPE.sessionHeader) {
      if (len < 1) err("bad_length", "SessionHeader body is empty, expected 138 bytes");
      const version = dv.getUint8(body);
      if (version !== SPEC_VERSION && version !== SPEC_VERSION_HIGHG) {
        err("unknown_version", `spec_version ${SPEC_VERSION} or ${SPEC_VERSION_HIGHG} expected, got ${version}`);
      }
      const need = version === SPEC_VERSION ? SESSION_HEADER_BODY_BYTES : SESSION_HEADER_V2_BODY_BYTES;
      if (len !== need) {
        err("bad_length", `SessionHeader body (version ${version}) must be ${need} bytes, got ${len}`);
      }
      const parsed = readHeaderBody(stream.subarray(body, body + len));
      if (typeof parsed === "string") err("bad_field", `SessionHeader ${parsed}`);
      header = parsed as SessionHeader;
      sampleBytes = rawSampleBytes(header.has_mag);
      trajExpected = expectedTrajectoryCount(header);
    } else if (type === SIGNATURE_FRAME_TYPE) {
      signature = readSignature(stream.subarray(body, body + len), err);
      signedEnd = p;
    } else if (type === FRAME_TYPE.highGSamples) {
      const g = header!.highg!;
      if (len < HIGHG_PREFIX_BYTES) err("bad_length", `HighGSamples body needs >= ${HIGHG_PREFIX_BYTES} bytes, got ${len}`);
      const first = dv.getUint32(body, true);
      const count = dv.getUint8(body + 4);
      if (count === 0 || count > g.per_frame) err("bad_field", `HighGSamples count must be 1..${g.per_frame}, got ${count}`);
      const need = HIGHG_PREFIX_BYTES + count * HIGHG_SAMPLE_BYTES;
      if (len !== need) err("bad_length", `HighGSamples of ${count} samples must be ${need} bytes, got ${len}`);
      const have = highg.samples.length;
      if (first !== have) err("sample_index_mismatch", `HighGSamples first_index ${have} expected, got ${first}`);
      if (have + count > g.sample_count) {
        err("count_mismatch", `HighGSamples would hold ${have + count} samples, header allows ${g.sample_count}`);
      }
      highg.frame_t_us.push(readHighGSamples(dv, body, count, highg.samples));
      seenHighG = true;
    } else if (type === FRAME_TYPE.rawSamples || type === FRAME_TYPE.trajectory) {
      const h = header!;
      const isRaw = type === FRAME_TYPE.rawSamples;
      const name = TYPE_NAMES[type]!;
      const perFrame = isRaw ? h.raw_per_frame : h.traj_per_frame;
      const size = isRaw ? sampleBytes : TRAJECTORY_SAMPLE_BYTES;
      const out = isRaw ? raw : trajectory;
      const total = isRaw ? h.sample_count : trajExpected;
      if (len < SAMPLES_PREFIX_BYTES) err("bad_length", `${name} body needs >= 5 bytes, got ${len}`);
      const first = dv.getUint32(body, true);
      const count = dv.getUint8(body + 4);
      if (count === 0 || count > perFrame) {
        err("bad_field", `${name} count must be 1..${perFrame}, got ${count}`);
      }
      if (len !== SAMPLES_PREFIX_BYTES + count * size) {
        err("bad_length", `${name} of ${count} samples must be ${SAMPLES_PREFIX_BYTES + count * size} bytes, got ${len}`);
      }
      if (first !== out.length) {
        err("sample_index_mismatch", `${name} first_index ${out.length} expected, got ${first}`);
      }
      if (out.length + count > total) {
        err("count_mismatch", `${name} would hold ${out.length + count} samples, header allows ${total}`);
      }
      let q = body + SAMPLES_PREFIX_BYTES;
      for (let k = 0; k < count; k++, q += size) {
        const s: number[] = [];
        if (isRaw) {
          s.push(dv.getUint16(q, true));
          for (let f = 2; f < size; f += 2) s.push(dv.getInt16(q + f, true));
        } else {
          for (let f = 0; f < 12; f += 2) s.push(dv.getInt16(q + f, true));
          s.push(dv.getUint16(q + 12, true));
        }
        out.push(s);
      }
      if (!isRaw) seenTrajectory = true;
    } else {
      const h = header!;
      if (len !== SESSION_END_BODY_BYTES) {
        err("bad_length", `SessionEnd body must be ${SESSION_END_BODY_BYTES} bytes, got ${len}`);
      }
      const end: SessionEnd = {
        raw_count: dv.getUint32(body, true),
        traj_count: dv.getUint32(body + 4, true),
        crc32: dv.getUint32(body + 8, true),
      };
      const actual = crc32(stream, 0, 0, body + 8);
      if (actual !== end.crc32) {
        err("crc_mismatch", `session CRC-32 is 0x${actual.toString(16).padStart(8, "0")}, SessionEnd says 0x${end.crc32.toString(16).padStart(8, "0")}`);
      }
      if (end.raw_count !== h.sample_count || end.raw_count !== raw.length) {
        err("count_mismatch", `raw_count ${end.raw_count}: header sample_count is ${h.sample_count}, ${raw.length} raw samples received`);
      }
      if (end.traj_count !== trajExpected || end.traj_count !== trajectory.length) {
        err("count_mismatch", `traj_count ${end.traj_count}: expected ${trajExpected}, ${trajectory.length} trajectory samples received`);
      }
      if (h.highg !== undefined && highg.samples.length !== h.highg.sample_count) {
        err("count_mismatch", `high-g samples: header ${h.highg.sample_count}, ${highg.samples.length} received`);
      }
      const after = body + len;
      if (after < n) {
        throw new FrameError("trailing_data", at(after), `${n - after} bytes after SessionEnd`);
      }
      return {
        header: h, raw, trajectory, end,
        ...(h.highg === undefined ? {} : { highg }),
        ...(signature === undefined ? {} : { signature, signedMessage: stream.slice(0, signedEnd) }),
      };
    }
    p = body + len;
  }
  throw new FrameError(
    "incomplete",
    endOffset,
    header === undefined
      ? "the stream ends before any frame"
      : `the stream ends without a SessionEnd after ${raw.length} of ${header.sample_count} raw samples`,
  );
}

// ---------------------------------------------------------------------------------------------
// Encoding

function checkArray(name: string, value: unknown, length: number): unknown[] {
  if (!Array.isArray(value) || value.length !== length) {
    throw new FrameError("value_out_of_range", 0, `${name}: expected an array of ${length}, got ${describe(value)}`);
  }
  return value;
}

function writeHeaderBody(w: ByteWriter, h: SessionHeader, signed: boolean): void {
  const wantVersion = h.highg === undefined ? SPEC_VERSION : SPEC_VERSION_HIGHG;
  if (h.spec_version !== wantVersion) {
    throw new FrameError("value_out_of_range", 0, `spec_version: expected ${wantVersion} (${h.highg === undefined ? "no" : "a"} high-g block), got ${describe(h.spec_version)}`);
  }
  const model = SENSOR_MODELS[h.sensor_model];
  if (!Object.hasOwn(SENSOR_MODELS, h.sensor_model) || model === undefined) {
    throw new FrameError("value_out_of_range", 0, `sensor_model: expected one of ${Object.keys(SENSOR_MODELS).join(", ")}, got ${describe(h.sensor_model)}`);
  }
  if (typeof h.device_id !== "string" || !/^[0-9a-fA-F]{12}$/.test(h.device_id)) {
    throw new FrameError("value_out_of_range", 0, `device_id: expected 12 hex digits, got ${describe(h.device_id)}`);
  }
  const fw = typeof h.firmware === "string" ? /^(\d{1,3})\.(\d{1,3})\.(\d{1,3})$/.exec(h.firmware) : null;
  if (fw === null) {
    throw new FrameError("value_out_of_range", 0, `firmware: expected "major.minor.patch", got ${describe(h.firmware)}`);
  }
  if (typeof h.has_mag !== "boolean") {
    throw new FrameError("value_out_of_range", 0, `has_mag: expected a boolean, got ${describe(h.has_mag)}`);
  }
  const positive = (name: string, v: number, kind: "u8" | "u32") => {
    if (checkInt(name, kind, v) === 0) throw new FrameError("value_out_of_range", 0, `${name}: expected >= 1, got 0`);
  };
  positive("sample_count", h.sample_count, "u32");
  positive("odr_mhz", h.odr_mhz, "u32");
  positive("raw_per_frame", h.raw_per_frame, "u8");
  positive("traj_per_frame", h.traj_per_frame, "u8");

  w.put("u8", "spec_version", h.spec_version);
  w.put("u8", "sensor_model", model);
  for (let k = 0; k < 6; k++) w.put("u8", "device_id", parseInt(h.device_id.substr(k * 2, 2), 16));
  for (let k = 1; k <= 3; k++) w.put("u8", "firmware", Number(fw[k]));
  if (h.end_anchored !== undefined && h.end_anchored !== true) {
    throw new FrameError("value_out_of_range", 0, `end_anchored: expected true or absent, got ${describe(h.end_anchored)}`);
  }
  w.put("u8", "flags", (h.has_mag ? FLAG_HAS_MAG : 0) | (signed ? FLAG_SIGNED : 0) | (h.end_anchored ? FLAG_END_ANCHORED : 0));
  w.put("u16", "capture_id", h.capture_id);
  w.put("u32", "sample_count", h.sample_count);
  w.put("u32", "odr_mhz", h.odr_mhz);
  w.put("u16", "accel_range_g", h.accel_range_g);
  w.put("u16", "gyro_range_dps", h.gyro_range_dps);
  w.put("u16", "mag_range_uT", h.mag_range_uT);
  w.put("u32", "accel_scale_ng", h.accel_scale_ng);
  w.put("u32", "gyro_scale_udps", h.gyro_scale_udps);
  w.put("u32", "mag_scale_pT", h.mag_scale_pT);
  w.putU64("start_unix_ms", h.start_unix_ms);
  w.put("u32", "start_uptime_ms", h.start_uptime_ms);
  w.put("u8", "raw_per_frame", h.raw_per_frame);
  w.put("u8", "traj_per_frame", h.traj_per_frame);
  w.put("u8", "traj_stride", h.traj_stride);
  w.put("u8", "reserved", 0);
  const c = h.calibration;
  if (typeof c !== "object" || c === null) {
    throw new FrameError("value_out_of_range", 0, `calibration: expected an object, got ${describe(c)}`);
  }
  w.put("u32", "calibration.id", c.id);
  const list = (name: keyof Calibration, length: number, kind: "i16" | "i32") => {
    for (const v of checkArray(`calibration.${name}`, c[name], length)) w.put(kind, `calibration.${name}`, v);
  };
  list("accel_bias", 3, "i16");
  list("accel_gain_ppm", 3, "i32");
  list("gyro_bias", 3, "i16");
  list("gyro_gain_ppm", 3, "i32");
  list("mag_hard_iron", 3, "i16");
  list("mag_soft_iron_ppm", 9, "i32");
  if (h.highg !== undefined) writeHighGBlock(w, h.highg);
}

function beginFrame(w: ByteWriter, type: number): number {
  w.put("u8", "frame type", type);
  const lenAt = w.length;
  w.put("u16", "frame len", 0);
  return lenAt;
}

function endFrame(w: ByteWriter, lenAt: number): void {
  w.patchU16(lenAt, w.length - lenAt - 2);
}

/**
 * The canonical session stream for a decoded session: header, ceil(n/raw_per_frame)
 * RawSamples frames, the Trajectory frames the same way, and a SessionEnd whose counts and
 * CRC-32 are computed here (the session's `end` is not trusted). Throws `value_out_of_range`
 * (the encoders' one code, SPEC §11) for a value that does not fit its field and for sample
 * arrays that do not match the header's counts.
 */
export function encodeSessionStream(session: {
  header: SessionHeader;
  raw: RawSample[];
  trajectory: TrajectorySample[];
  highg?: HighGData;
  signature?: Signature;
}): Uint8Array {
  const h = session.header;
  const w = new ByteWriter();
  const at = beginFrame(w, FRAME_TYPE.sessionHeader);
  writeHeaderBody(w, h, session.signature !== undefined);
  endFrame(w, at);

  const raw = session.raw;
  const traj = session.trajectory;
  if (!Array.isArray(raw) || raw.length !== h.sample_count) {
    throw new FrameError("value_out_of_range", 0, `header sample_count is ${h.sample_count}, got ${describe(raw)} raw samples`);
  }
  const trajExpected = expectedTrajectoryCount(h);
  checkInt("traj_stride", "u8", h.traj_stride);
  if (!Array.isArray(traj) || traj.length !== trajExpected) {
    throw new FrameError("value_out_of_range", 0, `expected ${trajExpected} trajectory samples (ceil(${h.sample_count}/${h.traj_stride})), got ${describe(traj)}`);
  }
  const width = h.has_mag ? 10 : 7;
  for (let first = 0; first < raw.length; first += h.raw_per_frame) {
    const count = Math.min(h.raw_per_frame, raw.length - first);
    const lenAt = beginFrame(w, FRAME_TYPE.rawSamples);
    w.put("u32", "first_index", first);
    w.put("u8", "count", count);
    for (let k = first; k < first + count; k++) {
      const s = checkArray(`raw[${k}]`, raw[k], width);
      w.put("u16", `raw[${k}] dt_us`, s[0]);
      for (let f = 1; f < width; f++) w.put("i16", `raw[${k}][${f}]`, s[f]);
    }
    endFrame(w, lenAt);
  }
  if (h.highg !== undefined) writeHighGFrames(w, h.highg.sample_count, h.highg.per_frame, session.highg);
  for (let first = 0; first < traj.length; first += h.traj_per_frame) {
    const count = Math.min(h.traj_per_frame, traj.length - first);
    const lenAt = beginFrame(w, FRAME_TYPE.trajectory);
    w.put("u32", "first_index", first);
    w.put("u8", "count", count);
    for (let k = first; k < first + count; k++) {
      const s = checkArray(`trajectory[${k}]`, traj[k], 7);
      for (let f = 0; f < 6; f++) w.put("i16", `trajectory[${k}][${f}]`, s[f]);
      w.put("u16", `trajectory[${k}] speed_mmps`, s[6]);
    }
    endFrame(w, lenAt);
  }
  if (session.signature !== undefined) writeSignatureFrame(w, session.signature); // SPEC §13.2
  // The length is written up front: the CRC covers it.
  w.put("u8", "frame type", FRAME_TYPE.sessionEnd);
  w.put("u16", "frame len", SESSION_END_BODY_BYTES);
  w.put("u32", "raw_count", raw.length);
  w.put("u32", "traj_count", traj.length);
  w.put("u32", "crc32", crc32(w.bytes()));
  return w.bytes();
}

function writeHighGFrames(w: ByteWriter, sampleCount: number, perFrame: number, data: HighGData | undefined): void {
  const samples = data?.samples;
  if (!Array.isArray(samples) || samples.length !== sampleCount) {
    throw new FrameError("value_out_of_range", 0, `header highg.sample_count is ${sampleCount}, got ${describe(samples)} high-g samples`);
  }
  const frames = Math.ceil(samples.length / perFrame);
  const times = data!.frame_t_us;
  if (!Array.isArray(times) || times.length !== frames) {
    throw new FrameError("value_out_of_range", 0, `${samples.length} high-g samples in frames of ${perFrame} need ${frames} frame times, got ${describe(times)}`);
  }
  for (let f = 0; f < frames; f++) {
    const first = f * perFrame;
    const count = Math.min(perFrame, samples.length - first);
    const lenAt = beginFrame(w, FRAME_TYPE.highGSamples);
    w.put("u32", "first_index", first);
    w.put("u8", "count", count);
    w.put("i32", `highg frame ${f} t_first_us`, times[f]);
    for (let k = first; k < first + count; k++) {
      for (const v of checkArray(`highg[${k}]`, samples[k], 3)) w.put("i16", `highg[${k}]`, v);
    }
    endFrame(w, lenAt);
  }
}
