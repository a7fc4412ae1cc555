// The phone's own copy of every throw, written the moment the coach presses Save, before any
// network call: IndexedDB survives reloads, tab crashes and days without coverage.
import { openDB, type DBSchema, type IDBPDatabase } from "idb";

/** draft: received and acknowledged, not yet saved with an athlete; pending: saved, waiting
 * for the server; uploaded: the server has it; rejected: the server refused it (kept); held:
 * saved under another login than the one now in use (or the login now in use may not send it
 * to its athlete), waiting for the user to say which account it goes to (kept). */
export type UploadStatus = "draft" | "pending" | "uploaded" | "rejected" | "held";

export interface ThrowMeta {
  /** 0 while a draft. */
  athlete_id: number;
  session_id: number | null;
  implement_kg: number;
  measured_distance_m: number | null;
  notes: string;
}

export interface StoredThrow extends ThrowMeta {
  /** Client-generated UUID; the server stores a UUID once, however often it is sent. */
  id: string;
  created_ms: number;
  /** The capture log exactly as reassembled (spec section 5). */
  capture_log: Uint8Array;
  /** What the device said, shown in the list before the server has answered. */
  device_peak_speed_mps: number | null;
  athlete_name: string;
  status: UploadStatus;
  attempts: number;
  next_attempt_ms: number;
  last_error: string | null;
  server_throw_id: number | string | null;
  /** Who was logged in when it was saved (absent on throws saved before this was recorded). */
  account_id?: number | null;
  account_email?: string | null;
}

interface MoladisDb extends DBSchema {
  throws: { key: string; value: StoredThrow; indexes: { by_status: UploadStatus } };
  kv: { key: string; value: unknown };
}

export const DB_NAME = "moladis";

export type ThrowDb = IDBPDatabase<MoladisDb>;

export function openThrowDb(name = DB_NAME): Promise<ThrowDb> {
  return openDB<MoladisDb>(name, 1, {
    upgrade(db) {
      const throws = db.createObjectStore("throws", { keyPath: "id" });
      throws.createIndex("by_status", "status");
      db.createObjectStore("kv");
    },
  });
}

export async function putThrow(db: ThrowDb, record: StoredThrow): Promise<void> {
  await db.put("throws", record);
}

/** Writes `record` only if a throw with its id is still stored (one transaction): an upload's
 * outcome must not bring back a throw deleted while the upload was under way. */
export async function updateThrow(db: ThrowDb, record: StoredThrow): Promise<boolean> {
  const tx = db.transaction("throws", "readwrite");
  const present = (await tx.store.getKey(record.id)) !== undefined;
  if (present) await tx.store.put(record);
  await tx.done;
  return present;
}

export async function getThrow(db: ThrowDb, id: string): Promise<StoredThrow | undefined> {
  return db.get("throws", id);
}

export async function throwsWithStatus(db: ThrowDb, status: UploadStatus): Promise<StoredThrow[]> {
  const rows = await db.getAllFromIndex("throws", "by_status", status);
  return rows.sort((a, b) => a.created_ms - b.created_ms);
}

export async function allThrows(db: ThrowDb): Promise<StoredThrow[]> {
  const rows = await db.getAll("throws");
  return rows.sort((a, b) => b.created_ms - a.created_ms);
}

/** A capture as soon as it arrived whole, before the device is told it may free it. */
export async function saveDraft(db: ThrowDb, draft: { id: string; created_ms: number; capture_log: Uint8Array; device_peak_speed_mps: number | null }): Promise<void> {
  await putThrow(db, {
    ...draft,
    athlete_id: 0,
    athlete_name: "",
    session_id: null,
    implement_kg: 0,
    measured_distance_m: null,
    notes: "",
    status: "draft",
    attempts: 0,
    next_attempt_ms: 0,
    last_error: null,
    server_throw_id: null,
  });
}

export async function deleteThrow(db: ThrowDb, id: string): Promise<void> {
  await db.delete("throws", id);
}

/** Small cached lists (athletes, the user) so the capture page works with no network. */
export async function kvGet<T>(db: ThrowDb, key: string): Promise<T | undefined> {
  return (await db.get("kv", key)) as T | undefined;
}

export async function kvSet(db: ThrowDb, key: string, value: unknown): Promise<void> {
  await db.put("kv", value, key);
}
