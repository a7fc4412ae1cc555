// For the live view's tests: wristbands as ports holding real capture logs (the frame codec
// encodes and decodes them), without Bluetooth. A status version 3 wristband (`summaries`) also
// tells of each throw on "summary" before its samples, answers list_held, delete_throw and
// set_mode, and reports its mode and vault in a version 3 status; a version 1 one has none of it.
import { Emitter } from "../app/emitter";
import type { TransferResult } from "../capture/transfer";
import type { ConnectionState } from "../device/connection";
import { DeviceError } from "../device/device-error";
import { decodeCaptureLog, encodeCaptureLog, type DeviceMode, type DeviceState, type Session, type Status, type ThrowSummary } from "../frame-spec";
import { makeSession } from "../frame-spec/test-support";
import { memoryBindings, type Binding } from "./bindings";
import { LiveSession, type LiveDeps, type LiveThrow } from "./live-session";
import { captureThrowId } from "./throw-identity";
import type { StoreBeforeAck, WristbandEvents, WristbandPort } from "./wristband";

/** Another throw under the same id (a wristband reset starts its capture ids again). */
export interface CaptureVariant {
  seed?: number;
  sampleCount?: number;
}

export function capture(captureId: number, deviceId: string, variant: CaptureVariant = {}): { log: Uint8Array; session: Session } {
  const s = makeSession({ sampleCount: variant.sampleCount ?? 12, seed: variant.seed ?? captureId });
  const log = encodeCaptureLog({ ...s, header: { ...s.header, capture_id: captureId, device_id: deviceId } }, 64);
  return { log, session: decodeCaptureLog(log) };
}

/** The summary such a wristband sends for a capture: 20.00 m/s + capture id cm/s, ±0.40 m/s. */
export function summaryOf(c: { session: Session }): ThrowSummary {
  const id = c.session.header.capture_id;
  return {
    summary_version: 1, throw_id: id, detected: true, has_interval: true, release_unix_ms: 0n,
    peak_speed_cmps: 2000 + id, peak_speed_low_cmps: 1960 + id, peak_speed_high_cmps: 2040 + id, sample_count: c.session.header.sample_count,
  };
}

export interface FakeOptions {
  /** A status version 3 wristband with the `throws` characteristic. */
  summaries?: boolean;
  capacity?: number;
}

/** A wristband holding captures, oldest first; ACKed (removed) only after `store` resolved. */
export class FakeWristband extends Emitter<WristbandEvents> implements WristbandPort {
  state: ConnectionState = "idle";
  held: { log: Uint8Array; session: Session }[] = [];
  /** Every capture it made, in order (held or not). */
  made: { log: Uint8Array; session: Session }[] = [];
  pulls: number[] = [];
  /** Make the next pulls fail (the link went before the ACK): the capture stays held. */
  failNext = 0;
  /** The ACK of the next pull is lost after the phone stored it: the capture stays held. */
  loseNextAck = false;
  deviceState: DeviceState = "idle";
  /** While set, a pull waits for it before the samples are "received" (a long transfer). */
  gate: Promise<void> | null = null;
  mode: DeviceMode = "continuous";
  storageError = false;
  refuseMode = false;
  readonly summaries: boolean;
  readonly capacity: number;
  /** Summary fields this wristband reports differently for a capture id (detected, release time). */
  summaryOver: Record<number, Partial<ThrowSummary>> = {};
  listCalls = 0;
  deleted: number[] = [];
  modes: DeviceMode[] = [];

  /** The header's device_id: 12 hex digits from the Bluetooth id. */
  readonly deviceId: string;

  constructor(readonly id: string, readonly name = id, options: FakeOptions = {}) {
    super();
    this.deviceId = Array.from(id, (c) => c.charCodeAt(0).toString(16)).join("").padEnd(12, "0").slice(0, 12);
    this.summaries = options.summaries ?? false;
    this.capacity = options.capacity ?? 22;
  }

  get hasThrowSummaries(): boolean {
    return this.summaries && this.state !== "idle";
  }

  async open(): Promise<void> {
    this.setState("ready");
    this.sendStatus();
  }

  /** The wristband found a throw (or was out of range while it did): a v3 one tells of it. */
  throwNow(captureId: number, variant: CaptureVariant = {}): void {
    const c = capture(captureId, this.deviceId, variant);
    this.held.push(c);
    this.made.push(c);
    if (this.summaries && (this.state === "ready" || this.state === "transferring")) this.emit("summary", this.summaryOf(c));
    if (this.state === "ready") this.sendStatus();
  }

  summaryOf(c: { session: Session }): ThrowSummary {
    return { ...summaryOf(c), ...this.summaryOver[c.session.header.capture_id] };
  }

  setState(state: ConnectionState): void {
    this.state = state;
    this.emit("state", state);
  }

  status(): Status {
    const oldest = this.held[0]?.session.header.capture_id ?? 0xffff;
    const base: Status = { status_version: 1, state: this.held.length ? "ready" : this.deviceState, battery_pct: 77, firmware: "1.0.0", mtu: 247, captures_held: this.held.length, oldest_capture_id: oldest, last_result: "ok", last_peak_speed_cmps: 0xffff };
    if (!this.summaries) return base;
    return {
      ...base, status_version: 3, imu: "LSM9DS1", highg: "none", free_heap_bytes: 0,
      mode: this.mode, vault_capacity: this.capacity, vault_full: this.held.length >= this.capacity, vault_storage_error: this.storageError,
    };
  }

  sendStatus(): void {
    this.emit("status", this.status());
  }

  async pullOldest(store: StoreBeforeAck): Promise<TransferResult> {
    const oldest = this.held[0];
    if (!oldest) throw new DeviceError("protocol", "no capture held");
    this.pulls.push(oldest.session.header.capture_id);
    await new Promise((r) => setTimeout(r, 2));
    if (this.gate) await this.gate;
    if (this.failNext > 0) {
      this.failNext--;
      throw new DeviceError("disconnected", "the link dropped during the transfer");
    }
    await store(oldest.log, oldest.session);
    if (this.loseNextAck) this.loseNextAck = false;
    else this.held.splice(this.held.indexOf(oldest), 1);
    this.sendStatus(); // the transfer reads the status after the ACK
    return { log: oldest.log, session: oldest.session, captureId: oldest.session.header.capture_id, lastNotification_ms: 0, progress: {} as TransferResult["progress"] };
  }

  async setMode(mode: DeviceMode): Promise<Status> {
    if (!this.summaries) throw new DeviceError("protocol", "set_mode: unknown_command");
    if (this.refuseMode) throw new DeviceError("protocol", `set_mode ${mode}: the wristband stayed in ${this.mode} (it answered busy)`);
    this.modes.push(mode);
    this.mode = mode;
    this.sendStatus();
    return this.status();
  }

  async listHeld(): Promise<void> {
    // A status version 1 or 2 device answers unknown_command: the session must not ask it.
    if (!this.summaries) throw new DeviceError("protocol", "list_held: unknown_command");
    this.listCalls++;
    for (const c of [...this.held]) setTimeout(() => this.emit("summary", this.summaryOf(c)), 1);
  }

  async deleteThrow(throwId: number): Promise<void> {
    if (!this.summaries) throw new DeviceError("protocol", "delete_throw: unknown_command");
    const i = this.held.findIndex((c) => c.session.header.capture_id === throwId);
    if (i < 0) throw new DeviceError("protocol", `delete_throw ${throwId}: the wristband answered no_such_capture`);
    this.held.splice(i, 1);
    this.deleted.push(throwId);
    this.sendStatus();
  }

  reconnectNow(): void {}
  close(): void {
    this.setState("idle");
  }
}

export const ANA: Binding = { athlete_id: 1, athlete_name: "Ana" };
export const BEN: Binding = { athlete_id: 2, athlete_name: "Ben" };

export function harness(overrides: Partial<LiveDeps> = {}) {
  const stored: { entry: LiveThrow; log: Uint8Array }[] = [];
  const reassigned: { id: string; to: number }[] = [];
  const removed: string[] = [];
  const bindings = memoryBindings();
  const session = new LiveSession({
    bindings,
    store: async (entry, log) => void stored.push({ entry, log }),
    reassign: async (entry, to) => void reassigned.push({ id: entry.id, to: to.athlete_id }),
    remove: async (entry) => void removed.push(entry.id),
    throwId: captureThrowId,
    peakOf: (s) => s.header.capture_id / 10,
    undo_ms: 40,
    retry_ms: 30,
    ...overrides,
  });
  return { session, stored, reassigned, removed, bindings };
}

export const settle = (ms = 40) => new Promise((r) => setTimeout(r, ms));

export async function until(what: string, fn: () => boolean, timeout_ms = 2000): Promise<void> {
  const end = Date.now() + timeout_ms;
  while (!fn()) {
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await settle(5);
  }
}

/** A gate a test opens when it has looked at what the page shows before the samples came. */
export function gate(): { promise: Promise<void>; open: () => void } {
  let open = () => {};
  const promise = new Promise<void>((r) => (open = r));
  return { promise, open };
}
