// A MOLADIS wristband on Chromium's own emulated Bluetooth adapter (DevTools domain
// BluetoothEmulation, on a browser-level CDP session): the page meets it through the real
// navigator.bluetooth — chooser, requestDevice filters, GATT connect and discovery, real events.
// Its GATT table comes from the spec (gatt-table.ts); every operation the page makes arrives here
// as an event and is answered by this model. Its bytes are devsim's (the firmware core's host
// build): the capture log's records for START_TRANSFER, every notification by seq for RESEND.
// Its status (version 3) and throw summaries are written by the firmware's codec
// (lib/device-values.ts), the fixed part of the status being the one devsim's device wrote.
// The model parses commands itself (not with the app's codec), as the firmware would.
// Several wristbands share one browser-level CDP session (one emulated adapter): each answers
// only the events of its own address, characteristics and descriptors.
//
// Emulation quirks this works around (Chromium 156):
// - no command pushes a notification; a readValue() answered with bytes fires
//   characteristicvaluechanged on the page's own characteristic object. The feeder reads the
//   page's characteristic (navigator.bluetooth.getDevices() hands out the same objects) once per
//   notification, and this model answers each read with the next value;
// - simulateGATTDisconnection drops the peripheral's services: they are added again;
// - properties are not enforced: the write type is recorded from the event for the test;
// - a prompt event can arrive twice for one chooser: it is answered once.
import type { Browser, CDPSession, Page } from "playwright-core";
import type { DevsimCapture } from "../lib/devsim";
import { logRecords } from "../lib/devsim";
import { devsimStatus, summaryOfCapture, type CanonicalStatus, type DeviceValues } from "../lib/device-values";
import { CCCD, type GattService } from "./gatt-table";

export const ADDRESS = "E5:F6:4D:4F:4C:41"; // upper case: the emulation answers with upper case
export const NAME = "MOLADIS-e5f6";
const STATES = ["idle", "stabilising", "capturing", "processing", "ready", "transferring", "acknowledged", "error"] as const;
type State = (typeof STATES)[number];
/** GATT error code for a refused operation ("unlikely error": the stack reports it as unknown). */
const GATT_REFUSED = 0x0e;
/** HCI "connection failed to be established". */
const HCI_CONNECT_FAILED = 0x3e;
const COMMAND_LENGTHS: Record<number, [string, number]> = {
  1: ["start_capture", 1], 2: ["start_transfer", 3], 3: ["resend", 7], 4: ["ack", 7], 5: ["set_time", 9], 6: ["abort", 1],
  0x11: ["set_mode", 2], 0x12: ["delete_throw", 3], 0x13: ["list_held", 1],
};
const RESULTS = ["ok", "unknown_command", "bad_length", "no_such_capture", "busy", "mtu_changed", "crc_mismatch", "bad_range"] as const;

export interface Behaviour {
  /** Connection attempts refused, counted from the first (the chooser's) one. */
  refuseConnections?: (attempt: number) => boolean;
  /** Discovery requests left unanswered (the page's step must time out). */
  silentDiscovery?: boolean;
  /** Characteristic names (gatt-table) the peripheral lacks. */
  omit?: string[];
  /** Command names whose write is answered with a GATT error. */
  refuseCommands?: string[];
  /** Characteristic names whose reads are answered with a GATT error. */
  refuseReads?: string[];
  /** Drop the link right after this seq is delivered the first time. */
  dropAfterSeq?: number | null;
  /** Wait before the first notification of a START_TRANSFER (a slow wristband). */
  firstNotificationDelay_ms?: number;
  /** Captures held before the page connects. */
  heldAtStart?: number;
  /** The wristband sends no status notification after an ACK (the page must read it). */
  quietAfterAck?: boolean;
  phases_ms?: [number, number, number];
  /** Battery Level and the status's battery_pct. */
  battery_pct?: number;
  /** The mode the wristband starts in (status version 3). */
  mode?: "button" | "continuous";
}

export interface Peripheral {
  /** Upper case (the emulation answers with upper case). */
  address: string;
  name: string;
}

export interface Command {
  op: string;
  at_ms: number;
  capture_id?: number;
  from_seq?: number;
  to_seq?: number;
  crc32?: number;
  unix_ms?: number;
  mode?: number;
  throw_id?: number;
  bytes?: number[];
}

export interface WristbandLog {
  connectionAttempts: { at_ms: number; refused: boolean }[];
  discoveries: number;
  commands: Command[];
  writeTypes: string[];
  subscribes: { name: string; at_ms: number }[];
  sent: number[];
  drops: number[];
  /** Characteristic names read by the page (through Chromium), in order. */
  reads: string[];
}

export class Wristband {
  readonly log: WristbandLog = { connectionAttempts: [], discoveries: 0, commands: [], writeTypes: [], subscribes: [], sent: [], drops: [], reads: [] };
  private readonly byId = new Map<string, string>(); // characteristic id -> name
  private readonly descriptors = new Set<string>();
  private readonly all: Uint8Array[];
  private readonly firstPass: Uint8Array[];
  private state: State;
  private held: number;
  private lastResult = 0;
  private connected = false;
  private pending: Uint8Array[] = []; // the next data reads' answers, in order
  /** The pipeline's number is out while the throw is still being stored (findThrowStoring). */
  private numberOut = false;
  private pendingThrows: Uint8Array[] = []; // the next throws reads' answers (list_held)
  private mode: "button" | "continuous";
  private readonly base: CanonicalStatus;
  private feeding = false;
  private generation = 0; // link generations: a drop starts a new one
  private dropWhenIdle = false;
  private page: Page | null = null;
  private readonly timers = new Set<ReturnType<typeof setTimeout>>();
  private readonly started_ms = Date.now();
  private dropAfter: number | null;
  private closed = false;

  private constructor(
    private readonly cdp: CDPSession,
    private readonly table: GattService[],
    private readonly capture: DevsimCapture,
    private readonly behaviour: Behaviour,
    readonly peripheral: Peripheral,
    private readonly values: DeviceValues,
  ) {
    this.base = devsimStatus(capture);
    this.mode = behaviour.mode ?? this.base.mode ?? "button";
    this.all = capture.notifications.map((h) => Uint8Array.from(Buffer.from(h, "hex")));
    this.firstPass = logRecords(capture.log).map((h) => Uint8Array.from(Buffer.from(h, "hex")));
    this.held = behaviour.heldAtStart ?? 0;
    this.state = this.held > 0 ? "ready" : "idle";
    this.dropAfter = behaviour.dropAfterSeq ?? null;
  }

  /** Enables the emulated adapter on `browser` (or joins the one `cdp` enabled: a second
   * wristband) and makes the wristband visible to a chooser. */
  static async start(browser: Browser, table: GattService[], capture: DevsimCapture, behaviour: Behaviour, values: DeviceValues, options: { cdp?: CDPSession; peripheral?: Peripheral } = {}): Promise<Wristband> {
    const cdp = options.cdp ?? (await browser.newBrowserCDPSession());
    const peripheral = options.peripheral ?? { address: ADDRESS, name: NAME };
    const band = new Wristband(cdp, table, capture, behaviour, peripheral, values);
    cdp.on("BluetoothEmulation.gattOperationReceived", (e) => {
      const g = e as { address: string; type: string };
      if (g.address.toUpperCase() === peripheral.address) void band.onGatt(g).catch(band.report);
    });
    cdp.on("BluetoothEmulation.characteristicOperationReceived", (e) => {
      const c = e as CharOp;
      if (band.byId.has(c.characteristicId)) void band.onCharacteristic(c).catch(band.report);
    });
    cdp.on("BluetoothEmulation.descriptorOperationReceived", (e) => {
      const d = e as { descriptorId: string; type: string };
      if (!band.descriptors.has(d.descriptorId)) return;
      void cdp.send("BluetoothEmulation.simulateDescriptorOperationResponse", { descriptorId: d.descriptorId, type: d.type as "read", code: 0 }).catch(band.report);
    });
    if (!options.cdp) await cdp.send("BluetoothEmulation.enable", { state: "powered-on", leSupported: true });
    const uuids = [table[0]!.uuid];
    await cdp.send("BluetoothEmulation.simulatePreconnectedPeripheral", { address: peripheral.address, name: peripheral.name, manufacturerData: [], knownServiceUuids: uuids });
    await cdp.send("BluetoothEmulation.simulateAdvertisement", {
      entry: { deviceAddress: peripheral.address, rssi: -55, scanRecord: { name: peripheral.name, uuids, appearance: 0, txPower: 0, manufacturerData: [] } },
    });
    await band.addServices();
    return band;
  }

  /** The CDP session of the emulated adapter (a second wristband joins it). */
  get session(): CDPSession {
    return this.cdp;
  }

  /** The page whose characteristics the feeder reads (its own objects, through getDevices()). */
  attach(page: Page): void {
    this.page = page;
  }

  /** Errors inside event handlers: kept for the test to assert on, never swallowed. */
  readonly errors: string[] = [];
  private readonly report = (error: unknown): void => {
    if (!this.closed) this.errors.push(String((error as Error)?.stack ?? error));
  };

  ms(): number {
    return Date.now() - this.started_ms;
  }

  /** The wristband goes out of range: Chromium fires gattserverdisconnected on the page. */
  async drop(): Promise<void> {
    this.connected = false;
    this.pending = [];
    // A read the feeder issued before the drop may never be answered: that feeder is left
    // behind (its generation is over) and the next START_TRANSFER/RESEND starts a new one.
    this.generation++;
    this.feeding = false;
    if (this.state === "transferring") this.state = "ready";
    this.log.drops.push(this.ms());
    await this.cdp.send("BluetoothEmulation.simulateGATTDisconnection", { address: this.peripheral.address });
    this.byId.clear();
    this.descriptors.clear();
    await this.addServices(); // the disconnection dropped them
  }

  /** The wristband finds its throw by itself (worn mode) or the athlete presses the button
   * away from the page: it now holds its capture. When connected it tells the page (a status
   * "notification" and, on the throws characteristic, the summary); out of range nobody hears. */
  findThrow(): void {
    if (this.held > 0) throw new Error(`${this.peripheral.name} already holds its one capture`);
    this.held = 1;
    this.state = "ready";
    if (!this.connected) return;
    this.notifyStatus();
    void this.summaryBytes().then((v) => this.sendThrows([v]), this.report);
  }

  /** Worn mode as the firmware runs it (device_continuous.cpp): the window cut (status
   * `processing`, no new number yet), the pipeline's number in a status still `processing`
   * before the vault put, `storing_ms` of writing, then the throw held (status and summary).
   * Each status is read on the page before the next state is set. */
  async findThrowStoring(storing_ms: number): Promise<void> {
    if (this.held > 0) throw new Error(`${this.peripheral.name} already holds its one capture`);
    this.state = "processing";
    await this.readOnPage("status", 1);
    this.numberOut = true;
    await this.readOnPage("status", 1);
    await new Promise((r) => setTimeout(r, storing_ms));
    this.numberOut = false;
    this.findThrow();
  }

  /** One advertisement on the emulated adapter (the wristband is in range and advertising):
   * a page watching it (watchAdvertisements) gets advertisementreceived. */
  async advertise(rssi = -58): Promise<void> {
    const uuids = [this.table[0]!.uuid];
    await this.cdp.send("BluetoothEmulation.simulateAdvertisement", {
      entry: { deviceAddress: this.peripheral.address, rssi, scanRecord: { name: this.peripheral.name, uuids, appearance: 0, txPower: 0, manufacturerData: [] } },
    });
  }

  /** Is the link up (as the model sees it)? */
  get isConnected(): boolean {
    return this.connected;
  }

  /** Lets the next `count` connection attempts through or not, from now on. */
  setBehaviour(change: Partial<Behaviour>): void {
    Object.assign(this.behaviour, change);
  }

  close(): void {
    this.closed = true;
    for (const t of this.timers) clearTimeout(t);
  }

  private after(ms: number, fn: () => void): void {
    const t = setTimeout(() => {
      this.timers.delete(t);
      if (!this.closed) fn();
    }, ms);
    this.timers.add(t);
  }

  private async addServices(): Promise<void> {
    for (const service of this.table) {
      const { serviceId } = await this.cdp.send("BluetoothEmulation.addService", { address: this.peripheral.address, serviceUuid: service.uuid });
      for (const c of service.characteristics) {
        if (this.behaviour.omit?.includes(c.name)) continue;
        const { characteristicId } = await this.cdp.send("BluetoothEmulation.addCharacteristic", { serviceId, characteristicUuid: c.uuid, properties: c.properties });
        this.byId.set(characteristicId, c.name);
        if (c.properties.notify || c.properties.indicate) {
          const { descriptorId } = await this.cdp.send("BluetoothEmulation.addDescriptor", { characteristicId, descriptorUuid: CCCD });
          this.descriptors.add(descriptorId);
        }
      }
    }
  }

  private async onGatt(e: { address: string; type: string }): Promise<void> {
    if (e.type === "connection") {
      const attempt = this.log.connectionAttempts.length;
      const refused = this.behaviour.refuseConnections?.(attempt) ?? false;
      this.log.connectionAttempts.push({ at_ms: this.ms(), refused });
      if (!refused) this.connected = true;
      await this.cdp.send("BluetoothEmulation.simulateGATTOperationResponse", { address: e.address, type: "connection", code: refused ? HCI_CONNECT_FAILED : 0 });
      return;
    }
    this.log.discoveries++;
    if (this.behaviour.silentDiscovery) return; // never answered
    await this.cdp.send("BluetoothEmulation.simulateGATTOperationResponse", { address: e.address, type: "discovery", code: 0 });
  }

  private async onCharacteristic(e: CharOp): Promise<void> {
    const name = this.byId.get(e.characteristicId) ?? "?";
    const answer = (code: number, data?: Uint8Array) =>
      this.cdp.send("BluetoothEmulation.simulateCharacteristicOperationResponse", {
        characteristicId: e.characteristicId,
        type: e.type as "read",
        code,
        ...(data ? { data: Buffer.from(data).toString("base64") } : {}),
      });
    if (e.type === "subscribe-to-notifications" || e.type === "unsubscribe-from-notifications") {
      if (e.type === "subscribe-to-notifications") this.log.subscribes.push({ name, at_ms: this.ms() });
      return void (await answer(0));
    }
    if (e.type === "write") {
      this.log.writeTypes.push(`${name}:${e.writeType}`);
      const bytes = Uint8Array.from(Buffer.from(e.data ?? "", "base64"));
      const op = COMMAND_LENGTHS[bytes[0] ?? 0]?.[0];
      if (name === "control" && op && this.behaviour.refuseCommands?.includes(op)) {
        this.log.commands.push({ op: `${op} (refused)`, at_ms: this.ms() });
        return void (await answer(GATT_REFUSED));
      }
      await answer(0);
      if (name === "control") this.onCommand(bytes);
      return;
    }
    // reads
    this.log.reads.push(name);
    if (this.behaviour.refuseReads?.includes(name)) return void (await answer(GATT_REFUSED));
    if (name === "data") {
      const value = this.pending.shift();
      if (!value) return void (await answer(GATT_REFUSED));
      await answer(0, value);
      const seq = value[0]! | (value[1]! << 8);
      this.log.sent.push(seq);
      if (this.dropAfter !== null && seq === this.dropAfter) {
        this.dropAfter = null;
        this.dropWhenIdle = true; // by the feeder, once no read is in flight (see feed())
      }
      return;
    }
    if (name === "throws") {
      // A list_held answer the feeder reads (fires characteristicvaluechanged on the page), or the newest held.
      const value = this.pendingThrows.shift() ?? (this.held > 0 ? await this.summaryBytes() : null);
      return void (await (value ? answer(0, value) : answer(GATT_REFUSED)));
    }
    const text = (s: string) => new TextEncoder().encode(s);
    const values: Record<string, () => Uint8Array | Promise<Uint8Array>> = {
      status: () => this.statusBytes(),
      manufacturer_name: () => text("MOLADIS"),
      model_number: () => text("LSM9DS1"),
      firmware_revision: () => text(this.base.firmware),
      battery_level: () => Uint8Array.of(this.battery()),
    };
    const value = values[name];
    await (value ? answer(0, await value()) : answer(GATT_REFUSED));
  }

  private onCommand(b: Uint8Array): void {
    const dv = new DataView(b.buffer, b.byteOffset, b.byteLength);
    const known = COMMAND_LENGTHS[b[0] ?? 0];
    const at_ms = this.ms();
    this.lastResult = 0;
    if (!known || known[1] !== b.length) {
      this.log.commands.push({ op: "invalid", at_ms, bytes: [...b] });
      this.lastResult = known ? 2 : 1;
      return this.notifyStatus();
    }
    const [op] = known;
    const phases = this.behaviour.phases_ms ?? [300, 600, 200];
    switch (op) {
      case "start_capture":
        this.log.commands.push({ op, at_ms });
        this.setState("stabilising");
        this.after(phases[0], () => this.setState("capturing"));
        this.after(phases[0] + phases[1], () => this.setState("processing"));
        this.after(phases[0] + phases[1] + phases[2], () => {
          this.held = 1;
          this.setState("ready");
        });
        return;
      case "start_transfer":
        this.log.commands.push({ op, at_ms, capture_id: dv.getUint16(1, true) });
        this.setState("transferring");
        this.after(this.behaviour.firstNotificationDelay_ms ?? 0, () => this.send(this.firstPass));
        return;
      case "resend": {
        const from = dv.getUint16(3, true);
        const to = dv.getUint16(5, true);
        this.log.commands.push({ op, at_ms, capture_id: dv.getUint16(1, true), from_seq: from, to_seq: to });
        const last = to === 0xffff ? this.all.length - 1 : Math.min(to, this.all.length - 1);
        this.state = "transferring";
        return this.send(this.all.slice(from, last + 1));
      }
      case "ack": {
        const crc = dv.getUint32(3, true);
        this.log.commands.push({ op, at_ms, capture_id: dv.getUint16(1, true), crc32: crc });
        if (crc !== this.capture.summary.crc32) {
          this.lastResult = 6;
          return this.notifyStatus();
        }
        this.held = 0;
        if (this.behaviour.quietAfterAck) {
          this.state = "idle";
          return;
        }
        this.setState("acknowledged");
        this.after(200, () => this.setState("idle"));
        return;
      }
      case "set_time":
        this.log.commands.push({ op, at_ms, unix_ms: Number(dv.getBigUint64(1, true)) });
        return;
      case "set_mode": {
        const mode = b[1]!;
        this.log.commands.push({ op, at_ms, mode });
        if (mode > 1) this.lastResult = RESULTS.indexOf("bad_range");
        else this.mode = mode === 1 ? "continuous" : "button";
        return this.notifyStatus();
      }
      case "list_held":
        this.log.commands.push({ op, at_ms });
        if (this.held > 0) void this.summaryBytes().then((v) => this.sendThrows([v]), this.report);
        return;
      case "delete_throw": {
        const id = dv.getUint16(1, true);
        this.log.commands.push({ op, at_ms, throw_id: id });
        if (this.held > 0 && id === this.capture.summary.capture_id) this.held = 0;
        else this.lastResult = RESULTS.indexOf("no_such_capture");
        return this.notifyStatus();
      }
      default:
        this.log.commands.push({ op, at_ms });
        this.pending = [];
    }
  }

  private setState(state: State): void {
    this.state = state;
    this.notifyStatus();
  }

  /** A status notification: the page's status characteristic read once from the test side. */
  private notifyStatus(): void {
    if (this.connected) void this.readOnPage("status", 1);
  }

  /** Summaries "notified" on throws: the page's characteristic read once per value. */
  private sendThrows(values: Uint8Array[]): void {
    if (!this.connected) return;
    this.pendingThrows.push(...values);
    void this.readOnPage("throws", values.length);
  }

  private send(values: Uint8Array[]): void {
    if (!this.connected) return;
    this.pending.push(...values);
    void this.feed();
  }

  private async feed(): Promise<void> {
    if (this.feeding) return;
    this.feeding = true;
    const generation = this.generation;
    try {
      while (this.pending.length > 0 && this.connected && !this.closed && generation === this.generation) {
        // Read up to the seq after which the link drops, and drop it between reads: a read still
        // in flight at simulateGATTDisconnection left Chromium's emulated link half up (no
        // connection request on the next gatt.connect(), writes never delivered).
        const k = this.dropAfter === null ? -1 : this.pending.findIndex((v) => (v[0]! | (v[1]! << 8)) === this.dropAfter);
        const ok = await this.readOnPage("data", k >= 0 ? k + 1 : this.pending.length);
        if (this.dropWhenIdle) {
          this.dropWhenIdle = false;
          await this.drop();
          break;
        }
        if (!ok) break;
      }
    } finally {
      if (generation === this.generation) this.feeding = false;
    }
  }

  /** Reads the page's own characteristic `count` times; false when the link went away. */
  private async readOnPage(name: string, count: number): Promise<boolean> {
    const uuid = this.table.flatMap((s) => s.characteristics.map((c) => ({ ...c, service: s.uuid }))).find((c) => c.name === name);
    if (!this.page || !uuid) return false;
    try {
      await this.page.evaluate(
        async ({ service, characteristic, count, name }) => {
          const device = (await navigator.bluetooth.getDevices()).find((d) => d.name === name);
          if (!device?.gatt?.connected) return;
          const c = await (await device.gatt.getPrimaryService(service)).getCharacteristic(characteristic);
          for (let i = 0; i < count && device.gatt.connected; i++) await c.readValue();
        },
        { service: uuid.service, characteristic: uuid.uuid, count, name: this.peripheral.name },
      );
      return true;
    } catch {
      return false; // the link dropped under the read, or the page went away
    }
  }

  private battery(): number {
    return this.behaviour.battery_pct ?? 81;
  }

  /** The status (version 3) now, as the firmware's codec writes it: devsim's device supplies the
   * fixed part (firmware, IMU, add-on, free heap, vault capacity), this model the rest. */
  private statusBytes(): Promise<Uint8Array> {
    const held = this.held > 0;
    return this.values.bytes("status", {
      ...this.base,
      state: this.state,
      battery_pct: this.battery(),
      mtu: this.capture.summary.mtu,
      captures_held: this.held,
      oldest_capture_id: held ? this.capture.summary.capture_id : 0xffff,
      last_result: RESULTS[this.lastResult] ?? "ok",
      last_peak_speed_cmps: held || this.numberOut ? Math.floor(this.capture.summary.peak_speed_mps * 100 + 0.5) : 0xffff,
      mode: this.mode,
      vault_full: this.held >= (this.base.vault_capacity ?? 0) && (this.base.vault_capacity ?? 0) > 0,
      vault_storage_error: false,
    });
  }

  /** The held capture's summary, as device.cpp sendThrow() writes it (firmware codec). */
  private summaryBytes(): Promise<Uint8Array> {
    return this.values.bytes("throw_summary", summaryOfCapture(this.capture, { detected: this.mode === "continuous" }));
  }
}

interface CharOp {
  characteristicId: string;
  type: string;
  data?: string;
  writeType?: string;
}
