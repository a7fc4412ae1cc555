// Release angle and height from a path alone (the device's trajectory, before the server has
// its own figures). One definition on every side (ALGORITHM.md step 11.4, the server's
// release_metrics): the angle of the hand's velocity at the release sample above the horizontal,
// atan2(vz, hypot(vx, vy)). Differencing strided positions instead reads the chord of a curving
// path, several degrees off the tangent on a discus throw's sweep.
import type { PathData } from "../scene/path-data";

export interface ReleaseFigures {
  height_above_start_m: number;
  /** Null when the path carries no velocity (a legacy thesis log) or the hand is not moving. */
  angle_deg: number | null;
}

export function releaseAngle_deg(vx_mps: number, vy_mps: number, vz_mps: number): number | null {
  const horizontal = Math.hypot(vx_mps, vy_mps);
  if (horizontal === 0 && vz_mps === 0) return null;
  return (Math.atan2(vz_mps, horizontal) * 180) / Math.PI;
}

export function releaseFromPath(path: PathData): ReleaseFigures {
  const r = path.release_index;
  const height_above_start_m = (path.z_m[r] ?? 0) - path.start_z_m;
  if (path.velocity_mps === null) return { height_above_start_m, angle_deg: null };
  const [vx, vy, vz] = path.velocity_mps;
  return { height_above_start_m, angle_deg: releaseAngle_deg(vx[r] ?? 0, vy[r] ?? 0, vz[r] ?? 0) };
}
