// The live page's small phrases, kept apart so they are tested without a DOM.
import type { DeviceMode } from "../../frame-spec";
import type { UploadStatus } from "../../storage/throw-db";

/** "just now", "40 s ago", "3 min ago"; "–" before the wristband ever answered. */
export function lastSeenWords(seen_ms: number | null, now_ms: number): string {
  if (seen_ms === null) return "–";
  const ago_s = Math.max(0, Math.round((now_ms - seen_ms) / 1000));
  if (ago_s < 10) return "just now";
  if (ago_s < 60) return `${ago_s} s ago`;
  const min = Math.round(ago_s / 60);
  return min < 60 ? `${min} min ago` : `${Math.round(min / 60)} h ago`;
}

export function uploadWords(status: UploadStatus | "gone"): string {
  switch (status) {
    case "uploaded": return "uploaded";
    case "pending": return "on this phone, uploading by itself";
    case "rejected": return "refused by the server (kept on this phone)";
    case "held": return "waiting: saved under another login";
    case "draft": return "on this phone";
    case "gone": return "deleted";
  }
}

/** The wristband's mode in a coach's words (status version 3; null before: no mode shown). */
export function modeWords(mode: DeviceMode | null): string | null {
  if (mode === "continuous") return "worn: finds each throw by itself";
  if (mode === "button") return "button: a throw is taken when the button is pressed";
  return null;
}

/** The mode switch's label: what pressing it does. */
export function modeSwitchWords(mode: DeviceMode): string {
  return mode === "continuous" ? "Use the button instead" : "Switch to worn mode";
}

/** "3", or "3 of 22" when the wristband says how many it can keep. */
export function heldWords(held: number | null, capacity: number | null): string {
  if (held === null) return "–";
  return capacity ? `${held} of ${capacity}` : String(held);
}

/** What a full vault means for the coach, and the next step. */
export function vaultFullWords(bound: boolean): string {
  return bound
    ? "Full: this wristband keeps no new throws until the ones it holds are sent here. They are being sent now; keep it near this phone."
    : "Full: this wristband keeps no new throws until the ones it holds are sent. Choose the athlete and they come over.";
}

export const STORAGE_ERROR_WORDS =
  "The wristband's memory failed: new throws may not be kept. Let it send what it holds, then switch it off and on again.";

export const STORING_WORDS = "the wristband's number: it is storing the throw";

export const WAITING_WORDS = "the wristband's number: its samples are on the way";

/** How the throw was taken, from its summary (null: the wristband sent none, status v1/v2). */
export function takenWords(detected: boolean | null): string | null {
  if (detected === true) return "found by the wristband";
  if (detected === false) return "taken with the button";
  return null;
}

export interface ThrowTime {
  ms: number;
  /** "wristband": the release by the wristband's clock (its summary); "phone": when this phone
   * heard of the throw, used only when the wristband gave no release time. */
  source: "wristband" | "phone";
  words: string;
}

/** The row's time: the release the wristband measured when it gave one, else the phone's
 * received time, and the words say which ("released 10:32:05" / "received 10:32:05"). */
export function throwTime(t: { release_unix_ms: number | null; received_ms: number }, clock: (ms: number) => string): ThrowTime {
  if (t.release_unix_ms !== null) return { ms: t.release_unix_ms, source: "wristband", words: `released ${clock(t.release_unix_ms)}` };
  return { ms: t.received_ms, source: "phone", words: `received ${clock(t.received_ms)}` };
}
