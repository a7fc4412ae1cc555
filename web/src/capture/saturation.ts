// Which samples count as saturated: SPEC 4.6, the one rule the server's pipeline applies too
// (server/moladis/kinematics/clipping.py, ALGORITHM.md step 1). Pure functions on calibrated
// values so the shared vectors (shared/frame_spec/clipping_vectors.json) test them directly.

export const CLIP_NEAR_RANGE = 0.95; // a flat top at >= 95 % of the nominal range is saturation
export const CLIP_TOLERANCE = 1e-4; // relative: a saturated sensor repeats the same count
export const CLIP_MIN_SAMPLES = 3;
export const CLIP_ANY_RANGE_MIN_G = 2.0; // below this a side never clipped
export const CLIP_ANY_RANGE_SAMPLES = 5; // a flat top below the range (read with the wrong range) ...
export const CLIP_ANY_RANGE_MIN_LSB = 1000; // ... at least this many LSB up
export const GYRO_OVER_RANGE = 0.995; // of the nominal gyroscope range

function lsbOf(values: ArrayLike<number>): number {
  const sorted = Float64Array.from(values).sort();
  let step = Infinity;
  for (let i = 1; i < sorted.length; i++) {
    const d = sorted[i]! - sorted[i - 1]!;
    if (d > 0 && d < step) step = d;
  }
  return Number.isFinite(step) ? step : 0;
}

/** One axis: true where the reading sits on a saturated flat top (either sign). */
export function clippedSamples(values_g: ArrayLike<number>, accel_range_g: number): boolean[] {
  const n = values_g.length;
  const out = new Array<boolean>(n).fill(false);
  let lsb: number | null = null;
  for (const sign of [-1, 1]) {
    let top = -Infinity;
    for (let k = 0; k < n; k++) top = Math.max(top, sign * values_g[k]!);
    if (!(top >= CLIP_ANY_RANGE_MIN_G)) continue;
    const at = (k: number) => sign * values_g[k]! >= top * (1 - CLIP_TOLERANCE);
    let count = 0;
    for (let k = 0; k < n; k++) if (at(k)) count++;
    let clipped: boolean;
    if (top >= CLIP_NEAR_RANGE * accel_range_g) clipped = count >= CLIP_MIN_SAMPLES;
    else {
      lsb ??= lsbOf(values_g);
      clipped = count >= CLIP_ANY_RANGE_SAMPLES && top >= CLIP_ANY_RANGE_MIN_LSB * lsb;
    }
    if (clipped) for (let k = 0; k < n; k++) if (at(k)) out[k] = true;
  }
  return out;
}

/** One axis of the gyroscope: true where it reached the end of its range. */
export function gyroOverRange(values_dps: ArrayLike<number>, gyro_range_dps: number): boolean[] {
  return Array.from(values_dps, (w) => Math.abs(w) >= GYRO_OVER_RANGE * gyro_range_dps);
}
