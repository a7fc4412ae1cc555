// Sends saved throws to the server, oldest first, until each is stored there.
// "Never twice": the server keys a throw by its client UUID, so a retry after a lost response
// returns the stored throw instead of a copy; and only one flush runs at a time (per tab by a
// promise, across tabs by the Web Locks API where the browser has it).
import { putThrow, throwsWithStatus, type StoredThrow, type ThrowDb } from "./throw-db";

export type UploadOutcome =
  | { kind: "stored"; server_throw_id: number | string }
  /** The server refused the throw itself (e.g. a corrupt log): retrying cannot help. */
  | { kind: "rejected"; message: string }
  /** Not logged in or the token expired: wait for a login, keep the throw. */
  | { kind: "unauthorized"; message: string }
  /** Network down, server error, rate limit: try again later. */
  | { kind: "retry"; message: string };

export type Uploader = (record: StoredThrow) => Promise<UploadOutcome>;

export interface QueueState {
  pending: number;
  rejected: number;
  needsLogin: boolean;
  lastError: string | null;
  uploading: boolean;
}

export interface QueueOptions {
  now?: () => number;
  setTimer?: (fn: () => void, delay_ms: number) => unknown;
  clearTimer?: (handle: unknown) => void;
  base_delay_ms?: number;
  max_delay_ms?: number;
}

/** Exponential backoff with a per-throw offset (from its UUID, not a random draw) so that
 * several waiting throws do not all hit a recovering server in the same millisecond. */
export function backoffDelay_ms(attempts: number, id: string, base_ms: number, max_ms: number): number {
  const exp = Math.min(max_ms, base_ms * 2 ** Math.max(0, attempts - 1));
  let hash = 0;
  for (let i = 0; i < id.length; i++) hash = (hash * 31 + id.charCodeAt(i)) >>> 0;
  return Math.round(exp * (0.8 + 0.4 * ((hash % 1000) / 1000)));
}

export class UploadQueue {
  private running: Promise<void> | null = null;
  private queued: Promise<void> | null = null;
  private queuedIgnoreBackoff = false;
  private timer: unknown = null;
  /** After a failed attempt the whole queue waits: the server is down for all throws alike. */
  private blockedUntil_ms = 0;
  private readonly listeners = new Set<(state: QueueState) => void>();
  private state: QueueState = { pending: 0, rejected: 0, needsLogin: false, lastError: null, uploading: false };
  private readonly now: () => number;
  private readonly setTimer: (fn: () => void, delay_ms: number) => unknown;
  private readonly clearTimer: (handle: unknown) => void;
  private readonly base_ms: number;
  private readonly max_ms: number;

  constructor(
    private readonly db: ThrowDb,
    private uploader: Uploader,
    options: QueueOptions = {},
  ) {
    this.now = options.now ?? (() => Date.now());
    this.setTimer = options.setTimer ?? ((fn, ms) => setTimeout(fn, ms));
    this.clearTimer = options.clearTimer ?? ((h) => clearTimeout(h as ReturnType<typeof setTimeout>));
    this.base_ms = options.base_delay_ms ?? 1000;
    this.max_ms = options.max_delay_ms ?? 60_000;
  }

  subscribe(listener: (state: QueueState) => void): () => void {
    this.listeners.add(listener);
    listener(this.state);
    return () => this.listeners.delete(listener);
  }

  getState(): QueueState {
    return this.state;
  }

  /** Stores the throw (awaited: it is on disk when this resolves), then starts an upload. */
  async enqueue(record: Omit<StoredThrow, "status" | "attempts" | "next_attempt_ms" | "last_error" | "server_throw_id">): Promise<void> {
    await putThrow(this.db, {
      ...record,
      status: "pending",
      attempts: 0,
      next_attempt_ms: 0,
      last_error: null,
      server_throw_id: null,
    });
    await this.refresh();
    void this.flush();
  }

  /** After a login, throws that waited for one go at once. */
  async loggedIn(): Promise<void> {
    this.state = { ...this.state, needsLogin: false };
    await this.flush({ ignoreBackoff: true });
  }

  async refresh(): Promise<void> {
    const pending = await throwsWithStatus(this.db, "pending");
    const rejected = await throwsWithStatus(this.db, "rejected");
    this.emit({ pending: pending.length, rejected: rejected.length });
  }

  /** Uploads every due pending throw. A call during a pass queues one more pass (calls while
   * one is queued share it), and resolves when that pass is over. */
  flush(options: { ignoreBackoff?: boolean } = {}): Promise<void> {
    this.queuedIgnoreBackoff ||= options.ignoreBackoff ?? false;
    if (this.queued) return this.queued;
    if (this.running) {
      this.queued = this.running.then(() => {
        this.queued = null;
        return this.start();
      });
      return this.queued;
    }
    return this.start();
  }

  private start(): Promise<void> {
    const ignoreBackoff = this.queuedIgnoreBackoff;
    this.queuedIgnoreBackoff = false;
    this.running = this.withLock(() => this.pass(ignoreBackoff)).finally(() => {
      this.running = null;
    });
    return this.running;
  }

  private async withLock(fn: () => Promise<void>): Promise<void> {
    const locks = typeof navigator !== "undefined" ? navigator.locks : undefined;
    if (locks) await locks.request("moladis-upload-queue", fn);
    else await fn();
  }

  private async pass(ignoreBackoff: boolean): Promise<void> {
    this.emit({ uploading: true });
    try {
      // Re-read from the database: another tab may have uploaded some meanwhile.
      const pending = await throwsWithStatus(this.db, "pending");
      if (!ignoreBackoff && this.blockedUntil_ms > this.now()) return;
      for (const record of pending) {
        if (!ignoreBackoff && record.next_attempt_ms > this.now()) continue;
        const outcome = await this.tryUpload(record);
        if (outcome.kind !== "retry") this.blockedUntil_ms = 0;
        if (outcome.kind === "stored") {
          await putThrow(this.db, { ...record, status: "uploaded", server_throw_id: outcome.server_throw_id, last_error: null });
        } else if (outcome.kind === "rejected") {
          await putThrow(this.db, { ...record, status: "rejected", last_error: outcome.message });
        } else if (outcome.kind === "unauthorized") {
          this.emit({ needsLogin: true, lastError: outcome.message });
          break; // every other throw would get the same answer
        } else {
          const attempts = record.attempts + 1;
          const delay = backoffDelay_ms(attempts, record.id, this.base_ms, this.max_ms);
          this.blockedUntil_ms = this.now() + delay;
          await putThrow(this.db, { ...record, attempts, next_attempt_ms: this.blockedUntil_ms, last_error: outcome.message });
          this.emit({ lastError: outcome.message });
          break; // the server is unreachable: do not hammer it with the rest
        }
      }
    } finally {
      await this.refresh();
      this.emit({ uploading: false });
      await this.schedule();
    }
  }

  private async tryUpload(record: StoredThrow): Promise<UploadOutcome> {
    try {
      return await this.uploader(record);
    } catch (error) {
      return { kind: "retry", message: error instanceof Error ? error.message : String(error) };
    }
  }

  /** One timer for the earliest due retry. */
  private async schedule(): Promise<void> {
    if (this.timer !== null) this.clearTimer(this.timer);
    this.timer = null;
    if (this.state.needsLogin) return;
    const pending = await throwsWithStatus(this.db, "pending");
    if (pending.length === 0) return;
    const due = Math.max(this.blockedUntil_ms, Math.min(...pending.map((r) => r.next_attempt_ms)));
    const delay = Math.max(0, due - this.now());
    this.timer = this.setTimer(() => {
      this.timer = null;
      void this.flush();
    }, delay);
  }

  stop(): void {
    if (this.timer !== null) this.clearTimer(this.timer);
    this.timer = null;
  }

  private emit(patch: Partial<QueueState>): void {
    this.state = { ...this.state, ...patch };
    for (const listener of this.listeners) listener(this.state);
  }
}
