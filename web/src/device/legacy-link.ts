// The thesis device (SPEC §8): one characteristic that notifies 20 ASCII bytes per sample,
// no sequence numbers, no commands. We can only listen, and decide the throw is over when the
// notifications stop.
import { Emitter } from "../app/emitter";
import { LEGACY_GATT } from "../frame-spec";
import { DeviceError } from "./device-error";
import { bytesOf, type CharacteristicLike, type DeviceLike } from "./gatt-like";

export type LegacyEvents = { data: Uint8Array; disconnected: undefined };

export class LegacyLink extends Emitter<LegacyEvents> {
  private char: CharacteristicLike | null = null;

  constructor(readonly device: DeviceLike) {
    super();
    device.addEventListener("gattserverdisconnected", () => this.emit("disconnected", undefined));
  }

  get name(): string {
    return this.device.name ?? LEGACY_GATT.name;
  }

  async connect(): Promise<void> {
    const gatt = this.device.gatt;
    if (!gatt) throw new DeviceError("gatt-failed", `${this.name} has no GATT server`);
    try {
      const server = await gatt.connect();
      const service = await server.getPrimaryService(LEGACY_GATT.service);
      this.char?.removeEventListener("characteristicvaluechanged", this.onValue);
      this.char = await service.getCharacteristic(LEGACY_GATT.characteristic);
      this.char.addEventListener("characteristicvaluechanged", this.onValue);
      await this.char.startNotifications();
    } catch (error) {
      throw new DeviceError("gatt-failed", `could not connect to the thesis device: ${(error as Error).message ?? error}`, { cause: error });
    }
  }

  disconnect(): void {
    this.char?.removeEventListener("characteristicvaluechanged", this.onValue);
    this.device.gatt?.disconnect();
  }

  private readonly onValue = (event: Event): void => {
    const value = (event.target as CharacteristicLike).value;
    if (value) this.emit("data", bytesOf(value));
  };
}

/** The capture log of what arrived (SPEC §8: the §5 records with 20-byte values). */
export function legacyCaptureLog(values: readonly Uint8Array[]): Uint8Array {
  const out = new Uint8Array(values.reduce((n, v) => n + 2 + v.length, 0));
  let o = 0;
  for (const v of values) {
    out[o] = v.length & 0xff;
    out[o + 1] = v.length >> 8;
    out.set(v, o + 2);
    o += 2 + v.length;
  }
  return out;
}
