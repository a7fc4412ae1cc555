// Sends waiting clips once their throw is on the server (issue 21). A clip never goes before
// its throw: the server files it under the throw's UUID, which it knows only once the throw
// is stored. PUT is idempotent by content (the same bytes again: 200, nothing stored twice),
// so a retry after a lost answer is safe.
import { CSRF_HEADER, detailOf, hasSession } from "../api/client";
import { uploadTimeout_ms, withTimeout } from "../api/timeout";
import { allClips, deleteClip, putClip, type ClipDb, type StoredClip } from "../storage/clip-db";
import { getThrow, type ThrowDb } from "../storage/throw-db";
import { backoffDelay_ms } from "../storage/upload-queue";

export type ClipOutcome =
  | { kind: "stored" }
  /** The throw is not on the server any more (deleted), or has another clip: drop this one. */
  | { kind: "gone"; message: string }
  | { kind: "rejected"; message: string }
  | { kind: "unauthorized"; message: string }
  | { kind: "retry"; message: string };

export function clipOutcomeFor(status: number, body: unknown): ClipOutcome {
  if (status === 200 || status === 201) return { kind: "stored" };
  const detail = detailOf(body, status);
  if (status === 401) return { kind: "unauthorized", message: detail };
  if (status === 404 || status === 409) return { kind: "gone", message: detail };
  if (status === 408 || status === 429 || status >= 500) return { kind: "retry", message: `server answered ${status}: ${detail}` };
  const code = body && typeof body === "object" && "code" in body ? ` (${String((body as { code: unknown }).code)})` : "";
  return { kind: "rejected", message: `server refused the video (${status}): ${detail}${code}` };
}

/** `doFetch`, `session`, `timeoutFor`: tests pass their own. */
export async function sendClip(clip: StoredClip, doFetch: typeof fetch = fetch, session = hasSession,
  timeoutFor = uploadTimeout_ms): Promise<ClipOutcome> {
  if (!session()) return { kind: "unauthorized", message: "log in to upload" };
  const query = new URLSearchParams({
    offset_s: String(clip.offset_s), duration_s: String(clip.duration_s), width: String(clip.width),
    height: String(clip.height), frame_rate_hz: String(clip.frame_rate_hz), sync_method: clip.sync_method,
  });
  // A half-open connection never answers: the PUT and its answer give up (uploadTimeout_ms, by
  // the clip's size) and the clip is retried.
  let answer: { status: number; body: unknown };
  try {
    answer = await withTimeout(timeoutFor(clip.bytes.length), async (signal) => {
      const response = await doFetch(`/api/throws/${clip.id}/video?${query}`, {
        method: "PUT",
        headers: { "Content-Type": clip.content_type, [CSRF_HEADER]: "1" },
        credentials: "same-origin",
        body: new Blob([clip.bytes as BlobPart], { type: clip.content_type }),
        signal,
      });
      let body: unknown = null;
      try {
        body = await response.json();
      } catch (error) {
        if (signal.aborted) throw error; // the answer stalled: not "no JSON body"
      }
      return { status: response.status, body };
    });
  } catch (error) {
    return { kind: "retry", message: `server not reachable (${(error as Error).message}); trying again` };
  }
  return clipOutcomeFor(answer.status, answer.body);
}

export interface ClipQueueState {
  waiting: number;
  lastError: string | null;
}

export class ClipUploader {
  private running: Promise<void> | null = null;
  private again = false;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private readonly listeners = new Set<(s: ClipQueueState) => void>();
  private state: ClipQueueState = { waiting: 0, lastError: null };
  private ignoreBackoff = false;

  constructor(
    private readonly clips: ClipDb,
    private readonly throws: ThrowDb,
    private readonly send: (clip: StoredClip) => Promise<ClipOutcome> = sendClip,
    private readonly now: () => number = () => Date.now(),
  ) {}

  subscribe(listener: (s: ClipQueueState) => void): () => void {
    this.listeners.add(listener);
    listener(this.state);
    return () => this.listeners.delete(listener);
  }

  /** One pass over the waiting clips; a call during a pass runs one more after it.
   * `ignoreBackoff`: back online, waiting clips go at once (as the throws' queue does). */
  flush(ignoreBackoff = false): Promise<void> {
    this.ignoreBackoff ||= ignoreBackoff;
    if (this.running) {
      this.again = true;
      return this.running;
    }
    this.running = this.pass().finally(() => {
      this.running = null;
      if (this.again) {
        this.again = false;
        void this.flush();
      }
    });
    return this.running;
  }

  private async pass(): Promise<void> {
    const ignoreBackoff = this.ignoreBackoff;
    this.ignoreBackoff = false;
    let earliest = Infinity;
    for (const clip of await allClips(this.clips)) {
      if (clip.status !== "waiting") continue;
      const record = await getThrow(this.throws, clip.id);
      if (!record) {
        await deleteClip(this.clips, clip.id); // the capture was discarded on this phone
        continue;
      }
      if (record.status !== "uploaded") continue; // the throw's own upload comes first
      if (!ignoreBackoff && clip.next_attempt_ms > this.now()) {
        earliest = Math.min(earliest, clip.next_attempt_ms);
        continue;
      }
      const outcome = await this.send(clip);
      if (outcome.kind === "stored" || outcome.kind === "gone") {
        await deleteClip(this.clips, clip.id); // the server holds it (or will never want it)
        this.emit({ lastError: outcome.kind === "gone" ? outcome.message : null });
      } else if (outcome.kind === "rejected") {
        await putClip(this.clips, { ...clip, status: "rejected", last_error: outcome.message });
        this.emit({ lastError: outcome.message });
      } else if (outcome.kind === "unauthorized") {
        this.emit({ lastError: outcome.message });
        break;
      } else {
        const attempts = clip.attempts + 1;
        const next = this.now() + backoffDelay_ms(attempts, clip.id, 2000, 60_000);
        await putClip(this.clips, { ...clip, attempts, next_attempt_ms: next, last_error: outcome.message });
        this.emit({ lastError: outcome.message });
        earliest = Math.min(earliest, next);
        break; // the server is unreachable: the rest would fail alike
      }
    }
    const left = (await allClips(this.clips)).filter((c) => c.status === "waiting").length;
    this.emit({ waiting: left });
    if (this.timer) clearTimeout(this.timer);
    this.timer = Number.isFinite(earliest) ? setTimeout(() => void this.flush(), Math.max(0, earliest - this.now())) : null;
  }

  private emit(patch: Partial<ClipQueueState>): void {
    this.state = { ...this.state, ...patch };
    for (const l of this.listeners) l(this.state);
  }
}
