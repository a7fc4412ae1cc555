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

/** The number alone in the unit ("21.20", "76.3"), for a table whose header names the unit. */
export function formatSpeedNumber(mps: number | null | undefined, unit: SpeedUnit = speedUnit()): string {
  if (mps === null || mps === undefined || !Number.isFinite(mps)) return "–";
  return (mps * UNIT_FACTOR[unit]).toFixed(UNIT_DIGITS[unit]);
}

/** A signed difference or rate in the unit: "+0.42 m/s", "−1.5 km/h". */
export function formatSpeedChange(mps: number | null | undefined, unit: SpeedUnit = speedUnit()): string {
  if (mps === null || mps === undefined || !Number.isFinite(mps)) return "–";
  const sign = mps > 0 ? "+" : mps < 0 ? "−" : "";
  return `${sign}${formatSpeed(Math.abs(mps), unit)}`;
}

/** "21.20 m/s (likely 20.60–21.90)" when the interval matters, else just the speed. */
export function formatSpeedWithInterval(mps: number | null | undefined, interval: SpeedInterval | null | undefined, unit: SpeedUnit = speedUnit()): string {
  const shown = shownInterval(mps, interval);
  if (!shown) return formatSpeed(mps, unit);
  return `${formatSpeed(mps, unit)} (likely ${formatSpeedNumber(shown[0], unit)}–${formatSpeedNumber(shown[1], unit)})`;
}

/** What the headline number is, in a coach's words: the peak speed of the hand at the wrist,
 * reached at release, which is what a throws coach calls release speed. */
export const SPEED_HEADLINE = "Release speed";
export const SPEED_HEADLINE_DETAIL = "the hand's peak speed at release, measured at the wrist";

/** Wider than this share of the speed, the range gets a one-line reason. */
export const RANGE_EXPLAINED_ABOVE_FRACTION = 0.03;

/** "likely between 21.0 and 21.5 m/s", or null when the range is the sensor's noise. */
export function rangeWords(mps: number | null | undefined, interval: SpeedInterval | null | undefined, unit: SpeedUnit = speedUnit()): string | null {
  const shown = shownInterval(mps, interval);
  if (!shown) return null;
  return `likely between ${formatSpeedNumber(shown[0], unit)} and ${formatSpeed(shown[1], unit)}`;
}

/** One line on why the range is wide, or null when it is narrow (or not shown). */
export function rangeReason(mps: number | null | undefined, interval: SpeedInterval | null | undefined): string | null {
  const shown = shownInterval(mps, interval);
  if (!shown || mps === null || mps === undefined) return null;
  if (shown[1] - shown[0] <= RANGE_EXPLAINED_ABOVE_FRACTION * Math.abs(mps)) return null;
  return isReconstructed(interval)
    ? "Wide because the wrist sensor saturated near release: the top of the peak was estimated, so trust the range more than the single number."
    : "Wide because the sensor data around release leave doubt about the exact peak: trust the range more than the single number.";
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
