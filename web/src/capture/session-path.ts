// A decoded capture or a server throw as the PathData the 3D view and the chart draw.
import type { TrajectoryArrays } from "../api/client";
import { trajectorySI, type LegacySession, type Session } from "../frame-spec";
import { pathFromArrays, type PathData } from "../scene/path-data";

/** The device's own trajectory frames (what the browser has right after the transfer). They run
 * forward in time whatever the device's pipeline did; an end-anchored capture (SPEC §4.7) was
 * reconstructed from the still that closes it, so its heights are measured from there. */
export function pathFromSession(session: Session, label = "this throw"): PathData | null {
  if (session.trajectory.length === 0) return null;
  const t = trajectorySI(session);
  const z = t.position_m[2];
  return pathFromArrays({
    start_z_m: session.header.end_anchored === true ? (z[z.length - 1] ?? 0) : null,
    time_s: t.time_s,
    x_m: t.position_m[0],
    y_m: t.position_m[1],
    z_m: t.position_m[2],
    speed_mps: t.speed_mps,
    vx_mps: t.velocity_mps[0],
    vy_mps: t.velocity_mps[1],
    vz_mps: t.velocity_mps[2],
    label,
  });
}

/** The thesis device sends no timing; it sampled at the LSM9DS1's 476 Hz. */
export const LEGACY_SAMPLE_RATE_HZ = 476;

export function pathFromLegacy(legacy: LegacySession, label = "thesis device"): PathData {
  const n = legacy.legacy.length;
  const col = (k: number) => legacy.legacy.map((row) => (row[k] ?? 0) / 100);
  return pathFromArrays({
    time_s: Array.from({ length: n }, (_, i) => i / LEGACY_SAMPLE_RATE_HZ),
    x_m: col(0),
    y_m: col(1),
    z_m: col(2),
    speed_mps: col(3),
    label,
  });
}

export function pathFromServer(
  arrays: TrajectoryArrays,
  release: { peak_time_s: number; release_height_m: number | null; wrist_height_m?: number | null },
  label: string,
): PathData {
  let release_index = 0;
  let best = Infinity;
  arrays.time_s.forEach((t, i) => {
    const d = Math.abs(t - release.peak_time_s);
    if (d < best) {
      best = d;
      release_index = i;
    }
  });
  const release_z = arrays.z_m[release_index] ?? 0;
  // The server measures the release height from the start position: that fixes where the start
  // is in this frame even if the path's first sample is not exactly it.
  return pathFromArrays({
    time_s: arrays.time_s,
    x_m: arrays.x_m,
    y_m: arrays.y_m,
    z_m: arrays.z_m,
    speed_mps: arrays.speed_mps,
    vx_mps: arrays.vx_mps,
    vy_mps: arrays.vy_mps,
    vz_mps: arrays.vz_mps,
    release_index,
    start_z_m: release.release_height_m === null ? null : release_z - release.release_height_m,
    wrist_height_m: release.wrist_height_m ?? null,
    label,
  });
}

export function peakSpeed_mps(path: PathData): number {
  return path.speed_mps[path.release_index] ?? 0;
}
