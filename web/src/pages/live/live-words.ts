// The live page's small phrases, kept apart so they are tested without a DOM.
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
