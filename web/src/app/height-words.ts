// The release height as what it is: the server measures it from the start position (the still
// hand before the throw), not from the ground. With the athlete's standing wrist height (their
// profile, optional) it becomes a height above the ground.
import { fmt } from "./dom";

export interface HeightWords {
  /** The main figure, e.g. "1.02 m above the ground" or "0.17 m above the start position". */
  text: string;
  /** The other reading, when there is one, e.g. "0.17 m above the start position". */
  detail: string | null;
  /** The number shown in `text`, for tests. */
  value_m: number | null;
}

/** Said plainly when the athlete's standing wrist height is missing. */
export const UNKNOWN_GROUND = "measured from where the hand was held still before the throw; set the athlete's standing wrist height (History) to read it from the ground";

export function releaseHeightWords(releaseAboveStart_m: number | null | undefined, standingWrist_m: number | null | undefined): HeightWords {
  if (releaseAboveStart_m === null || releaseAboveStart_m === undefined || !Number.isFinite(releaseAboveStart_m)) {
    return { text: "–", detail: null, value_m: null };
  }
  const aboveStart = `${fmt(releaseAboveStart_m, 2, "m")} above the start position`;
  if (standingWrist_m === null || standingWrist_m === undefined) {
    return { text: `${aboveStart} (height above the ground unknown)`, detail: UNKNOWN_GROUND, value_m: releaseAboveStart_m };
  }
  const aboveGround_m = standingWrist_m + releaseAboveStart_m;
  return { text: `${fmt(aboveGround_m, 2, "m")} above the ground`, detail: `${aboveStart}; standing wrist height ${fmt(standingWrist_m, 2, "m")}`, value_m: aboveGround_m };
}
