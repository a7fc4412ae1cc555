/** The 14-byte `status` characteristic value (SPEC §7). */

import { ByteWriter, describe, view } from "./bytes.js";
import { FrameError } from "./errors.js";
import { COMMAND_RESULTS, DEVICE_STATES, STATUS_BYTES, STATUS_VERSION } from "./gatt.js";
import type { Status } from "./types.js";

/** Decodes a status value; offsets are within the value. */
export function decodeStatus(value: Uint8Array): Status {
  if (value.length !== STATUS_BYTES) {
    throw new FrameError("bad_length", 0, `status must be ${STATUS_BYTES} bytes, got ${value.length}`);
  }
  const dv = view(value);
  const version = dv.getUint8(0);
  if (version !== STATUS_VERSION) {
    throw new FrameError("unknown_version", 0, `status_version ${STATUS_VERSION} expected, got ${version}`);
  }
  const state = DEVICE_STATES[dv.getUint8(1)];
  if (state === undefined) {
    throw new FrameError("bad_field", 1, `status state must be 0..${DEVICE_STATES.length - 1}, got ${dv.getUint8(1)}`);
  }
  const result = COMMAND_RESULTS[dv.getUint8(11)];
  if (result === undefined) {
    throw new FrameError("bad_field", 11, `status last_result must be 0..${COMMAND_RESULTS.length - 1}, got ${dv.getUint8(11)}`);
  }
  return {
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
}

export function encodeStatus(status: Status): Uint8Array {
  const state = DEVICE_STATES.indexOf(status.state);
  const result = COMMAND_RESULTS.indexOf(status.last_result);
  if (state < 0) throw new FrameError("value_out_of_range", 0, `state: expected one of ${DEVICE_STATES.join(", ")}, got ${describe(status.state)}`);
  if (result < 0) throw new FrameError("value_out_of_range", 0, `last_result: expected one of ${COMMAND_RESULTS.join(", ")}, got ${describe(status.last_result)}`);
  const fw = typeof status.firmware === "string" ? /^(\d{1,3})\.(\d{1,3})\.(\d{1,3})$/.exec(status.firmware) : null;
  if (fw === null) throw new FrameError("value_out_of_range", 0, `firmware: expected "major.minor.patch", got ${describe(status.firmware)}`);
  if (status.status_version !== STATUS_VERSION) {
    throw new FrameError("value_out_of_range", 0, `status_version: expected ${STATUS_VERSION}, got ${describe(status.status_version)}`);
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
  return w.bytes();
}
