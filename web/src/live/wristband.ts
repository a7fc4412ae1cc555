// One wristband on the live page, as the live session needs it: its connection's state, its
// status, its throw summaries (status version 3 devices: SPEC §7.1, each held throw told before
// its samples come), "pull the oldest capture it holds", and the vault commands (set_mode,
// list_held, delete_throw). The real one is a DeviceConnection (with its reconnection and
// resume) and a CaptureTransfer asking for capture 0xFFFF (SPEC §6: the oldest held); the unit
// tests give the session their own port instead of Bluetooth.
import { Emitter } from "../app/emitter";
import { CaptureTransfer, type TransferOptions, type TransferResult } from "../capture/transfer";
import { DeviceConnection, type ConnectionSettings, type ConnectionState } from "../device/connection";
import type { GattTimeouts } from "../device/device-error";
import type { DeviceLike } from "../device/gatt-like";
import { MoladisLink } from "../device/moladis-link";
import { DeviceError } from "../device/device-error";
import { DEVICE_MODES, OLDEST_CAPTURE, type DeviceMode, type DeviceState, type Session, type Status, type ThrowSummary } from "../frame-spec";

export type WristbandEvents = {
  state: ConnectionState;
  status: Status;
  /** A throw the wristband holds, told before its samples (only when hasThrowSummaries). */
  summary: ThrowSummary;
  battery: number | null;
  error: DeviceError;
};

/** Runs after the capture passed its checks and before the ACK: the throw must be safe on the
 * phone (stored and queued) before the wristband may forget it. */
export type StoreBeforeAck = (log: Uint8Array, session: Session) => Promise<void>;

export interface WristbandPort {
  /** The Bluetooth device id (stable per origin): what a binding is remembered under. */
  readonly id: string;
  readonly name: string;
  readonly state: ConnectionState;
  /** It has the `throws` characteristic (known once open; false for a status v2 device). */
  readonly hasThrowSummaries: boolean;
  on: Emitter<WristbandEvents>["on"];
  open(): Promise<void>;
  pullOldest(store: StoreBeforeAck): Promise<TransferResult>;
  /** set_mode, then the status read back: resolves with it once the wristband is in `mode`. */
  setMode(mode: DeviceMode): Promise<Status>;
  /** list_held: one summary per held throw arrives on "summary", oldest first. */
  listHeld(): Promise<void>;
  /** delete_throw: the wristband forgets a held throw without sending it. */
  deleteThrow(throwId: number): Promise<void>;
  reconnectNow(): void;
  close(): void;
}

/** Device states in which START_TRANSFER is refused (firmware device.cpp: Busy) or one runs. */
const BUSY: ReadonlySet<DeviceState> = new Set(["stabilising", "capturing", "processing", "transferring"]);
/** oldest_capture_id when none is held (SPEC §7). */
const NO_CAPTURE = 0xffff;

/** The one place that says "this status means a throw waits on the wristband and may be asked
 * for now". Every status version counts held throws in captures_held (version 3: the vault's
 * queue depth, SPEC §7); none waits when oldest_capture_id says none is held. A busy state
 * refuses START_TRANSFER whatever the mode (firmware device.cpp: Busy while stabilising,
 * capturing or processing, in continuous mode while a detected window is processed); a full
 * vault or a storage error does not stop a sync: syncing is what frees the vault. */
export function holdsThrow(status: Status): boolean {
  return status.captures_held > 0 && status.oldest_capture_id !== NO_CAPTURE && !BUSY.has(status.state);
}

/** The mode byte of set_mode (SPEC §6: 0 button, 1 continuous). */
export function modeByte(mode: DeviceMode): number {
  const byte = DEVICE_MODES.indexOf(mode);
  if (byte < 0) throw new RangeError(`mode: expected one of ${DEVICE_MODES.join(", ")}, got ${String(mode)}`);
  return byte;
}

export interface BluetoothWristbandOptions {
  connection?: Partial<ConnectionSettings>;
  timeouts?: GattTimeouts;
  transfer?: Omit<TransferOptions, "beforeAck" | "captureId">;
}

export class BluetoothWristband extends Emitter<WristbandEvents> implements WristbandPort {
  private readonly connection: DeviceConnection;

  constructor(
    readonly device: DeviceLike,
    private readonly options: BluetoothWristbandOptions = {},
  ) {
    super();
    this.connection = new DeviceConnection(new MoladisLink(device, options.timeouts), options.connection);
    this.connection.on("state", (s) => this.emit("state", s));
    this.connection.on("status", (s) => this.emit("status", s));
    this.connection.on("summary", (s) => this.emit("summary", s));
    this.connection.on("info", ({ battery_pct }) => this.emit("battery", battery_pct));
    this.connection.on("error", (e) => this.emit("error", e));
  }

  get id(): string {
    return this.device.id;
  }

  get name(): string {
    return this.connection.name;
  }

  get state(): ConnectionState {
    return this.connection.state;
  }

  get hasThrowSummaries(): boolean {
    return this.connection.link.hasThrowSummaries;
  }

  open(): Promise<void> {
    return this.connection.open();
  }

  async pullOldest(store: StoreBeforeAck): Promise<TransferResult> {
    const transfer = new CaptureTransfer(this.connection, { ...this.options.transfer, captureId: OLDEST_CAPTURE, beforeAck: store });
    this.connection.beginTransfer();
    try {
      return await transfer.run();
    } finally {
      this.connection.endTransfer();
    }
  }

  async setMode(mode: DeviceMode): Promise<Status> {
    await this.connection.send({ op: "set_mode", mode: modeByte(mode) });
    const status = await this.connection.readStatus();
    if (status.mode !== mode) {
      throw new DeviceError("protocol", `set_mode ${mode}: the wristband stayed in ${status.mode ?? "a mode it does not report"} (it answered ${status.last_result})`, { step: "command" });
    }
    return status;
  }

  async listHeld(): Promise<void> {
    await this.connection.send({ op: "list_held" });
  }

  async deleteThrow(throwId: number): Promise<void> {
    await this.connection.send({ op: "delete_throw", throw_id: throwId });
    const status = await this.connection.readStatus();
    if (status.last_result !== "ok") throw new DeviceError("protocol", `delete_throw ${throwId}: the wristband answered ${status.last_result}`, { step: "command" });
  }

  reconnectNow(): void {
    this.connection.reconnectNow();
  }

  close(): void {
    this.connection.close();
  }
}
