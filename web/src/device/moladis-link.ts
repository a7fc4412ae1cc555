// The MOLADIS GATT profile (SPEC §2): data notifications, control commands, status, throw
// summaries (SPEC §7.1, optional: a device before status version 3 has no `throws`), device
// information and battery. Bytes are parsed only by the frame-spec codec.
import { Emitter } from "../app/emitter";
import { decodeStatus, decodeThrowSummary, encodeCommand, GATT, type Command, type Status, type ThrowSummary } from "../frame-spec";
import { DEFAULT_GATT_TIMEOUTS, DeviceError, withTimeout, type DeviceStep, type GattTimeouts } from "./device-error";
import { bytesOf, type CharacteristicLike, type DeviceLike, type GattServerLike } from "./gatt-like";

export interface DeviceInfo {
  manufacturer: string | null;
  model: string | null;
  firmware: string | null;
}

export type LinkEvents = {
  data: Uint8Array;
  status: Status;
  /** A throw the wristband holds (a detected throw, or one answer to list_held). */
  summary: ThrowSummary;
  disconnected: undefined;
  /** Failures inside notification handlers (a status that does not decode): never swallowed. */
  error: DeviceError;
};

export class MoladisLink extends Emitter<LinkEvents> {
  private server: GattServerLike | null = null;
  private dataChar: CharacteristicLike | null = null;
  private controlChar: CharacteristicLike | null = null;
  private statusChar: CharacteristicLike | null = null;
  private throwsChar: CharacteristicLike | null = null;
  private closing = false;

  constructor(
    readonly device: DeviceLike,
    private readonly timeouts: GattTimeouts = DEFAULT_GATT_TIMEOUTS,
  ) {
    super();
    device.addEventListener("gattserverdisconnected", () => {
      if (!this.closing) this.emit("disconnected", undefined);
    });
  }

  get name(): string {
    return this.device.name ?? "MOLADIS device";
  }

  get connected(): boolean {
    return this.server?.connected ?? false;
  }

  /** The device has the `throws` characteristic (SPEC §7.1): it tells of each throw it holds
   * before the samples come. False for a device before status version 3. */
  get hasThrowSummaries(): boolean {
    return this.throwsChar !== null;
  }

  /** Connects (or reconnects: handles from a dropped link are stale, so all are fetched anew).
   * Every step has its own time limit; a failure names the step (DeviceError.step). */
  async connect(): Promise<void> {
    const gatt = this.device.gatt;
    if (!gatt) throw new DeviceError("gatt-failed", `${this.name} has no GATT server`, { step: "connect" });
    this.closing = false;
    const { connect_ms, step_ms } = this.timeouts;
    this.server = await this.step("connect", `connecting to ${this.name}`, connect_ms, () => gatt.connect());
    const server = this.server;
    const service = await this.step("discover", `finding the MOLADIS service on ${this.name}`, step_ms, () => server.getPrimaryService(GATT.service), "unsupported");
    this.detach();
    const char = (uuid: string, what: string) => this.step("discover", `finding the ${what} characteristic ${uuid}`, step_ms, () => service.getCharacteristic(uuid), "unsupported");
    this.dataChar = await char(GATT.data, "data");
    this.controlChar = await char(GATT.control, "control");
    this.statusChar = await char(GATT.status, "status");
    this.throwsChar = await char(GATT.throws, "throws").catch((error: unknown) => {
      if (error instanceof DeviceError && error.code === "unsupported") return null; // an older device: it still works
      throw error;
    });
    this.dataChar.addEventListener("characteristicvaluechanged", this.onData);
    this.statusChar.addEventListener("characteristicvaluechanged", this.onStatus);
    this.throwsChar?.addEventListener("characteristicvaluechanged", this.onThrow);
    const data = this.dataChar;
    const status = this.statusChar;
    const throws = this.throwsChar;
    await this.step("subscribe", "subscribing to data notifications", step_ms, () => data.startNotifications());
    await this.step("subscribe", "subscribing to status notifications", step_ms, () => status.startNotifications());
    if (throws) await this.step("subscribe", "subscribing to throw summaries", step_ms, () => throws.startNotifications());
  }

  /** One GATT step under its time limit; a DOMException becomes a DeviceError naming the step.
   * NotFoundError (no such service or characteristic) is `notFound`: the device lacks it. */
  private async step<T>(step: DeviceStep, what: string, ms: number, run: () => Promise<T>, notFound: "unsupported" | "gatt-failed" = "gatt-failed"): Promise<T> {
    try {
      return await withTimeout(run(), ms, what, step);
    } catch (error) {
      if (error instanceof DeviceError) throw error;
      const code = error instanceof DOMException && error.name === "NotFoundError" ? notFound : "gatt-failed";
      throw new DeviceError(code, `${what}: ${(error as Error).message ?? error}`, { cause: error, step });
    }
  }

  async readStatus(): Promise<Status> {
    const status = this.need(this.statusChar, "status");
    const value = await this.step("read-status", "reading the status", this.timeouts.step_ms, () => status.readValue());
    try {
      return decodeStatus(bytesOf(value));
    } catch (error) {
      throw new DeviceError("protocol", `the status did not decode: ${(error as Error).message}`, { cause: error, step: "read-status" });
    }
  }

  async send(command: Command): Promise<void> {
    const control = this.need(this.controlChar, "control");
    const step: DeviceStep = command.op === "set_time" ? "set-time" : "command";
    await this.step(step, `${command.op} was not accepted`, this.timeouts.step_ms, () => control.writeValueWithResponse(new Uint8Array(encodeCommand(command))));
  }

  /** Device Information and Battery are optional: a device without them still works. */
  async readInfo(): Promise<DeviceInfo> {
    const info: DeviceInfo = { manufacturer: null, model: null, firmware: null };
    if (!this.server) return info;
    try {
      const server = this.server;
      const ms = this.timeouts.step_ms;
      const service = await withTimeout(server.getPrimaryService(GATT.deviceInformation), ms, "Device Information", "discover");
      const text = new TextDecoder();
      const read = async (uuid: number) => {
        try {
          return text.decode(bytesOf(await withTimeout(service.getCharacteristic(uuid).then((c) => c.readValue()), ms, `Device Information ${uuid}`, "discover")));
        } catch {
          return null;
        }
      };
      info.manufacturer = await read(GATT.manufacturerName);
      info.model = await read(GATT.modelNumber);
      info.firmware = await read(GATT.firmwareRevision);
    } catch {
      // no Device Information service
    }
    return info;
  }

  async readBattery_pct(): Promise<number | null> {
    if (!this.server) return null;
    try {
      const server = this.server;
      const value = await withTimeout(
        server.getPrimaryService(GATT.battery).then((service) => service.getCharacteristic(GATT.batteryLevel)).then((c) => c.readValue()),
        this.timeouts.step_ms, "Battery Level", "discover");
      return value.byteLength >= 1 ? value.getUint8(0) : null;
    } catch {
      return null;
    }
  }

  /** Closes the link (also one still being set up: a timed-out connect may yet succeed). */
  disconnect(): void {
    this.closing = true;
    this.detach();
    (this.server ?? this.device.gatt)?.disconnect();
  }

  private need(char: CharacteristicLike | null, what: string): CharacteristicLike {
    if (!char || !this.connected) throw new DeviceError("disconnected", `${this.name} is not connected (needed ${what})`, { step: "command" });
    return char;
  }

  private detach(): void {
    this.dataChar?.removeEventListener("characteristicvaluechanged", this.onData);
    this.statusChar?.removeEventListener("characteristicvaluechanged", this.onStatus);
    this.throwsChar?.removeEventListener("characteristicvaluechanged", this.onThrow);
  }

  private readonly onData = (event: Event): void => {
    const value = (event.target as CharacteristicLike).value;
    if (value) this.emit("data", bytesOf(value));
  };

  private readonly onStatus = (event: Event): void => {
    const value = (event.target as CharacteristicLike).value;
    if (!value) return;
    try {
      this.emit("status", decodeStatus(bytesOf(value)));
    } catch (error) {
      this.emit("error", new DeviceError("protocol", `status notification did not decode: ${(error as Error).message}`, { cause: error }));
    }
  };

  private readonly onThrow = (event: Event): void => {
    const value = (event.target as CharacteristicLike).value;
    if (!value) return;
    try {
      this.emit("summary", decodeThrowSummary(bytesOf(value)));
    } catch (error) {
      this.emit("error", new DeviceError("protocol", `throw summary notification did not decode: ${(error as Error).message}`, { cause: error }));
    }
  };
}
