// How a speed is written everywhere in the app: in the coach's unit (m/s or km/h, a setting kept
// on this phone), with the server's interval when it is wider than the sensor noise, and marked
// when the peak was reconstructed (the accelerometer clipped and the pipeline filled it in).

export type SpeedUnit = "mps" | "kmh";

const UNIT_KEY = "moladis.speed_unit";
const UNIT_LABEL: Record<SpeedUnit, string> = { mps: "m/s", kmh: "km/h" };
const UNIT_FACTOR: Record<SpeedUnit, number> = { mps: 1, kmh: 3.6 };
const UNIT_DIGITS: Record<SpeedUnit, number> = { mps: 2, kmh: 1 };
/** Below this relative width the interval is the sensor's noise and not worth a coach's eye. */
export const INTERVAL_SHOWN_ABOVE_FRACTION = 0.01;

/** The interval fields the kinematics issue adds to throws and trend/PB/leaderboard rows; read
 * as optional until every server sends them. */
export interface SpeedInterval {
  peak_speed_mps?: number | null;
  peak_speed_low_mps?: number | null;
  peak_speed_high_mps?: number | null;
  peak_speed_reconstructed?: boolean | null;
}

export function speedUnit(): SpeedUnit {
  try {
    return localStorage.getItem(UNIT_KEY) === "kmh" ? "kmh" : "mps";
  } catch {
    return "mps";
  }
}

export function setSpeedUnit(unit: SpeedUnit): void {
  localStorage.setItem(UNIT_KEY, unit);
}

export function unitLabel(unit: SpeedUnit = speedUnit()): string {
  return UNIT_LABEL[unit];
}

/** m/s → the unit's number (charts scale their values with it). */
export function speedFactor(unit: SpeedUnit = speedUnit()): number {
  return UNIT_FACTOR[unit];
}

/** "21.20 m/s" or "76.3 km/h"; "–" when there is no number. */
export function formatSpeed(mps: number | null | undefined, unit: SpeedUnit = speedUnit()): string {
  if (mps === null || mps === undefined || !Number.isFinite(mps)) return "–";
  return `${(mps * UNIT_FACTOR[unit]).toFixed(UNIT_DIGITS[unit])} ${UNIT_LABEL[unit]}`;
}

/** The interval to show, or null when it is missing or no wider than the noise. */
export function shownInterval(mps: number | null | undefined, interval: SpeedInterval | null | undefined): [number, number] | null {
  const low = interval?.peak_speed_low_mps;
  const high = interval?.peak_speed_high_mps;
  if (mps === null || mps === undefined || low === null || low === undefined || high === null || high === undefined) return null;
  if (!Number.isFinite(low) || !Number.isFinite(high) || high < low) return null;
  return high - low > INTERVAL_SHOWN_ABOVE_FRACTION * Math.abs(mps) ? [low, high] : null;
}

/** "21.20 m/s (20.60–21.90)" when the interval matters, else just the speed. */
export function formatSpeedWithInterval(mps: number | null | undefined, interval: SpeedInterval | null | undefined, unit: SpeedUnit = speedUnit()): string {
  const shown = shownInterval(mps, interval);
  if (!shown) return formatSpeed(mps, unit);
  const f = UNIT_FACTOR[unit];
  const d = UNIT_DIGITS[unit];
  return `${formatSpeed(mps, unit)} (${(shown[0] * f).toFixed(d)}–${(shown[1] * f).toFixed(d)})`;
}

export function isReconstructed(interval: SpeedInterval | null | undefined): boolean {
  return interval?.peak_speed_reconstructed === true;
}

/** The mark beside a reconstructed peak, with its explanation for a hover or a screen reader. */
export const RECONSTRUCTED_MARK = "≈";
export const RECONSTRUCTED_TITLE = "reconstructed: the accelerometer clipped near the peak, so the peak was estimated (the interval says how well)";

/** HTML for a speed cell: the speed (with interval) and the reconstructed mark when it applies. */
export function speedHtml(mps: number | null | undefined, interval: SpeedInterval | null | undefined, unit: SpeedUnit = speedUnit()): string {
  const text = formatSpeedWithInterval(mps, interval, unit);
  return isReconstructed(interval)
    ? `<span class="reconstructed" title="${RECONSTRUCTED_TITLE}" data-reconstructed="true">${RECONSTRUCTED_MARK}${text}</span>`
    : text;
}
