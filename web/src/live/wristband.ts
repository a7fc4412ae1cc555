// One wristband on the live page, as the live session needs it: its connection's state, its
// status, and "pull the oldest capture it holds". The real one is a DeviceConnection (with its
// reconnection and resume) and a CaptureTransfer asking for capture 0xFFFF (SPEC §6: the oldest
// held); the unit tests give the session their own port instead of Bluetooth.
import { Emitter } from "../app/emitter";
import { CaptureTransfer, type TransferOptions, type TransferResult } from "../capture/transfer";
import { DeviceConnection, type ConnectionSettings, type ConnectionState } from "../device/connection";
import type { DeviceError, GattTimeouts } from "../device/device-error";
import type { DeviceLike } from "../device/gatt-like";
import { MoladisLink } from "../device/moladis-link";
import { OLDEST_CAPTURE, type DeviceState, type Session, type Status } from "../frame-spec";

export type WristbandEvents = {
  state: ConnectionState;
  status: Status;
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
  on: Emitter<WristbandEvents>["on"];
  open(): Promise<void>;
  pullOldest(store: StoreBeforeAck): Promise<TransferResult>;
  reconnectNow(): void;
  close(): void;
}

/** Device states in which START_TRANSFER is refused (firmware device.cpp: Busy) or one runs. */
const BUSY: ReadonlySet<DeviceState> = new Set(["stabilising", "capturing", "processing", "transferring"]);

/** The one place that says "this status means a throw waits on the wristband". Today that is
 * captures_held; a newer status (the session vault's queue depth) only has to be read into
 * captures_held by the codec, or added here, and the same pull follows. */
export function holdsThrow(status: Status): boolean {
  return status.captures_held > 0 && !BUSY.has(status.state);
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

  reconnectNow(): void {
    this.connection.reconnectNow();
  }

  close(): void {
    this.connection.close();
  }
}
