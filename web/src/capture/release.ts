// Release angle and height from a path alone (the device's trajectory, before the server has
// its own figures): height above the start position, angle of the hand's velocity above the
// horizontal at release, from the neighbouring samples.
import type { PathData } from "../scene/path-data";

export interface ReleaseFigures {
  height_above_start_m: number;
  angle_deg: number | null;
}

export function releaseFromPath(path: PathData): ReleaseFigures {
  const r = path.release_index;
  const n = path.time_s.length;
  const a = Math.max(0, r - 1);
  const b = Math.min(n - 1, r + 1);
  const dt = (path.time_s[b] ?? 0) - (path.time_s[a] ?? 0);
  const height_above_start_m = (path.z_m[r] ?? 0) - path.start_z_m;
  if (b === a || dt <= 0) return { height_above_start_m, angle_deg: null };
  const vx = ((path.x_m[b] ?? 0) - (path.x_m[a] ?? 0)) / dt;
  const vy = ((path.y_m[b] ?? 0) - (path.y_m[a] ?? 0)) / dt;
  const vz = ((path.z_m[b] ?? 0) - (path.z_m[a] ?? 0)) / dt;
  return { height_above_start_m, angle_deg: (Math.atan2(vz, Math.hypot(vx, vy)) * 180) / Math.PI };
}
