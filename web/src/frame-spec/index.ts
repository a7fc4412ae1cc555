/**
 * MOLADIS frame spec v1 codec (shared/frame_spec/SPEC.md). Import from here:
 *   import { decodeCaptureLog, Reassembler, GATT, FrameError } from "./frame-spec";
 * See README.md in this folder for the API summary.
 */

export { FrameError, FRAME_ERROR_CODES, isFrameError, type FrameErrorCode } from "./errors.js";
export * from "./gatt.js";
export type * from "./types.js";
export { crc32 } from "./crc32.js";
export { canonicalJson, parseJson, type JsonValue } from "./canonical-json.js";
export {
  decodeCaptureLog,
  encodeCaptureLog,
  splitRecords,
  streamToCaptureLog,
  type LogRecord,
} from "./capture-log.js";
export {
  canonicalStreamBytes,
  decodeSessionStream,
  encodeSessionStream,
  expectedTrajectoryCount,
  rawSampleBytes,
} from "./frame-codec.js";
export { decodeLegacyFrame, decodeLegacyLog, encodeLegacyLog } from "./legacy.js";
export { decodeStatus, encodeStatus } from "./status.js";
export { decodeCommand, encodeCommand } from "./commands.js";
export { decodeThrowSummary, encodeThrowSummary } from "./throw-summary.js";
export {
  commandFromCanonical,
  commandToCanonical,
  legacyFromCanonical,
  legacyToCanonical,
  sessionFromCanonical,
  sessionToCanonicalJson,
  statusFromCanonical,
  statusToCanonical,
  toCanonical,
} from "./canonical.js";
export { Reassembler, type PushResult, type ReassemblerProgress } from "./reassembler.js";
export { calibrate, sampleTimes, trajectorySI, type Axes, type CalibratedSamples, type TrajectorySI } from "./calibrate.js";
export { fromHex, toHex } from "./bytes.js";
