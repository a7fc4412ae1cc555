/**
 * The `status` characteristic value (SPEC §7): 14 bytes in version 1, 18 in version 2
 * (imu, highg, free_heap_bytes appended). Decoders accept both; encoders write the version the
 * value names (2 for a device; 1 only to re-encode an old device's value).
 */

import { ByteWriter, describe, view } from "./bytes.js";
import { FrameError } from "./errors.js";
import { COMMAND_RESULTS, DEVICE_MODES, DEVICE_STATES, STATUS_BYTES_BY_VERSION, STATUS_HIGHG, STATUS_IMUS } from "./gatt.js";
import { STATUS_OFFSETS as AT, VAULT_FLAGS } from "./spec-constants.js";
import type { Status } from "./types.js";

const KNOWN_LENGTHS = [...new Set(Object.values(STATUS_BYTES_BY_VERSION))].sort((a, b) => a - b);
const VERSIONS = Object.keys(STATUS_BYTES_BY_VERSION).join(" or ");
const VAULT_FLAGS_KNOWN = VAULT_FLAGS.continuous | VAULT_FLAGS.full | VAULT_FLAGS.storage_error;

/** Decodes a status value; offsets are within the value. Checks in SPEC §7's order. */
export function decodeStatus(value: Uint8Array): Status {
  if (!KNOWN_LENGTHS.includes(value.length)) {
    throw new FrameError("bad_length", 0, `status must be ${KNOWN_LENGTHS.join(" or ")} bytes, got ${value.length}`);
  }
  const dv = view(value);
  const version = dv.getUint8(0);
  const versionBytes = STATUS_BYTES_BY_VERSION[version];
  if (versionBytes === undefined) {
    throw new FrameError("unknown_version", 0, `status_version ${VERSIONS} expected, got ${version}`);
  }
  if (value.length !== versionBytes) {
    throw new FrameError("bad_length", 0, `status version ${version} must be ${versionBytes} bytes, got ${value.length}`);
  }
  const state = DEVICE_STATES[dv.getUint8(1)];
  if (state === undefined) {
    throw new FrameError("bad_field", 1, `status state must be 0..${DEVICE_STATES.length - 1}, got ${dv.getUint8(1)}`);
  }
  const result = COMMAND_RESULTS[dv.getUint8(11)];
  if (result === undefined) {
    throw new FrameError("bad_field", 11, `status last_result must be 0..${COMMAND_RESULTS.length - 1}, got ${dv.getUint8(11)}`);
  }
  const status: Status = {
    status_version: version,
    state,
    battery_pct: dv.getUint8(2),
    firmware: `${dv.getUint8(3)}.${dv.getUint8(4)}.${dv.getUint8(5)}`,
    mtu: dv.getUint16(6, true),
    captures_held: dv.getUint8(8),
    oldest_capture_id: dv.getUint16(9, true),
    last_result: result,
    last_peak_speed_cmps: dv.getUint16(12, true),
  };
  if (version === 1) return status;
  const imu = STATUS_IMUS[dv.getUint8(14)];
  if (imu === undefined) {
    throw new FrameError("bad_field", 14, `status imu must be 0..${STATUS_IMUS.length - 1}, got ${dv.getUint8(14)}`);
  }
  const highg = STATUS_HIGHG[dv.getUint8(15)];
  if (highg === undefined) {
    throw new FrameError("bad_field", 15, `status highg must be 0..${STATUS_HIGHG.length - 1}, got ${dv.getUint8(15)}`);
  }
  const v2: Status = { ...status, imu, highg, free_heap_bytes: dv.getUint16(16, true) };
  if (version === 2) return v2;
  const flags = dv.getUint8(AT.vault_flags);
  if ((flags & ~VAULT_FLAGS_KNOWN) !== 0) {
    throw new FrameError("bad_field", AT.vault_flags, `status vault_flags must use bits of 0x${VAULT_FLAGS_KNOWN.toString(16)}, got 0x${flags.toString(16)}`);
  }
  return {
    ...v2,
    mode: DEVICE_MODES[flags & VAULT_FLAGS.continuous]!,
    vault_capacity: dv.getUint8(AT.vault_capacity),
    vault_full: (flags & VAULT_FLAGS.full) !== 0,
    vault_storage_error: (flags & VAULT_FLAGS.storage_error) !== 0,
  };
}

export function encodeStatus(status: Status): Uint8Array {
  const state = DEVICE_STATES.indexOf(status.state);
  const result = COMMAND_RESULTS.indexOf(status.last_result);
  if (state < 0) throw new FrameError("value_out_of_range", 0, `state: expected one of ${DEVICE_STATES.join(", ")}, got ${describe(status.state)}`);
  if (result < 0) throw new FrameError("value_out_of_range", 0, `last_result: expected one of ${COMMAND_RESULTS.join(", ")}, got ${describe(status.last_result)}`);
  const fw = typeof status.firmware === "string" ? /^(\d{1,3})\.(\d{1,3})\.(\d{1,3})$/.exec(status.firmware) : null;
  if (fw === null) throw new FrameError("value_out_of_range", 0, `firmware: expected "major.minor.patch", got ${describe(status.firmware)}`);
  if (status.status_version !== 1 && status.status_version !== 2 && status.status_version !== 3) {
    throw new FrameError("value_out_of_range", 0, `status_version: expected ${VERSIONS}, got ${describe(status.status_version)}`);
  }
  const w = new ByteWriter();
  w.put("u8", "status_version", status.status_version);
  w.put("u8", "state", state);
  w.put("u8", "battery_pct", status.battery_pct);
  for (let k = 1; k <= 3; k++) w.put("u8", "firmware", Number(fw[k]));
  w.put("u16", "mtu", status.mtu);
  w.put("u8", "captures_held", status.captures_held);
  w.put("u16", "oldest_capture_id", status.oldest_capture_id);
  w.put("u8", "last_result", result);
  w.put("u16", "last_peak_speed_cmps", status.last_peak_speed_cmps);
  if (status.status_version >= 2) {
    const imu = STATUS_IMUS.indexOf(status.imu as (typeof STATUS_IMUS)[number]);
    const highg = STATUS_HIGHG.indexOf(status.highg as (typeof STATUS_HIGHG)[number]);
    if (imu < 0) throw new FrameError("value_out_of_range", 0, `imu: expected one of ${STATUS_IMUS.join(", ")}, got ${describe(status.imu)}`);
    if (highg < 0) throw new FrameError("value_out_of_range", 0, `highg: expected one of ${STATUS_HIGHG.join(", ")}, got ${describe(status.highg)}`);
    w.put("u8", "imu", imu);
    w.put("u8", "highg", highg);
    w.put("u16", "free_heap_bytes", status.free_heap_bytes);
  }
  if (status.status_version === 3) {
    const mode = DEVICE_MODES.indexOf(status.mode as (typeof DEVICE_MODES)[number]);
    if (mode < 0) throw new FrameError("value_out_of_range", 0, `mode: expected one of ${DEVICE_MODES.join(", ")}, got ${describe(status.mode)}`);
    const flags = (mode === 1 ? VAULT_FLAGS.continuous : 0) | (status.vault_full ? VAULT_FLAGS.full : 0) | (status.vault_storage_error ? VAULT_FLAGS.storage_error : 0);
    w.put("u8", "vault_flags", flags);
    w.put("u8", "vault_capacity", status.vault_capacity ?? 0);
  }
  return w.bytes();
}
