/**
 * The throw summary (the `throws` characteristic, SPEC §7.1): 20 bytes about one held throw, so one
 * fits a notification at the minimum MTU. Layout and flags come from spec-constants.ts.
 */

import { ByteWriter, describe, view } from "./bytes.js";
import { FrameError } from "./errors.js";
import { SUMMARY_BYTES, SUMMARY_FLAGS, SUMMARY_NO_SPEED, SUMMARY_OFFSETS as AT, SUMMARY_VERSION } from "./spec-constants.js";
import type { ThrowSummary } from "./types.js";

const KNOWN_FLAGS = SUMMARY_FLAGS.detected | SUMMARY_FLAGS.has_interval;

/** Checks in order: length, version, flags (unknown bits, has_interval against the bounds). */
export function decodeThrowSummary(value: Uint8Array): ThrowSummary {
  if (value.length !== SUMMARY_BYTES) {
    throw new FrameError("bad_length", 0, `throw summary must be ${SUMMARY_BYTES} bytes, got ${value.length}`);
  }
  const dv = view(value);
  const version = dv.getUint8(AT.summary_version);
  if (version !== SUMMARY_VERSION) throw new FrameError("unknown_version", 0, `summary_version ${SUMMARY_VERSION} expected, got ${version}`);
  const flags = dv.getUint8(AT.flags);
  if ((flags & ~KNOWN_FLAGS) !== 0) {
    throw new FrameError("bad_field", AT.flags, `throw summary flags must use bits of 0x${KNOWN_FLAGS.toString(16)}, got 0x${flags.toString(16)}`);
  }
  const low = dv.getUint16(AT.peak_speed_low_cmps, true);
  const high = dv.getUint16(AT.peak_speed_high_cmps, true);
  const hasInterval = (flags & SUMMARY_FLAGS.has_interval) !== 0;
  if (hasInterval !== (low !== SUMMARY_NO_SPEED || high !== SUMMARY_NO_SPEED)) {
    throw new FrameError("bad_field", AT.flags, `throw summary has_interval is ${hasInterval} but the bounds are ${low}..${high} (65535 = none)`);
  }
  return {
    summary_version: version,
    throw_id: dv.getUint16(AT.throw_id, true),
    detected: (flags & SUMMARY_FLAGS.detected) !== 0,
    has_interval: hasInterval,
    release_unix_ms: dv.getBigUint64(AT.release_unix_ms, true),
    peak_speed_cmps: dv.getUint16(AT.peak_speed_cmps, true),
    peak_speed_low_cmps: low,
    peak_speed_high_cmps: high,
    sample_count: dv.getUint16(AT.sample_count, true),
  };
}

export function encodeThrowSummary(s: ThrowSummary): Uint8Array {
  if (s.summary_version !== SUMMARY_VERSION) {
    throw new FrameError("value_out_of_range", 0, `summary_version: expected ${SUMMARY_VERSION}, got ${describe(s.summary_version)}`);
  }
  const hasInterval = s.peak_speed_low_cmps !== SUMMARY_NO_SPEED || s.peak_speed_high_cmps !== SUMMARY_NO_SPEED;
  const w = new ByteWriter();
  w.put("u8", "summary_version", s.summary_version);
  w.put("u8", "flags", (s.detected ? SUMMARY_FLAGS.detected : 0) | (hasInterval ? SUMMARY_FLAGS.has_interval : 0));
  w.put("u16", "throw_id", s.throw_id);
  w.putU64("release_unix_ms", s.release_unix_ms);
  w.put("u16", "peak_speed_cmps", s.peak_speed_cmps);
  w.put("u16", "peak_speed_low_cmps", s.peak_speed_low_cmps);
  w.put("u16", "peak_speed_high_cmps", s.peak_speed_high_cmps);
  w.put("u16", "sample_count", s.sample_count);
  return w.bytes();
}
