// A MOLADIS device in the page: it answers the same GATT calls as a real one (gatt-like.ts) and
// sends a stored capture log's notifications, so the "simulated device" choice runs through
// exactly the connection, reassembly and decoding code a real device does. It answers
// START_TRANSFER, RESEND (by seq, byte-identical, as the spec requires) and ACK.
// It keeps time like the firmware: SET_TIME sets its wall clock, and a capture started after it
// carries that clock in start_unix_ms (SPEC §4.1), so a simulated throw is dated when it was made.
import {
  decodeCaptureLog,
  decodeCommand,
  encodeCaptureLog,
  encodeStatus,
  GATT,
  type DeviceState,
  type Session,
  type Status,
} from "../frame-spec";
import type { CharacteristicLike, DeviceLike, GattServerLike, ServiceLike } from "./gatt-like";

/** SPEC 4.1: the device_id the bundled simulated captures carry (web/scripts/make-demo-capture.sh),
 * so the server can keep their throws apart (all ones is no real BLE address). The device sends
 * its logs as they are: tests also use it to stand in for a real device. */
export const SIMULATED_DEVICE_ID = "ffffffffffff";

export interface SimulatedDeviceOptions {
  name?: string;
  /** Seqs left out the first time they are sent (a lossy link); resends always get through. */
  dropOnce?: readonly number[];
  /** Drop the link after sending this seq once (tests of resume-after-reconnect). */
  disconnectAfterSeq?: number | null;
  /** Notifications sent per tick, and the tick (a 7.5 ms connection interval by default). */
  perTick?: number;
  tick_ms?: number;
  /** Time spent in stabilising / capturing / processing after START_CAPTURE. */
  phases_ms?: readonly [number, number, number];
  /** Captures held when the page connects (the athlete threw before the coach connected). */
  heldAtStart?: number;
  /** The MTU a reconnection negotiates (tests of the restart when it shrinks). */
  mtuAfterReconnect?: number;
}

class SimCharacteristic extends EventTarget implements CharacteristicLike {
  value: DataView | undefined;
  notifying = false;
  constructor(
    readonly uuid: string | number,
    private readonly onRead: () => Uint8Array,
    private readonly onWrite: (bytes: Uint8Array) => Promise<void> = async () => {
      throw new DOMException("write not permitted", "NotSupportedError");
    },
  ) {
    super();
  }
  async readValue(): Promise<DataView> {
    this.value = toView(this.onRead());
    return this.value;
  }
  async startNotifications(): Promise<this> {
    this.notifying = true;
    return this;
  }
  async writeValueWithResponse(value: BufferSource): Promise<void> {
    const bytes = value instanceof ArrayBuffer ? new Uint8Array(value) : new Uint8Array(value.buffer, value.byteOffset, value.byteLength);
    await this.onWrite(bytes.slice());
  }
  notify(bytes: Uint8Array): void {
    if (!this.notifying) return;
    this.value = toView(bytes);
    this.dispatchEvent(new Event("characteristicvaluechanged"));
  }
}

class SimService implements ServiceLike {
  constructor(private readonly chars: Map<string | number, SimCharacteristic>) {}
  async getCharacteristic(uuid: string | number): Promise<CharacteristicLike> {
    const c = this.chars.get(typeof uuid === "string" ? uuid.toLowerCase() : uuid);
    if (!c) throw new DOMException(`no characteristic ${uuid}`, "NotFoundError");
    return c;
  }
}

function toView(bytes: Uint8Array): DataView {
  const copy = bytes.slice();
  return new DataView(copy.buffer);
}

export class SimulatedDevice extends EventTarget implements DeviceLike {
  readonly id = "simulated-moladis";
  readonly name: string;
  readonly gatt: GattServerLike;
  /** Every command the page wrote, decoded: tests look at the RESEND and ACK traffic. */
  readonly commands: ReturnType<typeof decodeCommand>[] = [];
  private bySeq = new Map<number, Uint8Array>();
  private session: Session;
  /** The device's wall clock minus Date.now(), once SET_TIME arrived (null: never set, as a
   * fresh device after power-up). */
  private clockOffset_ms: number | null = null;
  private readonly data: SimCharacteristic;
  private readonly status: SimCharacteristic;
  private readonly services: Map<string | number, SimService>;
  private connected = false;
  private state: DeviceState = "idle";
  private held: number;
  private lastResult: Status["last_result"] = "ok";
  private queue: number[] = [];
  private pump: ReturnType<typeof setInterval> | null = null;
  private readonly dropOnce: Set<number>;
  private disconnectAfterSeq: number | null;
  private readonly perTick: number;
  private readonly tick_ms: number;
  private readonly phases_ms: readonly [number, number, number];
  private timers: ReturnType<typeof setTimeout>[] = [];
  private reconnected = false;
  private readonly mtuAfterReconnect: number | null;

  /** The captures it holds, one movement each; every new capture is the next (issue 23: two
   * simulated throws differ in speed, angle and clipping). */
  private readonly logs: readonly Uint8Array[];
  private captures = 0;

  constructor(log: Uint8Array | readonly Uint8Array[], options: SimulatedDeviceOptions = {}) {
    super();
    this.logs = log instanceof Uint8Array ? [log] : log;
    if (this.logs.length === 0) throw new Error("the simulated device needs at least one capture log, got none");
    for (const l of this.logs) decodeCaptureLog(l); // refuse a broken bundled log at once, loudly
    this.session = this.load(this.logs[0]!);
    this.name = options.name ?? "MOLADIS-SIM";
    this.dropOnce = new Set(options.dropOnce ?? []);
    this.disconnectAfterSeq = options.disconnectAfterSeq ?? null;
    this.perTick = options.perTick ?? 6;
    this.tick_ms = options.tick_ms ?? 8;
    this.phases_ms = options.phases_ms ?? [500, 1500, 400];
    this.held = options.heldAtStart ?? 0;
    this.mtuAfterReconnect = options.mtuAfterReconnect ?? null;
    if (this.held > 0) this.state = "ready";

    this.data = new SimCharacteristic(GATT.data, () => new Uint8Array(0));
    const control = new SimCharacteristic(GATT.control, () => new Uint8Array(0), (bytes) => this.onCommand(bytes));
    this.status = new SimCharacteristic(GATT.status, () => this.statusBytes());
    const text = new TextEncoder();
    this.services = new Map<string | number, SimService>([
      [GATT.service, new SimService(new Map([[GATT.data, this.data], [GATT.control, control], [GATT.status, this.status]]))],
      [GATT.deviceInformation, new SimService(new Map([
        [GATT.manufacturerName, new SimCharacteristic(GATT.manufacturerName, () => text.encode("MOLADIS"))],
        [GATT.modelNumber, new SimCharacteristic(GATT.modelNumber, () => text.encode(`${this.session.header.sensor_model} (simulated)`))],
        [GATT.firmwareRevision, new SimCharacteristic(GATT.firmwareRevision, () => text.encode(this.session.header.firmware))],
      ]))],
      [GATT.battery, new SimService(new Map([[GATT.batteryLevel, new SimCharacteristic(GATT.batteryLevel, () => Uint8Array.of(87))]]))],
    ]);

    const device = this;
    this.gatt = {
      get connected() {
        return device.connected;
      },
      async connect() {
        device.connected = true;
        return device.gatt;
      },
      disconnect() {
        device.drop();
      },
      async getPrimaryService(uuid: string | number) {
        if (!device.connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
        const s = device.services.get(typeof uuid === "string" ? uuid.toLowerCase() : uuid);
        if (!s) throw new DOMException(`No Services matching UUID ${uuid} found in Device.`, "NotFoundError");
        return s;
      },
    };
  }

  /** Decodes a capture log and makes it the one this device holds and sends. */
  private load(log: Uint8Array): Session {
    const session = decodeCaptureLog(log);
    // The log passed the full check above, so its records can be walked without re-checking.
    const bySeq = new Map<number, Uint8Array>();
    for (let o = 0; o < log.length; ) {
      const length = log[o]! | (log[o + 1]! << 8);
      const value = log.slice(o + 2, o + 2 + length);
      bySeq.set(value[0]! | (value[1]! << 8), value);
      o += 2 + length;
    }
    this.bySeq = bySeq;
    this.session = session;
    return session;
  }

  /** The wall clock now as the device knows it, or 0 (the spec's "unknown") before SET_TIME. */
  private deviceClock_ms(): number {
    return this.clockOffset_ms === null ? 0 : Date.now() + this.clockOffset_ms;
  }

  /** A new capture: the same movement, stamped with the device's clock at its first sample
   * (the header changes, so the stream's CRC-32 and the ACK it expects change with it). */
  private newCapture(firstSample_unix_ms: number): void {
    const s = this.load(this.logs[this.captures++ % this.logs.length]!);
    if (firstSample_unix_ms === 0) return; // clock never set: the bundled log's own stamp stays
    const header = { ...s.header, start_unix_ms: BigInt(firstSample_unix_ms) };
    this.load(encodeCaptureLog({ header, raw: s.raw, trajectory: s.trajectory }, s.transport.chunk_bytes));
  }

  get mtu(): number {
    if (this.reconnected && this.mtuAfterReconnect !== null) return this.mtuAfterReconnect;
    return this.session.transport.chunk_bytes + 5;
  }

  private statusBytes(): Uint8Array {
    let peak = 0;
    for (const t of this.session.trajectory) peak = Math.max(peak, t[6] ?? 0);
    const h = this.session.header;
    const imu = h.sensor_model === "LSM9DS1" || h.sensor_model === "BMI270_BMM150" ? h.sensor_model : "unknown";
    return encodeStatus({
      status_version: 2,
      imu,
      highg: h.highg?.part ?? "none",
      // A plausible boot figure for the simulator (the device measures its own with mbed_stats_heap_get).
      free_heap_bytes: 30720,
      state: this.state,
      battery_pct: 87,
      firmware: this.session.header.firmware,
      mtu: this.mtu,
      captures_held: this.held,
      oldest_capture_id: this.held > 0 ? this.session.header.capture_id : 0xffff,
      last_result: this.lastResult,
      last_peak_speed_cmps: this.held > 0 ? Math.round(peak / 10) : 0xffff,
    });
  }

  private setState(state: DeviceState): void {
    this.state = state;
    if (this.connected) this.status.notify(this.statusBytes());
  }

  private async onCommand(bytes: Uint8Array): Promise<void> {
    if (!this.connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
    const command = decodeCommand(bytes);
    this.commands.push(command);
    this.lastResult = "ok";
    switch (command.op) {
      case "start_capture": {
        const [stabilise, capture, process] = this.phases_ms;
        let firstSample_unix_ms = 0;
        this.setState("stabilising");
        this.later(stabilise, () => {
          firstSample_unix_ms = this.deviceClock_ms();
          this.setState("capturing");
        });
        this.later(stabilise + capture, () => this.setState("processing"));
        this.later(stabilise + capture + process, () => {
          this.newCapture(firstSample_unix_ms);
          this.held = Math.min(2, this.held + 1);
          this.setState("ready");
        });
        break;
      }
      case "start_transfer":
        if (this.held === 0) {
          this.lastResult = "no_such_capture";
          this.setState(this.state);
          break;
        }
        this.queue = [...this.bySeq.keys()].sort((a, b) => a - b);
        this.setState("transferring");
        this.startPump();
        break;
      case "resend": {
        const last = command.to_seq === 0xffff ? this.bySeq.size - 1 : command.to_seq;
        for (let s = command.from_seq; s <= last; s++) if (this.bySeq.has(s)) this.queue.push(s);
        this.startPump();
        break;
      }
      case "ack":
        if (command.crc32 !== this.session.end.crc32) {
          this.lastResult = "crc_mismatch";
          this.setState(this.state);
        } else {
          this.held = Math.max(0, this.held - 1);
          this.setState("acknowledged");
          this.later(300, () => this.setState(this.held > 0 ? "ready" : "idle"));
        }
        break;
      case "abort":
        this.queue = [];
        this.setState(this.held > 0 ? "ready" : "idle");
        break;
      case "set_time":
        this.clockOffset_ms = Number(command.unix_ms) - Date.now();
        break;
    }
  }

  private startPump(): void {
    if (this.pump !== null) return;
    this.pump = setInterval(() => {
      for (let k = 0; k < this.perTick; k++) {
        const seq = this.queue.shift();
        if (seq === undefined) {
          this.stopPump();
          return;
        }
        if (this.dropOnce.delete(seq)) continue;
        this.data.notify(this.bySeq.get(seq)!);
        if (seq === this.disconnectAfterSeq) {
          this.disconnectAfterSeq = null;
          this.drop();
          return;
        }
      }
    }, this.tick_ms);
  }

  private stopPump(): void {
    if (this.pump !== null) clearInterval(this.pump);
    this.pump = null;
  }

  /** The link goes down; like a real device, the capture and its place are kept. */
  private drop(): void {
    if (!this.connected) return;
    this.connected = false;
    this.reconnected = true;
    this.queue = [];
    this.stopPump();
    this.data.notifying = false;
    this.status.notifying = false;
    if (this.state === "transferring") this.state = "ready";
    this.dispatchEvent(new Event("gattserverdisconnected"));
  }

  private later(ms: number, fn: () => void): void {
    this.timers.push(setTimeout(fn, ms));
  }

  dispose(): void {
    for (const t of this.timers) clearTimeout(t);
    this.stopPump();
  }
}
