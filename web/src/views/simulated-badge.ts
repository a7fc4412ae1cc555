// "simulated" beside a throw from the web app's simulated device (issue 23): it is kept out of
// bests, trends and the leaderboard, and the badge says why it is not counted.
export interface MaybeSimulated {
  simulated?: boolean | null;
}

export const SIMULATED_TITLE = "from the simulated device, not a real throw: left out of bests, trends and the leaderboard";

export function isSimulated(t: MaybeSimulated): boolean {
  return t.simulated === true;
}

/** The badge's HTML, or "" for a real throw. */
export function simulatedBadge(t: MaybeSimulated): string {
  return isSimulated(t) ? `<span class="badge simulated" data-role="simulated" title="${SIMULATED_TITLE}">simulated</span>` : "";
}
