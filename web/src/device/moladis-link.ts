// The MOLADIS GATT profile (SPEC §2): data notifications, control commands, status, device
// information and battery. Bytes are parsed only by the frame-spec codec.
import { Emitter } from "../app/emitter";
import { decodeStatus, encodeCommand, GATT, type Command, type Status } from "../frame-spec";
import { DeviceError } from "./device-error";
import { bytesOf, type CharacteristicLike, type DeviceLike, type GattServerLike } from "./gatt-like";

export interface DeviceInfo {
  manufacturer: string | null;
  model: string | null;
  firmware: string | null;
}

export type LinkEvents = {
  data: Uint8Array;
  status: Status;
  disconnected: undefined;
  /** Failures inside notification handlers (a status that does not decode): never swallowed. */
  error: DeviceError;
};

export class MoladisLink extends Emitter<LinkEvents> {
  private server: GattServerLike | null = null;
  private dataChar: CharacteristicLike | null = null;
  private controlChar: CharacteristicLike | null = null;
  private statusChar: CharacteristicLike | null = null;
  private closing = false;

  constructor(readonly device: DeviceLike) {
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

  /** Connects (or reconnects: handles from a dropped link are stale, so all are fetched anew). */
  async connect(): Promise<void> {
    const gatt = this.device.gatt;
    if (!gatt) throw new DeviceError("gatt-failed", `${this.name} has no GATT server`);
    this.closing = false;
    try {
      this.server = await gatt.connect();
      const service = await this.server.getPrimaryService(GATT.service);
      this.detach();
      this.dataChar = await service.getCharacteristic(GATT.data);
      this.controlChar = await service.getCharacteristic(GATT.control);
      this.statusChar = await service.getCharacteristic(GATT.status);
      this.dataChar.addEventListener("characteristicvaluechanged", this.onData);
      this.statusChar.addEventListener("characteristicvaluechanged", this.onStatus);
      await this.dataChar.startNotifications();
      await this.statusChar.startNotifications();
    } catch (error) {
      if (error instanceof DeviceError) throw error;
      throw new DeviceError("gatt-failed", `could not connect to ${this.name}: ${(error as Error).message ?? error}`, { cause: error });
    }
  }

  async readStatus(): Promise<Status> {
    const value = await this.need(this.statusChar, "status").readValue();
    return decodeStatus(bytesOf(value));
  }

  async send(command: Command): Promise<void> {
    const control = this.need(this.controlChar, "control");
    try {
      await control.writeValueWithResponse(new Uint8Array(encodeCommand(command)));
    } catch (error) {
      throw new DeviceError("gatt-failed", `${command.op} was not accepted: ${(error as Error).message ?? error}`, { cause: error });
    }
  }

  /** Device Information and Battery are optional: a device without them still works. */
  async readInfo(): Promise<DeviceInfo> {
    const info: DeviceInfo = { manufacturer: null, model: null, firmware: null };
    if (!this.server) return info;
    try {
      const service = await this.server.getPrimaryService(GATT.deviceInformation);
      const text = new TextDecoder();
      const read = async (uuid: number) => {
        try {
          return text.decode(bytesOf(await (await service.getCharacteristic(uuid)).readValue()));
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
      const service = await this.server.getPrimaryService(GATT.battery);
      const value = await (await service.getCharacteristic(GATT.batteryLevel)).readValue();
      return value.byteLength >= 1 ? value.getUint8(0) : null;
    } catch {
      return null;
    }
  }

  disconnect(): void {
    this.closing = true;
    this.detach();
    this.server?.disconnect();
  }

  private need(char: CharacteristicLike | null, what: string): CharacteristicLike {
    if (!char || !this.connected) throw new DeviceError("disconnected", `${this.name} is not connected (needed ${what})`);
    return char;
  }

  private detach(): void {
    this.dataChar?.removeEventListener("characteristicvaluechanged", this.onData);
    this.statusChar?.removeEventListener("characteristicvaluechanged", this.onStatus);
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
}
