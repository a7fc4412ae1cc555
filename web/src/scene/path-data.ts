// What the 3D view and the chart draw, whichever source it came from: the device's trajectory
// frames (live capture), the server's trajectory (history) or a legacy thesis log.

export interface PathData {
  time_s: Float64Array;
  x_m: Float64Array;
  y_m: Float64Array;
  z_m: Float64Array;
  speed_mps: Float64Array;
  /** The hand's velocity (earth frame, m/s) where the source has it (device trajectory frames,
   * server trajectory); null for a legacy thesis log. The release angle is read from it. */
  velocity_mps: readonly [Float64Array, Float64Array, Float64Array] | null;
  /** Index of the release (peak speed unless the server says otherwise). */
  release_index: number;
  /** Height of the start position (the still hand before the throw) in the path's frame: the
   * server's release height is measured from it. */
  start_z_m: number;
  /** The athlete's standing wrist height when their profile has it: the ground lies that far
   * below the start position. Null: a typical height is assumed (and said). */
  wrist_height_m: number | null;
  label: string;
  /** Where the release speed likely lies (the server's interval, m/s) once known; the speed
   * chart draws it as a band. Absent or null: no band. */
  release_range_mps?: readonly [number, number] | null;
}

/** Ground below the start position when the athlete's own wrist height is not known: an
 * adult's wrist, standing with the arm hanging, is about 0.45 of their height. */
export const TYPICAL_STANDING_WRIST_HEIGHT_M = 0.85;

/** The ground's height in the path's frame; both pages draw it from here. */
export function groundZ_m(path: Pick<PathData, "start_z_m" | "wrist_height_m">): number {
  return path.start_z_m - (path.wrist_height_m ?? TYPICAL_STANDING_WRIST_HEIGHT_M);
}

export function indexOfMax(values: ArrayLike<number>): number {
  let best = 0;
  for (let i = 1; i < values.length; i++) if ((values[i] ?? -Infinity) > (values[best] ?? -Infinity)) best = i;
  return best;
}

export function pathFromArrays(input: {
  time_s: ArrayLike<number>;
  x_m: ArrayLike<number>;
  y_m: ArrayLike<number>;
  z_m: ArrayLike<number>;
  speed_mps: ArrayLike<number>;
  vx_mps?: ArrayLike<number> | null;
  vy_mps?: ArrayLike<number> | null;
  vz_mps?: ArrayLike<number> | null;
  release_index?: number | null;
  start_z_m?: number | null;
  wrist_height_m?: number | null;
  label?: string;
}): PathData {
  const n = input.time_s.length;
  for (const [name, arr] of Object.entries(input)) {
    if (arr && typeof arr === "object" && "length" in arr && (arr as ArrayLike<number>).length !== n) {
      throw new Error(`path arrays differ in length: time_s has ${n} samples, ${name} has ${(arr as ArrayLike<number>).length}`);
    }
  }
  if (n === 0) throw new Error("path has no samples");
  const speed = Float64Array.from(input.speed_mps);
  return {
    time_s: Float64Array.from(input.time_s),
    x_m: Float64Array.from(input.x_m),
    y_m: Float64Array.from(input.y_m),
    z_m: Float64Array.from(input.z_m),
    speed_mps: speed,
    velocity_mps:
      input.vx_mps && input.vy_mps && input.vz_mps
        ? [Float64Array.from(input.vx_mps), Float64Array.from(input.vy_mps), Float64Array.from(input.vz_mps)]
        : null,
    release_index: input.release_index ?? indexOfMax(speed),
    start_z_m: input.start_z_m ?? Number(input.z_m[0] ?? 0),
    wrist_height_m: input.wrist_height_m ?? null,
    label: input.label ?? "throw",
  };
}

/** The sample at or just before `t_s` (binary search; time is increasing). */
export function indexAtTime(path: PathData, t_s: number): number {
  let lo = 0;
  let hi = path.time_s.length - 1;
  if (t_s <= (path.time_s[0] ?? 0)) return 0;
  if (t_s >= (path.time_s[hi] ?? 0)) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if ((path.time_s[mid] ?? 0) <= t_s) lo = mid;
    else hi = mid;
  }
  return lo;
}
