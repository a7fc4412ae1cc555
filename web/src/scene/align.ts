// Two throws compared "aligned at release": the second is moved so that its release happens at
// the same time, at the same place on the ground and in the same horizontal direction as the
// first's. Heights stay each throw's own above its start position, so a higher release shows
// as a release point above the other one.
import type { PathData } from "./path-data";

/** Horizontal direction of travel at sample i (radians from +x), from its neighbours. */
export function headingAt(path: PathData, i: number): number {
  const n = path.time_s.length;
  const a = Math.max(0, i - 1);
  const b = Math.min(n - 1, i + 1);
  const dx = (path.x_m[b] ?? 0) - (path.x_m[a] ?? 0);
  const dy = (path.y_m[b] ?? 0) - (path.y_m[a] ?? 0);
  return dx === 0 && dy === 0 ? 0 : Math.atan2(dy, dx);
}

export function alignAtRelease(main: PathData, other: PathData): PathData {
  const rm = main.release_index;
  const ro = other.release_index;
  const dt = (main.time_s[rm] ?? 0) - (other.time_s[ro] ?? 0);
  const turn = headingAt(main, rm) - headingAt(other, ro);
  const [cos, sin] = [Math.cos(turn), Math.sin(turn)];
  const ox = other.x_m[ro] ?? 0;
  const oy = other.y_m[ro] ?? 0;
  const mx = main.x_m[rm] ?? 0;
  const my = main.y_m[rm] ?? 0;
  const dz = main.start_z_m - other.start_z_m;
  const n = other.time_s.length;
  const x = new Float64Array(n);
  const y = new Float64Array(n);
  const z = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    const px = (other.x_m[i] ?? 0) - ox;
    const py = (other.y_m[i] ?? 0) - oy;
    x[i] = mx + cos * px - sin * py;
    y[i] = my + sin * px + cos * py;
    z[i] = (other.z_m[i] ?? 0) + dz;
  }
  return {
    ...other,
    time_s: other.time_s.map((t) => t + dt),
    x_m: x,
    y_m: y,
    z_m: z,
    start_z_m: main.start_z_m,
  };
}
