// One connection to a MOLADIS wristband, as a state machine the page only subscribes to:
//
//   idle -> connecting -> ready <-> transferring
//                           |            |
//                           v            v   (the link dropped: no chooser needed)
//                        reconnecting <--+  -- attempts with back-off --> ready / transferring
//                           |
//                           v   (attemptsBeforeLost failed: the coach is told; attempts go on)
//                          lost -- Reconnect (reconnectNow) or a later attempt --> ready
//
// Set-up is connect, discovery, subscriptions, Device Information and Battery, set_time and a
// status read. A failed set-up closes the GATT link (a real wristband would otherwise stay
// connected and stop advertising); a refused set_time is reported and the connection kept (only
// the capture's date depends on it). Every GATT step has a time limit (MoladisLink).
import { Emitter } from "../app/emitter";
import type { Command, Status, ThrowSummary } from "../frame-spec";
import { CLOCK_NOT_SET_WORDS } from "./coach-words";
import { DeviceError } from "./device-error";
import type { DeviceInfo, MoladisLink } from "./moladis-link";

export type ConnectionState = "idle" | "connecting" | "ready" | "transferring" | "reconnecting" | "lost";

export interface ConnectionSettings {
  /** Waits before the automatic reconnection attempts; the last repeats while the page is open. */
  reconnectDelays_ms: readonly number[];
  /** Failed attempts after which the state is "lost" and the coach is told. */
  attemptsBeforeLost: number;
  /** Clock for set_time (ms since 1970). */
  now_ms: () => number;
}

export const DEFAULT_CONNECTION_SETTINGS: ConnectionSettings = {
  reconnectDelays_ms: [300, 600, 1200, 2400, 5000, 10_000],
  attemptsBeforeLost: 4,
  now_ms: () => Date.now(),
};

export type ConnectionEvents = {
  state: ConnectionState;
  status: Status;
  /** A throw summary on `throws` (SPEC §7.1; only from a device that has the characteristic). */
  summary: ThrowSummary;
  data: Uint8Array;
  info: { info: DeviceInfo; battery_pct: number | null };
  /** The link dropped (a transfer pauses). */
  dropped: undefined;
  /** Set up again after a drop (a transfer resumes from the first missing notification). */
  reconnected: undefined;
  /** Reported, the connection kept (a refused set_time). */
  warning: string;
  /** set_time was accepted: the wall-clock it sent and when (page clock) it went and came back.
   * The camera ties its frame clock to the device's with it (issue 21, web/src/video/clock-tie.ts). */
  clockSet: { unix_ms: number; before_perf_ms: number; after_perf_ms: number };
  /** The reconnection keeps failing ("lost"), or a notification did not decode. */
  error: DeviceError;
};

export class DeviceConnection extends Emitter<ConnectionEvents> {
  private current: ConnectionState = "idle";
  private attempts = 0;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private transferring = false;
  private closed = false;
  private attempting = false;
  private readonly offs: (() => void)[];
  private readonly settings: ConnectionSettings;

  constructor(
    readonly link: MoladisLink,
    settings: Partial<ConnectionSettings> = {},
  ) {
    super();
    this.settings = { ...DEFAULT_CONNECTION_SETTINGS, ...settings };
    this.offs = [
      link.on("data", (v) => this.emit("data", v)),
      link.on("status", (s) => this.emit("status", s)),
      link.on("summary", (s) => this.emit("summary", s)),
      link.on("error", (e) => this.emit("error", e)),
      link.on("disconnected", () => this.onDrop()),
    ];
  }

  get state(): ConnectionState {
    return this.current;
  }

  get name(): string {
    return this.link.name;
  }

  /** A command can go out now (the transfer's resend/ACK check this before sending). */
  get connected(): boolean {
    return (this.current === "ready" || this.current === "transferring") && this.link.connected;
  }

  /** The first set-up, after the chooser. Throws (with the link closed) when a step fails. */
  async open(): Promise<void> {
    this.setState("connecting");
    try {
      await this.setUp();
    } catch (error) {
      this.link.disconnect();
      this.setState("idle");
      throw error;
    }
    if (this.closed) return;
    this.setState(this.transferring ? "transferring" : "ready");
  }

  async readStatus(): Promise<Status> {
    const status = await this.link.readStatus();
    this.emit("status", status); // the panel shows every status read, not only notifications
    return status;
  }

  send(command: Command): Promise<void> {
    return this.link.send(command);
  }

  beginTransfer(): void {
    this.transferring = true;
    if (this.current === "ready") this.setState("transferring");
  }

  endTransfer(): void {
    this.transferring = false;
    if (this.current === "transferring") this.setState("ready");
  }

  /** The coach pressed Reconnect: try now instead of waiting for the next attempt. */
  reconnectNow(): void {
    if (this.current !== "reconnecting" && this.current !== "lost") return;
    this.clearTimer();
    void this.attempt();
  }

  /** The coach's own disconnect (or another device chosen): no reconnection follows. */
  close(): void {
    this.closed = true;
    this.clearTimer();
    for (const off of this.offs.splice(0)) off();
    this.link.disconnect();
    this.setState("idle");
  }

  private async setUp(): Promise<void> {
    await this.link.connect();
    const info = await this.link.readInfo();
    const battery_pct = await this.link.readBattery_pct();
    this.emit("info", { info, battery_pct });
    try {
      const unix_ms = this.settings.now_ms();
      const before_perf_ms = performance.now();
      await this.link.send({ op: "set_time", unix_ms: BigInt(unix_ms) }); // so captures carry wall-clock time
      this.emit("clockSet", { unix_ms, before_perf_ms, after_perf_ms: performance.now() });
    } catch (error) {
      if (!this.link.connected) throw error; // the link went, not the clock
      this.emit("warning", CLOCK_NOT_SET_WORDS);
    }
    await this.readStatus();
  }

  private onDrop(): void {
    if (this.closed || (this.current !== "ready" && this.current !== "transferring")) return;
    this.attempts = 0;
    this.setState("reconnecting");
    this.emit("dropped", undefined);
    this.schedule();
  }

  private schedule(): void {
    const delays = this.settings.reconnectDelays_ms;
    const wait_ms = delays[Math.min(this.attempts, delays.length - 1)] ?? 1000;
    this.clearTimer();
    this.timer = setTimeout(() => void this.attempt(), wait_ms);
  }

  private async attempt(): Promise<void> {
    if (this.closed || this.attempting) return;
    this.attempting = true;
    this.timer = null;
    try {
      await this.setUp();
    } catch (error) {
      this.attempting = false;
      if (this.closed) return;
      this.link.disconnect(); // a half set-up link would keep the wristband from advertising
      this.attempts++;
      if (this.attempts >= this.settings.attemptsBeforeLost && this.current !== "lost") {
        this.setState("lost");
        const cause = error instanceof DeviceError ? error : new DeviceError("disconnected", String(error), { cause: error });
        this.emit("error", new DeviceError(cause.code === "gatt-failed" ? "disconnected" : cause.code, `${this.attempts} reconnection attempts failed; last: ${cause.message}`, { cause, step: "reconnect" }));
      }
      this.schedule();
      return;
    }
    this.attempting = false;
    if (this.closed) return;
    this.attempts = 0;
    this.setState(this.transferring ? "transferring" : "ready");
    this.emit("reconnected", undefined);
  }

  private clearTimer(): void {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
  }

  private setState(state: ConnectionState): void {
    if (state === this.current) return;
    this.current = state;
    this.emit("state", state);
  }
}
