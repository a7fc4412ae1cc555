// Where the live view's throws go: the phone's database and the upload queue (the same queue the
// capture page saves into: stored on disk before the ACK, uploaded without a tap, idempotent by
// UUID), and the server for a throw already uploaded when the coach moves or deletes it.
import { api, call } from "../api/client";
import { withTimeout } from "../api/timeout";
import { deleteThrow, getThrow, putThrow, type ThrowDb } from "../storage/throw-db";
import type { UploadQueue } from "../storage/upload-queue";
import type { Binding } from "./bindings";
import type { LiveDeps, LiveThrow } from "./live-session";

/** The two server calls for a throw the server already has (the tests pass their own). */
export interface LiveServer {
  moveThrow(throwId: string, athlete_id: number): Promise<void>;
  deleteThrow(throwId: string): Promise<void>;
}

/** These calls run while the upload queue is held (see remove): a request that hangs on a
 * half-open connection must not stop the uploads with it, so it gives up and the coach sees it. */
export const LIVE_SERVER_TIMEOUT_MS = 15_000;

export function apiServer(client: typeof api = api, timeout_ms = LIVE_SERVER_TIMEOUT_MS): LiveServer {
  return {
    moveThrow: async (throw_id, athlete_id) => {
      await withTimeout(timeout_ms, (signal) => call(client.PATCH("/api/throws/{throw_id}", { params: { path: { throw_id } }, body: { athlete_id }, signal })));
    },
    deleteThrow: async (throw_id) => {
      await withTimeout(timeout_ms, (signal) => call(client.DELETE("/api/throws/{throw_id}", { params: { path: { throw_id } }, signal })));
    },
  };
}

export const API_SERVER: LiveServer = apiServer();

export interface LiveStoreOptions {
  db: ThrowDb;
  queue: UploadQueue;
  /** The implement every pulled throw is saved with (the page's field), kg. */
  implement_kg: () => number;
  server?: LiveServer;
}

export function liveStore({ db, queue, implement_kg, server = API_SERVER }: LiveStoreOptions): Pick<LiveDeps, "store" | "reassign" | "remove"> {
  return {
    async store(entry: LiveThrow, log: Uint8Array) {
      if (await getThrow(db, entry.id)) return; // the same capture again (its ACK was lost): stored already
      await queue.enqueue({
        id: entry.id,
        created_ms: entry.received_ms,
        capture_log: log,
        device_peak_speed_mps: entry.device_peak_speed_mps,
        athlete_id: entry.athlete_id,
        athlete_name: entry.athlete_name,
        session_id: null,
        implement_kg: implement_kg(),
        measured_distance_m: null,
        notes: "",
      });
    },

    async reassign(entry: LiveThrow, to: Binding) {
      // No upload may run between reading the throw and writing it back: one would send the old
      // athlete, and this write would then mark the uploaded throw pending again.
      const uploaded = await queue.exclusive(async () => {
        const record = await getThrow(db, entry.id);
        if (!record) throw new Error(`the throw ${entry.id} is no longer on this phone`);
        if (record.status === "uploaded") await server.moveThrow(entry.id, to.athlete_id);
        await putThrow(db, { ...record, athlete_id: to.athlete_id, athlete_name: to.athlete_name });
        return record.status === "uploaded";
      });
      if (!uploaded) void queue.flush({ ignoreBackoff: true });
    },

    async remove(entry: LiveThrow) {
      // Likewise: an upload that began after the read and succeeded after the local delete would
      // leave the server a throw the phone no longer lists (so nothing would ever delete it).
      await queue.exclusive(async () => {
        const record = await getThrow(db, entry.id);
        if (record?.status === "uploaded") await server.deleteThrow(entry.id);
        await deleteThrow(db, entry.id);
      });
      await queue.refresh();
    },
  };
}
