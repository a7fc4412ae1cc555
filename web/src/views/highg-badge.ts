// "high-g" next to a peak speed the high-g add-on measured (issue 14): where the IMU clipped, the
// second accelerometer read the force, so the number is a measurement, not a reconstruction.
export interface SourcedThrow {
  accel_source?: string | null;
}

export const HIGHG_TITLE = "measured by the high-g accelerometer where the IMU clipped";

/** The badge's HTML, or "" when the IMU alone measured (or the throw predates the add-on). */
export function highgBadge(t: SourcedThrow): string {
  return t.accel_source === "highg" ? `<span class="badge highg" data-role="highg" title="${HIGHG_TITLE}">high-g</span>` : "";
}
