// Throw videos waiting on this phone (issue 21), in their own IndexedDB database so the throws'
// database keeps its schema: a clip is keyed by its throw's UUID and waits until that throw
// is on the server, then goes up (clip-uploader.ts) and is removed here.
import { openDB, type DBSchema, type IDBPDatabase } from "idb";

export type ClipStatus = "waiting" | "rejected";

export interface StoredClip {
  /** The throw's UUID. */
  id: string;
  created_ms: number;
  bytes: Uint8Array;
  content_type: "video/mp4" | "video/webm";
  /** Capture time (s from the first sample) = clip time + offset_s. */
  offset_s: number;
  duration_s: number;
  width: number;
  height: number;
  frame_rate_hz: number;
  sync_method: "set_time" | "status_arrival";
  status: ClipStatus;
  attempts: number;
  next_attempt_ms: number;
  last_error: string | null;
}

interface ClipSchema extends DBSchema {
  clips: { key: string; value: StoredClip };
}

export const CLIP_DB_NAME = "moladis-clips";
export type ClipDb = IDBPDatabase<ClipSchema>;

export function openClipDb(name = CLIP_DB_NAME): Promise<ClipDb> {
  return openDB<ClipSchema>(name, 1, {
    upgrade(db) {
      db.createObjectStore("clips", { keyPath: "id" });
    },
  });
}

/** What StorageManager.estimate() tells, or nothing where the browser has no such API. */
export interface QuotaEstimate {
  usage?: number;
  quota?: number;
}

/** Keep this much free for the throws themselves (a capture is ~150 kB; the page's cache). */
export const QUOTA_RESERVE_BYTES = 20 * 1024 * 1024;

export class StorageFullError extends Error {
  constructor(readonly needed_bytes: number, readonly free_bytes: number) {
    super(
      `This phone's storage for the app is full: the clip needs ${mb(needed_bytes)} and ${mb(Math.max(0, free_bytes))} is free. ` +
        "The throw is kept without its video; upload waiting throws or free space on the phone.",
    );
    this.name = "StorageFullError";
  }
}

function mb(bytes: number): string {
  return `${(bytes / 1024 / 1024).toFixed(1)} MB`;
}

/** Refuses a clip that would leave less than QUOTA_RESERVE_BYTES for the browser's quota. */
export function checkQuota(estimate: QuotaEstimate, needed_bytes: number): void {
  if (estimate.quota === undefined || estimate.usage === undefined) return; // no way to know: try, IndexedDB refuses if full
  const free = estimate.quota - estimate.usage - QUOTA_RESERVE_BYTES;
  if (needed_bytes > free) throw new StorageFullError(needed_bytes, free);
}

export async function saveClip(
  db: ClipDb,
  clip: Omit<StoredClip, "status" | "attempts" | "next_attempt_ms" | "last_error">,
  estimate: () => Promise<QuotaEstimate> = () => navigator.storage?.estimate?.() ?? Promise.resolve({}),
): Promise<void> {
  checkQuota(await estimate(), clip.bytes.byteLength);
  try {
    await db.put("clips", { ...clip, status: "waiting", attempts: 0, next_attempt_ms: 0, last_error: null });
  } catch (error) {
    if ((error as DOMException).name === "QuotaExceededError") throw new StorageFullError(clip.bytes.byteLength, 0);
    throw error;
  }
}

export async function getClip(db: ClipDb, id: string): Promise<StoredClip | undefined> {
  return db.get("clips", id);
}

export async function allClips(db: ClipDb): Promise<StoredClip[]> {
  return (await db.getAll("clips")).sort((a, b) => a.created_ms - b.created_ms);
}

export async function putClip(db: ClipDb, clip: StoredClip): Promise<void> {
  await db.put("clips", clip);
}

export async function deleteClip(db: ClipDb, id: string): Promise<void> {
  await db.delete("clips", id);
}
