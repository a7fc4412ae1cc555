import { describe, expect, it } from "vitest";

import { FRAME_ERROR_CODES } from "./errors.js";
import * as G from "./gatt.js";
import { readSpecJson } from "./test-support.js";

// spec.json is read at test time, so a change to it that gatt.ts does not follow fails here.
const spec = readSpecJson() as any;
const hex16 = (s: string) => parseInt(s, 16);

describe("gatt.ts matches shared/frame_spec/spec.json", () => {
  it("UUIDs and names", () => {
    expect(G.GATT.service).toBe(spec.gatt.service);
    expect(G.GATT.data).toBe(spec.gatt.data);
    expect(G.GATT.control).toBe(spec.gatt.control);
    expect(G.GATT.status).toBe(spec.gatt.status);
    expect(G.GATT.deviceInformation).toBe(hex16(spec.gatt.device_information));
    expect(G.GATT.battery).toBe(hex16(spec.gatt.battery));
    expect(G.GATT.namePrefix).toBe(spec.gatt.name_prefix);
    expect(G.LEGACY_GATT).toEqual({ service: spec.legacy.service, characteristic: spec.legacy.characteristic, name: spec.legacy.name });
  });
  it("transport", () => {
    expect(G.SPEC_VERSION).toBe(spec.spec_version);
    expect(G.TRANSPORT).toEqual({
      minMtu: spec.transport.min_mtu,
      maxMtu: spec.transport.max_mtu,
      attOverheadBytes: spec.transport.att_overhead_bytes,
      notificationHeaderBytes: spec.transport.notification_header_bytes,
      recordLengthMin: spec.transport.record_length_min,
      recordLengthMax: spec.transport.record_length_max,
    });
    expect(G.chunkBytesForMtu(23)).toBe(18);
    expect(G.chunkBytesForMtu(247)).toBe(242);
    expect(G.chunkBytesForMtu(517)).toBe(242);
  });
  it("frames", () => {
    expect(G.FRAME_HEADER_BYTES).toBe(spec.frame_header_bytes);
    expect(G.FRAME_TYPE).toEqual({
      sessionHeader: spec.frame_types.session_header,
      rawSamples: spec.frame_types.raw_samples,
      trajectory: spec.frame_types.trajectory,
      sessionEnd: spec.frame_types.session_end,
      highGSamples: spec.frame_types.highg_samples,
    });
    expect(G.SPEC_VERSION_HIGHG).toBe(spec.spec_version_highg);
    expect(G.SESSION_HEADER_V2_BODY_BYTES).toBe(spec.session_header.body_bytes_v2);
    expect(G.HIGHG_PREFIX_BYTES).toBe(spec.highg_samples.prefix_bytes);
    expect(G.HIGHG_SAMPLE_BYTES).toBe(spec.highg_samples.sample_bytes);
    expect(G.HIGHG_PARTS).toEqual(spec.highg_parts);
    expect(G.SESSION_HEADER_BODY_BYTES).toBe(spec.session_header.body_bytes);
    expect(G.FLAG_HAS_MAG).toBe(spec.session_header.flags.has_mag);
    expect(G.SESSION_END_BODY_BYTES).toBe(spec.session_end.body_bytes);
    expect(G.SAMPLES_PREFIX_BYTES).toBe(spec.raw_samples.prefix_bytes);
    expect(G.RAW_SAMPLE_BYTES).toBe(spec.raw_samples.sample_bytes);
    expect(G.RAW_SAMPLE_BYTES_WITH_MAG).toBe(spec.raw_samples.sample_bytes_with_mag);
    expect(G.TRAJECTORY_SAMPLE_BYTES).toBe(spec.trajectory.sample_bytes);
    expect(G.SENSOR_MODELS).toEqual(spec.sensor_models);
    // JSON object keys are strings; the table's numeric keys compare equal after JSON.
    expect(JSON.parse(JSON.stringify(G.SENSOR_SCALES))).toEqual(spec.sensor_scales);
  });
  it("header field offsets used by the decoder", () => {
    const offsets = Object.fromEntries(spec.session_header.fields.map((f: [string, number]) => [f[0], f[1]]));
    // The literal offsets in frame-codec.ts's readHeaderBody.
    expect(offsets).toMatchObject({
      spec_version: 0, sensor_model: 1, device_id: 2, firmware: 8, flags: 11, capture_id: 12,
      sample_count: 14, odr_mhz: 18, accel_range_g: 22, gyro_range_dps: 24, mag_range_uT: 26,
      accel_scale_ng: 28, gyro_scale_udps: 32, mag_scale_pT: 36, start_unix_ms: 40,
      start_uptime_ms: 48, raw_per_frame: 52, traj_per_frame: 53, traj_stride: 54, reserved: 55,
      "calibration.id": 56, "calibration.accel_bias": 60, "calibration.accel_gain_ppm": 66,
      "calibration.gyro_bias": 78, "calibration.gyro_gain_ppm": 84, "calibration.mag_hard_iron": 96,
      "calibration.mag_soft_iron_ppm": 102,
    });
  });
  it("commands, status, legacy", () => {
    // signed captures (SPEC §13) and the vault keep their commands in their own sections of spec.json
    const allCommands = { ...spec.commands, ...spec.signed_captures.commands, ...spec.vault.commands };
    for (const [name, c] of Object.entries<any>(allCommands)) {
      expect(G.COMMAND_OPS[name as G.CommandName]).toBe(c.op);
      const bytes = c.fields.reduce((n: number, f: [string, string]) => n + ({ u8: 1, u16: 2, u32: 4, u64: 8, bytes32: 32 } as any)[f[1]], 0);
      expect(G.COMMAND_BODY_BYTES[name as G.CommandName]).toBe(bytes);
    }
    expect(Object.keys(G.COMMAND_OPS).sort()).toEqual(Object.keys(allCommands).sort());
    const ops = Object.values<any>(allCommands).map((c) => c.op);
    expect(new Set(ops).size).toBe(ops.length);
    expect(G.STATUS_BYTES_BY_VERSION[2]).toBe(spec.status.bytes);
    expect(G.STATUS_BYTES).toBe(spec.vault.status_v3.bytes);
    expect(G.GATT.throws).toBe(spec.vault.gatt.throws);
    expect([...G.DEVICE_STATES]).toEqual(spec.status.states);
    expect([...G.COMMAND_RESULTS]).toEqual(spec.status.results);
    expect(G.LEGACY_FRAME_BYTES).toBe(spec.legacy.frame_bytes);
    expect(G.LEGACY_FIELD_CHARS).toBe(spec.legacy.field_chars);
  });
  it("error codes", () => expect([...FRAME_ERROR_CODES]).toEqual(spec.error_codes));
});
