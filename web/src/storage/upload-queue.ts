// Sends saved throws to the server, oldest first, until each is stored there.
// "Never twice": the server keys a throw by its client UUID, so a retry after a lost response
// returns the stored throw instead of a copy; and only one flush runs at a time (per tab by a
// promise, across tabs by the Web Locks API where the browser has it).
import { putThrow, throwsWithStatus, updateThrow, type StoredThrow, type ThrowDb } from "./throw-db";

export type UploadOutcome =
  | { kind: "stored"; server_throw_id: number | string }
  /** The server refused the throw itself (e.g. a corrupt log): retrying cannot help. */
  | { kind: "rejected"; message: string }
  /** Not logged in or the token expired: wait for a login, keep the throw. */
  | { kind: "unauthorized"; message: string }
  /** Network down, server error, rate limit: try again later. */
  | { kind: "retry"; message: string }
  /** The login in use may not send it there (403/404: the athlete is another account's): hold it
   * and ask which account it goes to; never "refused", never dropped. */
  | { kind: "other_account"; message: string };

/** Who is logged in, as the queue needs it. */
export interface Account {
  id: number;
  email: string;
}

export type Uploader = (record: StoredThrow) => Promise<UploadOutcome>;

export interface QueueState {
  pending: number;
  rejected: number;
  /** Throws waiting for the user to say which account they go to, and the logins they were saved under. */
  held: number;
  heldFor: string[];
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
  /** The login in use now (null: nobody). A throw saved under another login is held, not sent. */
  account?: () => Account | null;
}

/** Exponential backoff with a per-throw offset (from its UUID, not a random draw) so that
 * several waiting throws do not all hit a recovering server in the same millisecond. */
export function backoffDelay_ms(attempts: number, id: string, base_ms: number, max_ms: number): number {
  const exp = Math.min(max_ms, base_ms * 2 ** Math.max(0, attempts - 1));
  let hash = 0;
  for (let i = 0; i < id.length; i++) hash = (hash * 31 + id.charCodeAt(i)) >>> 0;
  return Math.round(exp * (0.8 + 0.4 * ((hash % 1000) / 1000)));
}

/** The reason a throw is held because another login is in use (not a 404 for this login). */
const HELD_FOR_ANOTHER_LOGIN = "saved while logged in as ";

export class UploadQueue {
  private running: Promise<void> | null = null;
  private queued: Promise<void> | null = null;
  private queuedIgnoreBackoff = false;
  private timer: unknown = null;
  /** After a failed attempt the whole queue waits: the server is down for all throws alike. */
  private blockedUntil_ms = 0;
  private readonly listeners = new Set<(state: QueueState) => void>();
  private state: QueueState = { pending: 0, rejected: 0, held: 0, heldFor: [], needsLogin: false, lastError: null, uploading: false };
  private readonly account: () => Account | null;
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
    this.account = options.account ?? (() => null);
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
    const account = this.account();
    await putThrow(this.db, {
      ...record,
      status: "pending",
      attempts: 0,
      next_attempt_ms: 0,
      last_error: null,
      server_throw_id: null,
      account_id: account?.id ?? null,
      account_email: account?.email ?? null,
    });
    await this.refresh();
    void this.flush();
  }

  /** The user's answer to "who do these go to?": every held throw is sent to `account` (the
   * login now in use), from now on as that account's. */
  async sendHeldTo(account: Account): Promise<void> {
    for (const record of await throwsWithStatus(this.db, "held")) {
      await putThrow(this.db, {
        ...record, status: "pending", attempts: 0, next_attempt_ms: 0, last_error: null,
        account_id: account.id, account_email: account.email,
      });
    }
    await this.refresh();
    await this.flush({ ignoreBackoff: true });
  }

  /** Held throws go back to waiting for the login they were saved under (sent when it is back). */
  async releaseHeld(): Promise<void> {
    for (const record of await throwsWithStatus(this.db, "held")) {
      await putThrow(this.db, { ...record, status: "pending", last_error: null });
    }
    await this.refresh();
  }

  /** After a login, throws that waited for one go at once. */
  async loggedIn(): Promise<void> {
    this.state = { ...this.state, needsLogin: false };
    await this.flush({ ignoreBackoff: true });
  }

  async refresh(): Promise<void> {
    const pending = await throwsWithStatus(this.db, "pending");
    const rejected = await throwsWithStatus(this.db, "rejected");
    const held = await throwsWithStatus(this.db, "held");
    const heldFor = [...new Set(held.map((r) => r.account_email ?? "another login"))];
    this.emit({ pending: pending.length, rejected: rejected.length, held: held.length, heldFor });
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

  /** Runs `fn` with no pass under way and none starting until it ends (in this tab, and in
   * others through the same Web Lock): a throw read and changed in `fn` is not being uploaded
   * meanwhile. A pass asked for during `fn` runs after it. */
  async exclusive<T>(fn: () => Promise<T>): Promise<T> {
    // No await between the last check and taking `running`: a flush() cannot slip in between.
    while (this.running || this.queued) await (this.queued ?? this.running)?.catch(() => undefined);
    const section = this.withLock(fn);
    this.running = section.then(
      () => undefined,
      () => undefined, // fn's error is the caller's (returned below), not the next pass's
    ).finally(() => {
      this.running = null;
    });
    return section;
  }

  private start(): Promise<void> {
    const ignoreBackoff = this.queuedIgnoreBackoff;
    this.queuedIgnoreBackoff = false;
    this.running = this.withLock(() => this.pass(ignoreBackoff)).finally(() => {
      this.running = null;
    });
    return this.running;
  }

  private async withLock<T>(fn: () => Promise<T>): Promise<T> {
    const locks = typeof navigator !== "undefined" ? navigator.locks : undefined;
    return locks ? await locks.request("moladis-upload-queue", fn) : await fn();
  }

  private async pass(ignoreBackoff: boolean): Promise<void> {
    this.emit({ uploading: true });
    try {
      const account = this.account();
      // Held for the login now in use ("keep it for them", then a pass under the other login
      // held it again): that login is back, so it goes.
      if (account) {
        for (const record of await throwsWithStatus(this.db, "held")) {
          if (record.account_id === account.id && record.last_error?.startsWith(HELD_FOR_ANOTHER_LOGIN)) await putThrow(this.db, { ...record, status: "pending", last_error: null });
        }
      }
      // Re-read from the database: another tab may have uploaded some meanwhile.
      const pending = await throwsWithStatus(this.db, "pending");
      if (!ignoreBackoff && this.blockedUntil_ms > this.now()) return;
      for (const record of pending) {
        if (account && record.account_id != null && record.account_id !== account.id) {
          // Saved under another login: sending it as this one could give it to the wrong coach
          // (or, after a forced login, to a stranger). Ask first.
          await putThrow(this.db, { ...record, status: "held", last_error: `${HELD_FOR_ANOTHER_LOGIN}${record.account_email ?? "another login"}` });
          continue;
        }
        if (!ignoreBackoff && record.next_attempt_ms > this.now()) continue;
        const outcome = await this.tryUpload(record);
        // From here on the throw may have been deleted meanwhile (live-store's remove): the
        // outcome is written only onto a throw still stored (updateThrow), never brings it back.
        if (outcome.kind !== "retry") this.blockedUntil_ms = 0;
        if (outcome.kind === "stored") {
          await updateThrow(this.db, { ...record, status: "uploaded", server_throw_id: outcome.server_throw_id, last_error: null });
        } else if (outcome.kind === "other_account") {
          await updateThrow(this.db, { ...record, status: "held", last_error: outcome.message });
        } else if (outcome.kind === "rejected") {
          await updateThrow(this.db, { ...record, status: "rejected", last_error: outcome.message });
        } else if (outcome.kind === "unauthorized") {
          this.emit({ needsLogin: true, lastError: outcome.message });
          break; // every other throw would get the same answer
        } else {
          const attempts = record.attempts + 1;
          const delay = backoffDelay_ms(attempts, record.id, this.base_ms, this.max_ms);
          this.blockedUntil_ms = this.now() + delay;
          await updateThrow(this.db, { ...record, attempts, next_attempt_ms: this.blockedUntil_ms, last_error: outcome.message });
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
