// The coach's live view without the DOM: several wristbands, each bound to an athlete once, and
// every capture a bound wristband holds pulled on its own (oldest first), stored and queued for
// upload before the wristband is told it may forget it, listed under its athlete, and movable to
// another athlete or deletable with undo. A wristband with throw summaries (status version 3,
// SPEC §7.1) tells of each throw before its samples: the row appears at once with the device's
// speed and interval, marked waiting, and the transfer completes that same row. The page
// (pages/live/) only subscribes and renders.
import { UNDO_WINDOW_MS } from "../app/undoable-delete";
import type { ConnectionState } from "../device/connection";
import type { DeviceMode, Session, Status, ThrowSummary } from "../frame-spec";
import { Emitter } from "../app/emitter";
import type { Binding, BindingStore } from "./bindings";
import { holdsThrow, type WristbandPort } from "./wristband";

export interface WristbandView {
  id: string;
  name: string;
  state: ConnectionState;
  binding: Binding | null;
  battery_pct: number | null;
  captures_held: number | null;
  /** Status version 3 only (null before): "continuous" = worn, throws found by the wristband. */
  mode: DeviceMode | null;
  /** How many throws the wristband can keep (status version 3; null before, 0 = no vault). */
  vault_capacity: number | null;
  /** A new throw would not be kept (status version 3). */
  vault_full: boolean;
  /** The wristband's flash failed (status version 3). */
  storage_error: boolean;
  /** It tells of each throw before the samples (has the `throws` characteristic). */
  summaries: boolean;
  /** A set_mode is on its way. */
  switching_mode: boolean;
  /** When the wristband last answered (a status, a notification's end): ms since 1970. */
  last_seen_ms: number | null;
  /** The number of a throw the wristband has just computed and is now writing to its flash
   * (m/s): its status says `processing` with a new last_peak_speed_cmps. Not yet a held throw
   * (SPEC §7: only the summary after the write promises that), so it is shown apart from the
   * rows, as "storing"; null otherwise. */
  storing_peak_mps: number | null;
  pulling: boolean;
  error: string | null;
}

export interface LiveThrow {
  /** The throw's UUID (from the capture itself: the same capture pulled twice is one throw). */
  id: string;
  wristband_id: string;
  athlete_id: number;
  athlete_name: string;
  capture_id: number;
  received_ms: number;
  device_peak_speed_mps: number | null;
  /** The device's interval of the peak (its throw summary), when it sent one. */
  device_peak_low_mps: number | null;
  device_peak_high_mps: number | null;
  /** From its summary: the wristband found this throw itself (worn mode), false when it was taken
   * with the button or start_capture; null when the wristband sent no summary (status v1/v2). */
  detected: boolean | null;
  /** From its summary: the release on the wristband's clock, ms since 1970; null when it sent no
   * summary or its clock was never set (the summary says 0). */
  release_unix_ms: number | null;
  /** The wristband told of this throw (summary) and its samples have not arrived yet: nothing
   * is stored on the phone and the id is provisional (`waiting:` + wristband + throw id). */
  waiting: boolean;
  /** Deleted, Undo still possible. */
  deleting: boolean;
}

/** A summary's speed field in m/s (0xFFFF cm/s = none, SPEC §7.1). */
function summarySpeed_mps(cmps: number): number | null {
  return cmps === 0xffff ? null : cmps / 100;
}

/** A summary's release time, ms since 1970 (0 = the wristband's clock was never set, SPEC §7.1). */
function summaryRelease_ms(summary: ThrowSummary): number | null {
  return summary.release_unix_ms === 0n ? null : Number(summary.release_unix_ms);
}

/** What the page knows of a throw it pulled from (or deleted on) a wristband: enough to tell a
 * late summary of that same throw (a list_held answer after the pull, an ACK lost and the link
 * back) from a new throw under the same id (a reset wristband starts its capture ids again). */
interface SeenThrow {
  sample_count: number;
  /** The summary it was told with, when there was one. */
  summary: ThrowSummary | null;
  /** From the capture's header: its first sample's wall clock (null = unknown) and its length. */
  start_unix_ms: number | null;
  window_ms: number | null;
}

function sameThrow(seen: SeenThrow, s: ThrowSummary): boolean {
  if (s.sample_count !== seen.sample_count) return false;
  if (seen.summary) return s.peak_speed_cmps === seen.summary.peak_speed_cmps && s.release_unix_ms === seen.summary.release_unix_ms && s.detected === seen.summary.detected;
  const release = summaryRelease_ms(s);
  if (release !== null && seen.start_unix_ms !== null && seen.window_ms !== null) return release >= seen.start_unix_ms && release <= seen.start_unix_ms + seen.window_ms;
  return true; // nothing tells them apart: taken as the same (a new one still comes with the pull)
}

function seenFromCapture(session: Session, summary: ThrowSummary | null): SeenThrow {
  const h = session.header;
  return {
    sample_count: Math.min(h.sample_count, 0xffff), // the summary's u16 (device.cpp throwSummaryOf)
    summary,
    start_unix_ms: h.start_unix_ms === 0n ? null : Number(h.start_unix_ms),
    window_ms: h.odr_mhz > 0 ? (h.sample_count * 1e6) / h.odr_mhz : null,
  };
}

/** What the session needs done outside it (the page passes the upload queue and the API). */
export interface LiveDeps {
  bindings: BindingStore;
  /** Stores the throw on this phone and queues its upload; awaited before the ACK. */
  store(entry: LiveThrow, log: Uint8Array): Promise<void>;
  /** Sends the throw to another athlete (the queued record, or the server's once uploaded). */
  reassign(entry: LiveThrow, to: Binding): Promise<void>;
  /** Deletes it for good (the undo window is over). */
  remove(entry: LiveThrow): Promise<void>;
  /** The throw's UUID from its capture. */
  throwId(session: Session): Promise<string>;
  peakOf(session: Session): number | null;
  now?: () => number;
  undo_ms?: number;
  /** Wait after a failed pull before the next try (a status arriving meanwhile does not hurry it). */
  retry_ms?: number;
}

export type LiveEvents = {
  /** Anything on screen changed. */
  changed: undefined;
  /** A throw arrived and is safe on the phone. */
  arrived: LiveThrow;
  /** Something failed that the coach should read (a reassign or delete that did not go). */
  problem: string;
};

interface Entry {
  port: WristbandPort;
  view: WristbandView;
  status: Status | null;
  notBefore_ms: number;
  retryTimer: ReturnType<typeof setTimeout> | null;
  /** list_held was sent since the wristband was last ready. */
  listed: boolean;
  /** Throws pulled (or deleted) from it on this page, by id: a late summary of the same throw does
   * not bring it back; a different throw under that id (after a reset) is listed. */
  done: Map<number, SeenThrow>;
  /** last_peak_speed_cmps when the wristband entered `processing` (null outside it): a change
   * while it stays there is the new throw's number (firmware device_continuous.cpp sends it
   * before the vault put); an unchanged one is the previous throw's. */
  processingFrom_cmps: number | null;
  offs: (() => void)[];
}

export class LiveSession extends Emitter<LiveEvents> {
  private readonly entries = new Map<string, Entry>();
  private readonly list: LiveThrow[] = [];
  private readonly deletes = new Map<string, ReturnType<typeof setTimeout>>();
  /** Rows told of whose samples are being written to the phone (by their waiting id): settles
   * once the throw is stored under the athlete the row shows (a move made meanwhile included). */
  private readonly storing = new Map<string, Promise<void>>();
  /** The summary each waiting row was told with (by its waiting id). */
  private readonly toldWith = new Map<string, ThrowSummary>();
  private readonly now: () => number;

  constructor(private readonly deps: LiveDeps) {
    super();
    this.now = deps.now ?? (() => Date.now());
  }

  get wristbands(): WristbandView[] {
    return [...this.entries.values()].map((e) => ({ ...e.view }));
  }

  /** Newest first; deleted ones (undo pending) included, flagged. */
  get throws(): LiveThrow[] {
    return this.list.map((t) => ({ ...t }));
  }

  has(id: string): boolean {
    return this.entries.has(id);
  }

  /** A wristband joins (chosen now, or remembered): it is opened, and pulled from once bound. */
  async add(port: WristbandPort): Promise<void> {
    if (this.entries.has(port.id)) return;
    const entry: Entry = {
      port,
      view: {
        id: port.id, name: port.name, state: port.state, binding: this.deps.bindings.get(port.id), battery_pct: null, captures_held: null,
        mode: null, vault_capacity: null, vault_full: false, storage_error: false, summaries: false, switching_mode: false,
        last_seen_ms: null, storing_peak_mps: null, pulling: false, error: null,
      },
      status: null,
      notBefore_ms: 0,
      retryTimer: null,
      listed: false,
      done: new Map(),
      processingFrom_cmps: null,
      offs: [],
    };
    this.entries.set(port.id, entry);
    entry.offs.push(
      port.on("state", (state) => {
        entry.view.state = state;
        if (state === "ready") entry.view.error = null;
        if (state !== "ready" && state !== "transferring") entry.listed = false; // back in range: ask again
        this.changed();
        this.maybeList(entry);
        this.maybePull(entry);
      }),
      port.on("status", (status) => {
        entry.status = status;
        const view = entry.view;
        view.captures_held = status.captures_held;
        if (status.battery_pct !== 255) view.battery_pct = status.battery_pct;
        view.mode = status.mode ?? null;
        view.vault_capacity = status.vault_capacity ?? null;
        view.vault_full = status.vault_full ?? false;
        view.storage_error = status.vault_storage_error ?? false;
        view.last_seen_ms = this.now();
        this.noteProcessing(entry, status);
        // Held nothing: a row still waiting will get no samples (deleted elsewhere). A pulled one is
        // complete before its ACK, so none of those is dropped.
        if (status.captures_held === 0) this.dropWaiting(entry);
        this.changed();
        this.maybePull(entry);
      }),
      port.on("summary", (summary) => this.onSummary(entry, summary)),
      port.on("battery", (pct) => {
        if (pct !== null) entry.view.battery_pct = pct;
        this.changed();
      }),
      port.on("error", (error) => {
        entry.view.error = error.message;
        this.changed();
      }),
    );
    this.changed();
    try {
      await port.open();
    } catch (error) {
      this.forget(entry);
      throw error;
    }
    entry.view.summaries = port.hasThrowSummaries;
    this.changed();
    this.maybeList(entry);
    this.maybePull(entry);
  }

  /** Binds (or re-binds) a wristband to an athlete; its held throws start coming at once. */
  bind(wristbandId: string, binding: Binding): void {
    const entry = this.need(wristbandId);
    this.deps.bindings.set(wristbandId, binding);
    entry.view.binding = { ...binding };
    this.changed();
    this.maybeList(entry);
    this.maybePull(entry);
  }

  /** The coach switches a wristband between worn (continuous) and button mode. */
  async setMode(wristbandId: string, mode: DeviceMode): Promise<void> {
    const entry = this.need(wristbandId);
    entry.view.switching_mode = true;
    this.changed();
    try {
      await entry.port.setMode(mode);
    } catch (error) {
      entry.view.error = `the mode was not changed: ${(error as Error).message}`;
      this.emit("problem", `${entry.view.name} stays in its mode: ${(error as Error).message}`);
      throw error;
    } finally {
      entry.view.switching_mode = false;
      this.changed();
    }
  }

  /** The coach's own disconnect: no reconnection follows; the binding stays remembered. */
  disconnect(wristbandId: string): void {
    const entry = this.entries.get(wristbandId);
    if (!entry) return;
    entry.port.close();
    this.forget(entry);
  }

  reconnectNow(wristbandId: string): void {
    this.entries.get(wristbandId)?.port.reconnectNow();
  }

  /** Moves a throw to another athlete (stored or uploaded alike). */
  async reassign(throwId: string, to: Binding): Promise<void> {
    const entry = this.list.find((t) => t.id === throwId);
    if (!entry) throw new Error(`no throw ${throwId} in the live list`);
    if (entry.athlete_id === to.athlete_id) return;
    const before = { athlete_id: entry.athlete_id, athlete_name: entry.athlete_name };
    entry.athlete_id = to.athlete_id;
    entry.athlete_name = to.athlete_name;
    this.changed();
    if (entry.waiting) {
      // Nothing stored yet: the samples are stored under the athlete the row shows. When they are
      // being written now (under the athlete before), the stored throw is moved once written.
      await this.storing.get(entry.id);
      return;
    }
    try {
      await this.deps.reassign({ ...entry }, to);
    } catch (error) {
      Object.assign(entry, before); // what is on screen is what is stored
      this.changed();
      this.emit("problem", `the throw stays with ${before.athlete_name}: ${(error as Error).message}`);
      throw error;
    }
  }

  /** Deleted from the list at once; sent after the undo window (or at flushDeletes()). */
  delete(throwId: string): void {
    const entry = this.list.find((t) => t.id === throwId);
    if (!entry || entry.deleting) return;
    entry.deleting = true;
    this.deletes.set(throwId, setTimeout(() => void this.finishDelete(throwId), this.deps.undo_ms ?? UNDO_WINDOW_MS));
    this.changed();
  }

  undo(throwId: string): boolean {
    const timer = this.deletes.get(throwId);
    const entry = this.list.find((t) => t.id === throwId);
    if (timer === undefined || !entry) return false;
    clearTimeout(timer);
    this.deletes.delete(throwId);
    entry.deleting = false;
    this.changed();
    return true;
  }

  /** Leaving the page: every delete waiting for its undo window goes now. */
  async flushDeletes(): Promise<void> {
    await Promise.all([...this.deletes.keys()].map((id) => this.finishDelete(id)));
  }

  private async finishDelete(throwId: string): Promise<void> {
    const timer = this.deletes.get(throwId);
    if (timer === undefined) return;
    clearTimeout(timer);
    this.deletes.delete(throwId);
    const index = this.list.findIndex((t) => t.id === throwId);
    if (index < 0) return;
    const entry = this.list[index]!;
    try {
      if (entry.waiting) await this.forgetOnWristband(entry);
      else await this.deps.remove({ ...entry });
      this.list.splice(this.list.indexOf(entry), 1);
    } catch (error) {
      entry.deleting = false; // it is still stored: show it again
      this.emit("problem", `the throw was not deleted: ${(error as Error).message}`);
    }
    this.changed();
  }

  private maybePull(entry: Entry): void {
    const { view, status, port } = entry;
    if (view.pulling || !view.binding || port.state !== "ready" || !status || !holdsThrow(status)) return;
    if (this.entries.get(port.id) !== entry) return;
    const wait_ms = entry.notBefore_ms - this.now();
    if (wait_ms > 0) {
      entry.retryTimer ??= setTimeout(() => {
        entry.retryTimer = null;
        this.maybePull(entry);
      }, wait_ms);
      return;
    }
    view.pulling = true;
    this.changed();
    const binding = view.binding;
    port
      .pullOldest(async (log, session) => {
        const id = await this.deps.throwId(session);
        const captureId = session.header.capture_id;
        const known = this.list.find((t) => t.id === id);
        if (known) return; // the ACK was lost last time: the device sent it again, it is stored
        // Told of before (summary): the same row is completed, under whoever it was moved to.
        const told = this.list.find((t) => t.waiting && t.wristband_id === port.id && t.capture_id === captureId);
        const arrived: LiveThrow = {
          id, wristband_id: port.id,
          athlete_id: told?.athlete_id ?? binding.athlete_id, athlete_name: told?.athlete_name ?? binding.athlete_name,
          capture_id: captureId, received_ms: told?.received_ms ?? this.now(),
          device_peak_speed_mps: told?.device_peak_speed_mps ?? this.deps.peakOf(session),
          device_peak_low_mps: told?.device_peak_low_mps ?? null, device_peak_high_mps: told?.device_peak_high_mps ?? null,
          detected: told?.detected ?? null, release_unix_ms: told?.release_unix_ms ?? null,
          waiting: false, deleting: false,
        };
        if (told) await this.storeTold(told, arrived, log);
        else await this.deps.store(arrived, log);
        entry.done.set(captureId, seenFromCapture(session, told ? (this.toldWith.get(told.id) ?? null) : null));
        if (told) this.toldWith.delete(told.id);
        if (!told) this.list.unshift(arrived);
        this.emit("arrived", { ...arrived });
      })
      .then(
        () => {
          view.error = null;
          view.last_seen_ms = this.now();
        },
        (error: unknown) => {
          view.error = `a throw is still on the wristband: ${(error as Error).message}`;
          entry.notBefore_ms = this.now() + (this.deps.retry_ms ?? 3000);
        },
      )
      .finally(() => {
        view.pulling = false;
        this.changed();
        this.maybePull(entry); // the status read after the ACK says whether another waits
      });
  }

  /** A summary: a new throw on the wristband (or one answer to list_held). Only a bound
   * wristband's throws are listed; a throw already pulled or listed is not listed again. */
  /** Tracks the "storing" number: set when a `processing` status brings a new peak, cleared
   * when the state leaves `processing` (kept: its summary came; or lost: storage_error says so). */
  private noteProcessing(entry: Entry, status: Status): void {
    const NONE = 0xffff;
    if (status.state !== "processing") {
      entry.processingFrom_cmps = null;
      entry.view.storing_peak_mps = null;
      return;
    }
    if (entry.processingFrom_cmps === null) {
      entry.processingFrom_cmps = status.last_peak_speed_cmps;
      return;
    }
    if (status.last_peak_speed_cmps !== entry.processingFrom_cmps && status.last_peak_speed_cmps !== NONE) {
      entry.view.storing_peak_mps = status.last_peak_speed_cmps / 100;
    }
  }

  private onSummary(entry: Entry, summary: ThrowSummary): void {
    const { view, port } = entry;
    view.last_seen_ms = this.now();
    view.storing_peak_mps = null; // the held throw's row replaces it
    const binding = view.binding;
    if (!binding || this.entries.get(port.id) !== entry) return this.changed();
    const seen = entry.done.get(summary.throw_id);
    if (seen && sameThrow(seen, summary)) return this.changed();
    if (seen) entry.done.delete(summary.throw_id); // another throw under that id: the wristband was reset
    const device_peak_speed_mps = summarySpeed_mps(summary.peak_speed_cmps);
    const low = summary.has_interval ? summarySpeed_mps(summary.peak_speed_low_cmps) : null;
    const high = summary.has_interval ? summarySpeed_mps(summary.peak_speed_high_cmps) : null;
    const told = { device_peak_speed_mps, device_peak_low_mps: low, device_peak_high_mps: high, detected: summary.detected, release_unix_ms: summaryRelease_ms(summary) };
    const listed = this.list.find((t) => t.waiting && t.wristband_id === port.id && t.capture_id === summary.throw_id);
    if (listed) {
      Object.assign(listed, told);
      this.toldWith.set(listed.id, summary);
    } else {
      const id = `waiting:${port.id}:${summary.throw_id}`;
      this.list.unshift({
        id, wristband_id: port.id, athlete_id: binding.athlete_id, athlete_name: binding.athlete_name,
        capture_id: summary.throw_id, received_ms: this.now(), ...told, waiting: true, deleting: false,
      });
      this.toldWith.set(id, summary);
    }
    this.changed();
  }

  /** list_held once per time the bound wristband is ready (it may have found throws meanwhile). */
  private maybeList(entry: Entry): void {
    const { view, port } = entry;
    if (entry.listed || !view.binding || !port.hasThrowSummaries || port.state !== "ready" || this.entries.get(port.id) !== entry) return;
    entry.listed = true;
    port.listHeld().catch((error: unknown) => {
      entry.listed = false;
      view.error = `the wristband did not list its throws: ${(error as Error).message}`;
      this.changed();
    });
  }

  /** The wristband says it holds nothing: rows still waiting for its samples will not get them. */
  private dropWaiting(entry: Entry): void {
    for (let i = this.list.length - 1; i >= 0; i--) {
      const t = this.list[i]!;
      if (t.waiting && !t.deleting && t.wristband_id === entry.port.id) {
        this.list.splice(i, 1);
        this.toldWith.delete(t.id);
      }
    }
  }

  /** A waiting row deleted for good: the wristband forgets the throw (delete_throw). */
  private async forgetOnWristband(row: LiveThrow): Promise<void> {
    const entry = this.entries.get(row.wristband_id);
    if (!entry) throw new Error("its wristband is not on this page: it still holds the throw");
    await entry.port.deleteThrow(row.capture_id);
    const summary = this.toldWith.get(row.id);
    this.toldWith.delete(row.id);
    entry.done.set(row.capture_id, { sample_count: summary?.sample_count ?? -1, summary: summary ?? null, start_unix_ms: null, window_ms: null });
  }

  /** The samples of a row told of are stored (before the ACK); the row is then completed in place.
   * The coach may move the row while the phone writes it: the throw was written under the athlete
   * before, so it is moved once written, to whoever the row shows by then. A failed store leaves
   * the row waiting (a move made meanwhile stays on it); a failed move puts the row back under
   * the athlete it is stored under and says so, and the ACK still goes: the throw is safe. */
  private async storeTold(told: LiveThrow, arrived: LiveThrow, log: Uint8Array): Promise<void> {
    let settle!: () => void;
    let fail!: (error: unknown) => void;
    const settled = new Promise<void>((resolve, reject) => {
      settle = resolve;
      fail = reject;
    });
    settled.catch(() => {}); // awaited only by a move made meanwhile, which reports its failure itself
    this.storing.set(told.id, settled);
    try {
      await this.deps.store(arrived, log);
    } catch (error) {
      this.storing.delete(told.id);
      settle();
      throw error;
    }
    this.storing.delete(told.id);
    const storedAs = { athlete_id: arrived.athlete_id, athlete_name: arrived.athlete_name };
    const to: Binding = { athlete_id: told.athlete_id, athlete_name: told.athlete_name };
    arrived.athlete_id = to.athlete_id;
    arrived.athlete_name = to.athlete_name;
    const at = this.list.indexOf(told);
    if (at >= 0) this.list[at] = arrived;
    else this.list.unshift(arrived);
    this.carryDelete(told, arrived);
    if (to.athlete_id === storedAs.athlete_id) {
      settle();
      return;
    }
    this.deps.reassign({ ...arrived, ...storedAs }, to).then(settle, (error: unknown) => {
      Object.assign(arrived, storedAs); // what is on screen is what is stored
      this.changed();
      this.emit("problem", `the throw stays with ${storedAs.athlete_name}: ${(error as Error).message}`);
      fail(error);
    });
  }

  /** The coach deleted the row while it waited (Undo still open): the completed throw stays
   * deleted, with the undo window started again under its real id. */
  private carryDelete(told: LiveThrow, arrived: LiveThrow): void {
    const timer = this.deletes.get(told.id);
    if (timer !== undefined) clearTimeout(timer);
    this.deletes.delete(told.id);
    arrived.deleting = told.deleting;
    if (arrived.deleting) this.deletes.set(arrived.id, setTimeout(() => void this.finishDelete(arrived.id), this.deps.undo_ms ?? UNDO_WINDOW_MS));
  }

  private forget(entry: Entry): void {
    for (const off of entry.offs.splice(0)) off();
    if (entry.retryTimer) clearTimeout(entry.retryTimer);
    this.entries.delete(entry.port.id);
    this.changed();
  }

  private need(id: string): Entry {
    const entry = this.entries.get(id);
    if (!entry) throw new Error(`no wristband ${id} on the live page`);
    return entry;
  }

  private changed(): void {
    this.emit("changed", undefined);
  }
}
