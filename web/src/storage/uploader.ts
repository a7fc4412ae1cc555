// How a stored throw is sent: POST /api/throws with its client UUID, and how each answer
// maps to what the queue does next.
import { api, detailOf, hasSession } from "../api/client";
import { uploadTimeout_ms, withTimeout } from "../api/timeout";
import type { StoredThrow } from "./throw-db";
import type { UploadOutcome } from "./upload-queue";

export function toBase64(bytes: Uint8Array): string {
  let text = "";
  const step = 0x8000; // String.fromCharCode takes a limited number of arguments
  for (let i = 0; i < bytes.length; i += step) text += String.fromCharCode(...bytes.subarray(i, i + step));
  return btoa(text);
}

export function outcomeFor(status: number, body: unknown, id: string | null): UploadOutcome {
  if ((status === 200 || status === 201) && id) return { kind: "stored", server_throw_id: id };
  const detail = detailOf(body, status);
  if (status === 401) return { kind: "unauthorized", message: detail };
  if (status === 408 || status === 429 || status >= 500) return { kind: "retry", message: `server answered ${status}: ${detail}` };
  // The athlete is not one this login may send throws to: the account changed since the save.
  if (status === 403 || status === 404) return { kind: "other_account", message: `this login cannot send it (${status}): ${detail}` };
  if (status === 422 && body && typeof body === "object" && "code" in body) {
    const { code, offset } = body as { code: unknown; offset: unknown };
    return { kind: "rejected", message: `${detail} (${String(code)} at byte ${String(offset)})` };
  }
  return { kind: "rejected", message: `server refused the throw (${status}): ${detail}` };
}

/** The queue's uploader over `client` (tests pass their own client, time-out and session). A
 * request on a half-open connection is never answered and the queue would wait on it: each
 * upload gives up (uploadTimeout_ms, by the log's size) and is retried. */
export function throwUploader(client: typeof api = api, timeoutFor = uploadTimeout_ms, session = hasSession) {
  return async (record: StoredThrow): Promise<UploadOutcome> => {
    if (!session()) return { kind: "unauthorized", message: "log in to upload" };
    let result;
    try {
      result = await withTimeout(timeoutFor(record.capture_log.length), (signal) => client.POST("/api/throws", {
        body: {
          id: record.id,
          athlete_id: record.athlete_id,
          session_id: record.session_id,
          implement_kg: record.implement_kg,
          measured_distance_m: record.measured_distance_m,
          notes: record.notes,
          capture_log_b64: toBase64(record.capture_log),
        },
        signal,
      }));
    } catch (error) {
      // fetch rejects only when no answer came: offline, server down, connection cut, timed out
      return { kind: "retry", message: `server not reachable (${(error as Error).message}); trying again` };
    }
    const { data, error, response } = result;
    return outcomeFor(response.status, error ?? data, data?.id ?? null);
  };
}

export const uploadThrow = throwUploader();
