// The capture page's connection and transfer controller, with no DOM: it picks and connects the
// device (the MOLADIS wristband through DeviceConnection, the thesis device through its
// adapter, or the simulated device), runs a transfer as soon as the device holds a throw, and
// tells the views what happened through events. Views never touch Bluetooth.
import { Emitter } from "../app/emitter";
import { detectKind, requestDevice } from "../device/choose-device";
import { DeviceConnection, type ConnectionSettings, type ConnectionState } from "../device/connection";
import { DeviceError, type GattTimeouts } from "../device/device-error";
import { LegacyLink } from "../device/legacy-link";
import { MoladisLink, type DeviceInfo } from "../device/moladis-link";
import { SimulatedDevice } from "../device/simulated-device";
import { ThesisAdapter } from "../device/thesis-adapter";
import type { DeviceLike } from "../device/gatt-like";
import type { Session, Status } from "../frame-spec";
import { CaptureTransfer, type TransferOptions, type TransferResult } from "./transfer";

export type DeviceKind = "moladis" | "legacy" | "simulated";

export type ControllerEvents = {
  /** The connection's state, with the device's name and kind (null kind: no device). */
  connection: { state: ConnectionState; name: string | null; kind: DeviceKind | null };
  /** A line for the device panel while nothing else says it ("Choose the device…"). */
  line: string;
  status: Status;
  info: { info: DeviceInfo; battery_pct: number | null };
  warning: string;
  /** set_time accepted (issue 21: the camera's clock tie). */
  clockSet: { unix_ms: number; before_perf_ms: number; after_perf_ms: number };
  /** `afterDrop`: the device had been connected (the coach presses Reconnect, not Connect). */
  error: { error: unknown; afterDrop: boolean };
  /** A transfer started: views subscribe to its progress, phase and notes. */
  transfer: CaptureTransfer;
  transferDone: TransferResult;
  /** The thesis device: samples so far, then the whole throw's log. */
  thesisProgress: number;
  thesisCapture: Uint8Array;
};

export interface ControllerOptions {
  /** Runs after the log passed its checks and before the ACK (the page stores the draft). */
  beforeAck: (log: Uint8Array, session: Session, transfer: CaptureTransfer) => Promise<void>;
  connection?: Partial<ConnectionSettings>;
  timeouts?: GattTimeouts;
  transfer?: Omit<TransferOptions, "beforeAck">;
  /** The chooser (navigator.bluetooth.requestDevice with our filters); a test passes its own. */
  chooseDevice?: () => Promise<DeviceLike>;
}

export class CaptureController extends Emitter<ControllerEvents> {
  private connection: DeviceConnection | null = null;
  private thesis: ThesisAdapter | null = null;
  private sim: SimulatedDevice | null = null;
  private kind: DeviceKind | null = null;
  private running: CaptureTransfer | null = null;
  private lastStatus: Status | null = null;
  private readonly offs: (() => void)[] = [];

  constructor(private readonly options: ControllerOptions) {
    super();
  }

  get state(): ConnectionState {
    return this.connection?.state ?? (this.thesis ? "ready" : "idle");
  }

  get status(): Status | null {
    return this.lastStatus;
  }

  get transfer(): CaptureTransfer | null {
    return this.running;
  }

  get deviceName(): string | null {
    return this.connection?.name ?? this.thesis?.name ?? null;
  }

  /** Connect device: the browser's chooser, then whichever profile the device speaks. */
  async connectReal(): Promise<void> {
    this.disconnect();
    this.emit("line", "Choose the device in the browser's list…");
    let device: DeviceLike;
    try {
      device = await (this.options.chooseDevice ?? requestDevice)();
    } catch (error) {
      this.emit("line", error instanceof DeviceError && error.code === "cancelled" ? "No device chosen." : "No device connected.");
      throw error;
    }
    this.emit("line", `Connecting to ${device.name ?? "the device"}…`);
    try {
      const kind = await detectKind(device, this.options.timeouts);
      if (kind === "legacy") return await this.openThesis(new LegacyLink(device));
      await this.openMoladis(new MoladisLink(device, this.options.timeouts), "moladis");
    } catch (error) {
      this.emit("line", "No device connected.");
      throw error;
    }
  }

  /** The simulated device: the bundled capture, through the same connection code. */
  async connectSimulated(log: Uint8Array | readonly Uint8Array[]): Promise<void> {
    this.disconnect();
    this.sim = new SimulatedDevice(log);
    await this.openMoladis(new MoladisLink(this.sim, this.options.timeouts), "simulated");
  }

  async startCapture(): Promise<void> {
    await this.requireConnection().send({ op: "start_capture" });
  }

  /** Issue 24 row 11: the device's signing secret (SPEC §13.1), after the server stored it. */
  async writeSecret(keyId: number, secretHex: string): Promise<void> {
    await this.requireConnection().send({ op: "set_secret", key_id: keyId, secret: secretHex });
  }

  reconnectNow(): void {
    this.connection?.reconnectNow();
  }

  disconnect(): void {
    for (const off of this.offs.splice(0)) off();
    this.running?.cancel();
    this.running = null;
    this.connection?.close();
    this.thesis?.close();
    this.sim?.dispose();
    const wasConnected = this.connection !== null || this.thesis !== null;
    this.connection = null;
    this.thesis = null;
    this.sim = null;
    this.kind = null;
    this.lastStatus = null;
    if (wasConnected) this.emitConnection("idle");
  }

  /** Download capture (or automatically once the device holds one). */
  async download(): Promise<TransferResult | null> {
    const connection = this.requireConnection();
    if (this.running) return null;
    const transfer: CaptureTransfer = new CaptureTransfer(connection, {
      ...this.options.transfer,
      beforeAck: (log, session) => this.options.beforeAck(log, session, transfer),
    });
    this.running = transfer;
    connection.beginTransfer();
    this.emit("transfer", transfer);
    try {
      const result = await transfer.run();
      this.emit("transferDone", result);
      return result;
    } finally {
      if (this.running === transfer) this.running = null;
      connection.endTransfer();
      if (this.lastStatus) this.emit("status", this.lastStatus); // Download's state follows
    }
  }

  private requireConnection(): DeviceConnection {
    if (!this.connection || !this.connection.connected) {
      throw new DeviceError("disconnected", this.connection ? `${this.connection.name} is ${this.connection.state}` : "no device connected", { step: "command" });
    }
    return this.connection;
  }

  private async openMoladis(link: MoladisLink, kind: DeviceKind): Promise<void> {
    const connection = new DeviceConnection(link, this.options.connection);
    this.connection = connection;
    this.kind = kind;
    let everReady = false;
    this.offs.push(
      connection.on("state", (state) => {
        if (state === "ready" || state === "transferring") everReady = true;
        this.emitConnection(state);
      }),
      connection.on("status", (status) => this.onStatus(status)),
      connection.on("info", (info) => this.emit("info", info)),
      connection.on("warning", (words) => this.emit("warning", words)),
      connection.on("clockSet", (tie) => this.emit("clockSet", tie)),
      connection.on("error", (error) => this.emit("error", { error, afterDrop: everReady })),
    );
    try {
      await connection.open();
    } catch (error) {
      for (const off of this.offs.splice(0)) off();
      if (this.connection === connection) {
        this.connection = null;
        this.kind = null;
        this.sim?.dispose();
        this.sim = null;
        this.emitConnection("idle");
      }
      throw error;
    }
    // A throw held on the device comes over at once: the status was read during the set-up.
    if (this.lastStatus) this.onStatus(this.lastStatus);
  }

  private async openThesis(link: LegacyLink): Promise<void> {
    await link.connect();
    const adapter = new ThesisAdapter(link);
    this.thesis = adapter;
    this.kind = "legacy";
    this.offs.push(
      adapter.on("progress", (n) => this.emit("thesisProgress", n)),
      adapter.on("capture", (log) => this.emit("thesisCapture", log)),
      adapter.on("disconnected", () => {
        // The thesis device has no commands to resume with: offer Connect again, no dead panel.
        const name = adapter.name;
        this.disconnect();
        this.emit("line", `${name}: disconnected. Press Connect device to listen again.`);
      }),
    );
    this.emitConnection("ready");
  }

  private onStatus(status: Status): void {
    this.lastStatus = status;
    this.emit("status", status);
    const connection = this.connection;
    // A throw on the device comes to the phone at once: the coach sees it seconds after it ends.
    if (connection?.state === "ready" && status.captures_held > 0 && status.state === "ready" && !this.running) {
      void this.download().catch((error: unknown) => this.emit("error", { error, afterDrop: false }));
    }
  }

  private emitConnection(state: ConnectionState): void {
    this.emit("connection", { state, name: this.deviceName, kind: state === "idle" ? null : this.kind });
  }
}
