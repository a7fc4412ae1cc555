/**
 * The one error type of the frame codec. `code` is from the shared list in
 * shared/frame_spec/spec.json (SPEC §11), identical in the C++ and Python codecs, so
 * the three implementations can be compared by code and offset alone.
 */

import { ERROR_CODES } from "./spec-constants.js";

/** Generated from spec.json (spec-constants.ts). */
export const FRAME_ERROR_CODES = ERROR_CODES;

export type FrameErrorCode = (typeof FRAME_ERROR_CODES)[number];

export class FrameError extends Error {
  override readonly name = "FrameError";
  /** Shared error code (SPEC §11). */
  readonly code: FrameErrorCode;
  /**
   * Byte offset of the problem: in the capture log for logs (SPEC §5.1), in the value for
   * status and commands; 0 for encoder and JSON-input errors that have no byte position.
   */
  readonly offset: number;

  constructor(code: FrameErrorCode, offset: number, message: string, options?: { cause?: unknown }) {
    super(`${code} at byte ${offset}: ${message}`, options);
    this.code = code;
    this.offset = offset;
  }
}

export function isFrameError(value: unknown): value is FrameError {
  return value instanceof FrameError;
}
