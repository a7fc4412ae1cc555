// One throw at a time on the capture screen (issue 23): Start is refused while a capture or a
// transfer runs (a double tap made two captures and stranded the first), and when the next throw
// starts arriving the previous result leaves the screen: saved with the form as it stood, or
// kept on this phone with a line saying so, never left looking like the new one.
import type { DeviceState } from "../frame-spec";
import { formatSpeed, isReconstructed, rangeWords, RECONSTRUCTED_MARK, SPEED_HEADLINE, speedUnit, type SpeedInterval, type SpeedUnit } from "../app/speed-format";

/** Device states in which a new START_CAPTURE would start a second capture over the first. */
const BUSY_STATES: ReadonlySet<DeviceState> = new Set(["stabilising", "capturing", "processing", "transferring"]);

export function startAllowed(state: DeviceState | null, transferring: boolean, startPending: boolean): boolean {
  return !transferring && !startPending && (state === null || !BUSY_STATES.has(state));
}

/** What the coach is told about the previous throw when the next one arrives. */
export type PreviousOutcome = { kind: "none" } | { kind: "saved"; athlete: string } | { kind: "kept"; reason: string };

export function previousWords(outcome: PreviousOutcome): string {
  switch (outcome.kind) {
    case "none":
      return "";
    case "saved":
      return `The previous throw was saved to ${outcome.athlete} with the form as it stood.`;
    case "kept":
      return `The previous throw is kept on this phone, not saved yet (${outcome.reason}): open it under "On this phone" to save it.`;
  }
}

/** The result card emptied for the next throw: no old number, path or chart beside "Receiving". */
export function clearResult(root: HTMLElement, previous: PreviousOutcome): void {
  const section = root.querySelector<HTMLElement>("[data-role=throw]")!;
  section.hidden = false;
  section.dataset.waiting = "true";
  const peak = root.querySelector<HTMLElement>("[data-role=peak-speed]")!;
  peak.textContent = "–";
  peak.dataset.value = "";
  delete peak.dataset.source;
  for (const role of ["release-angle", "release-height", "peak-source", "peak-range", "range-reason", "save-result"]) {
    const cell = root.querySelector<HTMLElement>(`[data-role=${role}]`);
    if (cell) cell.textContent = role === "release-angle" || role === "release-height" ? "–" : "";
  }
  root.querySelector<HTMLElement>("[data-role=throw-view]")!.hidden = true;
  root.querySelector<HTMLElement>("[data-role=chart-host]")!.hidden = true;
  root.querySelector<HTMLElement>("[data-role=detail-link]")!.hidden = true;
  const note = root.querySelector<HTMLElement>("[data-role=previous-note]");
  if (note) note.textContent = previousWords(previous);
}

/** The new throw is drawn: its view and chart come back. */
export function resultArrived(root: HTMLElement): void {
  root.querySelector<HTMLElement>("[data-role=chart-host]")!.hidden = false;
}

/** The server's answer for a throw no longer on screen (Save & next, or saved when the next one
 * started arriving): the coach reads its number and range without opening it (issue 23). */
export function previousServerWords(athlete: string, detail: SpeedInterval & { peak_speed_mps: number }, unit: SpeedUnit = speedUnit()): string {
  const mark = isReconstructed(detail) ? RECONSTRUCTED_MARK : "";
  const range = rangeWords(detail.peak_speed_mps, detail, unit);
  return `Previous throw${athlete ? ` (${athlete})` : ""}: ${SPEED_HEADLINE.toLowerCase()} ${mark}${formatSpeed(detail.peak_speed_mps, unit)}${range ? `, ${range}` : ""}, from the server.`;
}

export function previousRefusedWords(athlete: string, reason: string): string {
  return `Previous throw${athlete ? ` (${athlete})` : ""}: the server refused it (${reason}). It stays under "On this phone".`;
}
