// One capture's transfer from the device: start it, feed notifications to the reassembler,
// ask again for what went missing, survive a dropped link (the connection reconnects, see
// device/connection.ts; the transfer resumes from the first missing notification), check the
// whole log, and only then ACK so the device may free the capture, then read the status so the
// page shows what the device holds now. Rendering and storage never see any of this.
import { Emitter } from "../app/emitter";
import {
  chunkBytesForMtu,
  decodeCaptureLog,
  FrameError,
  LAST_SEQ,
  OLDEST_CAPTURE,
  Reassembler,
  type Session,
  type Status,
} from "../frame-spec";
import type { ConnectionEvents } from "../device/connection";
import { DeviceError } from "../device/device-error";
import type { Command } from "../frame-spec";

/** What a transfer needs of the connection (DeviceConnection, or a test's stand-in). */
export interface TransferLink {
  readonly connected: boolean;
  send(command: Command): Promise<void>;
  readStatus(): Promise<Status>;
  on: Emitter<Pick<ConnectionEvents, "data" | "status" | "dropped" | "reconnected">>["on"];
}

export type TransferPhase = "starting" | "receiving" | "resending" | "reconnecting" | "verifying" | "acknowledging" | "done" | "failed";

export interface TransferProgress {
  notificationsReceived: number;
  expectedNotifications: number | null;
  samplesDecoded: number;
  sampleCount: number | null;
  bytesReceived: number;
  elapsed_s: number;
  rate_kBps: number;
  samplesPerSecond: number;
  resentRequested: number;
  reconnects: number;
  duplicatesDropped: number;
}

export interface TransferResult {
  log: Uint8Array;
  session: Session;
  captureId: number;
  /** performance.now() when the last new notification arrived. */
  lastNotification_ms: number;
  progress: TransferProgress;
}

export type TransferEvents = {
  phase: TransferPhase;
  progress: TransferProgress;
  /** Plain-language notes for the page ("notifications 41-44 missing: asked again"). */
  note: string;
};

export interface TransferOptions {
  /** Which capture; the device's oldest by default. */
  captureId?: number;
  /** Quiet time after a notification after which missing ones are requested again. */
  idle_ms?: number;
  /** Wait after START_TRANSFER or a RESEND before the first notification counts as missing:
   * the firmware serves resends first, so asking early can send the whole capture twice. */
  firstNotification_ms?: number;
  maxResendRounds?: number;
  maxRestarts?: number;
  now?: () => number;
  /** Runs after the log passed its checks and before the ACK: the page stores the capture
   * there, so the device frees it only once it is safe on the phone. */
  beforeAck?: (log: Uint8Array, session: Session) => Promise<void>;
}

const MAX_RANGES_PER_ROUND = 16;

export function describeRanges(ranges: readonly (readonly [number, number])[]): string {
  return ranges
    .map(([a, b]) => (b === LAST_SEQ ? `${a} to the end` : a === b ? `${a}` : `${a}-${b}`))
    .join(", ");
}

export class CaptureTransfer extends Emitter<TransferEvents> {
  private reassembler = new Reassembler();
  private captureId: number;
  private phase: TransferPhase = "starting";
  private idleTimer: ReturnType<typeof setTimeout> | null = null;
  private resendRounds = 0;
  private resentRequested = 0;
  private reconnects = 0;
  private restarts = 0;
  private startedAt_ms = 0;
  private lastNotification_ms = 0;
  private chunkBytes: number | null = null;
  private readonly unsubscribe: (() => void)[] = [];
  private resolve!: (result: TransferResult) => void;
  private reject!: (error: Error) => void;
  private readonly idle_ms: number;
  private readonly firstNotification_ms: number;
  /** A notification arrived since the last START_TRANSFER / RESEND. */
  private heardSinceRequest = false;
  private readonly maxResendRounds: number;
  private readonly maxRestarts: number;
  private readonly now: () => number;
  private readonly beforeAck: (log: Uint8Array, session: Session) => Promise<void>;
  private finished = false;

  constructor(
    private readonly link: TransferLink,
    options: TransferOptions = {},
  ) {
    super();
    this.captureId = options.captureId ?? OLDEST_CAPTURE;
    this.idle_ms = options.idle_ms ?? 400;
    this.firstNotification_ms = options.firstNotification_ms ?? 3000;
    this.maxResendRounds = options.maxResendRounds ?? 10;
    this.maxRestarts = options.maxRestarts ?? 2;
    this.now = options.now ?? (() => performance.now());
    this.beforeAck = options.beforeAck ?? (async () => {});
  }

  run(): Promise<TransferResult> {
    const done = new Promise<TransferResult>((resolve, reject) => {
      this.resolve = resolve;
      this.reject = reject;
    });
    this.unsubscribe.push(
      this.link.on("data", (value) => this.onData(value)),
      this.link.on("dropped", () => this.onDropped()),
      this.link.on("reconnected", () => void this.onReconnected()),
      this.link.on("status", (status) => this.onStatus(status)),
    );
    this.startedAt_ms = this.now();
    void this.start().catch((error: unknown) => this.fail(error));
    return done;
  }

  /** Stops listening; the device keeps the capture (it was not acknowledged). */
  cancel(): void {
    this.fail(new DeviceError("cancelled", "transfer cancelled", { step: "transfer" }));
  }

  /** performance.now() when the last new notification arrived. */
  get lastNotificationAt_ms(): number {
    return this.lastNotification_ms;
  }

  progress(): TransferProgress {
    const p = this.reassembler.progress();
    const elapsed_s = Math.max(1e-3, ((this.lastNotification_ms || this.now()) - this.startedAt_ms) / 1000);
    return {
      notificationsReceived: p.notificationsReceived,
      expectedNotifications: p.expectedNotifications,
      samplesDecoded: p.samplesDecoded,
      sampleCount: p.sampleCount,
      bytesReceived: p.bytesReceived,
      elapsed_s,
      rate_kBps: p.bytesReceived / 1000 / elapsed_s,
      samplesPerSecond: p.samplesDecoded / elapsed_s,
      resentRequested: this.resentRequested,
      reconnects: this.reconnects,
      duplicatesDropped: this.reassembler.duplicates,
    };
  }

  private async start(): Promise<void> {
    this.setPhase("starting");
    if (this.captureId === OLDEST_CAPTURE) {
      // RESEND and ACK need the real id, and the header may be the part that gets lost.
      const status = await this.link.readStatus();
      if (status.oldest_capture_id !== 0xffff) this.captureId = status.oldest_capture_id;
    }
    await this.request({ op: "start_transfer", capture_id: this.captureId });
    this.setPhase("receiving");
    this.armIdle();
  }

  /** START_TRANSFER or RESEND: what follows waits for a first notification, not a gap. */
  private async request(command: Command): Promise<void> {
    this.heardSinceRequest = false;
    await this.link.send(command);
  }

  private onData(value: Uint8Array): void {
    if (this.finished) return;
    const result = this.reassembler.push(value);
    if (result.kind === "invalid") {
      this.emit("note", `ignored a notification that is not MOLADIS data: ${result.error.message}`);
      return;
    }
    if (result.kind === "conflict") this.emit("note", `notification ${result.seq} arrived twice with different bytes; kept the first`);
    if (result.kind !== "new") return;
    this.lastNotification_ms = this.now();
    this.heardSinceRequest = true;
    if (result.seq === 0) {
      this.chunkBytes = value.length - 2;
      const header = this.reassembler.header;
      if (header) this.captureId = header.capture_id;
    }
    if (this.phase === "resending" || this.phase === "starting") this.setPhase("receiving");
    this.emit("progress", this.progress());
    if (this.reassembler.isComplete()) {
      void this.finish();
      return;
    }
    const expected = this.reassembler.progress().expectedNotifications;
    if (expected !== null && result.seq === expected - 1 && this.reassembler.missingSeqs().length > 0) {
      // The last notification is here but some before it are not: ask now, not after a timeout.
      void this.requestMissing().catch((error: unknown) => this.fail(error));
      return;
    }
    this.armIdle();
  }

  private onStatus(status: Status): void {
    if (this.finished) return;
    // The device answers a RESEND on a link with a smaller MTU this way (SPEC §3): the chunks
    // no longer line up, so the transfer starts over.
    if (status.last_result === "mtu_changed" && (this.phase === "receiving" || this.phase === "resending")) {
      void this.restart("the device's MTU got smaller after reconnecting").catch((error: unknown) => this.fail(error));
    }
  }

  private armIdle(): void {
    this.clearIdle();
    this.idleTimer = setTimeout(
      () => {
        this.idleTimer = null;
        if (this.phase === "receiving" || this.phase === "resending") {
          void this.requestMissing().catch((error: unknown) => this.fail(error));
        }
      },
      this.heardSinceRequest ? this.idle_ms : this.firstNotification_ms,
    );
  }

  private clearIdle(): void {
    if (this.idleTimer !== null) clearTimeout(this.idleTimer);
    this.idleTimer = null;
  }

  private async requestMissing(): Promise<void> {
    if (this.finished || !this.link.connected) return;
    if (this.reassembler.isComplete()) return this.finish();
    if (++this.resendRounds > this.maxResendRounds) {
      throw new DeviceError("timeout", `the device did not send notifications ${describeRanges(this.missingRanges())} after ${this.maxResendRounds} requests`, { step: "transfer" });
    }
    const ranges = this.missingRanges().slice(0, MAX_RANGES_PER_ROUND);
    this.setPhase("resending");
    this.emit("note", `notifications ${describeRanges(ranges)} missing: asked the device to send them again`);
    for (const [from, to] of ranges) {
      this.resentRequested += to === LAST_SEQ ? 0 : to - from + 1;
      await this.request({ op: "resend", capture_id: this.captureId, from_seq: from, to_seq: to });
    }
    this.armIdle();
  }

  /** The reassembler cannot see SessionEnd past a gap, so it also asks for "the tail"; once
   * the header tells how many notifications there are, a tail past the last one is not asked. */
  private missingRanges(): Array<[number, number]> {
    const expected = this.reassembler.progress().expectedNotifications;
    const ranges = this.reassembler.missingRanges();
    return expected === null ? ranges : ranges.filter(([from]) => from < expected);
  }

  /** The link dropped: the connection reconnects by itself; the transfer waits for it. */
  private onDropped(): void {
    if (this.finished) return;
    this.clearIdle();
    this.setPhase("reconnecting");
    this.emit("note", "Bluetooth link lost during the transfer: reconnecting");
  }

  private async onReconnected(): Promise<void> {
    if (this.finished) return;
    this.reconnects++;
    try {
      await this.resume();
    } catch (error) {
      // A drop during the resume: the next reconnection resumes again.
      if (!this.link.connected) return;
      this.fail(error);
    }
  }

  /** After a reconnection: continue from the first missing notification, never from 0. */
  private async resume(): Promise<void> {
    const status = await this.link.readStatus();
    if (this.chunkBytes !== null && chunkBytesForMtu(status.mtu) < this.chunkBytes) {
      return this.restart(`the new link has a smaller MTU (${status.mtu})`);
    }
    if (this.reassembler.isComplete()) return this.finish();
    const first = this.missingRanges()[0]?.[0] ?? 0;
    if (first === 0 && this.reassembler.header === null && this.reassembler.progress().notificationsReceived === 0) {
      this.emit("note", "reconnected before any data arrived: starting the transfer");
      await this.request({ op: "start_transfer", capture_id: this.captureId });
    } else {
      this.emit("note", `reconnected: resuming from notification ${first}`);
      await this.request({ op: "resend", capture_id: this.captureId, from_seq: first, to_seq: LAST_SEQ });
    }
    this.resendRounds = 0;
    this.setPhase("receiving");
    this.armIdle();
  }

  private async restart(reason: string): Promise<void> {
    if (++this.restarts > this.maxRestarts) throw new DeviceError("protocol", `gave up after ${this.maxRestarts} restarts: ${reason}`, { step: "transfer" });
    this.emit("note", `${reason}: starting the transfer again`);
    this.reassembler = new Reassembler();
    this.chunkBytes = null;
    this.resendRounds = 0;
    await this.request({ op: "start_transfer", capture_id: this.captureId });
    this.setPhase("receiving");
    this.armIdle();
  }

  private async finish(): Promise<void> {
    if (this.finished || this.phase === "verifying" || this.phase === "acknowledging") return;
    this.clearIdle();
    this.setPhase("verifying");
    const log = this.reassembler.toCaptureLog();
    let session: Session;
    try {
      session = decodeCaptureLog(log); // the full check: sequence, frame structure, CRC-32
    } catch (error) {
      if (error instanceof FrameError) {
        this.setPhase("receiving");
        return this.restart(`the capture failed its integrity check (${error.code} at byte ${error.offset})`).catch((e: unknown) => this.fail(e));
      }
      throw error;
    }
    await this.beforeAck(log, session);
    this.setPhase("acknowledging");
    await this.link.send({ op: "ack", capture_id: session.header.capture_id, crc32: session.end.crc32 });
    this.finished = true;
    this.cleanup();
    try {
      // Whatever the device notifies (or not), the page shows what it holds after the ACK.
      await this.link.readStatus();
    } catch (error) {
      this.emit("note", `the status after the ACK could not be read: ${(error as Error).message}`);
    }
    this.setPhase("done");
    this.resolve({ log, session, captureId: session.header.capture_id, lastNotification_ms: this.lastNotification_ms, progress: this.progress() });
  }

  private fail(error: unknown): void {
    if (this.finished) return;
    this.finished = true;
    this.cleanup();
    this.setPhase("failed");
    this.reject(error instanceof Error ? error : new Error(String(error)));
  }

  private cleanup(): void {
    this.clearIdle();
    for (const off of this.unsubscribe.splice(0)) off();
  }

  private setPhase(phase: TransferPhase): void {
    if (this.phase === phase) return;
    this.phase = phase;
    this.emit("phase", phase);
  }
}
