// The server's interval for the release speed, put on a path so the speed chart draws it as a
// band (issue 23). Only a real interval: both ends known and not a single point.
import type { PathData } from "../scene/path-data";

export interface ReleaseInterval {
  peak_speed_low_mps?: number | null;
  peak_speed_high_mps?: number | null;
}

export function releaseRange(t: ReleaseInterval): readonly [number, number] | null {
  const low = t.peak_speed_low_mps;
  const high = t.peak_speed_high_mps;
  if (low === null || low === undefined || high === null || high === undefined || !(high > low)) return null;
  return [low, high];
}

export function withReleaseRange<P extends PathData>(t: ReleaseInterval, path: P): P {
  path.release_range_mps = releaseRange(t);
  return path;
}
