// The capture screen's speed in a coach's words (issue 23): the headline named for what it is,
// the range as "likely between ... and ...", a one-line reason when it is wide, and "≈" with its
// meaning written out (a phone has no hover). All through app/speed-format.ts.
import { isReconstructed, rangeReason, rangeWords, RECONSTRUCTED_MARK, type SpeedInterval, type SpeedUnit } from "../app/speed-format";

export function renderSpeedWords(root: HTMLElement, mps: number | null, interval: SpeedInterval | null, unit: SpeedUnit): void {
  const range = root.querySelector<HTMLElement>("[data-role=peak-range]");
  const reason = root.querySelector<HTMLElement>("[data-role=range-reason]");
  const reconstructed = isReconstructed(interval);
  if (range) range.textContent = rangeWords(mps, interval, unit) ?? "";
  if (reason) {
    const why = rangeReason(mps, interval);
    reason.textContent = why ?? (reconstructed ? `${RECONSTRUCTED_MARK} estimated: the wrist sensor saturated near release.` : "");
  }
  const peak = root.querySelector<HTMLElement>("[data-role=peak-speed]");
  if (peak && reconstructed && !peak.textContent?.startsWith(RECONSTRUCTED_MARK)) peak.textContent = `${RECONSTRUCTED_MARK}${peak.textContent}`;
  // A live region says the arriving throw's number to a screen reader (issue 23).
  const announce = root.querySelector<HTMLElement>("[data-role=announce]");
  const words = peak?.textContent && peak.textContent !== "–" ? `Throw received: release speed ${peak.textContent}${range?.textContent ? `, ${range.textContent}` : ""}.` : "";
  if (announce && announce.textContent !== words) announce.textContent = words;
}
