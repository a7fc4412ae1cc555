// Which part of the continuous recording belongs to a throw: from about 2 s before the motion
// starts to 1 s after it ends, cut at keyframes (a clip must start on one to decode).
import type { PathData } from "../scene/path-data";

export const BEFORE_MOTION_S = 2;
export const AFTER_MOTION_S = 1;
/** The hand is "moving" above this speed (a still hand reads a few cm/s of drift). */
export const MOTION_SPEED_MPS = 1.0;

export interface CaptureWindow {
  /** Capture time (s from the first sample). */
  from_s: number;
  to_s: number;
}

/** The motion on the capture's time axis, widened by BEFORE/AFTER; the whole capture when the
 * hand never moved past the threshold (a button press with no throw still gets its clip). */
export function clipWindow(path: Pick<PathData, "time_s" | "speed_mps"> | null, duration_s: number): CaptureWindow {
  let first = -1;
  let last = -1;
  if (path) {
    for (let i = 0; i < path.speed_mps.length; i++) {
      if ((path.speed_mps[i] ?? 0) > MOTION_SPEED_MPS) {
        if (first < 0) first = i;
        last = i;
      }
    }
  }
  if (!path || first < 0) return { from_s: -BEFORE_MOTION_S, to_s: duration_s + AFTER_MOTION_S };
  return { from_s: (path.time_s[first] ?? 0) - BEFORE_MOTION_S, to_s: (path.time_s[last] ?? duration_s) + AFTER_MOTION_S };
}

export interface ChunkTimes {
  /** performance.now() of the frame. */
  perf_ms: number;
  key: boolean;
}

/** Indexes [first, last] of the chunks to keep for [from, to] (performance.now() ms): first is
 * the last keyframe at or before `from` (or the first keyframe after it, if the recording
 * started later), last is the last chunk at or before `to`. Null when nothing overlaps. */
export function selectChunks(chunks: readonly ChunkTimes[], from_perf_ms: number, to_perf_ms: number): [number, number] | null {
  let first = -1;
  for (let i = 0; i < chunks.length; i++) {
    const c = chunks[i]!;
    if (!c.key) continue;
    if (c.perf_ms <= from_perf_ms) first = i;
    else {
      if (first < 0) first = i;
      break;
    }
  }
  if (first < 0) return null;
  let last = -1;
  for (let i = first; i < chunks.length; i++) if (chunks[i]!.perf_ms <= to_perf_ms) last = i;
  if (last < first) return null;
  return [first, last];
}
